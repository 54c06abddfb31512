//! `teq methods` and `teq equations`.

use std::process::ExitCode;

use clap::Args;
use serde::Serialize;

use crate::equations::{self, EquationInfo};
use crate::methods::{self, MethodInfo};
use crate::report::{self, Format, Report, Table};

#[derive(Debug, Args)]
pub struct CatalogueArgs {
    /// Output format.
    #[arg(short = 'f', long = "format", value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

#[derive(Serialize)]
struct MethodCatalogue {
    teq: &'static str,
    methods: Vec<MethodInfo>,
}

#[derive(Serialize)]
struct MethodRow {
    name: String,
    aliases: String,
    family: methods::Family,
    implicit: bool,
    order: Option<u32>,
    order_damped: Option<u32>,
    force_evals_per_step: u32,
    update: String,
}

impl Report for MethodCatalogue {
    type Row = MethodRow;
    fn csv_rows(&self) -> Vec<MethodRow> {
        self.methods
            .iter()
            .map(|m| MethodRow {
                name: m.name.clone(),
                aliases: m.aliases.join(" "),
                family: m.family,
                implicit: m.implicit,
                order: m.order,
                order_damped: m.order_damped,
                force_evals_per_step: m.force_evals_per_step,
                update: m.update.clone(),
            })
            .collect()
    }
    fn table(&self) -> Table {
        let mut t = Table::new(&[
            "name",
            "aliases",
            "family",
            "kind",
            "order",
            "order (damped)",
            "f/step",
            "update",
        ])
        .drop_first(&["aliases", "order (damped)", "family", "f/step"]);
        for m in &self.methods {
            t.rows.push(vec![
                m.name.clone(),
                m.aliases.join(", "),
                format!("{:?}", m.family)
                    .to_lowercase()
                    .replace("rungekutta", "runge-kutta"),
                if m.implicit { "implicit" } else { "explicit" }.to_string(),
                m.order.map(|o| o.to_string()).unwrap_or_default(),
                m.order_damped.map(|o| o.to_string()).unwrap_or_default(),
                m.force_evals_per_step.to_string(),
                m.update.to_string(),
            ]);
        }
        t.notes.push("Also: tableau:PATH (a Butcher tableau in TOML or JSON with a, b, c and optional name, order).".into());
        t.notes.push("order (damped): the order when the force depends on velocity; f/step: force evaluations per step (per Newton iteration when implicit).".into());
        t
    }
}

#[derive(Serialize)]
struct EquationCatalogue {
    teq: &'static str,
    equations: Vec<EquationInfo>,
}

#[derive(Serialize)]
struct EquationRow {
    name: &'static str,
    formula: &'static str,
    order: u32,
    parameters: String,
    rate: &'static str,
}

impl Report for EquationCatalogue {
    type Row = EquationRow;
    fn csv_rows(&self) -> Vec<EquationRow> {
        self.equations
            .iter()
            .map(|e| EquationRow {
                name: e.name,
                formula: e.formula,
                order: e.order,
                parameters: params(e),
                rate: e.rate,
            })
            .collect()
    }
    fn table(&self) -> Table {
        let mut t = Table::new(&[
            "name",
            "equation",
            "order",
            "parameters (defaults)",
            "rate for scaled dt",
        ]);
        // The names are the registry's (`prothero-robinson` has 17 characters): where even the
        // narrowest wrapping of the other columns does not fit, the order column gives way.
        let longest = |f: fn(&EquationInfo) -> &str| {
            self.equations
                .iter()
                .flat_map(|e| f(e).split(' ').map(str::len).collect::<Vec<_>>())
                .max()
                .unwrap_or(0)
        };
        let narrowest = longest(|e| e.name)
            + longest(|e| e.formula).max(12)
            + t.headers.iter().skip(2).map(|h| h.len()).sum::<usize>()
            + 2 * 4;
        if super::ui::stdout_style()
            .width
            .is_some_and(|w| w < narrowest)
        {
            t = t.drop_first(&["order"]);
        }
        for e in &self.equations {
            t.rows.push(vec![
                e.name.into(),
                e.formula.into(),
                e.order.to_string(),
                params(e),
                e.rate.into(),
            ]);
        }
        t
    }
}

fn params(e: &EquationInfo) -> String {
    e.parameters
        .iter()
        .map(|p| format!("{} {}", p.flag, p.default))
        .collect::<Vec<_>>()
        .join(" ")
}

pub fn methods(a: CatalogueArgs) -> anyhow::Result<ExitCode> {
    let c = MethodCatalogue {
        teq: crate::VERSION,
        methods: methods::catalogue(),
    };
    report::write_output(
        None,
        report::render(&c, a.format, &super::ui::stdout_style())?.as_bytes(),
    )?;
    Ok(ExitCode::SUCCESS)
}

pub fn equations(a: CatalogueArgs) -> anyhow::Result<ExitCode> {
    let c = EquationCatalogue {
        teq: crate::VERSION,
        equations: equations::catalogue(),
    };
    report::write_output(
        None,
        report::render(&c, a.format, &super::ui::stdout_style())?.as_bytes(),
    )?;
    Ok(ExitCode::SUCCESS)
}
