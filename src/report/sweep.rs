//! The rows of `teq sweep` (and the run columns `teq work` shares), written as they come.

use serde::Serialize;

use super::num::{self, human, human_opt};
use super::stream::{Column, Stream};
use super::table::Align;
use crate::analysis::sweep::{SweepHeader, SweepRow};

/// Width of a non-negative number written by [`human`] (`1.000e-300`, `inf`).
pub const NUMBER: usize = 10;
/// Width of a growth factor written by [`num::growth`] (`1.000000000`).
pub const GROWTH: usize = 11;

fn digits(n: u64) -> usize {
    n.max(1).ilog10() as usize + 1
}

/// How the columns of a sweep's rows are laid out: known before the first row.
#[derive(Clone, Debug)]
pub struct RunColumns {
    /// The longest method name.
    pub method_width: usize,
    /// The most steps of any row.
    pub max_steps: u64,
    /// Whether some row ends away from the requested T (then `t_end` is shown).
    pub show_t_end: bool,
    /// Whether rows carry wall times.
    pub timings: bool,
}

impl RunColumns {
    pub fn columns(&self) -> Vec<Column> {
        let steps = digits(self.max_steps);
        let mut c = vec![
            Column::left("method", self.method_width),
            Column::right("dt", NUMBER),
            Column::right("scaled_dt", NUMBER),
            Column::right("steps", steps),
        ];
        if self.show_t_end {
            c.push(Column::right("t_end", NUMBER));
        }
        c.extend([
            Column::right("error_x", NUMBER),
            Column::right("error_v", NUMBER),
            Column::right("max_error_x", NUMBER),
            Column::right("max_error_v", NUMBER),
            Column::right("growth/step", GROWTH),
            Column::right("sign_chg", steps),
            Column::right("f_evals", steps + 2),
            Column::right("solves", steps + 2),
        ]);
        if self.timings {
            c.push(Column::right("wall_s", 8));
        }
        c
    }

    pub fn cells(&self, r: &SweepRow) -> Vec<String> {
        let mut c = vec![
            r.method.clone(),
            human(r.dt),
            human_opt(r.scaled_dt),
            r.steps.to_string(),
        ];
        if self.show_t_end {
            c.push(human(r.t_end));
        }
        c.extend([
            human(r.error_x),
            human_opt(r.error_v),
            human(r.max_error_x),
            human_opt(r.max_error_v),
            r.growth_per_step
                .map(num::growth)
                .unwrap_or_else(|| "-".into()),
            r.sign_changes
                .map(|s| s.to_string())
                .unwrap_or_else(|| "-".into()),
            r.force_evals.to_string(),
            r.linear_solves.to_string(),
        ]);
        if self.timings {
            c.push(
                r.wall_s
                    .map(|w| format!("{w:.2e}"))
                    .unwrap_or_else(|| "-".into()),
            );
        }
        c
    }
}

/// Columns a narrow terminal drops first, least useful first.
pub const SWEEP_DROP: &[&str] = &[
    "wall_s",
    "max_error_v",
    "solves",
    "sign_chg",
    "scaled_dt",
    "max_error_x",
    "t_end",
    "f_evals",
    "error_v",
    "steps",
];

/// The one-line key under a sweep table.
pub const SWEEP_KEY: &str = "key: scaled_dt = dt * rate; error = |numerical - exact| at T (max_: over the run); \
growth/step = amplitude ratio per step; sign_chg = sign changes of a decaying component; \
f_evals, solves = force evaluations, linear solves; more: teq sweep --help";

/// A sweep: its head and how its rows are laid out.
#[derive(Clone, Debug)]
pub struct SweepStream {
    pub header: SweepHeader,
    pub columns: RunColumns,
}

impl Stream for SweepStream {
    type Row = SweepRow;
    type CsvRow = SweepCsvRow;

    fn head(&self) -> impl Serialize + '_ {
        &self.header
    }
    fn csv_row(&self, row: &SweepRow) -> SweepCsvRow {
        SweepCsvRow::from(row)
    }
    fn title(&self) -> Vec<String> {
        vec![format!(
            "teq sweep: {}; T = {}",
            self.header.equation.description,
            human(self.header.t_end)
        )]
    }
    fn columns(&self) -> Vec<Column> {
        let mut c = self.columns.columns();
        c.push(Column {
            header: "status",
            width: "status".len(),
            align: Align::Left,
        });
        c
    }
    fn cells(&self, r: &SweepRow) -> Vec<String> {
        let mut c = self.columns.cells(r);
        c.push(r.status.to_string());
        c
    }
    fn notes(&self) -> Vec<String> {
        vec![SWEEP_KEY.into()]
    }
    fn drop_order(&self) -> &'static [&'static str] {
        SWEEP_DROP
    }
}

/// One flat CSV row: the status as its kind and the step it failed at.
#[derive(Serialize)]
pub struct SweepCsvRow {
    method: String,
    #[serde(serialize_with = "num::f64")]
    dt: f64,
    #[serde(serialize_with = "num::opt")]
    scaled_dt: Option<f64>,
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
    #[serde(serialize_with = "num::opt")]
    growth_per_step: Option<f64>,
    sign_changes: Option<u64>,
    force_evals: u64,
    linear_solves: u64,
    #[serde(serialize_with = "num::opt")]
    wall_s: Option<f64>,
    status: &'static str,
    jacobian_evals: u64,
    factorizations: u64,
    newton_iterations: u64,
    #[serde(serialize_with = "num::f64")]
    peak_growth: f64,
    failed_step: Option<u64>,
}

impl From<&SweepRow> for SweepCsvRow {
    fn from(r: &SweepRow) -> Self {
        SweepCsvRow {
            method: r.method.clone(),
            dt: r.dt,
            scaled_dt: r.scaled_dt,
            steps: r.steps,
            t_end: r.t_end,
            error_x: r.error_x,
            error_v: r.error_v,
            max_error_x: r.max_error_x,
            max_error_v: r.max_error_v,
            growth_per_step: r.growth_per_step,
            sign_changes: r.sign_changes,
            force_evals: r.force_evals,
            linear_solves: r.linear_solves,
            wall_s: r.wall_s,
            status: r.status.kind(),
            jacobian_evals: r.jacobian_evals,
            factorizations: r.factorizations,
            newton_iterations: r.newton_iterations,
            peak_growth: r.peak_growth,
            failed_step: r.status.step(),
        }
    }
}
