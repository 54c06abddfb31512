//! Spectral radius, damping ratio and period error against the scaled step.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{Axis, FrameSpec, frame};
use super::style::{
    COINCIDENCE_TOL, Ctx, Entry, REFERENCE, Swatch, clean, coincident_groups, exit_marker,
    group_label, legend, marker, marker_indices, polyline, series_styles, split_legend,
};
use crate::analysis::figures::{AmplificationCurve, AmplificationFigure};

type Area<DB> = DrawingArea<DB, Shift>;

fn scaled_label(eq: &crate::equations::EquationSummary) -> String {
    crate::equations::lookup(eq.name)
        .map(|d| d.scaled_label)
        .unwrap_or("dt·rate")
        .into()
}

type Pick = fn(&AmplificationCurve, usize) -> Option<f64>;

/// The panels: name, vertical range, value.
fn panels(a: &AmplificationFigure) -> [(&'static str, (f64, f64), Pick); 3] {
    // The damping ratio's range holds the true one (where every curve starts).
    let xi0 = a
        .curves
        .iter()
        .filter_map(|c| c.damping_ratio.first().copied().flatten())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let xi_hi = (1.4 * xi0).clamp(0.6, 1.05);
    [
        ("spectral radius ρ", (0.0, 1.6), |c, i| Some(c.radius[i])),
        ("damping ratio ξ", (-0.1, xi_hi), |c, i| c.damping_ratio[i]),
        ("period error", (-0.5, 1.5), |c, i| c.period_error[i]),
    ]
}

pub(super) fn draw<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    a: &AmplificationFigure,
    custom: &[bool],
) -> anyhow::Result<()> {
    let (plots, leg) = split_legend(area);
    let areas = plots.split_evenly((3, 1));
    let x_axis = Axis::log(a.scaled[0], *a.scaled.last().unwrap_or(&1.0));
    let xlabel = scaled_label(&a.equation);
    let names: Vec<String> = a.curves.iter().map(|c| clean(&c.method)).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let styles = series_styles(&names, custom);
    let panels = panels(a);
    let series: Vec<Vec<f64>> = a
        .curves
        .iter()
        .map(|c| {
            panels
                .iter()
                .flat_map(|(_, (lo, hi), pick)| {
                    let y = Axis::linear(*lo, *hi);
                    (0..a.scaled.len())
                        .map(|i| pick(c, i).map_or(f64::NAN, |v| y.frac(v)))
                        .collect::<Vec<_>>()
                })
                .collect()
        })
        .collect();
    let groups = coincident_groups(&series, COINCIDENCE_TOL);
    let mut any_exit = false;
    for (k, (name, (ylo, yhi), pick)) in panels.iter().enumerate() {
        let y_axis = Axis::linear(*ylo, *yhi);
        let mut spec = FrameSpec::new(
            x_axis,
            y_axis,
            if k == 2 { xlabel.as_str() } else { "" },
            name,
        );
        spec.margin = [10.0, 24.0, 4.0, 6.0];
        let mut fr = frame(&areas[k], ctx, &spec)?;
        fr.draw_axes(ctx)?;
        if k == 0 {
            let run = fr.clip(&[(x_axis.lo, 1.0), (x_axis.hi, 1.0)]);
            for r in &run.runs {
                polyline(&fr.screen, ctx, r, REFERENCE, 1.5, &[8.0, 6.0])?;
            }
        }
        let mut marks = vec![];
        for (g, group) in groups.iter().enumerate() {
            let c = &a.curves[group[0]];
            let st = styles[group[0]];
            // Gaps where the mode does not exist split the curve.
            let mut segments: Vec<Vec<(f64, f64)>> = vec![vec![]];
            for (i, &s) in a.scaled.iter().enumerate() {
                match pick(c, i) {
                    Some(y) => segments.last_mut().expect("non-empty").push((s, y)),
                    None => segments.push(vec![]),
                }
            }
            let mut inside = vec![];
            for seg in segments.iter().filter(|s| !s.is_empty()) {
                let clipped = fr.clip(seg);
                for r in &clipped.runs {
                    polyline(&fr.screen, ctx, r, st.color, 3.0, st.dash)?;
                }
                if let Some(e) = clipped.exits.first() {
                    exit_marker(&fr.screen, ctx, e.at, e.up, st.color)?;
                    any_exit = true;
                }
                inside.extend(seg.iter().copied().filter(|p| fr.inside(*p)));
            }
            for j in marker_indices(inside.len(), g, groups.len(), 9) {
                marks.push((st, fr.px(inside[j])));
            }
        }
        for (st, p) in marks {
            marker(&fr.screen, ctx, st.marker, p, 5.5, st.color)?;
        }
    }
    let mut entries: Vec<Entry> = groups
        .iter()
        .map(|g| Entry::new(Swatch::Series(styles[g[0]]), group_label(&names, g)))
        .collect();
    entries.push(Entry::new(
        Swatch::Line {
            color: REFERENCE,
            dash: &[8.0, 6.0],
            width: 1.5,
        },
        "ρ = 1",
    ));
    if any_exit {
        entries.push(Entry::new(
            Swatch::Exit(RGBColor(90, 90, 90)),
            "where a curve leaves the plot",
        ));
    }
    legend(&leg, ctx, &entries)
}
