//! `teq sweep`: every method at every step size of a grid, one row each, produced in order
//! and handed to the caller as they are made (memory stays flat in the number of rows).

use rayon::prelude::*;
use serde::Serialize;

use super::run::{Failure, RunPlan, RunRecord, run};
use super::spectral::mode_map;
use crate::equations::{AnyEquation, EquationSummary, Spectral};
use crate::error::Result;
use crate::methods::{Counts, Method};
use crate::num::field as num;

/// What a row's run came to. JSON: `{"kind": "ok"}`, `{"kind": "overflow", "step": 4}`, ...;
/// tables print a sentence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Status {
    Ok,
    /// The one-step map, in exact arithmetic, has an eigenvalue outside the unit circle or a
    /// defective one on it (linear equations), or the amplitude grew (nonlinear ones).
    Unstable,
    /// Stable, but the component that should decay without changing sign changed sign.
    NonMonotone,
    /// The one-step map is stable, but the run's amplitude rose more than
    /// [`GREW_RATIO`](super::run::GREW_RATIO) times above the exact solution's largest: f64
    /// rounding or the map's own transient growth ruined it.
    Grew,
    /// A state component passed the overflow threshold or stopped being finite at this step.
    Overflow {
        step: u64,
    },
    /// The implicit stage solve failed at this step.
    SolverFailed {
        step: u64,
        singular: bool,
        iterations: u32,
    },
}

impl Status {
    pub fn from_failure(f: Failure) -> Status {
        match f {
            Failure::Overflow { step } => Status::Overflow { step },
            Failure::Solver {
                step,
                singular,
                iterations,
            } => Status::SolverFailed {
                step,
                singular,
                iterations,
            },
        }
    }

    /// The kind as one word (`ok`, `unstable`, `non-monotone`, `grew`, `overflow`,
    /// `solver-failed`).
    pub fn kind(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Unstable => "unstable",
            Status::NonMonotone => "non-monotone",
            Status::Grew => "grew",
            Status::Overflow { .. } => "overflow",
            Status::SolverFailed { .. } => "solver-failed",
        }
    }

    /// The step at which a failed run stopped.
    pub fn step(&self) -> Option<u64> {
        match self {
            Status::Overflow { step } | Status::SolverFailed { step, .. } => Some(*step),
            _ => None,
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Overflow { step } => write!(f, "overflow at step {step}"),
            Status::SolverFailed {
                step,
                singular: true,
                ..
            } => write!(f, "solver failed at step {step}: singular Newton matrix"),
            Status::SolverFailed {
                step, iterations, ..
            } => write!(
                f,
                "solver failed at step {step}: Newton did not converge in {iterations} iterations"
            ),
            s => f.write_str(s.kind()),
        }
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
    /// Seconds of the step loop; null with `--no-timings`.
    #[serde(serialize_with = "num::opt")]
    pub wall_s: Option<f64>,
    pub status: Status,
    /// Jacobian evaluations, factorizations and Newton iterations (after `status` so that the
    /// columns the interface names keep their places).
    pub jacobian_evals: u64,
    pub factorizations: u64,
    pub newton_iterations: u64,
    /// Largest amplitude over the samples relative to the initial one (transient growth).
    #[serde(serialize_with = "num::f64")]
    pub peak_growth: f64,
}

/// The head of a sweep report: what was run. The rows follow.
#[derive(Clone, Debug, Serialize)]
pub struct SweepHeader {
    pub teq: &'static str,
    pub equation: EquationSummary,
    /// The requested end time; each row's `t_end = steps * dt` is where its last step lands.
    #[serde(serialize_with = "num::f64")]
    pub t_end: f64,
}

/// Number of steps for a requested end time: the step `dt` is kept exactly (it matters at a
/// stability limit) and the run ends at `t_end = N dt` with `N = max(1, round(T / dt))`.
/// None when N does not fit a step counter.
pub fn steps_for(t_end: f64, dt: f64) -> Option<u64> {
    let n = (t_end / dt).round();
    (n.is_finite() && n < 1.8e19).then(|| (n as u64).max(1))
}

/// Whether the exact one-step map of `method` on every mode of `eq` is stable at `dt`; None
/// where the question does not apply (constant acceleration, a nonlinear equation).
pub fn map_stable(method: &Method, eq: &AnyEquation, dt: f64) -> Result<Option<bool>> {
    match eq.spectral() {
        Spectral::Modes(modes) => {
            for m in &modes {
                let Some(r) = m.kind.rate() else { continue };
                if !mode_map(method, &m.kind, dt * r)?.is_some_and(|map| map.is_stable()) {
                    return Ok(Some(false));
                }
            }
            Ok(Some(true))
        }
        _ => Ok(None),
    }
}

/// Integrate one method at one step and judge the run.
pub fn row(
    method: &Method,
    eq: &AnyEquation,
    dt: f64,
    steps: u64,
    timings: bool,
) -> Result<SweepRow> {
    let out = run(method, eq, &RunPlan::new(dt, steps))?;
    let status = status_of(method, eq, &out)?;
    Ok(make_row(method, eq, &out, status, timings))
}

/// What a run came to: its failure, else unstable by the exact one-step map (by the
/// trajectory's growth for a nonlinear equation; never for an unbounded exact solution), else
/// grew when its amplitude rose far above the exact solution's, else non-monotone when the
/// monitored component changed sign.
pub fn status_of(method: &Method, eq: &AnyEquation, out: &RunRecord) -> Result<Status> {
    let stable = if !eq.bounded() {
        None
    } else if eq.is_linear() {
        map_stable(method, eq, out.dt)?
    } else {
        Some(!out.amplitude_grew())
    };
    Ok(match out.failure {
        Some(f) => Status::from_failure(f),
        None if stable == Some(false) => Status::Unstable,
        None if out.grew_beyond_exact() => Status::Grew,
        None if out.sign_changes.unwrap_or(0) > 0 => Status::NonMonotone,
        None => Status::Ok,
    })
}

fn make_row(
    method: &Method,
    eq: &AnyEquation,
    out: &RunRecord,
    status: Status,
    timings: bool,
) -> SweepRow {
    let Counts {
        force_evals,
        jacobian_evals,
        factorizations,
        linear_solves,
        newton_iterations,
    } = out.counts;
    SweepRow {
        method: method.name.clone(),
        dt: out.dt,
        scaled_dt: eq.rate().map(|r| r * out.dt),
        steps: out.steps,
        t_end: out.t_end(),
        error_x: out.error_x,
        error_v: out.error_v,
        max_error_x: out.max_error_x,
        max_error_v: out.max_error_v,
        growth_per_step: out.growth_per_step,
        sign_changes: out.sign_changes,
        force_evals,
        linear_solves,
        wall_s: timings.then_some(out.wall_s),
        status,
        jacobian_evals,
        factorizations,
        newton_iterations,
        peak_growth: out.peak_growth,
    }
}

/// Rows are computed in parallel a chunk at a time and handed out in order: a chunk closes
/// at this much estimated work (step-evaluations, about 20 ms), so that slow rows stream out
/// as they finish while cheap ones do not pay a synchronisation each...
pub const CHUNK_WORK: f64 = 2e7;
/// ...or at this many rows, which bounds the memory held (a few hundred bytes a row).
pub const CHUNK_ROWS: usize = 4096;

/// Run every method at every step of `grid`, in parallel across cores, and hand each row to
/// `emit` in order (methods outer, steps inner).
pub fn sweep(
    methods: &[Method],
    eq: &AnyEquation,
    grid: &[f64],
    t_end: f64,
    timings: bool,
    mut emit: impl FnMut(SweepRow) -> Result<()>,
) -> Result<()> {
    // The methods apply: the plan was resolved so (`Method::applies_to`), and a stepper built
    // for an equation it does not apply to is refused all the same.
    eq.require_exact("a sweep")?;
    let total = methods.len() * grid.len();
    let job = |k: usize| -> Result<SweepRow> {
        let (m, dt) = (&methods[k / grid.len()], grid[k % grid.len()]);
        let steps = steps_for(t_end, dt).expect("the plan checked the step counts");
        row(m, eq, dt, steps, timings)
    };
    let work = |k: usize| {
        let (m, dt) = (&methods[k / grid.len()], grid[k % grid.len()]);
        super::budget::run_work_at(m, eq, steps_for(t_end, dt).unwrap_or(u64::MAX), dt)
    };
    let threads = rayon::current_num_threads();
    let mut start = 0;
    while start < total {
        crate::cancel::check()?;
        let (mut end, mut chunk_work) = (start, 0.0);
        while end < total
            && end - start < CHUNK_ROWS
            && (chunk_work < CHUNK_WORK || end - start < threads)
        {
            chunk_work += work(end);
            end += 1;
        }
        let rows = (start..end)
            .into_par_iter()
            .map(job)
            .collect::<Result<Vec<_>>>()?;
        for r in rows {
            emit(r)?;
        }
        start = end;
    }
    Ok(())
}

/// The whole sweep in memory (for tests and the figures).
pub fn sweep_rows(
    methods: &[Method],
    eq: &AnyEquation,
    grid: &[f64],
    t_end: f64,
) -> Result<Vec<SweepRow>> {
    let mut rows = Vec::new();
    sweep(methods, eq, grid, t_end, false, |r| {
        rows.push(r);
        Ok(())
    })?;
    Ok(rows)
}
