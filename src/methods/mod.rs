//! Time integrators: one [`Stepper`] trait for every method, the catalogue of names, and the
//! construction of a stepper with its workspace for an equation's dimensions.
//!
//! Methods are data: every Runge-Kutta method is a Butcher [`Tableau`] run by one explicit or
//! one implicit stepper; the partitioned second-order schemes of the notes (slides 21-27) are
//! a handful of update formulas. The analysis never matches on a method's name.

mod explicit;
mod implicit;
mod partitioned;
pub mod tableau;

use std::path::Path;

use serde::Serialize;

pub use explicit::ExplicitRk;
pub use implicit::{ImplicitCompromise, ImplicitRk, Newmark};
pub use partitioned::{ExplicitPartitioned, PartitionedKind};
pub use tableau::Tableau;

use crate::equations::Equation;
use crate::error::{Error, Result};

/// Work done by a run, counted by the steppers themselves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    /// Evaluations of the acceleration (or first-order right-hand side), one per vector.
    pub force_evals: u64,
    /// Evaluations of the Jacobian pair (da/dx, da/dv).
    pub jacobian_evals: u64,
    /// Matrix factorizations (once per run for a linear equation).
    pub factorizations: u64,
    /// Solves with a factored matrix (one per Newton iteration).
    pub linear_solves: u64,
    /// Newton iterations of implicit stages.
    pub newton_iterations: u64,
}

/// Why a step could not be taken. These are results of the run, not program errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepError {
    /// The Newton matrix `I - h A (x) J` is singular at this step size.
    Singular,
    /// Newton's iteration did not reach its tolerance.
    NoConvergence { iterations: u32 },
}

/// One time-stepping method with its workspace, for one equation size and one step `h`.
///
/// The internal state `z` is the method's own: `[x; v]` for most methods, `[x; v; a]` for
/// schemes that carry the last acceleration (Newmark) or a staggered velocity. `observe`
/// reads the physical (x, v) at the current step out of it.
///
/// `prepare` does once per run what does not change from step to step (products of `h` with
/// coefficients, the Jacobian and factorization of a linear equation's Newton matrix), so that
/// `step` allocates nothing.
pub trait Stepper {
    /// Length of the internal state.
    fn state_len(&self) -> usize;
    /// Fix the step size `h` for the steps that follow.
    fn prepare<E: Equation>(
        &mut self,
        eq: &E,
        h: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError>;
    /// Fill the internal state from the physical initial state at time `t0` (by default the
    /// layout `[x; v]`).
    fn start<E: Equation>(
        &mut self,
        _eq: &E,
        _t0: f64,
        x0: &[f64],
        v0: &[f64],
        z: &mut [f64],
        _counts: &mut Counts,
    ) {
        write_xv(z, x0, v0);
    }
    /// Advance the internal state from time `t` to `t + h`.
    fn step<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut [f64],
        counts: &mut Counts,
    ) -> Result<(), StepError>;
    /// The physical state at the time of `z` (by default the head `[x; v]` of the state).
    fn observe(&self, z: &[f64], x: &mut [f64], v: &mut [f64]) {
        read_xv(z, x, v);
    }
}

/// Write (x, v) into the head of an internal state laid out as `[x; v; ...]`.
#[inline]
pub(crate) fn write_xv(z: &mut [f64], x: &[f64], v: &[f64]) {
    let nx = x.len();
    z[..nx].copy_from_slice(x);
    z[nx..nx + v.len()].copy_from_slice(v);
}

/// Read (x, v) from the head of an internal state laid out as `[x; v; ...]`.
#[inline]
pub(crate) fn read_xv(z: &[f64], x: &mut [f64], v: &mut [f64]) {
    let nx = x.len();
    x.copy_from_slice(&z[..nx]);
    v.copy_from_slice(&z[nx..nx + v.len()]);
}

/// The two families of the catalogue.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Runge-Kutta from a Butcher tableau; any equation (second order as x' = v, v' = a).
    RungeKutta,
    /// A scheme that treats position and velocity differently; second-order equations only.
    Partitioned,
}

/// How a method advances, as data.
#[derive(Clone, Debug, PartialEq)]
pub enum Scheme {
    RungeKutta(Tableau),
    Partitioned(PartitionedKind),
    ImplicitCompromise,
    Newmark { beta: f64, gamma: f64 },
}

/// A method: its name and what the catalogue knows of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Method {
    pub name: String,
    pub scheme: Scheme,
    /// Claimed order of accuracy for forces a(x) and first-order equations.
    pub order: Option<u32>,
    /// Claimed order when the force depends on velocity (lower for schemes that lag or treat
    /// the velocity dependence with a first-order rule).
    pub order_damped: Option<u32>,
    /// Warnings raised while building the method (a user tableau's inconsistencies).
    pub warnings: Vec<String>,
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
    pub update: &'static str,
}

/// Catalogue entry: name, aliases, update formula (for `teq methods`).
struct Entry {
    name: &'static str,
    aliases: &'static [&'static str],
    update: &'static str,
    build: fn() -> (Scheme, u32, u32),
}

const ENTRIES: &[Entry] = &[
    Entry {
        name: "forward-euler",
        aliases: &["fe", "euler"],
        update: "y1 = y0 + h f(y0)",
        build: || (Scheme::RungeKutta(Tableau::forward_euler()), 1, 1),
    },
    Entry {
        name: "midpoint",
        aliases: &["modified-euler"],
        update: "y1 = y0 + h f(y0 + h/2 f(y0))",
        build: || (Scheme::RungeKutta(Tableau::midpoint()), 2, 2),
    },
    Entry {
        name: "heun",
        aliases: &["explicit-trapezoidal"],
        update: "y1 = y0 + h/2 (f(y0) + f(y0 + h f(y0)))",
        build: || (Scheme::RungeKutta(Tableau::heun()), 2, 2),
    },
    Entry {
        name: "rk3",
        aliases: &["kutta3"],
        update: "Kutta's third-order tableau",
        build: || (Scheme::RungeKutta(Tableau::rk3()), 3, 3),
    },
    Entry {
        name: "tvd-rk3",
        aliases: &["ssprk3"],
        update: "Shu-Osher: convex combinations of Forward Euler steps",
        build: || (Scheme::RungeKutta(Tableau::ssprk3()), 3, 3),
    },
    Entry {
        name: "rk4",
        aliases: &["classic-rk4"],
        update: "the classic four-stage tableau",
        build: || (Scheme::RungeKutta(Tableau::rk4()), 4, 4),
    },
    Entry {
        name: "backward-euler",
        aliases: &["be", "implicit-euler"],
        update: "y1 = y0 + h f(y1)",
        build: || (Scheme::RungeKutta(Tableau::backward_euler()), 1, 1),
    },
    Entry {
        name: "trapezoidal",
        aliases: &["trapezoid", "crank-nicolson"],
        update: "y1 = y0 + h/2 (f(y0) + f(y1))",
        build: || (Scheme::RungeKutta(Tableau::trapezoidal()), 2, 2),
    },
    Entry {
        name: "implicit-midpoint",
        aliases: &["gauss1"],
        update: "y1 = y0 + h f((y0 + y1)/2)",
        build: || (Scheme::RungeKutta(Tableau::implicit_midpoint()), 2, 2),
    },
    Entry {
        name: "symplectic-euler",
        aliases: &["se", "semi-implicit-euler"],
        update: "v1 = v0 + h a(x0, v0); x1 = x0 + h v1",
        build: || (Scheme::Partitioned(PartitionedKind::SymplecticEuler), 1, 1),
    },
    Entry {
        name: "symplectic-euler-xv",
        aliases: &["se-xv"],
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
        update: "v1/2 = v0 + h/2 a0; x(n+1) = x(n) + h v(n+1/2); v(n+3/2) = v(n+1/2) + h a(x(n+1), v(n+1/2)); vN = v(N-1/2) + h/2 a(xN, v(N-1/2))",
        build: || (Scheme::Partitioned(PartitionedKind::Staggered), 2, 1),
    },
    Entry {
        name: "common-explicit",
        aliases: &["common"],
        update: "v1 = v0 + h a(x0, v0); x1 = x0 + h (v0 + v1)/2",
        build: || (Scheme::Partitioned(PartitionedKind::CommonExplicit), 1, 1),
    },
    Entry {
        name: "implicit-compromise",
        aliases: &["compromise"],
        update: "x1 = x0 + h (v0 + v1)/2; v1 = v0 + h a((x0 + x1)/2, v1)",
        build: || (Scheme::ImplicitCompromise, 2, 1),
    },
    Entry {
        name: "newmark",
        aliases: &["newmark-beta"],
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

/// Options that shape a method beyond its name.
#[derive(Clone, Copy, Debug)]
pub struct MethodOptions {
    pub beta: f64,
    pub gamma: f64,
}

impl Default for MethodOptions {
    fn default() -> Self {
        MethodOptions {
            beta: 0.25,
            gamma: 0.5,
        }
    }
}

impl Method {
    /// Look a method up by name or alias, or load `tableau:PATH`.
    pub fn from_name(name: &str, opts: &MethodOptions) -> Result<Method> {
        if let Some(path) = name.strip_prefix("tableau:") {
            let loaded = tableau::load(Path::new(path))?;
            return Ok(Method {
                name: loaded.name.unwrap_or_else(|| name.to_string()),
                scheme: Scheme::RungeKutta(loaded.tableau),
                order: loaded.order,
                order_damped: loaded.order,
                warnings: loaded.warnings,
            });
        }
        let entry = ENTRIES
            .iter()
            .find(|e| e.name == name || e.aliases.contains(&name))
            .ok_or_else(|| Error::UnknownMethod {
                name: name.to_string(),
                suggestion: crate::error::suggest(
                    name,
                    ENTRIES
                        .iter()
                        .flat_map(|e| std::iter::once(e.name).chain(e.aliases.iter().copied())),
                ),
            })?;
        let (mut scheme, mut order, mut order_damped) = (entry.build)();
        if let Scheme::Newmark { beta, gamma } = &mut scheme {
            if !(opts.beta.is_finite() && opts.beta >= 0.0) {
                return Err(Error::invalid("--beta", opts.beta, "a finite number >= 0"));
            }
            if !(opts.gamma.is_finite() && opts.gamma >= 0.0) {
                return Err(Error::invalid(
                    "--gamma",
                    opts.gamma,
                    "a finite number >= 0",
                ));
            }
            (*beta, *gamma) = (opts.beta, opts.gamma);
            // Newmark is second order exactly when gamma = 1/2 (Hughes, *The Finite Element
            // Method*, 9.1); otherwise first order.
            order = if opts.gamma == 0.5 { 2 } else { 1 };
            order_damped = order;
        }
        let name = match scheme {
            Scheme::Newmark { beta, gamma } if (beta, gamma) != (0.25, 0.5) => {
                format!("newmark(beta={beta},gamma={gamma})")
            }
            _ => entry.name.to_string(),
        };
        Ok(Method {
            name,
            scheme,
            order: Some(order),
            order_damped: Some(order_damped),
            warnings: Vec::new(),
        })
    }

    /// Parse a comma-separated list (`fe,rk4`) or `all`.
    pub fn parse_list(list: &str, opts: &MethodOptions) -> Result<Vec<Method>> {
        let mut out = Vec::new();
        for part in list.split(',').map(str::trim) {
            if part.is_empty() {
                return Err(Error::invalid(
                    "--methods",
                    list,
                    "a comma-separated list of method names, or 'all'",
                ));
            }
            if part == "all" {
                for n in all_names() {
                    out.push(Method::from_name(n, opts)?);
                }
            } else {
                out.push(Method::from_name(part, opts)?);
            }
        }
        Ok(out)
    }

    pub fn family(&self) -> Family {
        match self.scheme {
            Scheme::RungeKutta(_) => Family::RungeKutta,
            _ => Family::Partitioned,
        }
    }

    pub fn is_implicit(&self) -> bool {
        match &self.scheme {
            Scheme::RungeKutta(t) => !t.is_explicit(),
            Scheme::Partitioned(_) => false,
            Scheme::ImplicitCompromise => true,
            Scheme::Newmark { beta, gamma } => *beta != 0.0 || *gamma != 0.0,
        }
    }

    /// The Butcher tableau of a Runge-Kutta method.
    pub fn tableau(&self) -> Option<&Tableau> {
        match &self.scheme {
            Scheme::RungeKutta(t) => Some(t),
            _ => None,
        }
    }

    fn force_evals_per_step(&self) -> u32 {
        match &self.scheme {
            Scheme::RungeKutta(t) => t.stages() as u32,
            _ => 1,
        }
    }

    /// Build the stepper and its workspace for an equation with `nx` positions and `nv`
    /// velocities.
    pub fn stepper(&self, equation: &str, nx: usize, nv: usize) -> Result<AnyStepper> {
        let second_order = || {
            if nx == 0 {
                Err(Error::NotApplicable {
                    method: self.name.clone(),
                    equation: equation.to_string(),
                    reason: "a partitioned second-order scheme needs an equation with position and velocity (constant, spring, damping, oscillator, drag); use a Runge-Kutta method for first-order equations".into(),
                })
            } else {
                Ok(())
            }
        };
        Ok(match &self.scheme {
            Scheme::RungeKutta(t) if t.is_explicit() => {
                AnyStepper::ExplicitRk(ExplicitRk::new(t, nx, nv))
            }
            Scheme::RungeKutta(t) => AnyStepper::ImplicitRk(ImplicitRk::new(t, nx, nv)),
            Scheme::Partitioned(kind) => {
                second_order()?;
                AnyStepper::Partitioned(ExplicitPartitioned::new(*kind, nx))
            }
            Scheme::ImplicitCompromise => {
                second_order()?;
                AnyStepper::ImplicitCompromise(ImplicitCompromise::new(nx))
            }
            Scheme::Newmark { beta, gamma } => {
                second_order()?;
                AnyStepper::Newmark(Newmark::new(*beta, *gamma, nx))
            }
        })
    }

    pub fn info(&self) -> MethodInfo {
        let newmark = matches!(self.scheme, Scheme::Newmark { .. });
        let entry = ENTRIES
            .iter()
            .find(|e| e.name == self.name || (newmark && e.name == "newmark"));
        MethodInfo {
            name: self.name.clone(),
            aliases: entry.map(|e| e.aliases.to_vec()).unwrap_or_default(),
            family: self.family(),
            implicit: self.is_implicit(),
            order: self.order,
            order_damped: self.order_damped,
            force_evals_per_step: self.force_evals_per_step(),
            update: entry.map(|e| e.update).unwrap_or("user Butcher tableau"),
        }
    }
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

/// A stepper of any kind; [`with_stepper!`](crate::with_stepper) opens it into its concrete
/// type so that the step loop is monomorphized.
pub enum AnyStepper {
    ExplicitRk(ExplicitRk),
    ImplicitRk(ImplicitRk),
    Partitioned(ExplicitPartitioned),
    ImplicitCompromise(ImplicitCompromise),
    Newmark(Newmark),
}

/// Binds `$s` to the concrete stepper inside an [`AnyStepper`] and evaluates `$body`.
#[macro_export]
macro_rules! with_stepper {
    ($any:expr, $s:ident => $body:expr) => {
        match $any {
            $crate::methods::AnyStepper::ExplicitRk(mut $s) => $body,
            $crate::methods::AnyStepper::ImplicitRk(mut $s) => $body,
            $crate::methods::AnyStepper::Partitioned(mut $s) => $body,
            $crate::methods::AnyStepper::ImplicitCompromise(mut $s) => $body,
            $crate::methods::AnyStepper::Newmark(mut $s) => $body,
        }
    };
}

/// Shared helper: `y += alpha * x`.
#[inline(always)]
pub(crate) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_aliases_resolve() {
        let o = MethodOptions::default();
        for (alias, name) in [
            ("fe", "forward-euler"),
            ("modified-euler", "midpoint"),
            ("ssprk3", "tvd-rk3"),
            ("be", "backward-euler"),
            ("crank-nicolson", "trapezoidal"),
            ("trapezoid", "trapezoidal"),
        ] {
            assert_eq!(Method::from_name(alias, &o).unwrap().name, name);
        }
        assert_eq!(Method::parse_list("all", &o).unwrap().len(), ENTRIES.len());
    }

    #[test]
    fn catalogue_rows_describe_their_own_method() {
        // Regression: symplectic-euler-xv once showed symplectic-euler's aliases and update.
        let xv = Method::from_name("se-xv", &MethodOptions::default())
            .unwrap()
            .info();
        assert_eq!(xv.aliases, vec!["se-xv"]);
        assert!(xv.update.starts_with("x1 = x0 + h v0"), "{}", xv.update);
        let nm = Method::from_name(
            "newmark",
            &MethodOptions {
                beta: 0.0,
                gamma: 0.5,
            },
        )
        .unwrap()
        .info();
        assert!(nm.update.contains("beta"), "{}", nm.update);
        let names: Vec<String> = catalogue()
            .into_iter()
            .map(|m| m.update.to_string())
            .collect();
        let mut unique = names.clone();
        unique.dedup();
        assert_eq!(names.len(), unique.len());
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
    fn partitioned_schemes_refuse_first_order_equations() {
        let o = MethodOptions::default();
        for n in [
            "symplectic-euler",
            "staggered-euler",
            "newmark",
            "implicit-compromise",
        ] {
            let e = Method::from_name(n, &o)
                .unwrap()
                .stepper("scalar", 0, 1)
                .err()
                .unwrap()
                .to_string();
            assert!(e.contains(n) && e.contains("scalar"), "{e}");
        }
        assert!(
            Method::from_name("rk4", &o)
                .unwrap()
                .stepper("scalar", 0, 1)
                .is_ok()
        );
    }
}
