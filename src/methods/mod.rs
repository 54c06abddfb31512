//! Time integrators: one [`Stepper`] trait for every method, the catalogue of names, and the
//! construction of a stepper for an equation.
//!
//! Methods are data: every Runge-Kutta method is a Butcher [`Tableau`] run by one explicit or
//! one implicit stepper (the built-in explicit tableaux are also compile-time constants, so that
//! their stage loops unroll); the partitioned second-order schemes of the notes (slides 21-27)
//! are a handful of update formulas. The analysis never matches on a method's name.

pub mod algebra;
mod alpha;
mod bathe;
mod bdf2;
mod catalogue;
mod explicit;
mod implicit;
mod partitioned;
pub mod tableau;

pub use alpha::{AlphaFamily, AlphaParams, GeneralizedAlpha};
pub use bdf2::Bdf2;
pub use catalogue::{
    Family, MethodInfo, MethodOptions, NOTES_METHODS, all_names, catalogue, expand_list,
    figure_colour, is_catalogue_name, split_list,
};
pub use explicit::{ExplicitRk, FixedRk};
pub use implicit::{ImplicitCompromise, ImplicitRk, Newmark};
use partitioned::{COMMON_EXPLICIT, SYMPLECTIC_EULER, SYMPLECTIC_EULER_XV};
pub use partitioned::{Partitioned, PartitionedKind, Staggered};
pub use tableau::{ConstTableau, Tableau};

use serde::Serialize;

use crate::equations::{AnyEquation, Equation};
use crate::error::{Error, Result};
use crate::real::Real;

/// Work done by a run, counted by the steppers themselves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    /// Evaluations of the acceleration (or first-order right-hand side), one per vector.
    pub force_evals: u64,
    /// Evaluations of the Jacobian (once per step size for a linear equation).
    pub jacobian_evals: u64,
    /// Matrix factorizations (once per step size for a linear equation).
    pub factorizations: u64,
    /// Solves with a factored matrix (one per Newton iteration).
    pub linear_solves: u64,
    /// Newton iterations of implicit stages.
    pub newton_iterations: u64,
}

impl std::ops::AddAssign for Counts {
    fn add_assign(&mut self, o: Counts) {
        self.force_evals += o.force_evals;
        self.jacobian_evals += o.jacobian_evals;
        self.factorizations += o.factorizations;
        self.linear_solves += o.linear_solves;
        self.newton_iterations += o.newton_iterations;
    }
}

/// Why a step could not be taken; defined on the bottom floor, where the equations that
/// factor their Newton matrices can name it too.
pub use crate::error::StepError;

/// One time-stepping method with its workspace, for one equation and one step `h`, computing in
/// the number type `T`.
///
/// The internal state is the method's own: `[x; v]` for most methods, `[x; v; a]` for schemes
/// that carry the last acceleration (Newmark) or a staggered velocity. `observe` reads the
/// physical (x, v) at the current step out of it. A scheme that carries entries beyond the
/// physical state says how many ([`Stepper::cached`]): after every step they are a function of
/// the physical ones, so its one-step map has that many exact zero eigenvalues.
///
/// `prepare` does once per run what does not change from step to step (products of `h` with
/// coefficients, the factorization of a linear equation's Newton matrix), so that `step`
/// allocates nothing.
pub trait Stepper<E: Equation, T: Real>: Send {
    type State: AsRef<[T]> + AsMut<[T]> + Clone + Send + Sync + std::fmt::Debug;

    fn new_state(&self, eq: &E) -> Self::State;
    /// Entries of the state beyond the physical `[x; v]`.
    fn cached(&self, _eq: &E) -> usize {
        0
    }
    /// Fix the step size `h` for the steps that follow.
    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError>;
    /// Fill the internal state from the physical initial state at time `t0`.
    fn start(
        &mut self,
        _eq: &E,
        _t0: f64,
        x0: &[T],
        v0: &[T],
        z: &mut Self::State,
        _counts: &mut Counts,
    ) {
        write_xv(z.as_mut(), x0, v0);
    }
    /// Advance the internal state from time `t` to `t + h`.
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError>;
    /// The physical state at the time of `z`.
    fn observe(&self, z: &Self::State, x: &mut [T], v: &mut [T]) {
        read_xv(z.as_ref(), x, v);
    }
}

/// Write (x, v) into the head of an internal state laid out as `[x; v; ...]`.
#[inline(always)]
pub(crate) fn write_xv<T: Copy>(z: &mut [T], x: &[T], v: &[T]) {
    let nx = x.len();
    z[..nx].copy_from_slice(x);
    z[nx..nx + v.len()].copy_from_slice(v);
}

/// The start of a scheme that carries the acceleration in `z = [x; v; a]`: `x0`, `v0` and
/// `a0 = a(t0, x0, v0)`, counted as one force evaluation.
pub(crate) fn start_with_acceleration<E: Equation, T: Real>(
    eq: &E,
    t0: f64,
    x0: &[T],
    v0: &[T],
    z: &mut [T],
    counts: &mut Counts,
) {
    write_xv(z, x0, v0);
    eq.accel(t0, x0, v0, &mut z[2 * x0.len()..]);
    counts.force_evals += 1;
}

/// Read (x, v) from the head of an internal state laid out as `[x; v; ...]`.
#[inline(always)]
pub(crate) fn read_xv<T: Copy>(z: &[T], x: &mut [T], v: &mut [T]) {
    let nx = x.len();
    x.copy_from_slice(&z[..nx]);
    v.copy_from_slice(&z[nx..nx + v.len()]);
}

/// `y += alpha * x`.
#[inline(always)]
pub(crate) fn axpy<T: Real>(alpha: T, x: &[T], y: &mut [T]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * *xi;
    }
}

/// `y += sum_k c_k x[j_k]` over `terms = [(j_k, c_k)]`: for each entry the same sum, in the same
/// order and rounding, as the successive [`axpy`] of each term. A short `y` (a test equation's
/// one or two entries) is summed in registers, as a run of axpys would wait on each store of an
/// entry before adding the next term to it (a 200-stage tableau's stage combinations ran at a
/// quarter of the speed); a longer one term by term, whose entries overlap.
#[inline]
pub(crate) fn combine<T: Real, X: AsRef<[T]>>(y: &mut [T], terms: &[(usize, T)], x: &[X]) {
    match y.len() {
        1 => combine_short::<T, X, 1>(y, terms, x),
        2 => combine_short::<T, X, 2>(y, terms, x),
        3 => combine_short::<T, X, 3>(y, terms, x),
        4 => combine_short::<T, X, 4>(y, terms, x),
        n => {
            for &(j, c) in terms {
                axpy(c, &x[j].as_ref()[..n], y);
            }
        }
    }
}

/// [`combine`] of an `N`-entry `y`, kept in registers.
#[inline(always)]
fn combine_short<T: Real, X: AsRef<[T]>, const N: usize>(
    y: &mut [T],
    terms: &[(usize, T)],
    x: &[X],
) {
    let mut acc: [T; N] = std::array::from_fn(|e| y[e]);
    for &(j, c) in terms {
        let xj = &x[j].as_ref()[..N];
        for e in 0..N {
            acc[e] += c * xj[e];
        }
    }
    y.copy_from_slice(&acc);
}

/// How a method advances, as data.
#[derive(Clone, Debug, PartialEq)]
pub enum Scheme {
    /// A Butcher tableau; `fixed` names a built-in explicit tableau that has a compile-time
    /// stepper.
    RungeKutta {
        tableau: Tableau,
        fixed: Option<FixedKind>,
    },
    Partitioned(PartitionedKind),
    ImplicitCompromise,
    Newmark {
        beta: f64,
        gamma: f64,
    },
    /// The generalized-alpha family (Chung & Hulbert 1993; HHT, WBZ).
    Alpha(AlphaParams),
    /// The two-step backward differentiation formula, started by the trapezoidal rule.
    Bdf2,
}

/// The built-in explicit tableaux with compile-time steppers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FixedKind {
    ForwardEuler,
    Midpoint,
    Heun,
    Rk3,
    Ssprk3,
    Rk4,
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
    /// Where a user tableau came from.
    pub source: Option<std::path::PathBuf>,
}

impl Method {
    pub fn family(&self) -> Family {
        match self.scheme {
            Scheme::RungeKutta { .. } => Family::RungeKutta,
            _ => Family::Partitioned,
        }
    }

    pub fn is_implicit(&self) -> bool {
        match &self.scheme {
            Scheme::RungeKutta { tableau, .. } => !tableau.is_explicit(),
            Scheme::Partitioned(_) => false,
            Scheme::ImplicitCompromise => true,
            Scheme::Newmark { beta, gamma } => *beta != 0.0 || *gamma != 0.0,
            Scheme::Alpha(_) | Scheme::Bdf2 => true,
        }
    }

    /// The Butcher tableau of a Runge-Kutta method.
    pub fn tableau(&self) -> Option<&Tableau> {
        match &self.scheme {
            Scheme::RungeKutta { tableau, .. } => Some(tableau),
            _ => None,
        }
    }

    /// The parameters of a member of the generalized-alpha family.
    pub fn alpha(&self) -> Option<&AlphaParams> {
        match &self.scheme {
            Scheme::Alpha(p) => Some(p),
            _ => None,
        }
    }

    /// Force evaluations per step (per Newton iteration for an implicit method).
    pub fn force_evals_per_step(&self) -> u32 {
        match &self.scheme {
            Scheme::RungeKutta { tableau, .. } => tableau.stages() as u32,
            _ => 1,
        }
    }

    /// Force evaluations the method spends starting a run: one for a scheme that carries the
    /// acceleration (or a staggered velocity) from `M a0 = f(x0, v0)`, and for BDF2's
    /// trapezoidal first step (its `a0`); none otherwise.
    pub fn start_force_evals(&self) -> u64 {
        match self.scheme {
            Scheme::Newmark { .. }
            | Scheme::Alpha(_)
            | Scheme::Bdf2
            | Scheme::Partitioned(PartitionedKind::Staggered) => 1,
            _ => 0,
        }
    }

    /// Past states the method's one-step map carries beside the current one (its internal
    /// state is `[y(n); y(n-1); ...]`): 1 for a two-step method, 0 for the one-step methods.
    pub fn history(&self) -> usize {
        match self.scheme {
            Scheme::Bdf2 => 1,
            _ => 0,
        }
    }

    /// Whether the method can integrate `equation`; the error names the family that can.
    pub fn applies_to(&self, equation: &AnyEquation) -> Result<()> {
        self.check_applies(equation.name(), equation.is_first_order())
    }

    /// Whether the method can integrate the equation named `equation`, of first order or not;
    /// the error names the family that can.
    fn check_applies(&self, equation: &str, first_order: bool) -> Result<()> {
        if first_order && self.family() == Family::Partitioned {
            return Err(Error::NotApplicable {
                method: self.name.clone(),
                equation: equation.to_string(),
                reason: "it is a partitioned second-order scheme, which needs a position and a velocity; a first-order equation takes the Runge-Kutta family (forward-euler, midpoint, heun, rk3, tvd-rk3, rk4, backward-euler, trapezoidal, implicit-midpoint, or tableau:FILE)".into(),
            });
        }
        Ok(())
    }

    /// Build the stepper for an equation, in the number type `T`.
    pub fn stepper<E: Equation, T: Real>(&self, eq: &E) -> Result<AnyStepper<E, T>> {
        self.check_applies(eq.summary().name, eq.nx() == 0)?;
        use FixedKind::*;
        Ok(match &self.scheme {
            Scheme::RungeKutta {
                fixed: Some(kind), ..
            } => match kind {
                ForwardEuler => AnyStepper::ForwardEuler(FixedRk::new()),
                Midpoint => AnyStepper::Midpoint(FixedRk::new()),
                Heun => AnyStepper::Heun(FixedRk::new()),
                Rk3 => AnyStepper::Rk3(FixedRk::new()),
                Ssprk3 => AnyStepper::Ssprk3(FixedRk::new()),
                Rk4 => AnyStepper::Rk4(FixedRk::new()),
            },
            Scheme::RungeKutta { tableau, .. } if tableau.is_explicit() => {
                AnyStepper::ExplicitRk(ExplicitRk::new(tableau, eq))
            }
            Scheme::RungeKutta { tableau, .. } => {
                AnyStepper::ImplicitRk(ImplicitRk::new(tableau, eq))
            }
            Scheme::Partitioned(PartitionedKind::Staggered) => {
                AnyStepper::Staggered(Staggered::new(eq))
            }
            Scheme::Partitioned(PartitionedKind::SymplecticEuler) => {
                AnyStepper::SymplecticEuler(Partitioned::new(eq))
            }
            Scheme::Partitioned(PartitionedKind::SymplecticEulerXv) => {
                AnyStepper::SymplecticEulerXv(Partitioned::new(eq))
            }
            Scheme::Partitioned(PartitionedKind::CommonExplicit) => {
                AnyStepper::CommonExplicit(Partitioned::new(eq))
            }
            Scheme::ImplicitCompromise => {
                AnyStepper::ImplicitCompromise(ImplicitCompromise::new(eq))
            }
            Scheme::Newmark { beta, gamma } => AnyStepper::Newmark(Newmark::new(*beta, *gamma, eq)),
            Scheme::Alpha(p) => AnyStepper::GeneralizedAlpha(GeneralizedAlpha::new(*p, eq)),
            Scheme::Bdf2 => AnyStepper::Bdf2(Bdf2::new(eq)),
        })
    }
}

/// A stepper of any kind; [`with_stepper!`](crate::with_stepper) opens it into its concrete
/// type so that the step loop is monomorphized.
pub enum AnyStepper<E: Equation, T: Real> {
    ForwardEuler(FixedRk<tableau::ForwardEuler, 1, E, T>),
    Midpoint(FixedRk<tableau::Midpoint, 2, E, T>),
    Heun(FixedRk<tableau::Heun, 2, E, T>),
    Rk3(FixedRk<tableau::Rk3, 3, E, T>),
    Ssprk3(FixedRk<tableau::Ssprk3, 3, E, T>),
    Rk4(FixedRk<tableau::Rk4, 4, E, T>),
    ExplicitRk(ExplicitRk<E, T>),
    ImplicitRk(ImplicitRk<E, T>),
    SymplecticEuler(Partitioned<SYMPLECTIC_EULER, E, T>),
    SymplecticEulerXv(Partitioned<SYMPLECTIC_EULER_XV, E, T>),
    CommonExplicit(Partitioned<COMMON_EXPLICIT, E, T>),
    Staggered(Staggered<E, T>),
    ImplicitCompromise(ImplicitCompromise<E, T>),
    Newmark(Newmark<E, T>),
    GeneralizedAlpha(GeneralizedAlpha<E, T>),
    Bdf2(Bdf2<E, T>),
}

/// Binds `$s` to the concrete stepper inside an [`AnyStepper`] and evaluates `$body`.
#[macro_export]
macro_rules! with_stepper {
    ($any:expr, $s:ident => $body:expr) => {
        match $any {
            $crate::methods::AnyStepper::ForwardEuler(mut $s) => $body,
            $crate::methods::AnyStepper::Midpoint(mut $s) => $body,
            $crate::methods::AnyStepper::Heun(mut $s) => $body,
            $crate::methods::AnyStepper::Rk3(mut $s) => $body,
            $crate::methods::AnyStepper::Ssprk3(mut $s) => $body,
            $crate::methods::AnyStepper::Rk4(mut $s) => $body,
            $crate::methods::AnyStepper::ExplicitRk(mut $s) => $body,
            $crate::methods::AnyStepper::ImplicitRk(mut $s) => $body,
            $crate::methods::AnyStepper::SymplecticEuler(mut $s) => $body,
            $crate::methods::AnyStepper::SymplecticEulerXv(mut $s) => $body,
            $crate::methods::AnyStepper::CommonExplicit(mut $s) => $body,
            $crate::methods::AnyStepper::Staggered(mut $s) => $body,
            $crate::methods::AnyStepper::ImplicitCompromise(mut $s) => $body,
            $crate::methods::AnyStepper::Newmark(mut $s) => $body,
            $crate::methods::AnyStepper::GeneralizedAlpha(mut $s) => $body,
            $crate::methods::AnyStepper::Bdf2(mut $s) => $body,
        }
    };
}
