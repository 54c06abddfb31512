//! `teq sweep`.

use std::process::ExitCode;

use clap::Args;

use super::ui::Progress;
use super::{BudgetArgs, EquationArgs, GridArgs, MethodArgs, OutputArgs, TimeArgs};
use crate::Error;
use crate::analysis::sweep::{SweepHeader, steps_for, sweep};
use crate::equations::AnyEquation;
use crate::methods::Method;
use crate::report::stream::RowWriter;
use crate::report::sweep::{RunColumns, SweepStream};

const SWEEP_HELP: &str = "\
Columns (JSON and CSV field names in parentheses where they differ):
  method       the method's name
  dt           the step; scaled_dt = dt * rate (dt sqrt(K), dt D, dt |lambda|), the number the
               limits are stated in
  steps        N = round(T / dt) steps; the run ends at t_end = N dt (a t_end column appears when
               that differs from the requested T)
  error_x/_v   |numerical - exact| of x and v at t_end (error_x is y for a first-order equation)
  max_error_*  the largest error over the run's samples
  growth/step  (growth_per_step) the amplitude's growth per step, from the run's last quarter
               against its first, relative to the exact solution: 1 is neutral, > 1 grows
  sign_chg     (sign_changes) sign changes of the component that should decay without changing
               sign (- when the exact solution oscillates)
  f_evals      (force_evals) force evaluations; solves (linear_solves): linear solves
  wall_s       seconds of this run's step loop (not counting the exact solution at the
               samples), measured while other runs share the cores (teq work times runs
               alone); left out with --no-timings
  status       ok, unstable (the exact one-step map grows), grew (the map is stable but the
               run rose 1e6 times above the exact solution), non-monotone, overflow at step n,
               solver failed at step n (JSON: {\"kind\": \"overflow\", \"step\": n})
JSON and CSV add jacobian_evals, factorizations, newton_iterations and peak_growth; non-finite
numbers are the strings \"inf\", \"-inf\", \"nan\"; null (an empty CSV field) means \"does not exist\".
Rows are written as they are computed, in order (methods outer, steps inner).";

/// With no arguments: the methods of the notes on the spring K = 1, dt from 0.01 to 2.5.
#[derive(Debug, Args)]
#[command(after_long_help = SWEEP_HELP)]
pub struct SweepArgs {
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub equation: EquationArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub time: TimeArgs,
    /// Leave wall times out (null in JSON, empty in CSV), so that the same inputs give
    /// byte-identical output.
    #[arg(long)]
    pub no_timings: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Steps per grid point, refusing a step count that does not fit (`--t-end 1e300`).
pub fn step_counts(t_end: f64, dts: &[f64]) -> crate::Result<Vec<u64>> {
    dts.iter()
        .map(|&dt| {
            steps_for(t_end, dt).ok_or_else(|| {
                Error::Input(format!(
                    "T = {} with dt = {} is {:.3e} steps, more than a run can count (1.8e19): \
                     give a shorter --t-end or a larger --dt",
                    crate::num::Num(t_end),
                    crate::num::Num(dt),
                    t_end / dt
                ))
            })
        })
        .collect()
}

/// Refuse a sweep over the budget, with its estimate.
pub fn check_budget(
    what: &str,
    budget: &BudgetArgs,
    methods: &[Method],
    eq: &AnyEquation,
    steps: &[u64],
    t_end: f64,
) -> crate::Result<()> {
    let budget = budget.resolve()?;
    let dt = |n: u64| t_end / n.max(1) as f64;
    budget.check_runs(
        what,
        eq,
        methods
            .iter()
            .flat_map(|m| steps.iter().map(move |&n| (m, n, dt(n)))),
    )?;
    // A sweep's rows are judged by the one-step map of each mode (a linear, bounded equation):
    // a probe each, which for a many-stage implicit tableau costs more than the run.
    if what == "this sweep" && eq.is_linear() && eq.bounded() {
        let (mut work, mut runs) = (0.0, 0usize);
        for m in methods {
            for &n in steps {
                work += crate::analysis::budget::run_work_at(m, eq, n, dt(n))
                    + eq.dof().max(1) as f64 * crate::analysis::budget::probe_work(m, true);
                runs += 1;
            }
        }
        budget.check(what, work, runs)?;
    }
    Ok(())
}

pub fn run(a: SweepArgs) -> anyhow::Result<ExitCode> {
    let equation = a.equation.resolve()?;
    let methods = a.methods.resolve(Some(&equation))?;
    let grid = a.grid.resolve("0.01:2.5", 6)?;
    let t_end = a.time.resolve(&equation)?;
    let dts = grid.values();
    let steps = step_counts(t_end, &dts)?;
    check_budget("this sweep", &a.budget, &methods, &equation, &steps, t_end)?;
    equation.require_exact("a sweep")?;

    let stream = SweepStream {
        header: SweepHeader {
            teq: crate::VERSION,
            equation: equation.summary(),
            t_end,
        },
        columns: RunColumns {
            method_width: methods.iter().map(|m| m.name.len()).max().unwrap_or(6),
            max_steps: steps.iter().copied().max().unwrap_or(1),
            show_t_end: dts
                .iter()
                .zip(&steps)
                .any(|(&dt, &n)| ((n as f64 * dt) - t_end).abs() > 1e-9 * t_end),
            timings: !a.no_timings,
        },
    };
    let mut sink = a.output.open()?;
    let style = a.output.style(&sink);
    let to_stdout = sink.is_stdout();
    let progress = Progress::bar((methods.len() * dts.len()) as u64, "sweep");
    let mut w = RowWriter::start(
        &stream,
        &mut sink,
        "the output".into(),
        a.output.format(),
        style,
    )?;
    let mut done = 0usize;
    // A write error (a full disk, a closed pipe) stops the sweep; it is reported as itself.
    let mut failed: Option<anyhow::Error> = None;
    let r = sweep(&methods, &equation, &dts, t_end, !a.no_timings, |row| {
        done += 1;
        progress.set(done as u64);
        let written = if to_stdout {
            progress.suspend(|| w.row(&row).and_then(|_| w.flush()))
        } else {
            w.row(&row)
        };
        written.map_err(|e| {
            failed = Some(e);
            Error::OutputFailed
        })
    });
    if let Some(e) = failed {
        return Err(e);
    }
    r?;
    drop(progress);
    w.finish()?;
    sink.finish()?;
    Ok(ExitCode::SUCCESS)
}
