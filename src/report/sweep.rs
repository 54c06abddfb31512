//! Rendering of [`SweepReport`].

use super::num::{human, human_opt};
use super::{Report, Table};
use crate::analysis::sweep::{SweepReport, SweepRow};

impl Report for SweepReport {
    type Row = SweepRow;

    fn csv_rows(&self) -> Vec<SweepRow> {
        self.rows.clone()
    }

    fn table(&self) -> Table {
        let mut t = Table::new(&[
            "method",
            "dt",
            "scaled_dt",
            "steps",
            "error_x",
            "error_v",
            "max_error_x",
            "max_error_v",
            "growth/step",
            "sign_chg",
            "f_evals",
            "solves",
            "wall_s",
            "status",
        ]);
        t.title.push(format!(
            "teq sweep: {}; T = {}",
            self.equation.description,
            human(self.t_end)
        ));
        for r in &self.rows {
            t.rows.push(vec![
                r.method.clone(),
                human(r.dt),
                human_opt(r.scaled_dt),
                r.steps.to_string(),
                human(r.error_x),
                human_opt(r.error_v),
                human(r.max_error_x),
                human_opt(r.max_error_v),
                r.growth_per_step
                    .map(|g| format!("{g:.9}"))
                    .unwrap_or_else(|| "-".into()),
                r.sign_changes
                    .map(|s| s.to_string())
                    .unwrap_or_else(|| "-".into()),
                r.force_evals.to_string(),
                r.linear_solves.to_string(),
                format!("{:.2e}", r.wall_s),
                r.status.to_string(),
            ]);
        }
        t
    }
}
