//! `teq check`: regression cases from files, directories or standard input, or a saved
//! report measured again (`--baseline`); `--update` rewrites the expectations from measurement.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::{BudgetArgs, Cli, Command, OutputArgs};
use crate::Error;
use crate::analysis::baseline::{compare, figure_names, missing};
use crate::analysis::check::{Case, CheckReport, check, load, update};

/// Cases are TOML `[[case]]` tables; every field is described in `teq check --help` and in
/// docs/check.md. Exit 0 when every case passes, 1 when one misses, 2 when a file is malformed.
#[derive(Debug, Args)]
#[command(after_long_help = CASE_FORMAT)]
pub struct CheckArgs {
    /// Case files, directories (every *.toml in them) or `-` (standard input).
    #[arg(required_unless_present = "baseline", conflicts_with = "baseline")]
    pub files: Vec<PathBuf>,
    /// A saved `teq limits`, `teq order` or `teq table` report (-f json) to measure again and
    /// compare figure by figure.
    #[arg(long, value_name = "FILE")]
    pub baseline: Option<PathBuf>,
    /// Rewrite the expectations (or the baseline) from a fresh measurement, keeping
    /// tolerances, comments and order.
    #[arg(long)]
    pub update: bool,
    /// A figure's tolerance in a baseline, by field name, e.g. `--tol scaled=1e-6` (relative;
    /// absolute for orders and rho_inf). Repeatable.
    #[arg(long, value_name = "FIELD=TOL", value_parser = parse_tol)]
    pub tol: Vec<(String, f64)>,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

const CASE_FORMAT: &str = "\
Case files hold [[case]] tables:

  [[case]]
  name = \"slide 22: symplectic Euler on a spring: stable for dt < 2/sqrt(K)\"
  method = \"symplectic-euler\"   # a name, or tableau:PATH (relative to the case file)
  equation = \"spring\"           # not needed for ssp, k-max and the algebraic checks
  k = 1e8                         # any equation parameter: lambda (a number or a string
                                  # such as \"-1+2i\"), g, k, d, c, x0, v0 (arrays for systems),
                                  # jacobian, mass, stiffness, damping (inline or a .csv/.mtx
                                  # path relative to the case file), rayleigh = [alpha, beta],
                                  # beta, gamma (Newmark)
  check = \"stability\"           # stability, stability-dt, monotonicity, simulated-stability,
                                  # simulated-monotonicity, order-x, order-v, ssp, rho-inf,
                                  # substeps-per-frame, k-max; of a tableau alone:
                                  # algebraic-order, algebraic-order-autonomous,
                                  # stage-order, c-consistent, a-stable, l-stable,
                                  # principal-error-norm
  expect = 2.0                    # a number, or never, unconditional, not-applicable
                                  # (limits), exact, floor (orders), none, true, false;
                                  # the TOML number inf means unconditional (or an
                                  # infinite coefficient)
  tol = 1e-8                      # finite, >= 0: relative for limits, ssp and k-max
                                  # (default 1e-8; 1e-2 simulated), absolute for orders (0.2)
                                  # and rho-inf (1e-6), exact for substeps and algebraic
                                  # orders
  t_end = 10.0                    # order studies: the end time (default 10 / rate)
  fps = 60                        # substeps-per-frame: frame rate, and the scene's
                                  # amplitude_loss_per_second, period_error, no_overshoot

A malformed case (a missing or unknown field, a bad tol, expect = nan, an unknown word, a bad
t_end) is an error naming the file, line and field: exit 2.";

fn parse_tol(s: &str) -> Result<(String, f64), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}': give FIELD=TOL, e.g. scaled=1e-6"))?;
    let t: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': the tolerance '{v}' is not a number"))?;
    if !(t.is_finite() && t >= 0.0) {
        return Err(format!("'{s}': a tolerance must be finite and >= 0"));
    }
    Ok((k.trim().to_string(), t))
}

/// The case files named: files as given, directories by their *.toml (sorted), `-` as is.
fn expand(paths: &[PathBuf]) -> crate::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.as_os_str() != "-" && p.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::invalid_path("FILE", p, e.to_string()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "toml"))
                .collect();
            v.sort();
            if v.is_empty() {
                return Err(Error::invalid_path(
                    "FILE",
                    p,
                    "a directory with no *.toml case files",
                ));
            }
            out.extend(v);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Exit 0 when every case passes, 1 when any fails.
pub fn run(a: CheckArgs) -> anyhow::Result<ExitCode> {
    let mut report = match &a.baseline {
        Some(b) => baseline(b, &a)?,
        None => cases(&a)?,
    };
    if a.update {
        // The files now expect what was measured: nothing is left failing. Say what changed.
        let failed = report.failed;
        let changed = updated(&mut report);
        let files: std::collections::BTreeSet<&str> =
            report.outcomes.iter().map(|o| o.file.as_str()).collect();
        let files: Vec<&str> = files.into_iter().collect();
        eprintln!(
            "updated {}: {} of {} expectation{} changed ({failed} had failed)",
            files.join(", "),
            changed.len(),
            report.outcomes.len(),
            if report.outcomes.len() == 1 { "" } else { "s" }
        );
        const SHOWN: usize = 10;
        for c in changed.iter().take(SHOWN) {
            eprintln!("  {}", crate::text::message(c));
        }
        if changed.len() > SHOWN {
            eprintln!("  ... and {} more", changed.len() - SHOWN);
        }
    }
    a.output.write(&report)?;
    Ok(if report.failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// After `--update`: every outcome expects what was measured (and so passes); the lines that
/// say what changed, `FILE, line L: NAME (CHECK): OLD -> NEW`, one per expectation rewritten
/// to another value (marked when it had failed).
fn updated(report: &mut CheckReport) -> Vec<String> {
    let mut changed = Vec::new();
    for o in &mut report.outcomes {
        if o.expected != o.measured {
            // A baseline's figures have no line; they are named by their path.
            let at = match o.line {
                0 => o.file.clone(),
                l => format!("{}, line {l}", o.file),
            };
            changed.push(format!(
                "{at}: {} ({}): {} -> {}{}",
                crate::text::value(&o.name),
                o.check,
                o.expected,
                o.measured,
                if o.passed {
                    " (was within tol)"
                } else {
                    " (had failed)"
                }
            ));
        }
        o.expected = o.measured.clone();
        o.passed = true;
    }
    report.passed = report.outcomes.len();
    report.failed = 0;
    changed
}

/// `--tol` as typed: `FIELD=TOL`.
fn tol_text((k, v): &(String, f64)) -> String {
    format!("{k}={}", crate::num::Num(*v))
}

fn cases(a: &CheckArgs) -> anyhow::Result<CheckReport> {
    if let Some(t) = a.tol.first() {
        return Err(super::unused(
            "--tol",
            tol_text(t),
            "without --baseline (a case file gives each case its tol)",
        )
        .into());
    }
    let files = expand(&a.files)?;
    let mut all: Vec<(PathBuf, Vec<Case>)> = Vec::new();
    for f in &files {
        all.push((f.clone(), load(f)?));
    }
    let flat: Vec<Case> = all.iter().flat_map(|(_, c)| c.iter().cloned()).collect();
    check_budget(&flat, &a.budget)?;
    let report = check(&flat)?;
    if a.update {
        let mut k = 0;
        for (f, c) in &all {
            let measured: Vec<_> = report.outcomes[k..k + c.len()]
                .iter()
                .map(|o| o.measured.clone())
                .collect();
            k += c.len();
            if f.as_os_str() == "-" {
                anyhow::bail!("--update rewrites case files; standard input has none to rewrite");
            }
            let text = crate::input::file::read_text(f, crate::input::file::MAX_DOCUMENT_BYTES)
                .with_context(|| format!("could not read '{}'", crate::text::shown_path(f)))?;
            let new = update(&text, &measured)?;
            crate::report::write_output(Some(f), new.as_bytes())?;
        }
    }
    Ok(report)
}

/// Refuse cases whose measurements, summed, are estimated over the work budget (an order case
/// with `t_end = 1e15` ran for hours): each case's work as the command that measures the same
/// figure estimates it (`teq limits`, `teq order`). A case whose method or equation does not
/// build is left to its run, which reports it.
fn check_budget(cases: &[Case], budget: &BudgetArgs) -> anyhow::Result<()> {
    let budget = budget.resolve()?;
    let works: Vec<f64> = cases.iter().map(|c| case_work(c).unwrap_or(0.0)).collect();
    let work: f64 = works.iter().sum();
    let Some(dearest) = (0..cases.len()).max_by(|&i, &j| works[i].total_cmp(&works[j])) else {
        return Ok(());
    };
    let c = &cases[dearest];
    let case = format!(
        "{}, line {} ('{}', {:.1e})",
        crate::text::value(&c.file),
        c.line,
        crate::text::value(&c.name),
        works[dearest]
    );
    let what = if cases.len() == 1 {
        format!("the case {case}")
    } else {
        format!("these {} cases (the dearest: {case})", cases.len())
    };
    Ok(budget.check(&what, work, cases.len())?)
}

/// The estimated work of measuring one case (see [`check_budget`]).
fn case_work(c: &Case) -> Option<f64> {
    use crate::analysis::budget::run_work_at;
    use crate::analysis::check::Quantity as Q;
    use crate::analysis::limits::limits_work;
    let opts = crate::methods::MethodOptions {
        beta: c.beta,
        gamma: c.gamma,
    };
    let m = crate::methods::Method::parse_list(&c.method, &opts)
        .ok()?
        .into_iter()
        .next()?;
    let eq = match &c.equation {
        Some(name) => crate::equations::AnyEquation::from_name(name, &c.params).ok()?,
        None => crate::equations::SPRING.default_equation().ok()?,
    };
    Some(match c.check {
        Q::OrderX | Q::OrderV => {
            // The steps of the order study `measure` runs.
            let t = c.t_end.unwrap_or_else(|| eq.default_t_end());
            let r = eq.rate().unwrap_or(1.0);
            let steps = crate::analysis::order::step_counts(t, 1e-3 / r, 0.3 / r, 14).ok()?;
            steps
                .iter()
                .map(|&n| run_work_at(&m, &eq, n, t / n as f64))
                .sum()
        }
        Q::SimulatedStability | Q::SimulatedMonotonicity => limits_work(&m, &eq, true),
        Q::Stability
        | Q::StabilityDt
        | Q::Monotonicity
        | Q::RhoInf
        | Q::SubstepsPerFrame
        | Q::KMax => limits_work(&m, &eq, false),
        _ => 0.0,
    })
}

fn baseline(path: &Path, a: &CheckArgs) -> anyhow::Result<CheckReport> {
    let label = crate::text::shown_path(path);
    let (saved, command) = read_baseline(path)?;
    let cli = Cli::try_parse_words(&command).map_err(|e| {
        // clap's message, without its prefix and cut to its first lines (a command with
        // no subcommand would otherwise print teq's whole help).
        let text = e.to_string();
        let text = text.trim_start().strip_prefix("error:").unwrap_or(&text);
        Error::invalid_path(
            "--baseline",
            path,
            format!(
                "its command 'teq {}' does not parse: {}",
                crate::text::value(&command.join(" ")),
                crate::text::lines(text.trim())
            ),
        )
    })?;
    let figures = figure_names(&saved);
    if let Some(t) = a.tol.iter().find(|(k, _)| !figures.contains(k)) {
        return Err(Error::invalid(
            "--tol",
            tol_text(t),
            format!(
                "'{}' is not a figure of {label}; its figures are {}",
                t.0,
                figures.join(", ")
            ),
        )
        .into());
    }
    let context = || {
        format!(
            "--baseline {label}: its command 'teq {}'",
            crate::text::value(&command.join(" "))
        )
    };
    super::set_command_line(command.clone());
    let fresh = match cli.command {
        Command::Limits(l) => {
            serde_json::to_value(super::limits::report(&l).with_context(context)?)?
        }
        Command::Order(o) => serde_json::to_value(super::order::report(&o).with_context(context)?)?,
        Command::Table(t) => {
            serde_json::to_value(super::order::table_report(&t).with_context(context)?)?
        }
        _ => {
            return Err(Error::invalid_path(
                "--baseline",
                path,
                "a report of teq limits, teq order or teq table",
            )
            .into());
        }
    };
    let lacking = missing(&saved, &fresh);
    if !a.update {
        complete(path, &figures, &lacking)?;
    }
    if a.update {
        let mut s = serde_json::to_string_pretty(&fresh)?;
        s.push('\n');
        crate::report::write_output(Some(path), s.as_bytes())?;
    }
    let outcomes = compare(&label, &saved, &fresh, &a.tol);
    let passed = outcomes.iter().filter(|o| o.passed).count();
    Ok(CheckReport {
        teq: crate::VERSION,
        passed,
        failed: outcomes.len() - passed,
        outcomes,
    })
}

/// The saved report of a `--baseline` file and the command it records (not empty).
fn read_baseline(path: &Path) -> anyhow::Result<(serde_json::Value, Vec<String>)> {
    use crate::input::file;
    let text = file::read_text(path, file::MAX_DOCUMENT_BYTES)
        .map_err(|e| Error::invalid_path("--baseline", path, e.to_string()))?;
    let saved: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        Error::invalid_path(
            "--baseline",
            path,
            format!("not a JSON report: {}", file::json_error(&e)),
        )
    })?;
    let command: Vec<String> = saved
        .get("command")
        .and_then(|c| c.as_array())
        .map(|c| {
            c.iter()
                .filter_map(|s| s.as_str().map(String::from))
                .collect()
        })
        .ok_or_else(|| {
            Error::invalid_path(
                "--baseline",
                path,
                "a JSON report of teq limits, order or table (it records its command)",
            )
        })?;
    if command.is_empty() {
        return Err(Error::invalid_path(
            "--baseline",
            path,
            "its command is empty; a baseline is the JSON report of teq limits, order or table, \
             which records the command that made it",
        )
        .into());
    }
    Ok((saved, command))
}

/// A baseline must hold every figure a fresh run of its command measures (`lacking` names
/// those it does not).
fn complete(path: &Path, figures: &[String], lacking: &[String]) -> anyhow::Result<()> {
    if lacking.is_empty() {
        return Ok(());
    }
    // A truncated baseline would compare less than a fresh run measures, or nothing, and
    // pass: the CI gate a no-op. Every figure of the fresh report must be in it.
    const SHOWN: usize = 4;
    let mut what: Vec<String> = lacking.iter().take(SHOWN).cloned().collect();
    if lacking.len() > SHOWN {
        what.push(format!("and {} more", lacking.len() - SHOWN));
    }
    let none = if figures.is_empty() {
        " (it records a command but no figures)"
    } else {
        ""
    };
    Err(Error::invalid_path(
        "--baseline",
        path,
        format!(
            "a report holding every figure that a fresh run of its command measures{none}; \
             in this one {}; run `teq check --baseline FILE --update` to measure them",
            what.join("; ")
        ),
    )
    .into())
}
