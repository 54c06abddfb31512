//! `teq work`.

use std::process::ExitCode;

use clap::Args;

use super::sweep::step_counts;
use super::ui::Progress;
use super::{BudgetArgs, EquationArgs, GridArgs, MethodArgs, OutputArgs, TimeArgs};
use crate::Error;
use crate::analysis::work::{CostMeasure, ErrorMeasure, MIN_TIMED_S, WorkOptions, work};

/// The most runs `teq work` times (each takes at least twice 20 ms): about a minute.
pub const TIMED_RUNS_MAX: usize = 1500;

const WORK_HELP: &str = "\
Each method runs at each step of the grid; then each run is timed alone, on one thread, while no
other run competes for the cores: one warm-up run, then repeats until at least 20 ms are timed;
wall_s is their median, min_s and max_s the extremes. A run is on the Pareto front (pareto: *)
when no other run is both cheaper and more accurate. The cost is the median time (--cost time,
the default) or the force evaluations (--cost evals, and always with --no-timings, so that the
front and every byte of the output are reproducible). The error is the largest error of x over
the run (--error max, the default) or the error at T (--error final).
--target E names each method's cheapest run with error <= E, and the cheapest of all.
JSON and CSV carry every count: force_evals, jacobian_evals, factorizations, linear_solves,
newton_iterations; `teq plot work` draws error against time and against force evaluations.";

/// With no arguments: the notes' methods on the spring K = 1.
#[derive(Debug, Args)]
#[command(after_long_help = WORK_HELP)]
pub struct WorkArgs {
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub equation: EquationArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub time: TimeArgs,
    /// Name the cheapest method for this error (e.g. 1e-6).
    #[arg(long, value_name = "ERROR")]
    pub target: Option<f64>,
    /// What a run costs.
    #[arg(long, value_enum, default_value_t = CostMeasure::Time)]
    pub cost: CostMeasure,
    /// Which error a run is judged by.
    #[arg(long, value_enum, default_value_t = ErrorMeasure::Max)]
    pub error: ErrorMeasure,
    /// Leave wall times out: the cost is then force evaluations, and the same inputs give
    /// byte-identical output.
    #[arg(long)]
    pub no_timings: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The step grid: `--dt`, else scaled dt 1e-3 to 0.5 over the equation's rate.
pub fn grid(a: &WorkArgs, eq: &crate::equations::AnyEquation) -> crate::Result<Vec<f64>> {
    let default = if a.grid.dt.is_some() {
        String::new()
    } else {
        let (min, max) = super::default_dt_range(eq, 1e-3, 0.5)?;
        format!("{min:e}:{max:e}")
    };
    Ok(a.grid.resolve(&default, 12)?.values())
}

pub fn run(a: WorkArgs) -> anyhow::Result<ExitCode> {
    let equation = a.equation.resolve()?;
    let methods = a.methods.resolve(Some(&equation))?;
    if let Some(t) = a.target.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(Error::invalid("--target", t, "an error > 0, e.g. 1e-6").into());
    }
    if a.no_timings && a.cost == CostMeasure::Time && cost_given() {
        return Err(Error::invalid(
            "--cost",
            "time",
            "evals when --no-timings leaves the times out",
        )
        .into());
    }
    let dts = grid(&a, &equation)?;
    let t_end = a.time.resolve(&equation)?;
    let steps = step_counts(t_end, &dts)?;
    let runs = methods.len() * dts.len();
    // Timing runs each again at least twice (a warm-up and a repeat).
    let work_estimate: f64 = methods
        .iter()
        .flat_map(|m| steps.iter().map(move |&n| (m, n)))
        .map(|(m, n)| {
            let dt = t_end / n.max(1) as f64;
            crate::analysis::budget::work_run_work(m, &equation, n, dt, !a.no_timings)
        })
        .sum();
    let refs: Vec<&crate::methods::Method> = methods.iter().collect();
    crate::analysis::budget::check_memory("this measurement", &refs, &equation, runs)?;
    a.budget
        .resolve()?
        .check("this measurement", work_estimate, runs)?;
    if !a.no_timings && runs > TIMED_RUNS_MAX {
        return Err(Error::invalid(
            "--points",
            dts.len(),
            format!(
                "{runs} runs to time (each at least {} s twice) is over {TIMED_RUNS_MAX}; ask for fewer points or methods, or --no-timings",
                MIN_TIMED_S
            ),
        )
        .into());
    }
    let sink = a.output.open()?;
    let progress = Progress::bar(runs as u64, if a.no_timings { "runs" } else { "timing" });
    let mut result = work(
        &methods,
        &equation,
        &dts,
        t_end,
        WorkOptions {
            timings: !a.no_timings,
            cost: a.cost,
            error: a.error,
            target: a.target,
        },
        &mut |done, _| progress.set(done as u64),
    )?;
    drop(progress);
    result.command = super::command_line();
    a.output.write_to(sink, &result)?;
    Ok(ExitCode::SUCCESS)
}

/// Whether `--cost` was given on the command line (its default is `time`).
pub(super) fn cost_given() -> bool {
    super::command_line()
        .iter()
        .any(|a| a == "--cost" || a.starts_with("--cost="))
}
