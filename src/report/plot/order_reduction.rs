//! Order reduction: the measured order of x against the value of a varied equation parameter
//! (`teq order --vary`), one curve per method, its classical and stage orders marked.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{Axis, FrameSpec, frame};
use super::style::{
    Ctx, Entry, REFERENCE, SeriesStyle, Swatch, clean, legend, marker, polyline, series_styles,
    split_legend,
};
use crate::analysis::order::{FitKind, OrderReport, OrderResult};

type Area<DB> = DrawingArea<DB, Shift>;

/// Dash of a method's classical order, and of its stage order.
const CLASSICAL: &[f64] = &[10.0, 6.0];
const STAGE: &[f64] = &[2.0, 5.0];

/// One method's curve: its rows in the order of the values.
struct Curve<'r> {
    method: &'r str,
    rows: Vec<&'r OrderResult>,
}

fn curves(r: &OrderReport) -> Vec<Curve<'_>> {
    let mut out: Vec<Curve> = Vec::new();
    for row in &r.results {
        match out.iter_mut().find(|c| c.method == row.method) {
            Some(c) => c.rows.push(row),
            None => out.push(Curve {
                method: &row.method,
                rows: vec![row],
            }),
        }
    }
    out
}

/// The points `(|value|, measured order of x)` of a curve; None where no order was fitted
/// (the curve breaks there).
fn points(c: &Curve) -> Vec<Option<(f64, f64)>> {
    c.rows
        .iter()
        .map(|row| {
            let v = row.parameter.as_ref()?.value.abs();
            match (row.x.kind, row.x.order) {
                (FitKind::Order, Some(p)) if p.is_finite() => Some((v, p)),
                _ => None,
            }
        })
        .collect()
}

pub(super) fn draw<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    r: &OrderReport,
    custom: &[bool],
) -> anyhow::Result<()> {
    let vary = r
        .vary
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("an order-reduction figure needs a varied parameter"))?;
    let (plot, leg) = split_legend(area);
    let curves = curves(r);
    let names: Vec<String> = curves.iter().map(|c| clean(c.method)).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let styles = series_styles(&names, custom);
    let abs: Vec<f64> = vary.values.iter().map(|v| v.0.abs()).collect();
    let (lo, hi) = abs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let x_axis = Axis::log(lo, hi);
    let top = curves
        .iter()
        .flat_map(|c| {
            points(c)
                .into_iter()
                .flatten()
                .map(|p| p.1)
                .chain(c.rows.iter().filter_map(|row| row.claimed.map(f64::from)))
        })
        .fold(1.0f64, f64::max);
    let y_axis = Axis::linear(0.0, (top + 0.5).ceil());
    let negative = vary.values.iter().any(|v| v.0 < 0.0);
    let x_desc = if negative {
        format!("|{}| (the parameter's values are negative)", vary.name)
    } else {
        vary.name.clone()
    };
    let mut spec = FrameSpec::new(x_axis, y_axis, &x_desc, "measured order of x");
    spec.margin = [10.0, 24.0, 4.0, 6.0];
    let mut fr = frame(&plot, ctx, &spec)?;
    fr.draw_axes(ctx)?;
    let level = |fr: &super::axis::Frame<DB>, y: f64, st: &SeriesStyle, dash| {
        let run = fr.clip(&[(x_axis.lo, y), (x_axis.hi, y)]);
        run.runs
            .iter()
            .try_for_each(|r| polyline(&fr.screen, ctx, r, st.color, 1.5, dash))
    };
    let mut marks = vec![];
    for (k, c) in curves.iter().enumerate() {
        let st = styles[k];
        if let Some(p) = c.rows.first().and_then(|row| row.claimed) {
            level(&fr, f64::from(p), &st, CLASSICAL)?;
        }
        if let Some(q) = c.rows.first().and_then(|row| row.stage_order) {
            level(&fr, f64::from(q), &st, STAGE)?;
        }
        let mut segments: Vec<Vec<(f64, f64)>> = vec![vec![]];
        for p in points(c) {
            match p {
                Some(p) => segments.last_mut().expect("non-empty").push(p),
                None => segments.push(vec![]),
            }
        }
        for seg in segments.iter().filter(|s| !s.is_empty()) {
            for run in &fr.clip(seg).runs {
                polyline(&fr.screen, ctx, run, st.color, 3.0, st.dash)?;
            }
            for &p in seg.iter().filter(|p| fr.inside(**p)) {
                marks.push((st, fr.px(p)));
            }
        }
    }
    for (st, p) in marks {
        marker(&fr.screen, ctx, st.marker, p, 5.5, st.color)?;
    }
    let mut entries: Vec<Entry> = curves
        .iter()
        .enumerate()
        .map(|(k, c)| Entry::new(Swatch::Series(styles[k]), names[k]).details_from(c))
        .collect();
    for (dash, label) in [
        (CLASSICAL, "classical order (the method's)"),
        (STAGE, "stage order (the method's)"),
    ] {
        entries.push(Entry::new(
            Swatch::Line {
                color: REFERENCE,
                dash,
                width: 1.5,
            },
            label,
        ));
    }
    legend(&leg, ctx, &entries)
}

impl Entry {
    /// A method's legend entry says its orders.
    fn details_from(mut self, c: &Curve) -> Entry {
        let row = c.rows.first();
        let order = row.and_then(|r| r.claimed).map(|p| format!("order {p}"));
        let stage = row
            .and_then(|r| r.stage_order)
            .map(|q| format!("stage order {q}"));
        let text: Vec<String> = order.into_iter().chain(stage).collect();
        if !text.is_empty() {
            self.details.push(text.join(", "));
        }
        self
    }
}
