//! `teq work`: cost against error, in the manner of DiffEqDevTools' work-precision diagrams.
//!
//! Every method runs at every step of a grid (in parallel: errors and counts do not depend on
//! scheduling), then, unless timings are off, each run is timed alone on one thread: one
//! warm-up run, then repeats until at least [`MIN_TIMED_S`] seconds are timed, reporting the
//! median with the minimum and maximum. A run is on the Pareto front when no other run is both
//! cheaper and more accurate (cost: median wall time, or force evaluations with
//! `--cost evals` and always without timings, so that the front is reproducible).

use serde::Serialize;

use super::run::{RunPlan, run};
use super::sweep::{SweepRow, steps_for, sweep};
use crate::equations::{AnyEquation, EquationSummary};
use crate::error::Result;
use crate::methods::Method;
use crate::num::field as num;

/// At least this many seconds of repeats are timed per run.
pub const MIN_TIMED_S: f64 = 0.02;
/// At most this many repeats per run (a run of a microsecond stops here).
pub const MAX_REPEATS: u32 = 10_000;

/// What a run costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum CostMeasure {
    /// Median wall time of the step loop (advise: of a frame).
    Time,
    /// Force evaluations (advise: plus linear solves, per frame).
    Evals,
}

/// Which error a run is judged by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorMeasure {
    /// The error of x (of y for a first-order equation) at the end time.
    Final,
    /// The largest error of x over the run's samples.
    Max,
}

/// The wall time of one run, measured alone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Timing {
    #[serde(serialize_with = "num::f64")]
    pub median_s: f64,
    #[serde(serialize_with = "num::f64")]
    pub min_s: f64,
    #[serde(serialize_with = "num::f64")]
    pub max_s: f64,
    pub repeats: u32,
}

/// One run: the sweep's row (its `wall_s` is the median time), its timing, the error it is
/// judged by, and whether it is on the front.
#[derive(Clone, Debug, Serialize)]
pub struct WorkRow {
    #[serde(flatten)]
    pub run: SweepRow,
    /// `wall_s` is the median; these are the extremes and the number of timed repeats.
    #[serde(serialize_with = "num::opt")]
    pub wall_min_s: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    pub wall_max_s: Option<f64>,
    pub repeats: Option<u32>,
    /// The error of the chosen measure.
    #[serde(serialize_with = "num::f64")]
    pub error: f64,
    /// The cost of the chosen measure (seconds or force evaluations).
    #[serde(serialize_with = "num::f64")]
    pub cost: f64,
    pub pareto: bool,
}

/// The cheapest run of a method that meets a target error.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pick {
    pub method: String,
    #[serde(serialize_with = "num::f64")]
    pub dt: f64,
    #[serde(serialize_with = "num::f64")]
    pub error: f64,
    #[serde(serialize_with = "num::f64")]
    pub cost: f64,
}

/// The answer to `--target`.
#[derive(Clone, Debug, Serialize)]
pub struct TargetAnswer {
    #[serde(serialize_with = "num::f64")]
    pub error: f64,
    /// The cheapest run of any method with error at most the target; None when none reaches it.
    pub cheapest: Option<Pick>,
    /// Each method's cheapest run that reaches the target (None: none of its runs does).
    pub per_method: Vec<(String, Option<Pick>)>,
}

/// A whole work-precision measurement.
#[derive(Clone, Debug, Serialize)]
pub struct WorkResult {
    pub teq: &'static str,
    pub command: Vec<String>,
    pub equation: EquationSummary,
    #[serde(serialize_with = "num::f64")]
    pub t_end: f64,
    pub cost: CostMeasure,
    pub error: ErrorMeasure,
    pub timings: bool,
    pub target: Option<TargetAnswer>,
    pub rows: Vec<WorkRow>,
}

/// What to measure.
#[derive(Clone, Copy, Debug)]
pub struct WorkOptions {
    pub timings: bool,
    pub cost: CostMeasure,
    pub error: ErrorMeasure,
    pub target: Option<f64>,
}

/// Time one run alone: a warm-up, then repeats until [`MIN_TIMED_S`] are timed.
/// The timed runs compare nothing with the exact solution, so that the time is the
/// method's, not the exact solution's (the errors come from the first pass).
pub fn time_run(method: &Method, eq: &AnyEquation, dt: f64, steps: u64) -> Result<Timing> {
    let plan = RunPlan {
        samples: 1,
        compare: false,
        ..RunPlan::new(dt, steps)
    };
    run(method, eq, &plan)?;
    let mut times = Vec::new();
    let mut total = 0.0;
    while total < MIN_TIMED_S && (times.len() as u32) < MAX_REPEATS {
        let t = run(method, eq, &plan)?.wall_s;
        times.push(t);
        total += t;
    }
    times.sort_by(f64::total_cmp);
    let k = times.len();
    let median = if k % 2 == 1 {
        times[k / 2]
    } else {
        0.5 * (times[k / 2 - 1] + times[k / 2])
    };
    Ok(Timing {
        median_s: median,
        min_s: times[0],
        max_s: times[k - 1],
        repeats: k as u32,
    })
}

/// Which points `(cost, error)` are on the Pareto front: no other point has a cost and an
/// error both at most its own with one of them smaller. Points with a non-finite coordinate
/// are never on it.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    let mut front = vec![false; points.len()];
    let mut best = f64::INFINITY;
    let mut k = 0;
    while k < idx.len() {
        // A group of equal cost: its smallest error (first after sorting) and its ties.
        let cost = points[idx[k]].0;
        let least = points[idx[k]].1;
        let mut end = k;
        while end < idx.len() && points[idx[end]].0 == cost {
            if points[idx[end]].1 == least && least < best {
                front[idx[end]] = true;
            }
            end += 1;
        }
        best = best.min(least);
        k = end;
    }
    front
}

fn error_of(r: &SweepRow, m: ErrorMeasure) -> f64 {
    match m {
        ErrorMeasure::Final => r.error_x,
        ErrorMeasure::Max => r.max_error_x,
    }
}

/// Run the work-precision measurement. `progress(done, total)` is called from this thread as
/// runs are timed.
pub fn work(
    methods: &[Method],
    eq: &AnyEquation,
    grid: &[f64],
    t_end: f64,
    opts: WorkOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<WorkResult> {
    let mut runs = Vec::new();
    let total = methods.len() * grid.len();
    sweep(methods, eq, grid, t_end, false, |r| {
        runs.push(r);
        if !opts.timings {
            progress(runs.len(), total);
        }
        Ok(())
    })?;
    let cost_measure = if opts.timings {
        opts.cost
    } else {
        CostMeasure::Evals
    };
    let mut rows = Vec::with_capacity(runs.len());
    for (k, run) in runs.into_iter().enumerate() {
        let timing = if opts.timings {
            crate::cancel::check()?;
            let m = &methods[k / grid.len()];
            let steps = steps_for(t_end, run.dt).expect("the grid was checked");
            let t = time_run(m, eq, run.dt, steps)?;
            progress(k + 1, total);
            Some(t)
        } else {
            None
        };
        let error = error_of(&run, opts.error);
        let cost = match (cost_measure, timing) {
            (CostMeasure::Time, Some(t)) => t.median_s,
            _ => run.force_evals as f64,
        };
        let mut run = run;
        run.wall_s = timing.map(|t| t.median_s);
        rows.push(WorkRow {
            run,
            wall_min_s: timing.map(|t| t.min_s),
            wall_max_s: timing.map(|t| t.max_s),
            repeats: timing.map(|t| t.repeats),
            error,
            cost,
            pareto: false,
        });
    }
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.cost, r.error)).collect();
    for (r, on) in rows.iter_mut().zip(pareto_front(&points)) {
        r.pareto = on;
    }
    let target = opts.target.map(|e| target_answer(methods, &rows, e));
    Ok(WorkResult {
        teq: crate::VERSION,
        command: Vec::new(), // cli records the command line that asked for the report
        equation: eq.summary(),
        t_end,
        cost: cost_measure,
        error: opts.error,
        timings: opts.timings,
        target,
        rows,
    })
}

/// Each method's cheapest run with error at most `target`, and the cheapest of all.
pub fn target_answer(methods: &[Method], rows: &[WorkRow], target: f64) -> TargetAnswer {
    let pick = |r: &WorkRow| Pick {
        method: r.run.method.clone(),
        dt: r.run.dt,
        error: r.error,
        cost: r.cost,
    };
    let cheapest_of = |rows: &mut dyn Iterator<Item = &WorkRow>| {
        rows.filter(|r| r.error <= target && r.cost.is_finite())
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .map(pick)
    };
    let per_method: Vec<(String, Option<Pick>)> = methods
        .iter()
        .map(|m| {
            (
                m.name.clone(),
                cheapest_of(&mut rows.iter().filter(|r| r.run.method == m.name)),
            )
        })
        .collect();
    TargetAnswer {
        error: target,
        cheapest: cheapest_of(&mut rows.iter()),
        per_method,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_exactly_the_undominated_points() {
        let p = [
            (1.0, 10.0),          // front: cheapest
            (2.0, 5.0),           // front
            (2.0, 6.0),           // dominated by (2, 5)
            (3.0, 5.0),           // dominated by (2, 5)
            (4.0, 1.0),           // front
            (4.0, 1.0),           // a tie: also on it
            (5.0, f64::INFINITY), // unstable: never
            (f64::NAN, 0.1),      // no cost: never
            (0.5, f64::NAN),      // no error: never
        ];
        assert_eq!(
            pareto_front(&p),
            vec![true, true, false, false, true, true, false, false, false]
        );
    }

    #[test]
    fn brute_force_agrees_with_the_sorted_front() {
        // Deterministic pseudo-random points, with ties in both coordinates.
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) % 7) as f64
        };
        for _ in 0..50 {
            let p: Vec<(f64, f64)> = (0..12).map(|_| (next(), next())).collect();
            let brute: Vec<bool> = p
                .iter()
                .map(|&(c, e)| {
                    !p.iter()
                        .any(|&(c2, e2)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
                })
                .collect();
            assert_eq!(pareto_front(&p), brute, "{p:?}");
        }
    }
}
