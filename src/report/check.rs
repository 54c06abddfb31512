//! Rendering of [`CheckReport`].

use serde::Serialize;

use super::{Report, Table};
use crate::analysis::check::CheckReport;

#[derive(Serialize)]
pub struct CheckRow {
    file: String,
    name: String,
    expected: String,
    measured: String,
    passed: bool,
}

impl Report for CheckReport {
    type Row = CheckRow;

    fn csv_rows(&self) -> Vec<CheckRow> {
        self.outcomes
            .iter()
            .map(|o| CheckRow {
                file: o.file.clone(),
                name: o.name.clone(),
                expected: o.expected.to_string(),
                measured: o.measured.to_string(),
                passed: o.passed,
            })
            .collect()
    }

    fn table(&self) -> Table {
        let mut t = Table::new(&["case", "expected", "measured", "result"]);
        for o in &self.outcomes {
            t.rows.push(vec![
                o.name.clone(),
                o.expected.to_string(),
                o.measured.to_string(),
                if o.passed { "ok" } else { "FAILED" }.into(),
            ]);
        }
        t.notes
            .push(format!("{} passed, {} failed", self.passed, self.failed));
        t
    }
}
