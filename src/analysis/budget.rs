//! The work a command is about to do, estimated before it runs, and the budget it must fit.
//!
//! The unit is one *step-evaluation*: one force evaluation of a one-degree-of-freedom
//! equation (a few nanoseconds here). A run of `N` steps of a method with `s` force
//! evaluations per step on an equation whose evaluation costs `c` units (1 for the test
//! equations, the nonzeros of its matrices for a system) is `N s c`; an implicit method adds
//! its linear solves (and a Newton factor on a nonlinear equation); every run adds a fixed
//! overhead (allocation, the analysis of its one-step map). The default budget,
//! [`DEFAULT_MAX_STEPS`], keeps every command under a minute on one core of the reference
//! machine (docs/performance.md); `--max-steps` raises or lowers it.

use crate::equations::AnyEquation;
use crate::error::{Error, Result};
use crate::methods::Method;

/// The default budget, in step-evaluations (`--max-steps`).
pub const DEFAULT_MAX_STEPS: f64 = 5e9;

/// Work charged to every run besides its steps (setup, the one-step map's analysis).
pub const RUN_OVERHEAD: f64 = 2e3;

/// Newton iterations assumed per implicit stage on a nonlinear equation.
const NEWTON_GUESS: f64 = 4.0;

/// Work of one force evaluation of `eq`, and of one linear solve with its stage matrix.
fn unit_costs(eq: &AnyEquation) -> (f64, f64) {
    match eq {
        AnyEquation::System(s) => {
            let n = s.n as f64;
            let nnz = (s.k.nnz() + s.d.as_ref().map_or(0, |d| d.nnz())) as f64 + n;
            // Dense factors solve in n^2; sparse ones in a few times the nonzeros.
            let solve = if !s.k.is_sparse() { n * n } else { 8.0 * nnz };
            (nnz, solve)
        }
        AnyEquation::Linear(f) => {
            let n = f.n as f64;
            let nnz = f.j.nnz() as f64;
            (nnz, if !f.j.is_sparse() { n * n } else { 8.0 * nnz })
        }
        _ => (1.0, 1.0),
    }
}

/// Estimated work of `steps` steps of `method` on `eq`.
///
/// An explicit `s`-stage step is `s` evaluations plus `s^2 / 2` stage combinations. An
/// implicit one adds its solves: `s` of the stage matrix for a lower-triangular tableau, one
/// of the coupled `s n x s n` system otherwise (`(s n)^2`, after a factorization of
/// `(s n)^3 / 3` once per run, or per Newton iteration on a nonlinear equation).
pub fn run_work(method: &Method, eq: &AnyEquation, steps: u64) -> f64 {
    let (eval, solve) = unit_costs(eq);
    let (per_step, per_run) = step_work(method, eval, solve, eq.dof(), eq.is_linear());
    steps as f64 * per_step + per_run
}

/// Work per step and per run (see [`run_work`]) with `n` degrees of freedom whose evaluation
/// costs `eval` and whose stage solve costs `solve`.
fn step_work(method: &Method, eval: f64, solve: f64, n: usize, linear: bool) -> (f64, f64) {
    let n = n.max(1) as f64;
    let s = method.force_evals_per_step() as f64;
    let coupled = method
        .tableau()
        .is_some_and(|t| (0..t.stages()).any(|i| (i + 1..t.stages()).any(|j| t.a(i, j) != 0.0)));
    let mut per_step = s * eval + 0.5 * s * s * n;
    let mut per_run = RUN_OVERHEAD;
    if method.is_implicit() {
        let factor = if coupled {
            (s * n).powi(3) / 3.0
        } else {
            s * n.powi(3) / 3.0
        };
        per_step += if coupled { (s * n).powi(2) } else { s * solve };
        if linear {
            per_run += factor;
        } else {
            per_step = (per_step + factor) * NEWTON_GUESS;
        }
    }
    (per_step, per_run)
}

/// Estimated work of `teq limits` for `method` on `eq`: the one-step maps it probes (each a
/// step from every basis state, in double-double arithmetic, about ten times a double step),
/// and the simulated confirmations.
pub fn limits_work(method: &Method, eq: &AnyEquation, simulate: bool) -> f64 {
    /// Map probes of a limits run (two properties, scans and bisections, rho_inf), per mode.
    const MAP_PROBES: f64 = 600.0;
    /// Simulated runs (two properties, 3 per decade over up to 12 decades and bisections).
    const SIM_RUNS: f64 = 120.0;
    const DOUBLE_DOUBLE: f64 = 10.0;
    // The maps are probed per mode (a one-degree-of-freedom map of two states) for every
    // linear equation; systems have at most `dof` distinct modes.
    let (per_step, per_run) = step_work(method, 1.0, 1.0, 1, eq.is_linear());
    let factor = per_run - RUN_OVERHEAD;
    let maps = MAP_PROBES * DOUBLE_DOUBLE * eq.dof().max(1) as f64 * (2.0 * per_step + factor);
    let sims = if simulate && eq.dof() <= super::limits::SIMULATED_DOF_MAX {
        SIM_RUNS * run_work(method, eq, super::limits::SIM_STEPS)
    } else {
        0.0
    };
    maps + sims
}

/// A budget of work.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    pub max: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max: DEFAULT_MAX_STEPS,
        }
    }
}

impl Budget {
    /// A budget from `--max-steps` (a number > 0; `inf` lifts it).
    pub fn new(max: f64) -> Result<Budget> {
        if max.is_nan() || max <= 0.0 {
            return Err(Error::invalid(
                "--max-steps",
                max,
                "a number of step-evaluations > 0 (e.g. 1e10; inf for no limit)",
            ));
        }
        Ok(Budget { max })
    }

    /// `Err` naming the estimate when `work` (of `runs` runs, for `what`) exceeds the budget.
    pub fn check(&self, what: &str, work: f64, runs: usize) -> Result<()> {
        if work <= self.max {
            return Ok(());
        }
        Err(Error::Budget {
            what: what.into(),
            estimate: work,
            runs,
            budget: self.max,
        })
    }

    /// Check the runs `(method, steps)` of a command.
    pub fn check_runs<'a>(
        &self,
        what: &str,
        eq: &AnyEquation,
        runs: impl IntoIterator<Item = (&'a Method, u64)>,
    ) -> Result<()> {
        let (mut work, mut n) = (0.0, 0usize);
        for (m, steps) in runs {
            work += run_work(m, eq, steps);
            n += 1;
        }
        self.check(what, work, n)
    }
}
