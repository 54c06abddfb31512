//! `teq methods` and `teq equations`.

use std::process::ExitCode;

use clap::Args;
use serde::Serialize;

use crate::equations::{self, EquationInfo};
use crate::methods::algebra::{self, Algebra, Arithmetic};
use crate::methods::{self, MethodInfo};
use crate::report::{self, Format, Report, Table};

#[derive(Debug, Args)]
pub struct CatalogueArgs {
    /// Output format.
    #[arg(short = 'f', long = "format", value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `teq methods`: the catalogue, or with `-m` what each method's coefficients say.
#[derive(Debug, Args)]
pub struct MethodsArgs {
    /// Report the algebra of these methods' tableaux (order from the order conditions, stage
    /// order, consistency of c, kind, A- and L-stability, |R(inf)|, principal error norm,
    /// SSP coefficient): names, `all`, `notes` or `tableau:PATH`, separated by commas
    /// [default: list the catalogue].
    #[arg(short = 'm', long = "methods", value_name = "METHODS")]
    pub methods: Option<String>,
    /// Output format.
    #[arg(short = 'f', long = "format", value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// One method's algebra (None: not a Runge-Kutta method).
#[derive(Serialize)]
struct AlgebraRow {
    name: String,
    family: methods::Family,
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<String>,
    /// The order a tableau file states, where it states one.
    #[serde(skip_serializing_if = "Option::is_none")]
    stated_order: Option<u32>,
    #[serde(flatten)]
    algebra: Option<Algebra>,
    #[serde(serialize_with = "crate::num::field::opt")]
    ssp_coefficient: Option<f64>,
}

#[derive(Serialize)]
struct AlgebraReport {
    teq: &'static str,
    /// Conditions are checked on trees up to this order.
    order_limit: u32,
    /// Relative tolerance of a float order condition.
    #[serde(serialize_with = "crate::num::field::f64")]
    float_tolerance: f64,
    /// Tolerance of the float stability decisions.
    #[serde(serialize_with = "crate::num::field::f64")]
    stability_tolerance: f64,
    methods: Vec<AlgebraRow>,
}

#[derive(Serialize)]
struct AlgebraCsvRow {
    name: String,
    kind: Option<&'static str>,
    arithmetic: Option<Arithmetic>,
    order: Option<u32>,
    order_is_lower_bound: Option<bool>,
    order_autonomous: Option<u32>,
    stage_order: Option<u32>,
    c_consistent: Option<bool>,
    c_inconsistent_rows: String,
    stiffly_accurate: Option<bool>,
    a_stable: Option<bool>,
    l_stable: Option<bool>,
    #[serde(serialize_with = "crate::num::field::opt")]
    rho_inf: Option<f64>,
    #[serde(serialize_with = "crate::num::field::opt")]
    principal_error_norm: Option<f64>,
    #[serde(serialize_with = "crate::num::field::opt")]
    ssp_coefficient: Option<f64>,
}

impl Report for AlgebraReport {
    type Row = AlgebraCsvRow;
    fn csv_rows(&self) -> Vec<AlgebraCsvRow> {
        self.methods
            .iter()
            .map(|m| {
                let a = m.algebra.as_ref();
                AlgebraCsvRow {
                    name: m.name.clone(),
                    kind: a.map(|a| a.kind.text()),
                    arithmetic: a.map(|a| a.arithmetic),
                    order: a.map(|a| a.order),
                    order_is_lower_bound: a.map(|a| a.order_is_lower_bound),
                    order_autonomous: a.and_then(|a| a.order_autonomous),
                    stage_order: a.map(|a| a.stage_order),
                    c_consistent: a.map(|a| a.c_consistent),
                    c_inconsistent_rows: a
                        .map(|a| rows_text(&a.c_inconsistent_rows))
                        .unwrap_or_default(),
                    stiffly_accurate: a.map(|a| a.stiffly_accurate),
                    a_stable: a.and_then(|a| a.a_stable),
                    l_stable: a.and_then(|a| a.l_stable),
                    rho_inf: a.and_then(|a| a.rho_inf),
                    principal_error_norm: a.and_then(|a| a.principal_error_norm),
                    ssp_coefficient: m.ssp_coefficient,
                }
            })
            .collect()
    }
    fn table(&self) -> Table {
        let mut t = Table::new(&[
            "method",
            "kind",
            "order",
            "order (autonomous)",
            "stage order",
            "c = A 1",
            "stiffly accurate",
            "A-stable",
            "L-stable",
            "|R(inf)|",
            "error norm",
            "SSP coef.",
            "arithmetic",
        ])
        .drop_first(&[
            "arithmetic",
            "order (autonomous)",
            "stiffly accurate",
            "error norm",
            "SSP coef.",
            "kind",
        ]);
        let yes = |b: bool| if b { "yes" } else { "no" }.to_string();
        let mut any_float = false;
        for m in &self.methods {
            let Some(a) = &m.algebra else {
                let mut row = vec![m.name.clone(), "partitioned (no tableau)".into()];
                row.resize(t.headers.len(), "-".into());
                t.rows.push(row);
                continue;
            };
            any_float |= a.arithmetic != Arithmetic::Exact;
            t.rows.push(vec![
                m.name.clone(),
                a.kind.text().into(),
                if a.order_is_lower_bound {
                    format!(">={}", a.order)
                } else {
                    a.order.to_string()
                },
                a.order_autonomous
                    .map(|p| p.to_string())
                    .unwrap_or_else(|| "=".into()),
                a.stage_order.to_string(),
                if a.c_consistent {
                    "yes".into()
                } else {
                    format!("no (rows {})", rows_text(&a.c_inconsistent_rows))
                },
                yes(a.stiffly_accurate),
                a.a_stable.map(yes).unwrap_or_else(|| "-".into()),
                a.l_stable.map(yes).unwrap_or_else(|| "-".into()),
                report::num::human_opt(a.rho_inf),
                report::num::human_opt(a.principal_error_norm),
                report::num::human_opt(m.ssp_coefficient),
                match a.arithmetic {
                    Arithmetic::Exact => "exact",
                    Arithmetic::Float => "float",
                    Arithmetic::FloatAfterOverflow => "float (exact overflowed)",
                }
                .into(),
            ]);
        }
        t.notes.push(format!(
            "order: the classical order for time-dependent problems, from the order conditions on the rooted trees (up to order {}) with the tableau's own c; order (autonomous): with c = A 1, shown where c is not the row sums of A ('=' where it is). error norm: nodepy's principal error norm, the 2-norm of (Phi(t) - 1/gamma(t))/sigma(t) over the trees of order p+1.",
            algebra::MAX_ORDER
        ));
        if any_float {
            t.notes.push(format!(
                "float arithmetic: a condition holds when its residual is at most {} times the sum of the absolute values of its terms; A-stability samples |R(iy)| <= 1 + {} at {} points, L-stability needs |R(inf)| <= {}.",
                crate::num::Num(algebra::FLOAT_TOL),
                crate::num::Num(algebra::STABILITY_TOL),
                algebra::AXIS_SAMPLES,
                crate::num::Num(algebra::STABILITY_TOL),
            ));
        }
        t
    }
}

fn rows_text(rows: &[usize]) -> String {
    rows.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(" ")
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

pub fn methods(a: MethodsArgs) -> anyhow::Result<ExitCode> {
    if let Some(list) = &a.methods {
        let ms = super::MethodArgs {
            methods: Some(list.clone()),
            beta: None,
            gamma: None,
        }
        .resolve(None)?;
        let rows = ms
            .iter()
            .map(|m| {
                let loaded = m
                    .source
                    .as_ref()
                    .map(|p| methods::tableau::load(p))
                    .transpose();
                Ok(AlgebraRow {
                    name: m.name.clone(),
                    family: m.family(),
                    source: m.source.as_ref().map(|p| p.display().to_string()),
                    stated_order: loaded?.and_then(|l| l.order),
                    algebra: m.tableau().map(algebra::analyze),
                    ssp_coefficient: m.tableau().map(crate::analysis::ssp::ssp_coefficient),
                })
            })
            .collect::<crate::Result<Vec<_>>>()?;
        let r = AlgebraReport {
            teq: crate::VERSION,
            order_limit: algebra::MAX_ORDER,
            float_tolerance: algebra::FLOAT_TOL,
            stability_tolerance: algebra::STABILITY_TOL,
            methods: rows,
        };
        report::write_output(
            None,
            report::render(&r, a.format, &super::ui::stdout_style())?.as_bytes(),
        )?;
        return Ok(ExitCode::SUCCESS);
    }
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
