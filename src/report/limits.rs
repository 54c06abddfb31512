//! Rendering of [`LimitsReport`].

use serde::Serialize;

use super::num::{self, human, human_opt};
use super::{Report, Table};
use crate::analysis::limits::{Limit, LimitKind, LimitsReport};

/// One flat CSV row per method.
#[derive(Serialize)]
pub struct LimitsRow {
    method: String,
    stability_kind: LimitKind,
    #[serde(serialize_with = "num::opt")]
    stability_dt: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    stability_scaled: Option<f64>,
    stability_mode: Option<String>,
    stability_simulated_kind: Option<LimitKind>,
    #[serde(serialize_with = "num::opt")]
    stability_simulated_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    stability_theory_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    float_growth_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    rho_inf: Option<f64>,
    rho_inf_mode: Option<String>,
    monotonicity_kind: Option<LimitKind>,
    #[serde(serialize_with = "num::opt")]
    monotonicity_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    monotonicity_simulated_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    monotonicity_theory_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    ssp_bound_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    damping_dt: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    spectral_radius: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    damping_ratio: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    period_error: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    amplitude_per_period: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    damping_limit_scaled: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    ssp_coefficient: Option<f64>,
    /// The overshoot at scaled dt 10, 100 and 1000 (`max |x_n|`, `max |v_n| / sqrt(K)` over
    /// the first ten steps), empty for the methods without one.
    #[serde(serialize_with = "num::opt")]
    overshoot_x_10: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    overshoot_v_10: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    overshoot_x_100: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    overshoot_v_100: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    overshoot_x_1000: Option<f64>,
    #[serde(serialize_with = "num::opt")]
    overshoot_v_1000: Option<f64>,
}

/// The overshoot of `r` at scaled dt `s`: `(x, v)`.
fn overshoot_at(r: &crate::analysis::limits::LimitsResult, s: f64) -> Option<(f64, f64)> {
    r.overshoot
        .as_ref()?
        .iter()
        .find(|o| o.scaled_dt == s)
        .map(|o| (o.x, o.v))
}

/// The largest overshoot of `r` over its scaled steps: `(x, v)`.
fn overshoot_max(r: &crate::analysis::limits::LimitsResult) -> Option<(f64, f64)> {
    r.overshoot.as_ref().filter(|o| !o.is_empty()).map(|o| {
        o.iter().fold((0.0f64, 0.0f64), |(x, v), p| {
            // A step that could not be taken (NaN) shows as NaN.
            let pick = |a: f64, b: f64| {
                if b.is_nan() || a.is_nan() {
                    f64::NAN
                } else {
                    a.max(b)
                }
            };
            (pick(x, p.x), pick(v, p.v))
        })
    })
}

/// `conditional 2.785` / `unconditional` / `never`.
pub fn describe(kind: LimitKind, value: Option<f64>) -> String {
    match (kind, value) {
        (LimitKind::Conditional, Some(v)) => format!("<= {}", human(v)),
        (LimitKind::Conditional, None) => "conditional".into(),
        (LimitKind::Unconditional, _) => "unconditional".into(),
        (LimitKind::Never, _) => "never".into(),
        (LimitKind::NotApplicable, _) => "not applicable".into(),
    }
}

fn theory(l: &Limit, rate: Option<f64>) -> String {
    match l.theory_kind {
        Some(k) => describe(k, in_equation_units(l, l.theory_scaled, rate)),
        None => "-".into(),
    }
}

/// A figure of `l` in its governing mode's scaled step, in the equation's (`dt * rate`, the
/// unit of the table's header and of the simulated figures): on a system governed by a soft
/// mode the two differ by the ratio of the rates (a 7-mass chain with `--rayleigh 5,0`:
/// Forward Euler's 0.157 of mode 1 is 0.790 at the system's rate).
fn in_equation_units(l: &Limit, value: Option<f64>, rate: Option<f64>) -> Option<f64> {
    match (rate, l.mode_rate) {
        (Some(r), Some(m)) if m > 0.0 && m.is_finite() => value.map(|v| v / m * r),
        _ => value,
    }
}

impl Report for LimitsReport {
    type Row = LimitsRow;

    fn csv_rows(&self) -> Vec<LimitsRow> {
        let rate = self.equation.rate;
        self.results
            .iter()
            .map(|r| {
                let m = r.monotonicity.as_ref();
                let d = r.damping.as_ref();
                LimitsRow {
                    method: r.method.clone(),
                    stability_kind: r.stability.kind,
                    stability_dt: r.stability.dt,
                    stability_scaled: in_equation_units(&r.stability, r.stability.scaled, rate),
                    stability_mode: r.stability.mode.clone(),
                    stability_simulated_kind: r.stability.simulated_kind,
                    stability_simulated_scaled: r.stability.simulated_scaled,
                    stability_theory_scaled: in_equation_units(
                        &r.stability,
                        r.stability.theory_scaled,
                        rate,
                    ),
                    float_growth_scaled: r.stability.float_growth_scaled,
                    rho_inf: r.stability.rho_inf,
                    rho_inf_mode: r.stability.rho_inf_mode.clone(),
                    monotonicity_kind: m.map(|m| m.kind),
                    monotonicity_scaled: m.and_then(|m| in_equation_units(m, m.scaled, rate)),
                    monotonicity_simulated_scaled: m.and_then(|m| m.simulated_scaled),
                    monotonicity_theory_scaled: m
                        .and_then(|m| in_equation_units(m, m.theory_scaled, rate)),
                    ssp_bound_scaled: m.and_then(|m| m.ssp_bound_scaled),
                    damping_dt: d.map(|d| d.dt),
                    spectral_radius: d.map(|d| d.spectral_radius),
                    damping_ratio: d.and_then(|d| d.damping_ratio),
                    period_error: d.and_then(|d| d.period_error),
                    amplitude_per_period: d.and_then(|d| d.amplitude_per_period),
                    damping_limit_scaled: d.and_then(|d| d.limit_scaled),
                    ssp_coefficient: r.ssp_coefficient,
                    overshoot_x_10: overshoot_at(r, 10.0).map(|o| o.0),
                    overshoot_v_10: overshoot_at(r, 10.0).map(|o| o.1),
                    overshoot_x_100: overshoot_at(r, 100.0).map(|o| o.0),
                    overshoot_v_100: overshoot_at(r, 100.0).map(|o| o.1),
                    overshoot_x_1000: overshoot_at(r, 1000.0).map(|o| o.0),
                    overshoot_v_1000: overshoot_at(r, 1000.0).map(|o| o.1),
                }
            })
            .collect()
    }

    fn table(&self) -> Table {
        let mut t = Table::new(&[
            "method",
            "stable",
            "simulated",
            "theory",
            "rho_inf",
            "monotone",
            "simulated",
            "theory",
            "ssp C",
            "C*FE",
            "xi",
            "period err",
            "amp/period",
            "amp limit",
            "overshoot x",
            "overshoot v",
        ])
        // A repeated header drops its last column first (the monotone's simulated and theory).
        .drop_first(&[
            "overshoot v",
            "overshoot x",
            "C*FE",
            "amp/period",
            "period err",
            "ssp C",
            "amp limit",
            "rho_inf",
            "simulated",
            "theory",
            "xi",
            "simulated",
        ]);
        t.title
            .push(format!("teq limits: {}", self.equation.description));
        let rate = self.equation.rate;
        let unit = match rate {
            Some(_) => {
                "scaled dt = dt * rate (rate = ".to_string() + &human_opt(self.equation.rate) + ")"
            }
            None => "dt (no rate)".to_string(),
        };
        t.title.push(format!("limits in {unit}; measured on the one-step map, simulated from trajectories; theory from closed forms"));
        for r in &self.results {
            let s = &r.stability;
            let m = r.monotonicity.as_ref();
            let d = r.damping.as_ref();
            t.rows.push(vec![
                r.method.clone(),
                match s.scaled {
                    Some(v) => describe(s.kind, in_equation_units(s, Some(v), rate)),
                    None => describe(s.kind, s.simulated_scaled),
                },
                s.simulated_kind
                    .map(|k| describe(k, s.simulated_scaled))
                    .unwrap_or("-".into()),
                theory(s, rate),
                human_opt(s.rho_inf),
                m.map(|m| {
                    let measured = in_equation_units(m, m.scaled, rate);
                    describe(m.kind, measured.or(m.simulated_scaled))
                })
                .unwrap_or("-".into()),
                m.and_then(|m| m.simulated_kind.map(|k| describe(k, m.simulated_scaled)))
                    .unwrap_or("-".into()),
                m.map(|m| theory(m, rate)).unwrap_or("-".into()),
                human_opt(r.ssp_coefficient),
                human_opt(m.and_then(|m| m.ssp_bound_scaled)),
                human_opt(d.and_then(|d| d.damping_ratio)),
                human_opt(d.and_then(|d| d.period_error)),
                human_opt(d.and_then(|d| d.amplitude_per_period)),
                human_opt(d.and_then(|d| d.limit_scaled)),
                human_opt(overshoot_max(r).map(|o| o.0)),
                human_opt(overshoot_max(r).map(|o| o.1)),
            ]);
        }
        for r in &self.results {
            for (what, l) in [
                ("stability", Some(&r.stability)),
                ("monotonicity", r.monotonicity.as_ref()),
            ] {
                if let Some(n) = l.and_then(|l| l.note.as_ref()) {
                    t.notes.push(format!("{}, {what}: {n}", r.method));
                }
            }
        }
        if self.results.iter().any(|r| r.overshoot.is_some()) {
            t.notes.push(
                "overshoot x, v: the largest max |x_n|, max |v_n|/sqrt(K) of 10 steps from x0 = 1, v0 = 0 on the undamped spring at scaled dt 10, 100, 1000 (exact: <= 1)".into(),
            );
        }
        if let Some(d) = self.results.iter().find_map(|r| r.damping.as_ref()) {
            t.notes.push(format!(
                "xi, period err, amp/period at dt = {}; amp limit: largest scaled dt losing at most {} of the amplitude per true period",
                human(d.dt),
                human(self.damping_tol)
            ));
        }
        t
    }
}
