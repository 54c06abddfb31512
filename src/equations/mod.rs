//! Test equations, each with its analytic solution.
//!
//! The notes (cs533d, slides 9-15) linearize the acceleration a(x, v) about a state and split the
//! analysis into three test equations: constant acceleration `a = g`, position dependence
//! `a = -K x` and velocity dependence `a = -D v`; the scalar `x' = lambda x` is the first-order
//! test equation of the earlier lectures, and `a = -K x - D v` is the full linear oscillator
//! whose Jacobian eigenvalues are `-D/2 +- sqrt(D^2/4 - K)` (slide 13).
//!
//! # State layout
//! Every state is a position block `x` (length [`Equation::dim_x`]) and a velocity block `v`
//! (length [`Equation::dim_v`]). A first-order equation `y' = f(t, y)` is the special case with
//! no position: `dim_x = 0`, its `y` is stored in the velocity block and `f` plays the part of
//! the acceleration. One stepper code then serves both kinds; the reports name the first-order
//! state `x`, as the notes do.

mod constant;
mod drag;
mod oscillator;
mod scalar;

pub use constant::Constant;
pub use drag::Drag;
pub use oscillator::Kind as OscillatorKind;
pub use oscillator::Oscillator;
pub use scalar::{Complex, Scalar, parse_complex as scalar_parse_complex};

use nalgebra::DMatrix;
use serde::Serialize;

use crate::error::{Error, Result};

/// Which block of the state holds the quantity that must decay without changing sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Block {
    X,
    V,
}

/// A test equation: the acceleration (or first-order right-hand side), its Jacobian, and the
/// exact solution from the equation's initial state.
///
/// Implementations are small `Copy` structs so that the step loop, generic over `E`, is
/// monomorphized and inlined for each equation.
pub trait Equation: Sync {
    /// Length of the position block (0 for a first-order equation).
    fn dim_x(&self) -> usize;
    /// Length of the velocity block (the whole state of a first-order equation).
    fn dim_v(&self) -> usize;
    /// Whether `a` is affine in (x, v): then one Newton iteration solves an implicit stage
    /// exactly, and its matrix can be factored once per run.
    fn is_linear(&self) -> bool;
    /// `out = a(t, x, v)`; for a first-order equation `x` is empty and `v` is `y`.
    fn accel(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]);
    /// `jx = da/dx` (dim_v x dim_x) and `jv = da/dv` (dim_v x dim_v) at (t, x, v).
    fn jacobian(&self, t: f64, x: &[f64], v: &[f64], jx: &mut DMatrix<f64>, jv: &mut DMatrix<f64>);
    /// The analytic solution at time `t` from the equation's initial state.
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]);
    /// The norm in which the exact solution of a neutral equation keeps its size: the energy
    /// norm `sqrt(K x^2 + v^2)` for the oscillators, `|y|` for the scalar equation.
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64;
    /// The component whose exact solution decays without changing sign, if there is one.
    fn monotone_component(&self) -> Option<Block>;
    /// Whether the exact solution stays bounded, so that growth of the numerical solution is
    /// instability (false for constant acceleration and for `Re lambda > 0`).
    fn bounded(&self) -> bool;
}

/// A parsed, validated test equation: one of the catalogue's kinds with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyEquation {
    Scalar(Scalar),
    Constant(Constant),
    /// `spring`, `damping` and `oscillator` are one family with different defaults.
    Oscillator(Oscillator),
    Drag(Drag),
}

/// What every report says about the equation it analysed.
#[derive(Clone, Debug, Serialize)]
pub struct EquationSummary {
    pub name: &'static str,
    pub description: String,
    /// The parameters actually used (defaults filled in), by flag name without dashes.
    pub parameters: std::collections::BTreeMap<&'static str, serde_json::Value>,
    /// The rate that scales dt (`scaled_dt = dt * rate`), null when there is none.
    pub rate: Option<f64>,
    /// The period of the true oscillation, null when the solution does not oscillate.
    pub period: Option<f64>,
}

/// The parameters a user may give on the command line; `None` takes the equation's default.
#[derive(Clone, Debug, Default)]
pub struct Params {
    pub lambda: Option<Complex<f64>>,
    pub g: Option<f64>,
    pub k: Option<f64>,
    pub d: Option<f64>,
    pub c: Option<f64>,
    pub x0: Option<f64>,
    pub v0: Option<f64>,
}

/// One row of `teq equations`.
#[derive(Clone, Debug, Serialize)]
pub struct EquationInfo {
    pub name: &'static str,
    pub formula: &'static str,
    pub order: u32,
    pub parameters: Vec<ParamInfo>,
    pub rate: &'static str,
}

#[derive(Clone, Debug, Serialize)]
pub struct ParamInfo {
    pub flag: &'static str,
    pub default: String,
    pub meaning: &'static str,
}

/// Names accepted by `-e`.
pub const NAMES: [&str; 7] = [
    "scalar",
    "constant",
    "spring",
    "damping",
    "oscillator",
    "drag",
    "system",
];

fn param(flag: &'static str, default: impl ToString, meaning: &'static str) -> ParamInfo {
    ParamInfo {
        flag,
        default: default.to_string(),
        meaning,
    }
}

/// The catalogue shown by `teq equations`.
pub fn catalogue() -> Vec<EquationInfo> {
    let x0 = || param("--x0", 1, "initial position");
    let v0 = |d: f64| param("--v0", d, "initial velocity");
    vec![
        EquationInfo {
            name: "scalar",
            formula: "x' = lambda x (first order; lambda real or complex, e.g. -1+2i)",
            order: 1,
            parameters: vec![param("--lambda", -1, "eigenvalue"), x0()],
            rate: "|lambda|",
        },
        EquationInfo {
            name: "constant",
            formula: "a = g",
            order: 2,
            parameters: vec![param("--g", -9.81, "acceleration"), x0(), v0(0.0)],
            rate: "none (scaled dt = dt)",
        },
        EquationInfo {
            name: "spring",
            formula: "a = -K x",
            order: 2,
            parameters: vec![param("--k", 1, "stiffness per unit mass"), x0(), v0(0.0)],
            rate: "sqrt(K)",
        },
        EquationInfo {
            name: "damping",
            formula: "a = -D v",
            order: 2,
            parameters: vec![param("--d", 1, "damping per unit mass"), x0(), v0(1.0)],
            rate: "D",
        },
        EquationInfo {
            name: "oscillator",
            formula: "a = -K x - D v (under-, critically or over-damped)",
            order: 2,
            parameters: vec![
                param("--k", 1, "stiffness"),
                param("--d", 0.2, "damping"),
                x0(),
                v0(0.0),
            ],
            rate: "sqrt(K)",
        },
        EquationInfo {
            name: "drag",
            formula: "a = -c v |v| (nonlinear quadratic drag)",
            order: 2,
            parameters: vec![param("--c", 1, "drag coefficient"), x0(), v0(1.0)],
            rate: "c |v0|",
        },
    ]
}

fn finite(arg: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(arg, v, "a finite number"))
    }
}

fn positive(arg: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(arg, v, "a finite number > 0"))
    }
}

fn non_negative(arg: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(arg, v, "a finite number >= 0"))
    }
}

impl AnyEquation {
    /// Build an equation from its name and the user's parameters, rejecting parameters that
    /// the equation does not take (so that a typo is not silently ignored).
    pub fn from_name(name: &str, p: &Params) -> Result<Self> {
        let unused = |flags: &[(&str, bool)]| -> Result<()> {
            for (flag, given) in flags {
                if *given {
                    return Err(Error::invalid(
                        flag,
                        "(given)",
                        format!("equation '{name}' does not take {flag}"),
                    ));
                }
            }
            Ok(())
        };
        let x0 = finite("--x0", p.x0.unwrap_or(1.0))?;
        let eq = match name {
            "scalar" => {
                unused(&[
                    ("--g", p.g.is_some()),
                    ("--k", p.k.is_some()),
                    ("--d", p.d.is_some()),
                    ("--c", p.c.is_some()),
                    ("--v0", p.v0.is_some()),
                ])?;
                let lambda = p.lambda.unwrap_or(Complex::new(-1.0, 0.0));
                finite("--lambda", lambda.re)?;
                finite("--lambda", lambda.im)?;
                AnyEquation::Scalar(Scalar::new(lambda, x0))
            }
            "constant" => {
                unused(&[
                    ("--lambda", p.lambda.is_some()),
                    ("--k", p.k.is_some()),
                    ("--d", p.d.is_some()),
                    ("--c", p.c.is_some()),
                ])?;
                let g = finite("--g", p.g.unwrap_or(-9.81))?;
                let v0 = finite("--v0", p.v0.unwrap_or(0.0))?;
                AnyEquation::Constant(Constant { g, x0, v0 })
            }
            "spring" | "damping" | "oscillator" => {
                unused(&[
                    ("--lambda", p.lambda.is_some()),
                    ("--g", p.g.is_some()),
                    ("--c", p.c.is_some()),
                ])?;
                let (k, d, v0) = match name {
                    "spring" => {
                        unused(&[("--d", p.d.is_some())])?;
                        (
                            positive("--k", p.k.unwrap_or(1.0))?,
                            0.0,
                            p.v0.unwrap_or(0.0),
                        )
                    }
                    "damping" => {
                        unused(&[("--k", p.k.is_some())])?;
                        (
                            0.0,
                            positive("--d", p.d.unwrap_or(1.0))?,
                            p.v0.unwrap_or(1.0),
                        )
                    }
                    _ => (
                        positive("--k", p.k.unwrap_or(1.0))?,
                        non_negative("--d", p.d.unwrap_or(0.2))?,
                        p.v0.unwrap_or(0.0),
                    ),
                };
                let kind = match name {
                    "spring" => oscillator::Kind::Spring,
                    "damping" => oscillator::Kind::Damping,
                    _ => oscillator::Kind::Oscillator,
                };
                AnyEquation::Oscillator(Oscillator::new(kind, k, d, x0, finite("--v0", v0)?))
            }
            "drag" => {
                unused(&[
                    ("--lambda", p.lambda.is_some()),
                    ("--g", p.g.is_some()),
                    ("--k", p.k.is_some()),
                    ("--d", p.d.is_some()),
                ])?;
                let c = positive("--c", p.c.unwrap_or(1.0))?;
                let v0 = finite("--v0", p.v0.unwrap_or(1.0))?;
                AnyEquation::Drag(Drag { c, x0, v0 })
            }
            "system" => {
                return Err(Error::invalid(
                    "--equation",
                    name,
                    "linear systems are not available yet; use one of scalar, constant, spring, damping, oscillator, drag",
                ));
            }
            _ => {
                return Err(Error::UnknownEquation {
                    name: name.to_string(),
                    suggestion: crate::error::suggest(name, NAMES),
                });
            }
        };
        Ok(eq)
    }

    /// The catalogue name (`spring`, `oscillator`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            AnyEquation::Scalar(_) => "scalar",
            AnyEquation::Constant(_) => "constant",
            AnyEquation::Oscillator(o) => o.kind.name(),
            AnyEquation::Drag(_) => "drag",
        }
    }

    /// A one-line description with parameters, for titles and table headers.
    pub fn describe(&self) -> String {
        match self {
            AnyEquation::Scalar(s) => {
                format!("scalar x' = lambda x, lambda = {}, x0 = {}", s.lambda, s.x0)
            }
            AnyEquation::Constant(c) => {
                format!("constant a = g, g = {}, x0 = {}, v0 = {}", c.g, c.x0, c.v0)
            }
            AnyEquation::Oscillator(o) => match o.kind {
                oscillator::Kind::Spring => {
                    format!("spring a = -K x, K = {}, x0 = {}, v0 = {}", o.k, o.x0, o.v0)
                }
                oscillator::Kind::Damping => format!(
                    "damping a = -D v, D = {}, x0 = {}, v0 = {}",
                    o.d, o.x0, o.v0
                ),
                oscillator::Kind::Oscillator => format!(
                    "oscillator a = -K x - D v, K = {}, D = {} ({}), x0 = {}, v0 = {}",
                    o.k,
                    o.d,
                    o.regime().name(),
                    o.x0,
                    o.v0
                ),
            },
            AnyEquation::Drag(d) => format!(
                "drag a = -c v|v|, c = {}, x0 = {}, v0 = {}",
                d.c, d.x0, d.v0
            ),
        }
    }

    /// The rate that turns dt into the dimensionless scaled step: sqrt(K) for the spring and
    /// the oscillator, D for damping, |lambda| for the scalar, c |v0| for drag. `None` for
    /// constant acceleration, which has no time scale.
    pub fn rate(&self) -> Option<f64> {
        let r = match self {
            AnyEquation::Scalar(s) => s.lambda.norm(),
            AnyEquation::Constant(_) => return None,
            AnyEquation::Oscillator(o) => match o.kind {
                oscillator::Kind::Damping => o.d,
                _ => o.k.sqrt(),
            },
            AnyEquation::Drag(d) => d.c * d.v0.abs(),
        };
        (r > 0.0 && r.is_finite()).then_some(r)
    }

    /// The period of the true oscillation, if the solution oscillates.
    pub fn period(&self) -> Option<f64> {
        match self {
            AnyEquation::Scalar(s) => {
                (s.lambda.im != 0.0).then(|| 2.0 * std::f64::consts::PI / s.lambda.im.abs())
            }
            AnyEquation::Oscillator(o) => {
                o.damped_frequency().map(|w| 2.0 * std::f64::consts::PI / w)
            }
            _ => None,
        }
    }

    /// The default end time: ten time constants (1/rate), or 10 when there is no rate.
    pub fn default_t_end(&self) -> f64 {
        10.0 / self.rate().unwrap_or(1.0)
    }

    /// The summary that every report carries.
    pub fn summary(&self) -> EquationSummary {
        use serde_json::json;
        let mut p = std::collections::BTreeMap::new();
        match self {
            AnyEquation::Scalar(s) => {
                p.insert("lambda", json!({"re": s.lambda.re, "im": s.lambda.im}));
                p.insert("x0", json!(s.x0));
            }
            AnyEquation::Constant(c) => {
                p.insert("g", json!(c.g));
                p.insert("x0", json!(c.x0));
                p.insert("v0", json!(c.v0));
            }
            AnyEquation::Oscillator(o) => {
                if o.kind != oscillator::Kind::Damping {
                    p.insert("k", json!(o.k));
                }
                if o.kind != oscillator::Kind::Spring {
                    p.insert("d", json!(o.d));
                }
                p.insert("x0", json!(o.x0));
                p.insert("v0", json!(o.v0));
            }
            AnyEquation::Drag(d) => {
                p.insert("c", json!(d.c));
                p.insert("x0", json!(d.x0));
                p.insert("v0", json!(d.v0));
            }
        }
        EquationSummary {
            name: self.name(),
            description: self.describe(),
            parameters: p,
            rate: self.rate(),
            period: self.period(),
        }
    }

    pub fn is_first_order(&self) -> bool {
        matches!(self, AnyEquation::Scalar(_))
    }

    pub fn is_linear(&self) -> bool {
        !matches!(self, AnyEquation::Drag(_))
    }
}

/// Calls `$body` with `$e` bound to the concrete equation inside an [`AnyEquation`], so that
/// code generic over [`Equation`] is monomorphized for each kind.
#[macro_export]
macro_rules! with_equation {
    ($any:expr, $e:ident => $body:expr) => {
        match $any {
            $crate::equations::AnyEquation::Scalar($e) => $body,
            $crate::equations::AnyEquation::Constant($e) => $body,
            $crate::equations::AnyEquation::Oscillator($e) => $body,
            $crate::equations::AnyEquation::Drag($e) => $body,
        }
    };
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Checks that `e.exact` satisfies the equation: the central difference of the exact
    /// solution matches (v, a(x, v)) at several times, to the accuracy of the difference.
    pub fn assert_satisfies<E: Equation>(e: &E, times: &[f64]) {
        let (nx, nv) = (e.dim_x(), e.dim_v());
        let mut x = vec![0.0; nx];
        let mut v = vec![0.0; nv];
        let (mut xp, mut vp, mut xm, mut vm) = (x.clone(), v.clone(), x.clone(), v.clone());
        let mut a = vec![0.0; nv];
        for &t in times {
            let h = 1e-5 * (1.0 + t.abs());
            e.exact(t, &mut x, &mut v);
            e.exact(t + h, &mut xp, &mut vp);
            e.exact(t - h, &mut xm, &mut vm);
            e.accel(t, &x, &v, &mut a);
            let scale = 1.0 + x.iter().chain(&v).map(|c| c.abs()).fold(0.0, f64::max);
            for i in 0..nx {
                let dx = (xp[i] - xm[i]) / (2.0 * h);
                assert!(
                    (dx - v[i]).abs() < 1e-6 * scale,
                    "x' != v at t={t}: {dx} vs {}",
                    v[i]
                );
            }
            for i in 0..nv {
                let dv = (vp[i] - vm[i]) / (2.0 * h);
                assert!(
                    (dv - a[i]).abs() < 1e-6 * scale,
                    "v' != a at t={t}: {dv} vs {}",
                    a[i]
                );
            }
        }
    }

    #[test]
    fn unknown_equation_suggests_nearest() {
        let err = AnyEquation::from_name("sprng", &Params::default()).unwrap_err();
        assert!(err.to_string().contains("did you mean 'spring'"), "{err}");
    }

    #[test]
    fn rejects_parameters_the_equation_does_not_take() {
        let p = Params {
            d: Some(1.0),
            ..Params::default()
        };
        let err = AnyEquation::from_name("spring", &p).unwrap_err();
        assert!(err.to_string().contains("--d"), "{err}");
    }

    #[test]
    fn rejects_non_positive_stiffness() {
        for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let p = Params {
                k: Some(k),
                ..Params::default()
            };
            let err = AnyEquation::from_name("spring", &p).unwrap_err();
            assert!(err.to_string().contains("--k"), "{err}");
        }
    }
}
