//! Rendering of [`AdviceReport`].

use serde::Serialize;

use super::num::{self, human, human_opt};
use super::{Report, Table};
use crate::analysis::advise::AdviceReport;
use crate::analysis::work::CostMeasure;

#[derive(Serialize)]
pub struct AdviceRow {
    method: String,
    stable_at_frame: bool,
    monotone_at_frame: Option<bool>,
    substeps_per_frame: Option<u64>,
    #[serde(serialize_with = "num::opt")]
    max_substep: Option<f64>,
    limited_by: String,
    force_evals_per_frame: Option<u64>,
    linear_solves_per_frame: Option<u64>,
    factorizations: u64,
    #[serde(serialize_with = "num::opt")]
    amplitude_loss_per_second: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    period_error: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    gravity_error: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    k_max: Option<f64>,
    meets: bool,
    cheapest: bool,
    /// With timings only (every row then has the column; empty where not timed).
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "timed")]
    time_per_frame: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    timed_steps: Option<Option<u64>>,
}

fn timed<S: serde::Serializer>(v: &Option<Option<f64>>, s: S) -> Result<S::Ok, S::Error> {
    num::opt(&v.flatten(), s)
}

fn yes(b: bool) -> String {
    if b { "yes" } else { "no" }.into()
}

impl Report for AdviceReport {
    type Row = AdviceRow;

    fn csv_rows(&self) -> Vec<AdviceRow> {
        self.methods
            .iter()
            .map(|m| AdviceRow {
                method: m.method.clone(),
                stable_at_frame: m.stable_at_frame,
                monotone_at_frame: m.monotone_at_frame,
                substeps_per_frame: m.substeps_per_frame,
                max_substep: m.max_substep,
                limited_by: m.limited_by.join(" "),
                force_evals_per_frame: m.force_evals_per_frame,
                linear_solves_per_frame: m.linear_solves_per_frame,
                factorizations: m.factorizations,
                amplitude_loss_per_second: m.amplitude_loss_per_second,
                period_error: m.period_error,
                gravity_error: m.gravity_error,
                k_max: m.k_max,
                meets: m.meets,
                cheapest: self.cheapest.as_deref() == Some(&m.method),
                time_per_frame: m.timing.map(|t| t.time_per_frame),
                timed_steps: m.timing.map(|t| t.timed_steps),
            })
            .collect()
    }

    fn table(&self) -> Table {
        let timed = self.cost.is_some();
        let mut head = vec![
            "method",
            "stable@frame",
            "monotone@frame",
            "substeps",
            "substep",
            "limited by",
            "f/frame",
            "solves/frame",
        ];
        if timed {
            head.push("time/frame");
        }
        head.extend(["amp loss/s", "period err", "K_max"]);
        let mut t = Table::new(&head).drop_first(&[
            "K_max",
            "solves/frame",
            "period err",
            "monotone@frame",
            "substep",
            "amp loss/s",
        ]);
        t.title
            .push(format!("teq advise: {}", self.equation.description));
        let c = &self.constraints;
        t.title.push(format!(
            "{} fps (frame dt {}); amplitude loss/s <= {}, period error <= {}, no overshoot: {}{}",
            human(c.fps),
            human(self.frame_dt),
            human_opt(c.amplitude_loss_per_second),
            human_opt(c.period_error),
            yes(c.no_overshoot),
            c.gravity
                .map(|g| format!(", gravity {g}"))
                .unwrap_or_default()
        ));
        for m in &self.methods {
            let star = if self.cheapest.as_deref() == Some(&m.method) {
                " *"
            } else {
                ""
            };
            let mut row = vec![
                format!("{}{star}", m.method),
                yes(m.stable_at_frame),
                m.monotone_at_frame.map(yes).unwrap_or("-".into()),
                m.substeps_per_frame
                    .map(|n| n.to_string())
                    .unwrap_or("none <= 1e7".into()),
                human_opt(m.max_substep),
                if m.limited_by.is_empty() {
                    "-".into()
                } else {
                    m.limited_by.join(", ")
                },
                m.force_evals_per_frame
                    .map(|n| n.to_string())
                    .unwrap_or("-".into()),
                m.linear_solves_per_frame
                    .map(|n| n.to_string())
                    .unwrap_or("-".into()),
            ];
            if timed {
                row.push(m.time_per_frame().map(human).unwrap_or_else(|| "-".into()));
            }
            row.extend([
                human_opt(m.amplitude_loss_per_second),
                human_opt(m.period_error),
                human_opt(m.k_max),
            ]);
            t.rows.push(row);
        }
        if let Some(v) = &self.visible_mode {
            t.notes.push(format!(
                "amp loss/s and period err: of the visible mode, {v}, at the substep"
            ));
        }
        if timed {
            t.notes.push(
                "time/frame: the wall time in seconds of a frame at the substep, measured on this machine (a run's fixed costs taken out)"
                    .into(),
            );
        }
        let by = match self.cost {
            Some(CostMeasure::Time) => ", by time/frame",
            Some(CostMeasure::Evals) => ", by force evaluations plus solves",
            None => "",
        };
        t.notes.push(match &self.cheapest {
            Some(m) => format!("cheapest meeting every constraint (*){by}: {m}"),
            None => "no method meets every constraint".into(),
        });
        t.notes.push("K_max: the stiffest spring (per unit mass) each method keeps stable at the frame step, (Omega_crit / dt)^2".into());
        t
    }
}
