//! `teq sweep`: every method at every step size of a grid, one row each.

use rayon::prelude::*;
use serde::Serialize;

use super::Grid;
use super::run::{Failure, RunOutcome, integrate};
use super::stepmap::{probe, spectrum};
use crate::equations::{AnyEquation, Equation, EquationSummary};
use crate::error::Result;
use crate::methods::Method;
use crate::report::num;
use crate::{with_equation, with_stepper};

/// What a row's run came to. Serialized as the strings `ok`, `unstable`, `non-monotone`,
/// `overflow at step N`, `solver failed at step N: ...`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Status {
    Ok,
    /// The one-step map has an eigenvalue outside the unit circle or a defective one on it
    /// (linear equations), or the amplitude grew (nonlinear ones).
    Unstable,
    /// Stable, but the component that should decay without changing sign changed sign.
    NonMonotone,
    Failed(Failure),
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Ok => f.write_str("ok"),
            Status::Unstable => f.write_str("unstable"),
            Status::NonMonotone => f.write_str("non-monotone"),
            Status::Failed(Failure::Overflow { step }) => write!(f, "overflow at step {step}"),
            Status::Failed(Failure::Solver {
                step,
                singular: true,
                ..
            }) => {
                write!(f, "solver failed at step {step}: singular Newton matrix")
            }
            Status::Failed(Failure::Solver {
                step, iterations, ..
            }) => {
                write!(
                    f,
                    "solver failed at step {step}: Newton did not converge in {iterations} iterations"
                )
            }
        }
    }
}

impl Serialize for Status {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One row of a sweep. Non-finite numbers are written as the strings "inf", "-inf", "nan".
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    pub method: String,
    #[serde(serialize_with = "num::f64")]
    pub dt: f64,
    #[serde(serialize_with = "num::opt")]
    pub scaled_dt: Option<f64>,
    pub steps: u64,
    #[serde(serialize_with = "num::f64")]
    pub t_end: f64,
    #[serde(serialize_with = "num::f64")]
    pub error_x: f64,
    #[serde(serialize_with = "num::opt")]
    pub error_v: Option<f64>,
    #[serde(serialize_with = "num::f64")]
    pub max_error_x: f64,
    #[serde(serialize_with = "num::opt")]
    pub max_error_v: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    pub growth_per_step: Option<f64>,
    pub sign_changes: Option<u64>,
    pub force_evals: u64,
    pub linear_solves: u64,
    #[serde(serialize_with = "num::f64")]
    pub wall_s: f64,
    pub status: Status,
    /// Jacobian evaluations and Newton iterations (implicit methods; after `status` so that
    /// the columns the interface names keep their places).
    pub jacobian_evals: u64,
    pub newton_iterations: u64,
}

/// A whole sweep: what was run and one row per (method, dt).
#[derive(Clone, Debug, Serialize)]
pub struct SweepReport {
    pub teq: &'static str,
    pub equation: EquationSummary,
    /// The requested end time; each row's `t_end = steps * dt` is where its last step lands.
    #[serde(serialize_with = "num::f64")]
    pub t_end: f64,
    pub rows: Vec<SweepRow>,
}

/// Number of steps for a requested end time: the step `dt` is kept exactly (it matters at a
/// stability limit) and the run ends at `t_end = N dt` with `N = max(1, round(T / dt))`.
pub fn steps_for(t_end: f64, dt: f64) -> u64 {
    ((t_end / dt).round() as u64).max(1)
}

/// Run every method at every step of the grid, in parallel across cores.
pub fn sweep(
    methods: &[Method],
    equation: &AnyEquation,
    grid: &Grid,
    t_end: f64,
) -> Result<SweepReport> {
    // Refuse inapplicable methods before any numerics run.
    for m in methods {
        with_equation!(equation, e => m.stepper(equation.name(), e.dim_x(), e.dim_v()).map(|_| ()))?;
    }
    let jobs: Vec<(&Method, f64)> = methods
        .iter()
        .flat_map(|m| grid.values().into_iter().map(move |dt| (m, dt)))
        .collect();
    let rows = jobs
        .par_iter()
        .map(|&(m, dt)| row(m, equation, dt, steps_for(t_end, dt)))
        .collect::<Result<Vec<_>>>()?;
    Ok(SweepReport {
        teq: crate::VERSION,
        equation: equation.summary(),
        t_end,
        rows,
    })
}

/// Integrate one method at one step and judge the run.
pub fn row(method: &Method, equation: &AnyEquation, dt: f64, steps: u64) -> Result<SweepRow> {
    let (out, stable) = with_equation!(equation, e => {
        let stepper = method.stepper(equation.name(), e.dim_x(), e.dim_v())?;
        let out: RunOutcome = with_stepper!(stepper, s => integrate(e, &mut s, dt, steps, None));
        let stable = if !e.bounded() {
            None
        } else if e.is_linear() {
            let stepper = method.stepper(equation.name(), e.dim_x(), e.dim_v())?;
            with_stepper!(stepper, s => match probe(e, &mut s, dt) {
                Ok(map) => Some(spectrum(&map)?.is_stable()),
                Err(_) => None,
            })
        } else {
            Some(!amplitude_grew(&out))
        };
        (out, stable)
    });
    let status = match out.failure {
        Some(f) => Status::Failed(f),
        None if stable == Some(false) => Status::Unstable,
        None if out.sign_changes.unwrap_or(0) > 0 => Status::NonMonotone,
        None => Status::Ok,
    };
    Ok(SweepRow {
        method: method.name.clone(),
        dt,
        scaled_dt: equation.rate().map(|r| r * dt),
        steps,
        t_end: steps as f64 * dt,
        error_x: out.error_x,
        error_v: out.error_v,
        max_error_x: out.max_error_x,
        max_error_v: out.max_error_v,
        growth_per_step: out.growth_per_step,
        sign_changes: out.sign_changes,
        force_evals: out.counts.force_evals,
        linear_solves: out.counts.linear_solves,
        wall_s: out.wall_s,
        status,
        jacobian_evals: out.counts.jacobian_evals,
        newton_iterations: out.counts.newton_iterations,
    })
}

/// Trajectory test of growth: the mean log-amplitude of the last quarter of the run exceeds
/// that of the first quarter by more than ln 2. A bounded orbit, however eccentric, has equal
/// means; a defective unit eigenvalue (linear growth) or any exponential growth does not.
pub fn amplitude_grew(out: &RunOutcome) -> bool {
    out.failure.is_some()
        || out.log_amplitude_quarters.1 - out.log_amplitude_quarters.0 > std::f64::consts::LN_2
}
