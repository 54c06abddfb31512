//! Rendering of [`WorkResult`].

use serde::Serialize;

use super::num::{self, human, human_opt};
use super::{Report, Table};
use crate::analysis::work::{CostMeasure, ErrorMeasure, Pick, WorkResult};

/// One flat CSV row.
#[derive(Serialize)]
pub struct WorkCsvRow {
    method: String,
    #[serde(serialize_with = "num::f64")]
    dt: f64,
    steps: u64,
    #[serde(serialize_with = "num::f64")]
    t_end: f64,
    #[serde(serialize_with = "num::f64")]
    error_x: f64,
    #[serde(serialize_with = "num::opt")]
    error_v: Option<f64>,
    #[serde(serialize_with = "num::f64")]
    max_error_x: f64,
    #[serde(serialize_with = "num::opt")]
    max_error_v: Option<f64>,
    force_evals: u64,
    jacobian_evals: u64,
    factorizations: u64,
    linear_solves: u64,
    newton_iterations: u64,
    #[serde(serialize_with = "num::opt")]
    wall_s: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    wall_min_s: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    wall_max_s: Option<f64>,
    repeats: Option<u32>,
    #[serde(serialize_with = "num::f64")]
    error: f64,
    #[serde(serialize_with = "num::f64")]
    cost: f64,
    pareto: bool,
    status: &'static str,
    failed_step: Option<u64>,
}

fn cost_text(cost: CostMeasure, c: f64) -> String {
    match cost {
        CostMeasure::Time => format!("{} s", human(c)),
        CostMeasure::Evals => format!("{} force evaluations", human(c)),
    }
}

fn pick_text(cost: CostMeasure, p: &Pick) -> String {
    format!(
        "{} at dt = {} (error {}, {})",
        p.method,
        human(p.dt),
        human(p.error),
        cost_text(cost, p.cost)
    )
}

impl Report for WorkResult {
    type Row = WorkCsvRow;

    fn csv_rows(&self) -> Vec<WorkCsvRow> {
        self.rows
            .iter()
            .map(|w| {
                let r = &w.run;
                WorkCsvRow {
                    method: r.method.clone(),
                    dt: r.dt,
                    steps: r.steps,
                    t_end: r.t_end,
                    error_x: r.error_x,
                    error_v: r.error_v,
                    max_error_x: r.max_error_x,
                    max_error_v: r.max_error_v,
                    force_evals: r.force_evals,
                    jacobian_evals: r.jacobian_evals,
                    factorizations: r.factorizations,
                    linear_solves: r.linear_solves,
                    newton_iterations: r.newton_iterations,
                    wall_s: r.wall_s,
                    wall_min_s: w.wall_min_s,
                    wall_max_s: w.wall_max_s,
                    repeats: w.repeats,
                    error: w.error,
                    cost: w.cost,
                    pareto: w.pareto,
                    status: r.status.kind(),
                    failed_step: r.status.step(),
                }
            })
            .collect()
    }

    fn table(&self) -> Table {
        let error = match self.error {
            ErrorMeasure::Final => "error",
            ErrorMeasure::Max => "max_error",
        };
        let mut headers = vec![
            "method", "dt", "steps", error, "f_evals", "factor", "solves",
        ];
        if self.timings {
            headers.extend(["wall_s", "min_s", "max_s", "repeats"]);
        }
        headers.extend(["pareto", "status"]);
        let mut t =
            Table::new(&headers).drop_first(&["max_s", "min_s", "repeats", "factor", "steps"]);
        t.title.push(format!(
            "teq work: {}; T = {}",
            self.equation.description,
            human(self.t_end)
        ));
        for w in &self.rows {
            let r = &w.run;
            let mut row = vec![
                r.method.clone(),
                human(r.dt),
                r.steps.to_string(),
                human(w.error),
                r.force_evals.to_string(),
                r.factorizations.to_string(),
                r.linear_solves.to_string(),
            ];
            if self.timings {
                row.extend([
                    human_opt(r.wall_s),
                    human_opt(w.wall_min_s),
                    human_opt(w.wall_max_s),
                    w.repeats.map(|n| n.to_string()).unwrap_or_default(),
                ]);
            }
            row.extend([
                if w.pareto { "*" } else { "" }.to_string(),
                r.status.to_string(),
            ]);
            t.rows.push(row);
        }
        let measure = match self.error {
            ErrorMeasure::Final => "the error of x at T",
            ErrorMeasure::Max => "the largest error of x over the run",
        };
        let cost = match self.cost {
            CostMeasure::Time => "median wall time",
            CostMeasure::Evals => "force evaluations",
        };
        t.notes.push(format!(
            "{error}: {measure}; pareto (*): no other run is both cheaper ({cost}) and more accurate; factor, solves: factorizations and linear solves"
        ));
        if self.timings {
            t.notes.push(format!(
                "wall_s: median of repeats timed one run at a time after a warm-up, until at least {} s are timed (min_s, max_s: the extremes)",
                crate::analysis::work::MIN_TIMED_S
            ));
        }
        if let Some(a) = &self.target {
            t.notes.push(match &a.cheapest {
                Some(p) => format!(
                    "cheapest for {error} <= {}: {}",
                    human(a.error),
                    pick_text(self.cost, p)
                ),
                None => format!("no run reaches {error} <= {}", human(a.error)),
            });
            let rest: Vec<String> = a
                .per_method
                .iter()
                .filter(|(m, _)| a.cheapest.as_ref().is_none_or(|c| &c.method != m))
                .map(|(m, p)| match p {
                    Some(p) => format!("{m}: {}", cost_text(self.cost, p.cost)),
                    None => format!("{m}: never"),
                })
                .collect();
            if !rest.is_empty() {
                t.notes.push(format!(
                    "  the others at their cheapest: {}",
                    rest.join("; ")
                ));
            }
        }
        t
    }
}
