//! Rendering of [`SummaryTable`] (`teq table`) and [`OrderReport`] (`teq order`).

use serde::Serialize;

use super::limits::describe;
use super::num::{self, human, human_opt};
use super::{Report, Table};
use crate::analysis::order::{OrderFit, OrderReport};
use crate::analysis::table::{SummaryTable, Verdict};

#[derive(Serialize)]
pub struct SummaryRow {
    method: String,
    constant: Verdict,
    #[serde(serialize_with = "num::opt")]
    constant_order_x: Option<f64>,
    constant_exact_x: bool,
    spring: Verdict,
    spring_stability: crate::analysis::limits::LimitKind,
    #[serde(serialize_with = "num::opt")]
    spring_stability_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    spring_damping_ratio: Option<f64>,
    damping: Verdict,
    damping_stability: crate::analysis::limits::LimitKind,
    #[serde(serialize_with = "num::opt")]
    damping_stability_scaled: Option<f64>,
    damping_monotonicity: crate::analysis::limits::LimitKind,
    #[serde(serialize_with = "num::opt")]
    damping_monotonicity_scaled: Option<f64>,
}

impl Report for SummaryTable {
    type Row = SummaryRow;

    fn csv_rows(&self) -> Vec<SummaryRow> {
        self.rows
            .iter()
            .map(|r| SummaryRow {
                method: r.method.clone(),
                constant: r.constant.verdict,
                constant_order_x: r.constant.order_x,
                constant_exact_x: r.constant.exact_x,
                spring: r.spring.verdict,
                spring_stability: r.spring.stability,
                spring_stability_scaled: r.spring.stability_scaled,
                spring_damping_ratio: r.spring.damping_ratio,
                damping: r.damping.verdict,
                damping_stability: r.damping.stability,
                damping_stability_scaled: r.damping.stability_scaled,
                damping_monotonicity: r.damping.monotonicity,
                damping_monotonicity_scaled: r.damping.monotonicity_scaled,
            })
            .collect()
    }

    fn table(&self) -> Table {
        let mut t = Table::new(&["method", "constant acceleration", "spring", "damping"]);
        t.title
            .push("teq table: the notes' summary, measured".into());
        for r in &self.rows {
            let c = &r.constant;
            let constant = if c.exact_x {
                format!("{} (x exact)", c.verdict.word())
            } else if let Some(f) = c.floor_x {
                format!("{} (x exact to {})", c.verdict.word(), human(f))
            } else {
                format!(
                    "{} (order {})",
                    c.verdict.word(),
                    human_opt(c.order_x.map(|p| (p * 100.0).round() / 100.0))
                )
            };
            let s = &r.spring;
            let mut spring = format!(
                "{} (stable {}",
                s.verdict.word(),
                describe(s.stability, s.stability_scaled)
            );
            match s.damping_ratio {
                Some(x) if s.damps => spring.push_str(&format!(", damps: xi = {})", human(x))),
                Some(_) => spring.push_str(", no damping)"),
                None => spring.push(')'),
            }
            let d = &r.damping;
            let damping = format!(
                "{} (stable {}, monotone {})",
                d.verdict.word(),
                describe(d.stability, d.stability_scaled),
                describe(d.monotonicity, d.monotonicity_scaled)
            );
            t.rows
                .push(vec![r.method.clone(), constant, spring, damping]);
        }
        t.notes
            .push(format!("Equations: {}.", self.equations.join("; ")));
        t.notes.push(
            "Limits in scaled dt (dt sqrt(K) for the spring, dt D for damping); xi: the largest numerical damping ratio at scaled dt 0.1 and 1 where stable.".into(),
        );
        t
    }
}

#[derive(Serialize)]
pub struct OrderRow {
    method: String,
    /// The varied parameter and its value (`teq order --vary`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    parameter: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "num::opt")]
    value: Option<f64>,
    claimed: Option<u32>,
    #[serde(serialize_with = "num::opt")]
    order_x: Option<f64>,
    exact_x: bool,
    #[serde(serialize_with = "num::opt")]
    window_x_min: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    window_x_max: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    order_v: Option<f64>,
    exact_v: Option<bool>,
    #[serde(serialize_with = "num::opt")]
    window_v_min: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    window_v_max: Option<f64>,
}

fn fit_text(f: &OrderFit) -> String {
    if f.exact {
        return "exact".into();
    }
    if f.kind == crate::analysis::order::FitKind::Floor {
        return format!("exact to a floor of {}", human(f.floor.unwrap_or(f64::NAN)));
    }
    match (f.order, f.window) {
        (Some(p), Some([lo, hi])) => format!("{p:.3} over dt in [{}, {}]", human(lo), human(hi)),
        _ => "no asymptotic window".into(),
    }
}

impl Report for OrderReport {
    type Row = OrderRow;

    fn csv_rows(&self) -> Vec<OrderRow> {
        self.results
            .iter()
            .map(|r| OrderRow {
                method: r.method.clone(),
                parameter: r.parameter.as_ref().map(|p| p.name.clone()),
                value: r.parameter.as_ref().map(|p| p.value),
                claimed: r.claimed,
                order_x: r.x.order,
                exact_x: r.x.exact,
                window_x_min: r.x.window.map(|w| w[0]),
                window_x_max: r.x.window.map(|w| w[1]),
                order_v: r.v.as_ref().and_then(|v| v.order),
                exact_v: r.v.as_ref().map(|v| v.exact),
                window_v_min: r.v.as_ref().and_then(|v| v.window.map(|w| w[0])),
                window_v_max: r.v.as_ref().and_then(|v| v.window.map(|w| w[1])),
            })
            .collect()
    }

    fn table(&self) -> Table {
        let vary = self.vary.as_ref().map(|v| v.name.as_str());
        let mut head = vec!["method"];
        head.extend(vary);
        head.extend(["claimed", "order of x", "order of v"]);
        let mut t = Table::new(&head);
        t.title.push(format!(
            "teq order: {}; T = {}",
            self.equation.description,
            human(self.t_end)
        ));
        if let Some(v) = &self.vary {
            t.title.push(format!(
                "{} varied over {} values from {} to {} (the equation above is at the first); the same steps on every row",
                v.name,
                v.values.len(),
                human(v.values.first().map_or(f64::NAN, |n| n.0)),
                human(v.values.last().map_or(f64::NAN, |n| n.0)),
            ));
        }
        for r in &self.results {
            let mut row = vec![r.method.clone()];
            if vary.is_some() {
                row.push(r.parameter.as_ref().map_or("-".into(), |p| human(p.value)));
            }
            row.extend([
                r.claimed.map(|c| c.to_string()).unwrap_or("-".into()),
                fit_text(&r.x),
                r.v.as_ref().map(fit_text).unwrap_or("-".into()),
            ]);
            t.rows.push(row);
        }
        t
    }
}
