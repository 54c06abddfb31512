//! Test equations, each with its analytic solution, and the description each gives of itself
//! to the analyses (its modes, the quantity that must keep its sign, its time scale).
//!
//! The notes (cs533d, slides 9-15) linearize the acceleration a(x, v) about a state and split the
//! analysis into three test equations: constant acceleration `a = g`, position dependence
//! `a = -K x` and velocity dependence `a = -D v`; the scalar `x' = lambda x` is the first-order
//! test equation of the earlier lectures, and `a = -K x - D v` is the full linear oscillator
//! whose Jacobian eigenvalues are `-D/2 +- sqrt(D^2/4 - K)` (slide 13). A linear system reduces
//! to these through its modes (slides 11-14).
//!
//! # State layout
//! A second-order state is a position block `x` and a velocity block `v` of `n` components each
//! (`nx = n`). A first-order equation `y' = f(t, y)` is the case with no position (`nx = 0`): `y`
//! is stored in the velocity block and `f` plays the part of the acceleration. One stepper code
//! then serves both kinds; the reports name the first-order state `x`, as the notes do.

mod catalogue;
mod constant;
mod drag;
mod forced;
pub mod matrix;
mod mode;
mod oscillator;
mod prothero_robinson;
mod scalar;
pub mod system;
pub mod systems;

pub use catalogue::{
    Check, Default, Description, EquationInfo, Flag, Kind, Param, ParamInfo, Params, RegionPlane,
    Value, Values, catalogue, flag, flags, lookup, names,
};
pub use constant::{CONSTANT, Constant};
pub use drag::Drag;
pub use forced::Forced;
pub use mode::{Mode, ModeKind, Spectral};
pub use oscillator::{DAMPING, OSCILLATOR, Oscillator, OscillatorKind, Regime, SPRING};
pub use prothero_robinson::ProtheroRobinson;
pub use scalar::{Complex, ComplexScalar, Scalar, parse_complex};
pub use system::{FirstOrder, SecondOrder};

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Serialize;

use crate::dim::Dim;
use crate::error::StepError;
use crate::linalg::StageFactor;
use crate::real::Real;

/// The registry: every equation teq knows, in the order `-e` lists them and `teq equations`
/// shows them. Adding an equation is its file (a type implementing [`Equation`] and a
/// [`Description`]), its `mod` line above, its variant in [`AnyEquation`] and
/// [`with_equation!`], and its line here; see CONTRIBUTING.md.
pub static EQUATIONS: &[&Description] = &[
    &scalar::SCALAR,
    &constant::CONSTANT,
    &oscillator::SPRING,
    &oscillator::DAMPING,
    &oscillator::OSCILLATOR,
    &drag::DRAG,
    &systems::LINEAR,
    &systems::SYSTEM,
    &forced::FORCED,
    &prothero_robinson::PROTHERO_ROBINSON,
];

/// The equation `-e` takes when none is named.
pub const DEFAULT_EQUATION: &str = "spring";

/// Rates (|lambda|, sqrt K, D, K / D, c |v0|) are kept within `1 / RATE_RANGE ..= RATE_RANGE`:
/// the one-step maps square them and multiply them by steps of up to 1e6 / rate, and beyond
/// this range double precision overflows or underflows, so that no verdict would be honest.
pub const RATE_RANGE: f64 = 1e150;

/// Which block of the state holds the quantity that must decay without changing sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Block {
    X,
    V,
}

/// The component whose exact solution keeps its sign: the state block and the index in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Monitor {
    pub block: Block,
    pub index: usize,
}

/// A test equation: what the steppers evaluate (generic over the number type, so that a
/// one-step map can be probed in double-double) and what the analyses read (in `f64`).
///
/// Implementations for one degree of freedom are small structs with a fixed [`Dim`], so that
/// the step loop, generic over `E`, is monomorphized and runs in registers.
pub trait Equation: Sync + Send {
    /// The length of the state (`2n` for a second-order equation, `n` for a first-order one).
    type Dim: Dim;
    /// A factored Newton matrix of this equation's implicit stages.
    type Factor<T: Real>: StageFactor<T>;

    fn dim(&self) -> Self::Dim;
    /// Length of the position block: `n` for a second-order equation, 0 for a first-order one.
    fn nx(&self) -> usize;
    /// Length of the velocity block (the whole state of a first-order equation).
    fn nv(&self) -> usize {
        self.dim().len() - self.nx()
    }
    /// Whether `a` is affine in (x, v): then one Newton iteration solves an implicit stage
    /// exactly, and its matrix is factored once per step size.
    fn is_linear(&self) -> bool;
    /// `out = a(t, x, v)`; for a first-order equation `x` is empty and `v` is `y`.
    fn accel<T: Real>(&self, t: f64, x: &[T], v: &[T], out: &mut [T]);
    /// The Newton residual of a stage whose acceleration is `w`: `r = M w - F(t, x, v)` with
    /// the mass matrix M and the force F = M a (cs533d slide 19: multiplying by M keeps the
    /// Newton matrix symmetric). Equations in acceleration form have M = I.
    #[inline(always)]
    fn residual<T: Real>(&self, t: f64, x: &[T], v: &[T], w: &[T], r: &mut [T]) {
        self.accel(t, x, v, r);
        for (ri, wi) in r.iter_mut().zip(w) {
            *ri = *wi - *ri;
        }
    }
    /// Turn `r = -F` into `-M^{-1} F` in place, for a stage that is explicit in an implicit
    /// tableau (the identity for equations in acceleration form).
    #[inline(always)]
    fn explicit_stage_solve<T: Real>(&self, _r: &mut [T]) -> bool {
        true
    }
    /// A factor for the Newton matrix of `stages` coupled stages (see [`Equation::factor`]).
    fn new_factor<T: Real>(&self, stages: usize) -> Self::Factor<T>;
    /// Factor `delta_ij M - hcv_ij dF/dv - hcx_ij dF/dx` (s x s blocks, the coefficients already
    /// multiplied by `h` and `h^2`) into `f`. A nonlinear equation takes its Jacobians at the
    /// stage arguments `at = (X, V)` (stacked by stage); a linear one ignores them.
    fn factor<T: Real>(
        &self,
        f: &mut Self::Factor<T>,
        hcx: &[T],
        hcv: &[T],
        at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError>;

    /// The initial state `(x0, v0)` (first order: `x` empty, `v = y0`).
    fn initial(&self, x: &mut [f64], v: &mut [f64]);
    /// The analytic solution at time `t` from the initial state.
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]);
    /// The analytic solution at time `t`, given in `x`, `v` the exact state at `t - interval`
    /// (overwritten). A closed form evaluates at `t`; a linear system without a modal closed
    /// form advances the given state by `exp(interval J)`, so that a run sampling the exact
    /// solution at increasing times pays for its horizon once.
    fn exact_advance(&self, t: f64, _interval: f64, x: &mut [f64], v: &mut [f64]) {
        self.exact(t, x, v)
    }
    /// The work (in step-evaluations, see `analysis::budget`) of one [`Equation::exact_advance`]
    /// over `interval`: [`CLOSED_FORM_WORK`] for a closed form.
    fn exact_work(&self, _interval: f64) -> f64 {
        CLOSED_FORM_WORK
    }
    /// Whether [`Equation::exact_advance`] advances the given state (its work grows with the
    /// interval) rather than evaluating a closed form.
    fn exact_incremental(&self) -> bool {
        false
    }
    /// The norm in which the exact solution of a neutral equation keeps its size: the energy
    /// norm `sqrt(K x^2 + v^2)` for the oscillators, `|y|` for the scalar equation.
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64;
    /// The component whose exact solution decays without changing sign, if there is one.
    fn monitor(&self) -> Option<Monitor>;
    /// The size of the terms a step of size `h` from `(x, v)` adds into the monitored component:
    /// its rounding error is about `eps` times this, so a smaller value has no sign.
    fn monitor_scale(&self, h: f64, x: &[f64], v: &[f64]) -> f64;
    /// Whether the exact solution stays bounded, so that growth of the numerical solution is
    /// instability (false for constant acceleration and for `Re lambda > 0`).
    fn bounded(&self) -> bool;
    /// Whether the force depends on velocity (the catalogue's damped order then applies).
    fn damped(&self) -> bool;
    /// How the equation decomposes for the spectral analysis.
    fn spectral(&self) -> Spectral;
    /// Whether [`Equation::exact`] can be evaluated (a large system knows only its extreme
    /// modes, not its solution).
    fn has_exact(&self) -> bool {
        true
    }
    /// What every report says about the equation.
    fn summary(&self) -> EquationSummary;
    /// A time-dependent equation's homogeneous part (its force left out), whose one-step map
    /// and trajectories decide stability, monotonicity and damping; None for an equation that
    /// is its own.
    fn homogeneous(&self) -> Option<AnyEquation> {
        None
    }
}

/// The work of evaluating a closed-form exact solution (an exponential, a sine and a cosine),
/// in step-evaluations.
pub const CLOSED_FORM_WORK: f64 = 10.0;

/// What every report says about the equation it analysed.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EquationSummary {
    pub name: &'static str,
    pub description: String,
    /// The parameters actually used (defaults filled in), by flag name without dashes.
    pub parameters: BTreeMap<String, serde_json::Value>,
    /// Degrees of freedom (1 for the test equations).
    pub dof: usize,
    pub first_order: bool,
    /// The rate that scales dt (`scaled_dt = dt * rate`), null when there is none.
    #[serde(serialize_with = "crate::num::field::opt")]
    pub rate: Option<f64>,
    /// The period of the true oscillation (of the slowest oscillating mode), null when the
    /// solution does not oscillate.
    #[serde(serialize_with = "crate::num::field::opt")]
    pub period: Option<f64>,
}

/// A parsed, validated test equation. Systems hold matrices and are shared, not copied.
#[derive(Clone, Debug)]
pub enum AnyEquation {
    Scalar(Scalar),
    ComplexScalar(ComplexScalar),
    Constant(Constant),
    /// `spring`, `damping` and `oscillator` are one family with different defaults.
    Oscillator(Oscillator),
    Drag(Drag),
    Forced(Forced),
    ProtheroRobinson(ProtheroRobinson),
    /// `M a = -K x - D v` (`-e system`, or `-e linear` with a Jacobian in block form).
    System(Arc<SecondOrder>),
    /// `y' = J y` (`-e linear`).
    Linear(Arc<FirstOrder>),
}

/// Calls `$body` with `$e` bound to the concrete equation inside an [`AnyEquation`], so that
/// code generic over [`Equation`] is monomorphized for each kind. This is the one place that
/// lists the kinds.
#[macro_export]
macro_rules! with_equation {
    ($any:expr, $e:ident => $body:expr) => {
        match $any {
            $crate::equations::AnyEquation::Scalar($e) => $body,
            $crate::equations::AnyEquation::ComplexScalar($e) => $body,
            $crate::equations::AnyEquation::Constant($e) => $body,
            $crate::equations::AnyEquation::Oscillator($e) => $body,
            $crate::equations::AnyEquation::Drag($e) => $body,
            $crate::equations::AnyEquation::Forced($e) => $body,
            $crate::equations::AnyEquation::ProtheroRobinson($e) => $body,
            $crate::equations::AnyEquation::System(arc) => {
                let $e: &$crate::equations::SecondOrder = arc;
                $body
            }
            $crate::equations::AnyEquation::Linear(arc) => {
                let $e: &$crate::equations::FirstOrder = arc;
                $body
            }
        }
    };
}

impl AnyEquation {
    pub fn summary(&self) -> EquationSummary {
        with_equation!(self, e => e.summary())
    }
    pub fn name(&self) -> &'static str {
        self.summary().name
    }
    pub fn describe(&self) -> String {
        self.summary().description
    }
    pub fn rate(&self) -> Option<f64> {
        self.summary().rate
    }
    pub fn period(&self) -> Option<f64> {
        self.summary().period
    }
    pub fn is_first_order(&self) -> bool {
        with_equation!(self, e => e.nx() == 0)
    }
    pub fn is_linear(&self) -> bool {
        with_equation!(self, e => e.is_linear())
    }
    pub fn bounded(&self) -> bool {
        with_equation!(self, e => e.bounded())
    }
    pub fn damped(&self) -> bool {
        with_equation!(self, e => e.damped())
    }
    pub fn monitor(&self) -> Option<Monitor> {
        with_equation!(self, e => e.monitor())
    }
    pub fn spectral(&self) -> Spectral {
        with_equation!(self, e => e.spectral())
    }
    pub fn has_exact(&self) -> bool {
        with_equation!(self, e => e.has_exact())
    }
    /// See [`Equation::exact_work`].
    pub fn exact_work(&self, interval: f64) -> f64 {
        with_equation!(self, e => e.exact_work(interval))
    }
    /// The exact solution at each of the increasing `times` (from 0), advanced from one to the
    /// next ([`Equation::exact_advance`]): `f(k, x, v)` at `times[k]`, first order with `x`
    /// empty and `y` in `v`.
    pub fn exact_at(&self, times: &[f64], mut f: impl FnMut(usize, &[f64], &[f64])) {
        with_equation!(self, e => {
            let (mut x, mut v) = (vec![0.0; e.nx()], vec![0.0; e.nv()]);
            e.initial(&mut x, &mut v);
            let mut last = 0.0;
            for (k, &t) in times.iter().enumerate() {
                e.exact_advance(t, t - last, &mut x, &mut v);
                last = t;
                f(k, &x, &v);
            }
        })
    }
    /// See [`Equation::homogeneous`].
    pub fn homogeneous(&self) -> Option<AnyEquation> {
        with_equation!(self, e => e.homogeneous())
    }
    /// `Err` for an analysis that compares with the exact solution when there is none.
    pub fn require_exact(&self, what: &str) -> crate::Result<()> {
        if self.has_exact() {
            return Ok(());
        }
        Err(crate::Error::invalid(
            "--equation",
            self.name(),
            format!(
                "{what} compares with the exact solution, and a system of {} degrees of freedom (over {}) has only its extreme modes, not its exact solution; teq limits and teq advise analyse it",
                self.dof(),
                system::DENSE_MODES_MAX
            ),
        ))
    }
    /// The first-order Jacobian of a linear system (dense), for the exact flow's transient
    /// growth; None for the test equations.
    pub fn jacobian_matrix(&self) -> Option<nalgebra::DMatrix<f64>> {
        match self {
            AnyEquation::Linear(f) => Some(f.j.to_nalgebra()),
            AnyEquation::System(s) if s.n <= system::DENSE_MODES_MAX => Some(s.jacobian()),
            _ => None,
        }
    }
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        with_equation!(self, e => e.dim().len() / if e.nx() == 0 { 1 } else { 2 })
    }
    /// The default end time: ten time constants (1/rate), or 10 when there is no rate.
    pub fn default_t_end(&self) -> f64 {
        10.0 / self.rate().unwrap_or(1.0)
    }
    /// The initial state, first order as `(vec![], y0)`.
    pub fn initial(&self) -> (Vec<f64>, Vec<f64>) {
        with_equation!(self, e => {
            let (mut x, mut v) = (vec![0.0; e.nx()], vec![0.0; e.nv()]);
            e.initial(&mut x, &mut v);
            (x, v)
        })
    }
    pub fn exact(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        with_equation!(self, e => {
            let (mut x, mut v) = (vec![0.0; e.nx()], vec![0.0; e.nv()]);
            e.exact(t, &mut x, &mut v);
            (x, v)
        })
    }
}

/// Helpers for the parameter maps of [`EquationSummary`].
pub(crate) fn params(pairs: &[(&str, serde_json::Value)]) -> BTreeMap<String, serde_json::Value> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Checks that `e.exact` satisfies the equation: the central difference of the exact
    /// solution matches (v, a(x, v)) at several times, to the accuracy of the difference.
    pub fn assert_satisfies<E: Equation>(e: &E, times: &[f64]) {
        let (nx, nv) = (e.nx(), e.nv());
        let mut x = vec![0.0; nx];
        let mut v = vec![0.0; nv];
        let (mut xp, mut vp, mut xm, mut vm) = (x.clone(), v.clone(), x.clone(), v.clone());
        let mut a = vec![0.0; nv];
        let (mut x0, mut v0) = (x.clone(), v.clone());
        e.initial(&mut x0, &mut v0);
        e.exact(0.0, &mut x, &mut v);
        assert_eq!((&x, &v), (&x0, &v0), "exact(0) is the initial state");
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
}
