//! `teq order` and `teq table`.

use std::process::ExitCode;

use clap::Args;

use super::{ArgValue, BudgetArgs, EquationArgs, MethodArgs, OutputArgs};
use crate::Error;
use crate::analysis::order::{log_values, order, order_varied, step_counts};
use crate::analysis::parse_range;
use crate::analysis::table::summary;
use crate::equations::{self, AnyEquation, Kind};
use crate::methods::Method;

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
    /// Repeat the study over N values of one equation parameter, log spaced from A to B (a
    /// range that does not cross zero; N from 2 to 100, default 9), e.g. `lambda=-1:-1e8`:
    /// one row per method and value, with the end time and the steps of the first value for
    /// every row, so that the stiffness grows along them.
    #[arg(long, value_name = "NAME=A:B[:N]", allow_hyphen_values = true)]
    pub vary: Option<String>,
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
    let mut report = match &a.vary {
        None => {
            super::sweep::check_budget(
                "this order study",
                &a.budget,
                &methods,
                &equation,
                &counts,
                t_end,
            )?;
            order(&methods, &equation, t_end, &counts)?
        }
        Some(spec) => {
            let vary = Vary::resolve(spec, &a.equation)?;
            vary.check_budget("this order study", &a.budget, &methods, &counts, t_end)?;
            order_varied(
                &methods,
                vary.name,
                &vary.values,
                &vary.equations,
                t_end,
                &counts,
            )?
        }
    };
    report.command = super::command_line();
    Ok(report)
}

/// Most values of `--vary`.
pub const VARY_MAX: usize = 100;
/// Values of `--vary` when N is not given.
pub const VARY_DEFAULT: usize = 9;

/// `--vary NAME=A:B[:N]`: an equation parameter and the equations at its values.
pub struct Vary {
    pub name: &'static str,
    pub values: Vec<f64>,
    pub equations: Vec<AnyEquation>,
}

impl Vary {
    /// Parse and check `spec` against the equation `-e` names: NAME must be one of its real
    /// or complex parameters (a complex one takes real values) and not also given by its flag;
    /// A and B finite, nonzero, of one sign and apart. The first equation (at A) is built by
    /// the caller's `-e` as any other; each value is checked as its flag would be.
    pub fn resolve(spec: &str, eq: &EquationArgs) -> crate::Result<Vary> {
        let form = "NAME=A:B[:N], e.g. lambda=-1:-1e8";
        let (name, range) = spec
            .split_once('=')
            .ok_or_else(|| Error::invalid("--vary", spec, form))?;
        let name = name.trim();
        let d = equations::lookup(&eq.equation)
            .ok_or_else(|| Error::invalid("-e", &eq.equation, "a known equation"))?;
        let numeric: Vec<&str> = d
            .params
            .iter()
            .filter(|p| matches!(p.flag.kind, Kind::Real | Kind::Complex))
            .map(|p| p.flag.name)
            .collect();
        let flag = d
            .params
            .iter()
            .map(|p| p.flag)
            .find(|f| f.name == name && numeric.contains(&f.name))
            .ok_or_else(|| {
                Error::invalid(
                    "--vary",
                    name,
                    format!(
                        "a numeric parameter of equation '{}': {}",
                        d.name,
                        numeric.join(", ")
                    ),
                )
            })?;
        if eq.get(flag.name).is_some() {
            return Err(Error::invalid(
                "--vary",
                spec,
                format!("a parameter not also given as {}", flag.long()),
            ));
        }
        let parts: Vec<&str> = range.split(':').collect();
        let bad = || Error::invalid("--vary", spec, form);
        let num = |p: &str| p.trim().parse::<f64>().map_err(|_| bad());
        let (a, b, n) = match parts.as_slice() {
            [a, b] => (num(a)?, num(b)?, VARY_DEFAULT),
            [a, b, n] => (
                num(a)?,
                num(b)?,
                n.trim().parse::<usize>().map_err(|_| bad())?,
            ),
            _ => return Err(bad()),
        };
        if !(a.is_finite() && b.is_finite()) || a == 0.0 || b == 0.0 || a.signum() != b.signum() {
            return Err(Error::invalid(
                "--vary",
                spec,
                "finite A and B of one sign, a range that does not cross or touch zero (the \
                 values are log spaced)",
            ));
        }
        if a == b || !(2..=VARY_MAX).contains(&n) {
            return Err(Error::invalid(
                "--vary",
                spec,
                format!("A != B and from 2 to {VARY_MAX} values N"),
            ));
        }
        let values = log_values(a, b, n);
        let equations = values
            .iter()
            .map(|&v| {
                let mut given = eq.clone();
                let value = match flag.kind {
                    Kind::Complex => ArgValue::Complex(crate::equations::Complex::new(v, 0.0)),
                    _ => ArgValue::Real(v),
                };
                given.set(flag, Some(value));
                given.resolve()
            })
            .collect::<crate::Result<Vec<_>>>()?;
        Ok(Vary {
            name: flag.name,
            values,
            equations,
        })
    }

    /// Refuse the study above the budget: every equation's runs summed.
    pub fn check_budget(
        &self,
        what: &str,
        budget: &BudgetArgs,
        methods: &[Method],
        counts: &[u64],
        t_end: f64,
    ) -> crate::Result<()> {
        let dt = |n: u64| t_end / n.max(1) as f64;
        let (mut work, mut runs) = (0.0, 0usize);
        for eq in &self.equations {
            // Each value's runs as any order study's (and their memory)...
            super::sweep::check_budget(what, budget, methods, eq, counts, t_end)?;
            for m in methods {
                for &n in counts {
                    work += crate::analysis::budget::run_work_at(m, eq, n, dt(n));
                    runs += 1;
                }
            }
        }
        // ...and all of them together.
        budget.resolve()?.check(what, work, runs)
    }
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
