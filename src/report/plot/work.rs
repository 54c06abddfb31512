//! Work-precision diagrams (`teq plot work`), in the manner of DiffEqDevTools: for each method
//! its runs over the step grid as one curve of error against cost, log-log, one panel per cost
//! (median wall time, force evaluations). Lower left is better. The Pareto front of each panel
//! (no other run, of any method, both cheaper and at least as accurate; see
//! [`crate::analysis::work::pareto_front`]) is ringed.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Axis, FrameSpec, MAX_DECADES, frame};
use super::style::{
    Ctx, Entry, Swatch, anchored, clean, coincident_groups, err, exit_marker, group_label, legend,
    marker, polyline, ring, series_styles, split_legend,
};
use crate::analysis::sweep::Status;
use crate::analysis::work::{CostMeasure, ErrorMeasure, WorkResult, WorkRow, pareto_front};
use crate::report::num::human;

type Area<DB> = DrawingArea<DB, Shift>;
type Pt = (f64, f64);

/// Curves of a work-precision figure closer than this fraction of the axes at every point are
/// drawn once: a curve one force evaluation dearer per run (staggered Euler's first half-step)
/// lies under its twin's markers.
const NEAR: f64 = 0.01;

/// Errors below this are drawn at it (an exact method's zero error).
const FLOOR: f64 = 1e-17;

/// The cost of a run in a panel: the median wall time (NaN without timings) or the force
/// evaluations.
pub fn cost_of(r: &WorkRow, c: CostMeasure) -> f64 {
    match c {
        CostMeasure::Time => r.run.wall_s.unwrap_or(f64::NAN),
        CostMeasure::Evals => r.run.force_evals as f64,
    }
}

/// Whether a run blew up (its error says nothing about the method's accuracy).
fn blew_up(r: &WorkRow) -> bool {
    matches!(
        r.run.status,
        Status::Overflow { .. } | Status::SolverFailed { .. }
    ) || !r.error.is_finite()
}

/// The methods of a result in the order their rows come, each with the indices of its rows.
pub fn by_method(rows: &[WorkRow]) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = vec![];
    for (i, r) in rows.iter().enumerate() {
        match out.iter_mut().find(|(m, _)| *m == r.run.method) {
            Some((_, v)) => v.push(i),
            None => out.push((r.run.method.clone(), vec![i])),
        }
    }
    out
}

/// The error axis: from a decade below the smallest error to a decade above the largest error
/// of a run that did not blow up (and grew at most to its start: unstable runs with huge errors
/// leave the top, marked), at most [`MAX_DECADES`].
pub fn error_axis(rows: &[WorkRow]) -> Axis {
    let finite = |r: &&WorkRow| r.error.is_finite();
    let lo = rows
        .iter()
        .filter(finite)
        .map(|r| r.error.max(FLOOR))
        .fold(f64::INFINITY, f64::min);
    let tame: Vec<f64> = rows
        .iter()
        .filter(finite)
        .filter(|r| !blew_up(r) && r.run.status != Status::Unstable)
        .map(|r| r.error)
        .collect();
    let hi = if tame.is_empty() {
        rows.iter()
            .filter(finite)
            .map(|r| r.error)
            .fold(0.0, f64::max)
    } else {
        tame.iter().copied().fold(0.0, f64::max)
    };
    if !(lo.is_finite() && hi > 0.0) {
        return Axis::log(1e-16, 1.0);
    }
    let hi = (hi * 10.0).max(lo * 100.0);
    Axis::log(lo / 10.0, hi.min(lo / 10.0 * 10f64.powf(MAX_DECADES)))
}

fn panel_name(c: CostMeasure) -> &'static str {
    match c {
        CostMeasure::Time => "against wall time",
        CostMeasure::Evals => "against force evaluations",
    }
}

pub(super) fn draw<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    r: &WorkResult,
    panels: &[CostMeasure],
    custom: &[bool],
) -> anyhow::Result<()> {
    let (plots, leg) = split_legend(area);
    let panels: Vec<CostMeasure> = panels
        .iter()
        .copied()
        .filter(|c| *c == CostMeasure::Evals || r.timings)
        .collect();
    let panels = if panels.is_empty() {
        vec![CostMeasure::Evals]
    } else {
        panels
    };
    let areas = plots.split_evenly((1, panels.len()));
    let methods = by_method(&r.rows);
    let names: Vec<String> = methods.iter().map(|(m, _)| clean(m)).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let styles = series_styles(&names, custom);
    let y_axis = error_axis(&r.rows);
    let x_axes: Vec<Axis> = panels
        .iter()
        .map(|&c| {
            let (lo, hi) = r
                .rows
                .iter()
                .map(|w| cost_of(w, c))
                .filter(|v| v.is_finite() && *v > 0.0)
                .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            if lo.is_finite() {
                Axis::log(lo / 1.6, hi * 1.6)
            } else {
                Axis::log(1.0, 1e3)
            }
        })
        .collect();
    // Each method's points as drawn, by panel, in order of cost.
    let shown = |rows: &[usize], c: CostMeasure| -> Vec<(usize, Pt)> {
        let mut pts: Vec<(usize, Pt)> = rows
            .iter()
            .map(|&i| {
                let w = &r.rows[i];
                let e = if w.error.is_finite() {
                    w.error.max(FLOOR)
                } else {
                    f64::NAN
                };
                (i, (cost_of(w, c), e))
            })
            .collect();
        pts.sort_by(|a, b| a.1.0.total_cmp(&b.1.0));
        pts
    };
    let series: Vec<Vec<f64>> = methods
        .iter()
        .map(|(_, rows)| {
            panels
                .iter()
                .zip(&x_axes)
                .flat_map(|(&c, x)| {
                    shown(rows, c)
                        .into_iter()
                        .flat_map(|(_, (a, b))| [x.frac(a), y_axis.frac(b)])
                        .collect::<Vec<_>>()
                })
                .collect()
        })
        .collect();
    // Curves that coincide in every panel share one legend entry; curves that coincide in one
    // panel only (rk3 and tvd-rk3 count the same evaluations for the same errors on a linear
    // equation, but do not take the same time) are drawn once there and say so in the legend.
    let groups = coincident_groups(&series, NEAR);
    let per_panel: Vec<Vec<Vec<usize>>> = (0..panels.len())
        .map(|k| {
            let part: Vec<Vec<f64>> = methods
                .iter()
                .map(|(_, rows)| {
                    shown(rows, panels[k])
                        .into_iter()
                        .flat_map(|(_, (a, b))| [x_axes[k].frac(a), y_axis.frac(b)])
                        .collect()
                })
                .collect();
            coincident_groups(&part, NEAR)
        })
        .collect();
    let fronts: Vec<Vec<bool>> = panels
        .iter()
        .map(|&c| {
            let pts: Vec<(f64, f64)> = r.rows.iter().map(|w| (cost_of(w, c), w.error)).collect();
            pareto_front(&pts)
        })
        .collect();
    let y_desc = match r.error {
        ErrorMeasure::Max => "largest error of x over the run",
        ErrorMeasure::Final => "error of x at T",
    };
    let mut any_exit = false;
    for (k, &c) in panels.iter().enumerate() {
        let caption_h = ctx.font_px(22.0) * 1.6;
        let (cap, body) = areas[k].split_vertically(caption_h.round() as u32);
        let (caption, x_desc) = match c {
            CostMeasure::Time => ("against wall time", "median wall time of a run [s]"),
            CostMeasure::Evals => ("against force evaluations", "force evaluations of a run"),
        };
        let (cw, _) = cap.dim_in_pixel();
        cap.draw(&Text::new(
            caption,
            ((cw / 2) as i32, ctx.ipx(6.0)),
            anchored(&ctx.font(22.0), HPos::Center, VPos::Top),
        ))
        .map_err(err)?;
        let mut spec = FrameSpec::new(x_axes[k], y_axis, x_desc, if k == 0 { y_desc } else { "" });
        spec.margin = [6.0, 20.0, 8.0, 6.0];
        let mut fr = frame(&body, ctx, &spec)?;
        fr.draw_axes(ctx)?;
        let mut rings: Vec<Pt> = vec![];
        let mut marks: Vec<(usize, Pt)> = vec![];
        for group in &per_panel[k] {
            let i = group[0];
            let st = styles[i];
            let pts = shown(&methods[i].1, c);
            let line: Vec<Pt> = pts.iter().map(|(_, p)| *p).collect();
            for run in &fr.clip(&line).runs {
                polyline(&fr.screen, ctx, run, st.color, 3.0, st.dash)?;
            }
            // The same point of each member of the group (same place in cost order).
            let members: Vec<Vec<usize>> = group
                .iter()
                .map(|&j| {
                    shown(&methods[j].1, c)
                        .into_iter()
                        .map(|(q, _)| q)
                        .collect()
                })
                .collect();
            for (n, (_, p)) in pts.iter().enumerate() {
                let above = p.1.is_nan() || fr.y.t(p.1) > fr.y.t_range().1;
                if above && p.0 >= fr.x.lo && p.0 <= fr.x.hi {
                    let at = fr.px_t((fr.x.t(p.0), fr.y.t_range().1));
                    exit_marker(&fr.screen, ctx, at, true, st.color)?;
                    any_exit = true;
                } else if fr.inside(*p) {
                    marks.push((i, fr.px(*p)));
                    if members
                        .iter()
                        .any(|m| m.get(n).is_some_and(|&q| fronts[k][q]))
                    {
                        rings.push(fr.px(*p));
                    }
                }
            }
        }
        // The front's rings under the markers, then the markers over every line.
        for p in &rings {
            ring(&fr.screen, ctx, *p, 11.0)?;
        }
        for (i, p) in marks {
            marker(&fr.screen, ctx, styles[i].marker, p, 5.5, styles[i].color)?;
        }
    }

    let mut entries = vec![];
    for group in &groups {
        let i = group[0];
        let mut e = Entry::new(Swatch::Series(styles[i]), group_label(&names, group));
        let total = methods[i].1.len();
        let on: Vec<String> = panels
            .iter()
            .zip(&fronts)
            .filter_map(|(c, f)| {
                let n = methods[i].1.iter().filter(|&&q| f[q]).count();
                (n > 0).then(|| match (panels.len(), c) {
                    (1, _) => format!("{n} of {total} runs"),
                    (_, CostMeasure::Time) => format!("{n} of {total} (time)"),
                    (_, CostMeasure::Evals) => format!("{n} of {total} (evals)"),
                })
            })
            .collect();
        if !on.is_empty() {
            e.details.push(format!("on the front: {}", on.join(", ")));
        }
        // Where this entry's curve is drawn as another's (they coincide in that panel only).
        for (k, c) in panels.iter().enumerate() {
            if let Some(g) = per_panel[k].iter().find(|g| g[1..].contains(&i)) {
                if !group.contains(&g[0]) {
                    e.details
                        .push(format!("coincides with {} {}", names[g[0]], panel_name(*c)));
                }
            }
        }
        let bad: Vec<&WorkRow> = methods[i]
            .1
            .iter()
            .map(|&q| &r.rows[q])
            .filter(|w| w.run.status != Status::Ok && w.run.status != Status::NonMonotone)
            .collect();
        if let Some(w) = bad.iter().min_by(|a, b| a.run.dt.total_cmp(&b.run.dt)) {
            let kind = w.run.status.kind();
            if bad.len() == total && bad.iter().all(|b| b.run.status.kind() == kind) {
                e.details.push(format!("{kind} at every step size"));
            } else {
                e.details
                    .push(format!("{kind} from dt = {}", human(w.run.dt)));
            }
        }
        entries.push(e);
    }
    let mut front = Entry::new(
        Swatch::Ring,
        "Pareto front: no run is both cheaper and more accurate",
    );
    if r.timings {
        front
            .details
            .push("time: median of repeats of ≥ 20 ms, each run alone".into());
    }
    front.details.push(format!(
        "{} step sizes per method, T = {}",
        methods.first().map_or(0, |m| m.1.len()),
        human(r.t_end)
    ));
    entries.push(front);
    if any_exit {
        entries.push(Entry::new(
            Swatch::Exit(RGBColor(90, 90, 90)),
            "error above the axis or run blew up",
        ));
    }
    legend(&leg, ctx, &entries)
}
