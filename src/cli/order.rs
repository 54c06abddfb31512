//! `teq order` and `teq table`.

use std::process::ExitCode;

use clap::Args;

use super::{BudgetArgs, EquationArgs, MethodArgs, OutputArgs};
use crate::Error;
use crate::analysis::order::{order, step_counts};
use crate::analysis::parse_range;
use crate::analysis::table::summary;

#[derive(Debug, Args)]
pub struct OrderArgs {
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub equation: EquationArgs,
    /// End time T (default: 10 / rate, or 10).
    #[arg(long = "t-end", value_name = "T")]
    pub t_end: Option<f64>,
    /// Step range MIN:MAX; steps are T/N for whole N (default: scaled 1e-3 to 0.3).
    #[arg(long = "dt", value_name = "MIN:MAX", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Number of step sizes.
    #[arg(long, default_value_t = 14)]
    pub points: usize,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: OrderArgs) -> anyhow::Result<ExitCode> {
    let report = report(&a)?;
    a.output.write(&report)?;
    Ok(ExitCode::SUCCESS)
}

/// The report `teq order` writes.
pub fn report(a: &OrderArgs) -> anyhow::Result<crate::analysis::order::OrderReport> {
    let equation = a.equation.resolve()?;
    let methods = a.methods.resolve(Some(&equation))?;
    let t_end = match a.t_end {
        Some(t) if t.is_finite() && t > 0.0 => t,
        Some(t) => return Err(Error::invalid("--t-end", t, "a finite time > 0").into()),
        None => super::default_t_end(&equation)?,
    };
    let (min, max) = match &a.dt {
        Some(s) => parse_range(s)?,
        None => super::default_dt_range(&equation, 1e-3, 0.3)?,
    };
    crate::analysis::check_range(min, max)?;
    if a.points < 2 {
        return Err(Error::invalid(
            "--points",
            a.points,
            "at least 2 step sizes to fit an order",
        )
        .into());
    }
    let counts = step_counts(t_end, min, max, a.points)?;
    super::sweep::check_budget(
        "this order study",
        &a.budget,
        &methods,
        &equation,
        &counts,
        t_end,
    )?;
    let mut report = order(&methods, &equation, t_end, &counts)?;
    report.command = super::command_line();
    Ok(report)
}

#[derive(Debug, Args)]
pub struct TableArgs {
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn table(a: TableArgs) -> anyhow::Result<ExitCode> {
    let report = table_report(&a)?;
    a.output.write(&report)?;
    Ok(ExitCode::SUCCESS)
}

/// The report `teq table` writes.
pub fn table_report(a: &TableArgs) -> anyhow::Result<crate::analysis::table::SummaryTable> {
    let methods = a.methods.resolve(None)?;
    // Refused up front: a 1000-stage implicit tableau factors a 1000 x 1000 stage matrix in
    // double-double at every one of its map probes.
    let mut work = 0.0;
    for m in &methods {
        work += crate::analysis::table::table_work(m)?;
    }
    let spring = crate::equations::SPRING.default_equation()?;
    let refs: Vec<&crate::methods::Method> = methods.iter().collect();
    crate::analysis::budget::check_memory("this table", &refs, &spring, methods.len())?;
    a.budget
        .resolve()?
        .check("this table", work, methods.len())?;
    let mut report = summary(&methods)?;
    report.command = super::command_line();
    Ok(report)
}
