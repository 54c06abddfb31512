//! The work a command is about to do, estimated before it runs, and the budget it must fit.
//!
//! The unit is one *step-evaluation*: one force evaluation of a one-degree-of-freedom
//! equation (a few nanoseconds here). A run of `N` steps of a method with `s` force
//! evaluations per step on an equation whose evaluation costs `c` units (1 for the test
//! equations, the nonzeros of its matrices for a system) is `N s c`; an implicit method adds
//! its linear solves (and a Newton factor on a nonlinear equation); every run adds a fixed
//! overhead (allocation, the analysis of its one-step map). The default budget,
//! [`DEFAULT_MAX_STEPS`], is about a minute of the work of systems and explicit methods (5e8
//! to 8e8 units a second, docs/performance.md) and a few minutes of Newton on drag (6e7 to
//! 1.3e8), so that what runs in seconds is never refused and what would take hours always
//! is; `--max-steps` raises or lowers it.

use crate::equations::AnyEquation;
use crate::error::check_bytes;
use crate::error::{Error, Result};
use crate::methods::Method;

/// The default budget, in step-evaluations (`--max-steps`).
pub const DEFAULT_MAX_STEPS: f64 = 3e10;

/// Work charged to every run besides its steps (setup, the one-step map's analysis).
pub const RUN_OVERHEAD: f64 = 2e3;

/// Newton iterations assumed per implicit stage on a nonlinear equation.
const NEWTON_GUESS: f64 = 4.0;

/// What one force evaluation of an equation costs, and one solve and one factorization of a
/// one-stage matrix (`n x n`), in multiply-adds.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Units {
    n: f64,
    eval: f64,
    solve: f64,
    factor: f64,
    /// Whether the stage matrices are sparse (a coupled tableau's `s n x s n` matrix then has
    /// `s^2` blocks of the one-stage pattern).
    sparse: bool,
}

/// The unit costs of `eq`: a force evaluation is the entries of K and D (plus a solve with a
/// dense mass matrix, `n^2`); a dense stage matrix solves in `n^2` and factors in `n^3 / 3`
/// (LU); a sparse one by the size of its factor ([`crate::linalg::fill`]: the entries of `L`
/// twice a solve, and the factorization's multiply-adds), under the same ordering as the
/// factorization itself. On a 316 x 316 grid that is 8e6 a solve and 4e8 a factor, where
/// `n^3 / 3` would be 3.3e14.
fn units(eq: &AnyEquation) -> Units {
    let sparse_units = |n: f64, nnz: f64, size: Option<crate::linalg::fill::FactorSize>| match size
    {
        Some(f) => (f.solve + n, f.factor + f.entries),
        // Refused by the symbolic analysis (too large to factor): as dense.
        None => (8.0 * nnz, n * n * n / 3.0),
    };
    match eq {
        AnyEquation::System(s) => {
            let n = s.n as f64;
            let mass = if s.mass.is_diagonal() { 0.0 } else { n * n };
            let nnz = (s.k.nnz() + s.d.as_ref().map_or(0, |d| d.nnz())) as f64 + n;
            let sparse = s.sparse_stages();
            let (solve, factor) = if sparse {
                sparse_units(n, nnz, s.stage_factor_size())
            } else {
                (n * n, n * n * n / 3.0)
            };
            Units {
                n,
                eval: nnz + mass,
                solve,
                factor,
                sparse,
            }
        }
        AnyEquation::Linear(f) => {
            let n = f.n as f64;
            let nnz = f.j.nnz() as f64;
            let sparse = f.j.is_sparse();
            let (solve, factor) = if sparse {
                let size = crate::linalg::fill::cholesky_size(&f.j.to_csr());
                sparse_units(n, nnz, size)
            } else {
                (n * n, n * n * n / 3.0)
            };
            Units {
                n,
                eval: nnz,
                solve,
                factor,
                sparse,
            }
        }
        _ => Units {
            n: 1.0,
            eval: 1.0,
            solve: 1.0,
            factor: 1.0 / 3.0,
            sparse: false,
        },
    }
}

/// How a method's implicit stages are solved: `stages` one-stage matrices a step, or one
/// coupled `s n x s n` matrix of `s` stages; and how many matrices a run factors.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stages {
    Explicit,
    /// `solves` one-stage solves a step, `factors` one-stage matrices a run.
    Separate {
        solves: f64,
        factors: f64,
    },
    Coupled {
        s: f64,
    },
}

fn stages(method: &Method) -> Stages {
    if !method.is_implicit() {
        return Stages::Explicit;
    }
    match method.tableau() {
        Some(t) => {
            let s = t.stages();
            if !t.is_lower_triangular() {
                Stages::Coupled { s: s as f64 }
            } else {
                // A stage with a zero diagonal (the trapezoidal rule's first) is explicit.
                let k = (0..s).filter(|&i| t.a(i, i) != 0.0).count() as f64;
                Stages::Separate {
                    solves: k,
                    factors: k,
                }
            }
        }
        // Newmark, the alpha family, the compromise: one stage; a multistep method's start
        // (BDF2's trapezoidal first step) factors its own matrix too.
        None => Stages::Separate {
            solves: 1.0,
            factors: 1.0 + method.history() as f64,
        },
    }
}

/// The work of one solve and one factorization of the matrices of `stages` on `u`.
fn solve_factor(stages: Stages, u: &Units) -> (f64, f64) {
    match stages {
        Stages::Explicit => (0.0, 0.0),
        Stages::Separate { .. } => (u.solve, u.factor),
        Stages::Coupled { s } if u.sparse => (s * s * u.solve, s * s * s * u.factor),
        Stages::Coupled { s } => ((s * u.n).powi(2), (s * u.n).powi(3) / 3.0),
    }
}

/// Estimated work of `steps` steps of size `dt` of `method` on `eq`, with the errors sampled by
/// the default rule ([`sample_stride`]): [`run_work`] and the exact solution's work.
pub fn run_work_at(method: &Method, eq: &AnyEquation, steps: u64, dt: f64) -> f64 {
    let own = run_work(method, eq, steps);
    let stride = sample_stride(steps, dt, DEFAULT_SAMPLES, own, |i| eq.exact_work(i));
    own + exact_run_work(steps, stride, dt, |i| eq.exact_work(i))
}

/// Estimated work of one run of `teq work` (and `teq plot work`): [`run_work_at`], and with
/// `timed` its two timed passes at least (a warm-up and a repeat, which step but compare with
/// no exact solution).
pub fn work_run_work(method: &Method, eq: &AnyEquation, steps: u64, dt: f64, timed: bool) -> f64 {
    let timed = if timed {
        2.0 * run_work(method, eq, steps)
    } else {
        0.0
    };
    run_work_at(method, eq, steps, dt) + timed
}

/// Times at which the error against the exact solution is sampled by default: every
/// `steps / 1000` steps (every step of a run of fewer than 2000), when the exact solution is
/// cheap enough; a dear one is sampled less often ([`sample_stride`]).
pub const DEFAULT_SAMPLES: u64 = 1000;

/// The exact solution may take this share of a run's own work ([`sample_stride`]).
pub const EXACT_SHARE: f64 = 0.1;

/// ... or this much work, whichever is more (about 2 ms): an exact solution this cheap is
/// sampled as often as asked (every step of a run of up to 2000 steps, by default).
pub const EXACT_FREE: f64 = 1e6;

/// The fewest samples of a run (the final step always among them), however dear its exact
/// solution; a run with fewer steps samples every step.
pub const MIN_SAMPLES: u64 = 32;

/// Work of sampling the exact solution of a run of `steps` steps of size `dt` every `stride`
/// steps (and at the final step), each sample costing `work(interval)` from the one before.
pub fn exact_run_work(steps: u64, stride: u64, dt: f64, work: impl Fn(f64) -> f64) -> f64 {
    let stride = stride.max(1);
    let (full, rest) = (steps / stride, steps % stride);
    let mut w = full as f64 * work(stride as f64 * dt);
    if rest > 0 {
        w += work(rest as f64 * dt);
    }
    w
}

/// The steps between samples of the error of a run of `steps` steps of size `dt`, whose own
/// work is `own` and which asks for `wanted` samples: the stride `steps / wanted` (at least 1)
/// when the exact solution's work at that stride, [`exact_run_work`] with `work(interval)` a
/// sample, is within [`EXACT_SHARE`] of `own` or [`EXACT_FREE`]; otherwise the smallest stride
/// that is, up to `steps / MIN_SAMPLES` (so at least [`MIN_SAMPLES`] samples, however dear).
pub fn sample_stride(steps: u64, dt: f64, wanted: u64, own: f64, work: impl Fn(f64) -> f64) -> u64 {
    let allowance = (EXACT_SHARE * own).max(EXACT_FREE);
    let first = (steps / wanted.max(1)).max(1);
    let last = (steps / MIN_SAMPLES).max(first);
    let cost = |s: u64| exact_run_work(steps, s, dt, &work);
    if cost(first) <= allowance {
        return first;
    }
    if cost(last) > allowance {
        return last;
    }
    // The smallest stride within the allowance (the work falls as the stride grows).
    let (mut lo, mut hi) = (first, last);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if cost(mid) <= allowance {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Estimated work of `steps` steps of `method` on `eq`.
///
/// An explicit `s`-stage step is `s` evaluations plus `s^2 / 2` stage combinations
/// ([`combinations`]; an implicit tableau's are those of its nonzero coefficients). An
/// implicit one adds its solves: one of each one-stage matrix with a nonzero diagonal for a
/// lower-triangular tableau (one for Newmark and the alpha family), one of the coupled
/// `s n x s n` matrix otherwise; each matrix is factored once a run (a multistep method's
/// starting step has its own), or at every Newton iteration on a nonlinear equation. The
/// costs of a solve and a factorization are those of the stage matrix ([`units`]).
pub fn run_work(method: &Method, eq: &AnyEquation, steps: u64) -> f64 {
    let (per_step, per_run) = step_work(method, &units(eq), eq.is_linear());
    steps as f64 * per_step + per_run
}

/// Vector combinations (`y += c x`, of the state's length) a step of `method` forms. An
/// implicit tableau's stage arguments take one term of each nonzero of `A` (velocities) and of
/// `A^2` (positions), plus a predictor and two update terms a stage; an explicit `s`-stage step
/// at most `s^2 / 2` (its strictly lower `A` and `b`), as the other schemes are charged.
fn combinations(method: &Method) -> f64 {
    let s = method.force_evals_per_step() as f64;
    match method.tableau() {
        Some(t) if method.is_implicit() => {
            let nnz = |m: &[f64]| m.iter().filter(|c| **c != 0.0).count() as f64;
            nnz(&t.a) + nnz(t.a_squared()) + 3.0 * s
        }
        _ => 0.5 * s * s,
    }
}

/// Work per step and per run (see [`run_work`]) with the unit costs `u`.
fn step_work(method: &Method, u: &Units, linear: bool) -> (f64, f64) {
    let s = method.force_evals_per_step() as f64;
    let mut per_step = s * u.eval + combinations(method) * u.n;
    let mut per_run = RUN_OVERHEAD + method.start_force_evals() as f64 * u.eval;
    let st = stages(method);
    let (solve, factor) = solve_factor(st, u);
    let (solves, factors) = match st {
        Stages::Explicit => (0.0, 0.0),
        Stages::Separate { solves, factors } => (solves, factors),
        Stages::Coupled { .. } => (1.0, 1.0),
    };
    if solves > 0.0 {
        per_step += solves * solve;
        if linear {
            per_run += factors * factor;
        } else {
            per_step = (per_step + solves * factor) * NEWTON_GUESS;
        }
    }
    (per_step, per_run)
}

/// Work of one one-step-map probe of `method` on a mode (a one-degree-of-freedom map of two
/// states, in double-double: a factor of its `s x s` stage matrix and a step from each basis
/// state), as `teq sweep` judges each row's stability and `teq limits` scans.
pub fn probe_work(method: &Method, linear: bool) -> f64 {
    let one = Units {
        n: 1.0,
        eval: 1.0,
        solve: 1.0,
        factor: 1.0 / 3.0,
        sparse: false,
    };
    let (per_step, per_run) = step_work(method, &one, linear);
    DOUBLE_DOUBLE * (2.0 * per_step + (per_run - RUN_OVERHEAD))
}

/// Arithmetic in double-double costs about this many times a double's.
const DOUBLE_DOUBLE: f64 = 10.0;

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

    /// Check the runs `(method, steps, dt)` of a command (with their exact solutions), and the
    /// memory they need (see [`check_memory`]).
    pub fn check_runs<'a>(
        &self,
        what: &str,
        eq: &AnyEquation,
        runs: impl IntoIterator<Item = (&'a Method, u64, f64)>,
    ) -> Result<()> {
        let (mut work, mut n) = (0.0, 0usize);
        let mut methods: Vec<&Method> = Vec::new();
        for (m, steps, dt) in runs {
            work += run_work_at(m, eq, steps, dt);
            n += 1;
            if !methods.iter().any(|k| k.name == m.name) {
                methods.push(m);
            }
        }
        check_memory(what, &methods, eq, n)?;
        self.check(what, work, n)
    }
}

/// Bytes of the stage matrices of one run of `method` on `eq`, in a number type of `word`
/// bytes, and what they are: one `s n x s n` dense factor for a coupled implicit tableau, `s`
/// factors of `n x n` (dense) or of a few times the nonzeros (sparse) for a triangular one.
pub fn stage_memory(method: &Method, eq: &AnyEquation, word: f64) -> (f64, String) {
    if !method.is_implicit() {
        return (0.0, String::new());
    }
    let n = eq.dof().max(1) as f64;
    let s = method
        .tableau()
        .map_or(method.force_evals_per_step() as f64, |t| t.stages() as f64)
        .max(1.0);
    let coupled = method.tableau().is_some_and(|t| !t.is_lower_triangular());
    let sparse = match eq {
        AnyEquation::System(sys) => sys.k.is_sparse().then(|| sys.k.nnz() as f64),
        AnyEquation::Linear(f) => f.j.is_sparse().then(|| f.j.nnz() as f64),
        _ => None,
    };
    if coupled {
        let m = s * n;
        (
            word * m * m,
            format!(
                "the coupled stage matrix of {} is {m:.0} x {m:.0}: {s:.0} stages x {n:.0} degrees of freedom",
                method.name
            ),
        )
    } else {
        let each = match sparse {
            Some(nnz) => 16.0 * word * (nnz + n),
            None => word * n * n,
        };
        (
            s * each,
            format!(
                "{s:.0} stage factors of {} on {n:.0} degrees of freedom",
                method.name
            ),
        )
    }
}

/// `Err` naming the estimate when the stage matrices (in f64) of `runs` runs of `methods` on `eq`, as
/// many at once as there are threads, need more memory than the machine has available.
pub fn check_memory(what: &str, methods: &[&Method], eq: &AnyEquation, runs: usize) -> Result<()> {
    check_memory_in(what, methods, eq, runs, 8.0)
}

/// [`check_memory`] for runs in a number type of `word` bytes (16 for the double-double probes
/// of `teq limits`).
pub fn check_memory_in(
    what: &str,
    methods: &[&Method],
    eq: &AnyEquation,
    runs: usize,
    word: f64,
) -> Result<()> {
    let concurrent = runs.clamp(1, rayon::current_num_threads().max(1)) as f64;
    let Some((need, why)) = methods
        .iter()
        .map(|m| stage_memory(m, eq, word))
        .max_by(|a, b| a.0.total_cmp(&b.0))
    else {
        return Ok(());
    };
    check_bytes(what, concurrent * need, why)
}

/// Work counted as it is done (for calibrating the estimates in tests): every run adds its
/// counted steps, force evaluations, linear solves and factorizations, each weighed by what it
/// costs on the equation's matrices ([`units`]: a sparse stage matrix by the entries and the
/// multiply-adds of its factor), and [`RUN_OVERHEAD`].
static COUNTED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Add the counted work of a run of `steps` steps of `method` on `eq`.
pub fn count_run(method: &Method, eq: &AnyEquation, steps: u64, c: &crate::methods::Counts) {
    let u = units(eq);
    let s = method.force_evals_per_step() as f64;
    let (per_solve, factor) = solve_factor(stages(method), &u);
    // A step's combinations are formed with its stages' evaluations: once a step, or at every
    // Newton iteration of a nonlinear equation.
    let rounds = (c.force_evals as f64 / s).max(steps as f64);
    let work = c.force_evals as f64 * u.eval
        + rounds * combinations(method) * u.n
        + c.linear_solves as f64 * per_solve
        + c.factorizations as f64 * factor
        + RUN_OVERHEAD;
    COUNTED.fetch_add(work as u64, std::sync::atomic::Ordering::Relaxed);
}

/// The work counted so far by [`count_run`] in this process.
pub fn counted() -> f64 {
    COUNTED.load(std::sync::atomic::Ordering::Relaxed) as f64
}

#[cfg(test)]
mod tests {
    use super::{EXACT_FREE, MIN_SAMPLES, exact_run_work, sample_stride};

    #[test]
    fn a_cheap_exact_solution_is_sampled_as_asked() {
        // A closed form (10 a sample): 1000 samples of any run, every step of a short one.
        for steps in [1u64, 7, 1000, 1999, 2000, 123_456, 10_000_000] {
            let s = sample_stride(steps, 0.01, 1000, 1.5 * steps as f64, |_| 10.0);
            assert_eq!(s, (steps / 1000).max(1), "{steps} steps");
        }
        // Within EXACT_FREE however small the run.
        assert_eq!(
            sample_stride(1000, 0.01, 1000, 1.0, |_| EXACT_FREE / 1000.0),
            1
        );
        assert_eq!(
            sample_stride(1000, 0.01, 1000, 1.0, |_| EXACT_FREE / 999.0),
            2
        );
    }

    #[test]
    fn a_dear_exact_solution_takes_a_tenth_of_the_run_and_at_least_the_minimum() {
        // The cloth: 1000 steps of 1e4 each, a modal sample of 1.6e6: the tenth (1e6) allows
        // no sample, so the fewest: 1000 / 32 = 31 steps apart, 33 samples with the last.
        let (steps, own, sample) = (1000u64, 1e7, 1.6e6);
        let s = sample_stride(steps, 1e-3, 1000, own, |_| sample);
        assert_eq!(s, steps / MIN_SAMPLES);
        assert_eq!(exact_run_work(steps, s, 1e-3, |_| 1.0), 33.0);
        // A long run of the same: the smallest stride whose samples cost at most a tenth.
        let (steps, own) = (1_000_000u64, 1e10);
        let s = sample_stride(steps, 1e-3, 1000, own, |_| sample);
        let cost = |s: u64| exact_run_work(steps, s, 1e-3, |_| sample);
        assert!(
            cost(s) <= 0.1 * own && cost(s - 1) > 0.1 * own,
            "stride {s}"
        );
        assert_eq!(s, 1600, "625 samples of 1.6e6");
        // An advanced exact solution, whose work grows with the interval (a fixed cost of the
        // horizon, 1e6, plus 50 a sample), every step asked: 5e6 / s + 1e6 <= 1.2e6 at 25.
        let w = |i: f64| 50.0 + 1e3 * i;
        let s = sample_stride(100_000, 1e-2, 100_000, 1.2e7, w);
        let cost = |s: u64| exact_run_work(100_000, s, 1e-2, w);
        assert!(
            cost(s) <= 1.2e6 && cost(s - 1) > 1.2e6,
            "stride {s}: {}",
            cost(s)
        );
        assert_eq!(s, 25);
        // Fewer samples asked than the minimum: as asked.
        assert_eq!(sample_stride(1000, 1e-3, 1, own, |_| sample), 1000);
        // A run shorter than the minimum: every step.
        assert_eq!(sample_stride(20, 1e-3, 1000, 1.0, |_| 1e9), 1);
    }
}
