//! The catalogue of methods: names, aliases, update formulas, claimed orders, and the parsing
//! of method lists (`fe,rk4`, `notes`, `all`, `tableau:PATH`).

use std::path::Path;

use serde::Serialize;

use super::alpha::{self, AlphaFamily, AlphaParams};
use super::bathe;
use super::{FixedKind, Method, PartitionedKind, Scheme, Tableau, tableau};
use crate::error::{Error, Result};

/// The two families of the catalogue.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Runge-Kutta from a Butcher tableau; any equation (second order as x' = v, v' = a).
    RungeKutta,
    /// A scheme that treats position and velocity differently; second-order equations only.
    Partitioned,
}

/// One row of `teq methods`.
#[derive(Clone, Debug, Serialize)]
pub struct MethodInfo {
    pub name: String,
    pub aliases: Vec<&'static str>,
    pub family: Family,
    pub implicit: bool,
    pub order: Option<u32>,
    pub order_damped: Option<u32>,
    /// Force evaluations per step (per Newton iteration for an implicit method).
    pub force_evals_per_step: u32,
    pub update: String,
}

/// Catalogue entry: name, aliases, update formula, and how to build it (scheme, order,
/// damped order).
struct Entry {
    name: &'static str,
    aliases: &'static [&'static str],
    update: &'static str,
    /// Its colour on every figure.
    colour: [u8; 3],
    /// The parameters its name takes.
    takes: Takes,
    build: fn() -> (Scheme, u32, u32),
}

/// The parameters a method's name takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Takes {
    Nothing,
    /// `beta`, `gamma` (also as the `--beta`, `--gamma` shorthand).
    Newmark,
    /// A member of the generalized-alpha family ([`alpha::parse`]).
    Alpha(AlphaFamily),
    /// The Bathe method's `gamma` ([`bathe::parse`]).
    Bathe,
}

// Colours of the methods on figures. Okabe & Ito, "Color Universal Design" (2008), and Paul
// Tol, "Colour schemes" (SRON/EPS/TN/09-002, 2021): sets chosen to stay distinct under the
// common colour-vision deficiencies. No safe set has fifteen colours, so each series of a figure
// also has its own dash and marker (by its position: see `report::plot::style`). The methods of
// the notes (drawn together by default) have the most distinct colours.
const OI_BLUE: [u8; 3] = [0x00, 0x72, 0xB2];
const OI_ORANGE: [u8; 3] = [0xE6, 0x9F, 0x00];
const OI_VERMILLION: [u8; 3] = [0xD5, 0x5E, 0x00];
const OI_GREEN: [u8; 3] = [0x00, 0x9E, 0x73];
const OI_PURPLE: [u8; 3] = [0xCC, 0x79, 0xA7];
const OI_SKY: [u8; 3] = [0x56, 0xB4, 0xE9];
const TOL_INDIGO: [u8; 3] = [0x33, 0x22, 0x88];
const TOL_WINE: [u8; 3] = [0x88, 0x22, 0x55];
const TOL_OLIVE: [u8; 3] = [0x99, 0x99, 0x33];
const TOL_GREEN: [u8; 3] = [0x11, 0x77, 0x33];
const TOL_GOLD: [u8; 3] = [0xDD, 0xAA, 0x33];
const TOL_TEAL: [u8; 3] = [0x44, 0xAA, 0x99];
const TOL_MAGENTA: [u8; 3] = [0xAA, 0x44, 0x99];
const TOL_CYAN: [u8; 3] = [0x88, 0xCC, 0xEE];
const TOL_ROSE: [u8; 3] = [0xCC, 0x66, 0x77];
// Tol's vibrant set, for the generalized-alpha family and the central difference.
const TOL_ORANGE: [u8; 3] = [0xEE, 0x77, 0x33];
const TOL_VIBRANT_TEAL: [u8; 3] = [0x00, 0x99, 0x88];
const TOL_VIBRANT_MAGENTA: [u8; 3] = [0xEE, 0x33, 0x77];
const TOL_VIBRANT_BLUE: [u8; 3] = [0x00, 0x77, 0xBB];
// The rest of Tol's vibrant set, for BDF2 and the Bathe method.
const TOL_VIBRANT_CYAN: [u8; 3] = [0x33, 0xBB, 0xEE];
const TOL_VIBRANT_RED: [u8; 3] = [0xCC, 0x33, 0x11];

fn rk(tableau: Tableau, fixed: Option<FixedKind>) -> Scheme {
    Scheme::RungeKutta { tableau, fixed }
}

const ENTRIES: &[Entry] = &[
    Entry {
        name: "forward-euler",
        aliases: &["fe", "euler"],
        colour: OI_BLUE,
        takes: Takes::Nothing,
        update: "y1 = y0 + h f(y0)",
        build: || {
            (
                rk(Tableau::forward_euler(), Some(FixedKind::ForwardEuler)),
                1,
                1,
            )
        },
    },
    Entry {
        name: "midpoint",
        aliases: &["modified-euler"],
        colour: OI_ORANGE,
        takes: Takes::Nothing,
        update: "y1 = y0 + h f(y0 + h/2 f(y0))",
        build: || (rk(Tableau::midpoint(), Some(FixedKind::Midpoint)), 2, 2),
    },
    Entry {
        name: "heun",
        aliases: &["explicit-trapezoidal"],
        colour: TOL_TEAL,
        takes: Takes::Nothing,
        update: "y1 = y0 + h/2 (f(y0) + f(y0 + h f(y0)))",
        build: || (rk(Tableau::heun(), Some(FixedKind::Heun)), 2, 2),
    },
    Entry {
        name: "rk3",
        aliases: &["kutta3"],
        colour: OI_VERMILLION,
        takes: Takes::Nothing,
        update: "Kutta's third-order tableau",
        build: || (rk(Tableau::rk3(), Some(FixedKind::Rk3)), 3, 3),
    },
    Entry {
        name: "tvd-rk3",
        aliases: &["ssprk3"],
        colour: OI_GREEN,
        takes: Takes::Nothing,
        update: "Shu-Osher: convex combinations of Forward Euler steps",
        build: || (rk(Tableau::ssprk3(), Some(FixedKind::Ssprk3)), 3, 3),
    },
    Entry {
        name: "rk4",
        aliases: &["classic-rk4"],
        colour: OI_PURPLE,
        takes: Takes::Nothing,
        update: "the classic four-stage tableau",
        build: || (rk(Tableau::rk4(), Some(FixedKind::Rk4)), 4, 4),
    },
    Entry {
        name: "backward-euler",
        aliases: &["be", "implicit-euler"],
        colour: TOL_INDIGO,
        takes: Takes::Nothing,
        update: "y1 = y0 + h f(y1)",
        build: || (rk(Tableau::backward_euler(), None), 1, 1),
    },
    Entry {
        name: "trapezoidal",
        aliases: &["trapezoid", "crank-nicolson"],
        colour: TOL_WINE,
        takes: Takes::Nothing,
        update: "y1 = y0 + h/2 (f(y0) + f(y1))",
        build: || (rk(Tableau::trapezoidal(), None), 2, 2),
    },
    Entry {
        name: "implicit-midpoint",
        aliases: &["gauss1"],
        colour: TOL_MAGENTA,
        takes: Takes::Nothing,
        update: "y1 = y0 + h f((y0 + y1)/2)",
        build: || (rk(Tableau::implicit_midpoint(), None), 2, 2),
    },
    Entry {
        name: "symplectic-euler",
        aliases: &["se", "semi-implicit-euler"],
        colour: OI_SKY,
        takes: Takes::Nothing,
        update: "v1 = v0 + h a(x0, v0); x1 = x0 + h v1",
        build: || (Scheme::Partitioned(PartitionedKind::SymplecticEuler), 1, 1),
    },
    Entry {
        name: "symplectic-euler-xv",
        aliases: &["se-xv"],
        colour: TOL_CYAN,
        takes: Takes::Nothing,
        update: "x1 = x0 + h v0; v1 = v0 + h a(x1, v0)",
        build: || {
            (
                Scheme::Partitioned(PartitionedKind::SymplecticEulerXv),
                1,
                1,
            )
        },
    },
    Entry {
        name: "staggered-euler",
        aliases: &["staggered", "leapfrog"],
        colour: TOL_OLIVE,
        takes: Takes::Nothing,
        update: "v1/2 = v0 + h/2 a0; x(n+1) = x(n) + h v(n+1/2); v(n+3/2) = v(n+1/2) + h a(x(n+1), v(n+1/2)); vN = v(N-1/2) + h/2 a(xN, v(N-1/2))",
        build: || (Scheme::Partitioned(PartitionedKind::Staggered), 2, 1),
    },
    Entry {
        name: "common-explicit",
        aliases: &["common"],
        colour: TOL_GREEN,
        takes: Takes::Nothing,
        update: "v1 = v0 + h a(x0, v0); x1 = x0 + h (v0 + v1)/2",
        build: || (Scheme::Partitioned(PartitionedKind::CommonExplicit), 1, 1),
    },
    Entry {
        name: "implicit-compromise",
        aliases: &["compromise"],
        colour: TOL_GOLD,
        takes: Takes::Nothing,
        update: "x1 = x0 + h (v0 + v1)/2; v1 = v0 + h a((x0 + x1)/2, v1)",
        build: || (Scheme::ImplicitCompromise, 2, 1),
    },
    Entry {
        name: "newmark",
        aliases: &["newmark-beta"],
        colour: TOL_ROSE,
        takes: Takes::Newmark,
        update: "x1 = x0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1); v1 = v0 + h ((1 - gamma) a0 + gamma a1)",
        build: || {
            (
                Scheme::Newmark {
                    beta: 0.25,
                    gamma: 0.5,
                },
                2,
                2,
            )
        },
    },
    Entry {
        name: "generalized-alpha",
        aliases: &["chung-hulbert", "gen-alpha"],
        colour: TOL_ORANGE,
        takes: Takes::Alpha(AlphaFamily::Generalized),
        update: "M a(n+1-alpha_m) + D v(n+1-alpha_f) + K x(n+1-alpha_f) = 0, y(n+1-alpha) = (1-alpha) y(n+1) + alpha y(n); Newmark's x1, v1; from rho_inf: alpha_m = (2 rho_inf - 1)/(rho_inf + 1), alpha_f = rho_inf/(rho_inf + 1), gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2/4",
        build: || (Scheme::Alpha(AlphaParams::GeneralizedRho(0.8)), 2, 2),
    },
    Entry {
        name: "hht-alpha",
        aliases: &["hht"],
        colour: TOL_VIBRANT_TEAL,
        takes: Takes::Alpha(AlphaFamily::Hht),
        update: "generalized-alpha with alpha_m = 0, alpha_f = (1 - rho_inf)/(1 + rho_inf) = -alpha, gamma = 1/2 + alpha_f, beta = (1 + alpha_f)^2/4",
        build: || (Scheme::Alpha(AlphaParams::HhtRho(0.8)), 2, 2),
    },
    Entry {
        name: "wbz-alpha",
        aliases: &["bossak", "wbz"],
        colour: TOL_VIBRANT_MAGENTA,
        takes: Takes::Alpha(AlphaFamily::Wbz),
        update: "generalized-alpha with alpha_f = 0, alpha_m = (rho_inf - 1)/(rho_inf + 1), gamma = 1/2 - alpha_m, beta = (1 - alpha_m)^2/4",
        build: || (Scheme::Alpha(AlphaParams::WbzRho(0.8)), 2, 2),
    },
    Entry {
        name: "central-difference",
        aliases: &[],
        colour: TOL_VIBRANT_BLUE,
        takes: Takes::Nothing,
        update: "Newmark with beta = 0, gamma = 1/2: x1 = x0 + h v0 + h^2/2 a0; v1 = v0 + h (a0 + a1)/2 (a solve with M + h/2 D)",
        build: || {
            (
                Scheme::Newmark {
                    beta: 0.0,
                    gamma: 0.5,
                },
                2,
                2,
            )
        },
    },
    Entry {
        name: "bdf2",
        aliases: &[],
        colour: TOL_VIBRANT_CYAN,
        takes: Takes::Nothing,
        update: "(3 y(n+1) - 4 y(n) + y(n-1)) / (2h) = f(y(n+1)) on y = (x, v); the first step by the trapezoidal rule",
        build: || (Scheme::Bdf2, 2, 2),
    },
    Entry {
        name: "bathe",
        aliases: &["bathe-2005"],
        colour: TOL_VIBRANT_RED,
        takes: Takes::Bathe,
        update: "Bathe & Baig 2005: Y = y0 + gamma h/2 (f(y0) + f(Y)) (trapezoidal to t + gamma h); c1 y0 + c2 Y + c3 y1 = f(y1), c1 = (1 - gamma)/(gamma h), c2 = -1/((1 - gamma) gamma h), c3 = (2 - gamma)/((1 - gamma) h) (three-point backward Euler)",
        build: || (rk(bathe::tableau(bathe::GAMMA_DEFAULT), None), 2, 2),
    },
];

/// The methods of the lecture notes (what `-m notes`, the default, stands for).
pub const NOTES_METHODS: [&str; 11] = [
    "forward-euler",
    "midpoint",
    "rk3",
    "tvd-rk3",
    "rk4",
    "backward-euler",
    "trapezoidal",
    "symplectic-euler",
    "staggered-euler",
    "common-explicit",
    "implicit-compromise",
];

/// The names that `-m all` stands for, in catalogue order.
pub fn all_names() -> Vec<&'static str> {
    ENTRIES.iter().map(|e| e.name).collect()
}

/// Options that shape a method beyond its name: Newmark's parameters (None: 1/4 and 1/2).
#[derive(Clone, Copy, Debug, Default)]
pub struct MethodOptions {
    pub beta: Option<f64>,
    pub gamma: Option<f64>,
}

impl MethodOptions {
    pub fn newmark(beta: f64, gamma: f64) -> Self {
        MethodOptions {
            beta: Some(beta),
            gamma: Some(gamma),
        }
    }
}

/// The colour of a built-in method on figures, by the name it prints (a method with
/// parameters, `newmark(beta=0.3,gamma=0.6)`, has its family's colour); None for a name the
/// catalogue does not know.
pub fn figure_colour(name: &str) -> Option<[u8; 3]> {
    let base = name.split('(').next().unwrap_or(name);
    ENTRIES.iter().find(|e| e.name == base).map(|e| e.colour)
}

/// Whether a printed name is a built-in method's (the catalogue's names, with or without
/// parameters).
pub fn is_catalogue_name(name: &str) -> bool {
    figure_colour(name).is_some()
}

fn entry(name: &str) -> Option<&'static Entry> {
    ENTRIES.iter().find(|e| {
        e.name.eq_ignore_ascii_case(name) || e.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    })
}

impl Method {
    /// Look a method up by name or alias (case-insensitive), or load `tableau:PATH`.
    pub fn from_name(name: &str, opts: &MethodOptions) -> Result<Method> {
        if let Some(path) = name.strip_prefix("tableau:") {
            if path.trim().is_empty() {
                return Err(Error::Tableau {
                    path: path.into(),
                    field: "path".into(),
                    message: format!(
                        "'{name}' names no file: give tableau:PATH, the path of a Butcher \
                         tableau file"
                    ),
                });
            }
            let loaded = tableau::load(Path::new(path))?;
            return Ok(Method {
                name: loaded.name.unwrap_or_else(|| name.to_string()),
                scheme: Scheme::RungeKutta {
                    tableau: loaded.tableau,
                    fixed: None,
                },
                // The order the coefficients have (for time-dependent problems, with c as
                // written), not the order the file states (a warning says where they differ).
                order: Some(loaded.algebra.order),
                order_damped: Some(loaded.algebra.order),
                warnings: loaded.warnings,
                source: Some(Path::new(path).to_path_buf()),
            });
        }
        let full = name;
        let (name, params) = parameters(name)?;
        let entry = entry(name).ok_or_else(|| Error::UnknownMethod {
            name: name.to_string(),
            suggestion: crate::error::suggest(
                &name.to_ascii_lowercase(),
                ENTRIES
                    .iter()
                    .flat_map(|e| std::iter::once(e.name).chain(e.aliases.iter().copied())),
            ),
        })?;
        let (mut scheme, mut order, mut order_damped) = (entry.build)();
        let mut warnings = Vec::new();
        if !params.is_empty() && entry.takes == Takes::Nothing {
            return Err(Error::invalid(
                "--methods",
                full,
                format!(
                    "{} takes no parameters (newmark(beta=B,gamma=G), generalized-alpha, \
                     hht-alpha, wbz-alpha and bathe(gamma=G) do)",
                    entry.name
                ),
            ));
        }
        let name = match entry.takes {
            Takes::Nothing => entry.name.to_string(),
            Takes::Alpha(family) => {
                let (p, printed) = alpha::parse(family, entry.name, full, &params)?;
                order = if p.second_order() { 2 } else { 1 };
                order_damped = order;
                warnings = alpha::warnings(&p, &printed);
                scheme = Scheme::Alpha(p);
                printed
            }
            Takes::Newmark => newmark(&mut scheme, full, &params, opts, &mut order)?,
            Takes::Bathe => {
                let (gamma, printed) = bathe::parse(entry.name, full, &params)?;
                scheme = rk(bathe::tableau(gamma), None);
                printed
            }
        };
        order_damped = order_damped.min(order);
        Ok(Method {
            name,
            scheme,
            order: Some(order),
            order_damped: Some(order_damped),
            warnings,
            source: None,
        })
    }

    /// Parse a comma-separated list (`fe,rk4`), with `all` and `notes` expanded.
    pub fn parse_list(list: &str, opts: &MethodOptions) -> Result<Vec<Method>> {
        let names = expand_list(list)?;
        let methods = names
            .iter()
            .map(|n| Method::from_name(n, opts))
            .collect::<Result<Vec<_>>>()?;
        // The flags shape a plain `newmark` only (one named with parameters has its own).
        let newmark = names
            .iter()
            .zip(&methods)
            .any(|(n, _)| !n.contains('(') && entry(n).is_some_and(|e| e.takes == Takes::Newmark));
        for (flag, v) in [("--beta", opts.beta), ("--gamma", opts.gamma)] {
            if let Some(v) = v
                && !newmark
            {
                return Err(Error::invalid(
                    flag,
                    v,
                    "only a plain newmark takes --beta and --gamma; add newmark to --methods, or write \
                     newmark(beta=B,gamma=G)",
                ));
            }
        }
        Ok(methods)
    }

    pub fn info(&self) -> MethodInfo {
        let base = self.name.split('(').next().unwrap_or(&self.name);
        let entry = match self.scheme {
            Scheme::RungeKutta { fixed: None, .. } if self.source.is_some() => None,
            _ => entry(base),
        };
        MethodInfo {
            name: self.name.clone(),
            aliases: entry.map(|e| e.aliases.to_vec()).unwrap_or_default(),
            family: self.family(),
            implicit: self.is_implicit(),
            order: self.order,
            order_damped: self.order_damped,
            force_evals_per_step: self.force_evals_per_step(),
            update: match (entry, self.tableau()) {
                (Some(e), _) => e.update.to_string(),
                (None, Some(t)) => format!(
                    "user Butcher tableau ({} stages, {}): a = {:?}, b = {:?}, c = {:?}",
                    t.stages(),
                    if t.is_explicit() {
                        "explicit"
                    } else {
                        "implicit"
                    },
                    (0..t.stages())
                        .map(|i| (0..t.stages()).map(|j| t.a(i, j)).collect::<Vec<_>>())
                        .collect::<Vec<_>>(),
                    t.b,
                    t.c
                ),
                (None, None) => String::new(),
            },
        }
    }
}

/// Newmark's parameters from the name (or the `--beta`, `--gamma` shorthand of a plain
/// `newmark`): fills the scheme and its order, and returns the name teq prints.
fn newmark(
    scheme: &mut Scheme,
    full: &str,
    params: &[(String, f64)],
    opts: &MethodOptions,
    order: &mut u32,
) -> Result<String> {
    if let Some((k, _)) = params.iter().find(|(k, _)| k != "beta" && k != "gamma") {
        return Err(Error::invalid(
            "--methods",
            full,
            format!(
                "newmark has no parameter '{}'; its parameters are beta (>= 0, default 0.25) \
                 and gamma (>= 0, default 0.5)",
                crate::text::value(k)
            ),
        ));
    }
    // Parameters in the name describe the method whole; the flags are a shorthand for a plain
    // `newmark`.
    let given = |k: &str| params.iter().find(|(q, _)| q == k).map(|p| p.1);
    let (b, g) = if params.is_empty() {
        (opts.beta.unwrap_or(0.25), opts.gamma.unwrap_or(0.5))
    } else {
        (given("beta").unwrap_or(0.25), given("gamma").unwrap_or(0.5))
    };
    for (key, v, flag) in [("beta", b, "--beta"), ("gamma", g, "--gamma")] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(if params.is_empty() {
                Error::invalid(flag, v, "a finite number >= 0")
            } else {
                Error::invalid(
                    "--methods",
                    full,
                    format!("newmark's {key} is a finite number >= 0"),
                )
            });
        }
    }
    *scheme = Scheme::Newmark { beta: b, gamma: g };
    // Newmark is second order exactly when gamma = 1/2 (Hughes, *The Finite Element Method*,
    // 9.1); otherwise first order.
    *order = if g == 0.5 { 2 } else { 1 };
    Ok(if (b, g) != (0.25, 0.5) {
        format!(
            "newmark(beta={},gamma={})",
            crate::num::Num(b),
            crate::num::Num(g)
        )
    } else {
        "newmark".to_string()
    })
}

/// The entries of a comma-separated method list, trimmed, splitting only at the commas
/// outside parentheses (`newmark(beta=0.3,gamma=0.6),rk4` is two entries). Unbalanced
/// parentheses are an error naming the list.
pub fn split_list(list: &str) -> Result<Vec<&str>> {
    let unbalanced = || {
        Error::invalid(
            "--methods",
            list,
            "a comma-separated list of method names, each with its parameters in balanced \
             parentheses, e.g. newmark(beta=0.3,gamma=0.6),rk4 (the parentheses do not match)",
        )
    };
    let (mut out, mut depth, mut start) = (Vec::new(), 0usize, 0);
    for (i, c) in list.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.checked_sub(1).ok_or_else(unbalanced)?,
            ',' if depth == 0 => {
                out.push(list[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    if depth != 0 {
        return Err(unbalanced());
    }
    out.push(list[start..].trim());
    Ok(out)
}

/// A method entry `name(key=value,...)` split into its name and its parameters; a plain name
/// has none. `Err` (naming the entry) for a malformed parameter list.
fn parameters(entry: &str) -> Result<(&str, Vec<(String, f64)>)> {
    let Some(open) = entry.find('(') else {
        return Ok((entry, Vec::new()));
    };
    let bad = |what: String| Error::invalid("--methods", entry, what);
    let name = entry[..open].trim();
    let inner = entry[open + 1..].strip_suffix(')').ok_or_else(|| {
        bad(format!(
            "{name}(KEY=VALUE,...): the parameters end the entry"
        ))
    })?;
    let mut params: Vec<(String, f64)> = Vec::new();
    for p in inner.split(',').map(str::trim) {
        let (k, v) = p.split_once('=').ok_or_else(|| {
            bad(format!(
                "{name}(KEY=VALUE,...): each parameter is KEY=VALUE ('{}' is not)",
                crate::text::value(p)
            ))
        })?;
        let k = k.trim().to_ascii_lowercase();
        let v: f64 = v.trim().parse().map_err(|_| {
            bad(format!(
                "{name}(KEY=VALUE,...): the value of {k} is a number ('{}' is not)",
                crate::text::value(v.trim())
            ))
        })?;
        if params.iter().any(|(q, _)| *q == k) {
            return Err(bad(format!("{name}(...): {k} is given twice")));
        }
        params.push((k, v));
    }
    Ok((name, params))
}

/// Split a method list into names, expanding the words `all` and `notes` (whole entries only,
/// so that a tableau path containing "notes" stays as written). Names are matched without
/// regard to case.
pub fn expand_list(list: &str) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for part in split_list(list)? {
        if part.is_empty() {
            return Err(Error::invalid(
                "--methods",
                list,
                "a comma-separated list of method names, 'notes' or 'all' (an entry is empty)",
            ));
        }
        if part.eq_ignore_ascii_case("all") {
            out.extend(all_names().into_iter().map(String::from));
        } else if part.eq_ignore_ascii_case("notes") {
            out.extend(NOTES_METHODS.iter().map(|s| s.to_string()));
        } else {
            out.push(part.to_string());
        }
    }
    Ok(out)
}

/// The catalogue shown by `teq methods`.
pub fn catalogue() -> Vec<MethodInfo> {
    let opts = MethodOptions::default();
    all_names()
        .into_iter()
        .map(|n| {
            Method::from_name(n, &opts)
                .expect("catalogue names resolve")
                .info()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_aliases_resolve_in_any_case() {
        let o = MethodOptions::default();
        for (alias, name) in [
            ("fe", "forward-euler"),
            ("modified-euler", "midpoint"),
            ("ssprk3", "tvd-rk3"),
            ("be", "backward-euler"),
            ("crank-nicolson", "trapezoidal"),
            ("trapezoid", "trapezoidal"),
            ("RK4", "rk4"),
            ("Symplectic-Euler", "symplectic-euler"),
        ] {
            assert_eq!(Method::from_name(alias, &o).unwrap().name, name);
        }
        assert_eq!(Method::parse_list("all", &o).unwrap().len(), ENTRIES.len());
        assert_eq!(Method::parse_list("Notes", &o).unwrap().len(), 11);
    }

    #[test]
    fn catalogue_rows_describe_their_own_method() {
        // Regression: symplectic-euler-xv once showed symplectic-euler's aliases and update.
        let xv = Method::from_name("se-xv", &MethodOptions::default())
            .unwrap()
            .info();
        assert_eq!(xv.aliases, vec!["se-xv"]);
        assert!(xv.update.starts_with("x1 = x0 + h v0"), "{}", xv.update);
        let nm = Method::from_name("newmark", &MethodOptions::newmark(0.0, 0.5))
            .unwrap()
            .info();
        assert!(nm.update.contains("beta"), "{}", nm.update);
        let mut names: Vec<String> = catalogue().into_iter().map(|m| m.update).collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
    }

    #[test]
    fn unknown_method_suggests_nearest() {
        let e = Method::from_name("rk5", &MethodOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'rk5'") && e.contains("did you mean 'rk4'"),
            "{e}"
        );
        let e = Method::from_name("symplectc-euler", &MethodOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean 'symplectic-euler'"), "{e}");
    }

    #[test]
    fn lists_expand_whole_words_only() {
        // Regression: `xnotesx` was rewritten to `xforward-euler,...x`.
        let e = Method::parse_list("xnotesx", &MethodOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("'xnotesx'"), "{e}");
        assert_eq!(
            expand_list("tableau:my-notes.toml,rk4").unwrap(),
            vec!["tableau:my-notes.toml", "rk4"]
        );
    }

    #[test]
    fn newmark_parameters_need_newmark() {
        let e = Method::parse_list("rk4", &MethodOptions::newmark(f64::NAN, 0.5))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--beta") && e.contains("newmark"), "{e}");
        assert!(Method::parse_list("rk4,newmark", &MethodOptions::newmark(0.3, 0.6)).is_ok());
    }
}
