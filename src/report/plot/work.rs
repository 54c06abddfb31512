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
    Ctx, Entry, SeriesStyle, Swatch, anchored, clean, coincident_groups, err, exit_marker,
    group_label, legend, marker, polyline, ring, series_styles, split_legend,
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
        .filter(|r| !blew_up(r) && !matches!(r.run.status, Status::Unstable | Status::Grew))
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

/// What the panels and the legend of a work-precision figure share: the panels kept, the axes,
/// each method's rows and style, which curves coincide, and each panel's Pareto front.
struct Layout<'r> {
    r: &'r WorkResult,
    panels: Vec<CostMeasure>,
    /// Each method with the indices of its rows, in the order they come.
    methods: Vec<(String, Vec<usize>)>,
    names: Vec<String>,
    styles: Vec<SeriesStyle>,
    x_axes: Vec<Axis>,
    y_axis: Axis,
    /// Methods whose curves coincide in every panel.
    groups: Vec<Vec<usize>>,
    /// Methods whose curves coincide, by panel.
    per_panel: Vec<Vec<Vec<usize>>>,
    /// Whether each row is on the Pareto front, by panel.
    fronts: Vec<Vec<bool>>,
}

impl<'r> Layout<'r> {
    fn new(r: &'r WorkResult, panels: &[CostMeasure], custom: &[bool]) -> Layout<'r> {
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
        let methods = by_method(&r.rows);
        let names: Vec<String> = methods.iter().map(|(m, _)| clean(m)).collect();
        let styles = {
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            series_styles(&names, custom)
        };
        let y_axis = error_axis(&r.rows);
        let x_axes: Vec<Axis> = panels.iter().map(|&c| cost_axis(r, c)).collect();
        let mut lay = Layout {
            r,
            panels,
            methods,
            names,
            styles,
            x_axes,
            y_axis,
            groups: vec![],
            per_panel: vec![],
            fronts: vec![],
        };
        // Curves that coincide in every panel share one legend entry; curves that coincide in
        // one panel only (rk3 and tvd-rk3 count the same evaluations for the same errors on a
        // linear equation, but do not take the same time) are drawn once there and say so in
        // the legend.
        let series: Vec<Vec<f64>> = lay
            .methods
            .iter()
            .map(|(_, rows)| {
                (0..lay.panels.len())
                    .flat_map(|k| lay.fracs(rows, k))
                    .collect()
            })
            .collect();
        lay.groups = coincident_groups(&series, NEAR);
        lay.per_panel = (0..lay.panels.len())
            .map(|k| {
                let part: Vec<Vec<f64>> = lay
                    .methods
                    .iter()
                    .map(|(_, rows)| lay.fracs(rows, k))
                    .collect();
                coincident_groups(&part, NEAR)
            })
            .collect();
        lay.fronts = lay
            .panels
            .iter()
            .map(|&c| {
                let pts: Vec<(f64, f64)> =
                    r.rows.iter().map(|w| (cost_of(w, c), w.error)).collect();
                pareto_front(&pts)
            })
            .collect();
        lay
    }

    /// A method's points as drawn in a panel (cost, error at least [`FLOOR`]), in order of
    /// cost, each with the index of its row.
    fn shown(&self, rows: &[usize], c: CostMeasure) -> Vec<(usize, Pt)> {
        let mut pts: Vec<(usize, Pt)> = rows
            .iter()
            .map(|&i| {
                let w = &self.r.rows[i];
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
    }

    /// A method's points in panel `k` as fractions of its axes, x then y.
    fn fracs(&self, rows: &[usize], k: usize) -> Vec<f64> {
        self.shown(rows, self.panels[k])
            .into_iter()
            .flat_map(|(_, (a, b))| [self.x_axes[k].frac(a), self.y_axis.frac(b)])
            .collect()
    }
}

/// The cost axis of a panel: the runs' costs with some room, log.
fn cost_axis(r: &WorkResult, c: CostMeasure) -> Axis {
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
}

pub(super) fn draw<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    r: &WorkResult,
    panels: &[CostMeasure],
    custom: &[bool],
) -> anyhow::Result<()> {
    let (plots, leg) = split_legend(area);
    let lay = Layout::new(r, panels, custom);
    let areas = plots.split_evenly((1, lay.panels.len()));
    let mut any_exit = false;
    for (k, area) in areas.iter().enumerate() {
        any_exit |= draw_panel(area, ctx, &lay, k)?;
    }
    legend(&leg, ctx, &legend_entries(&lay, any_exit))
}

/// Panel `k`: its caption, axes, one curve per group of coinciding methods, the front's rings
/// and the markers. Whether a point left the top of the axes (and was drawn as an exit).
fn draw_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    lay: &Layout,
    k: usize,
) -> anyhow::Result<bool> {
    let c = lay.panels[k];
    let styles = &lay.styles;
    let y_desc = match lay.r.error {
        ErrorMeasure::Max => "largest error of x over the run",
        ErrorMeasure::Final => "error of x at T",
    };
    let mut any_exit = false;
    let caption_h = ctx.font_px(22.0) * 1.6;
    let (cap, body) = area.split_vertically(caption_h.round() as u32);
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
    let mut spec = FrameSpec::new(
        lay.x_axes[k],
        lay.y_axis,
        x_desc,
        if k == 0 { y_desc } else { "" },
    );
    spec.margin = [6.0, 20.0, 8.0, 6.0];
    let mut fr = frame(&body, ctx, &spec)?;
    fr.draw_axes(ctx)?;
    let mut rings: Vec<Pt> = vec![];
    let mut marks: Vec<(usize, Pt)> = vec![];
    for group in &lay.per_panel[k] {
        let i = group[0];
        let st = styles[i];
        let pts = lay.shown(&lay.methods[i].1, c);
        let line: Vec<Pt> = pts.iter().map(|(_, p)| *p).collect();
        for run in &fr.clip(&line).runs {
            polyline(&fr.screen, ctx, run, st.color, 3.0, st.dash)?;
        }
        // The same point of each member of the group (same place in cost order).
        let members: Vec<Vec<usize>> = group
            .iter()
            .map(|&j| {
                lay.shown(&lay.methods[j].1, c)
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
                    .any(|m| m.get(n).is_some_and(|&q| lay.fronts[k][q]))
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
    Ok(any_exit)
}

/// One entry per group of methods coinciding in every panel (its runs on the front, where it
/// coincides with another in one panel only, where its runs failed), then the front's entry and,
/// when a point left the axes, the exit marker's.
fn legend_entries(lay: &Layout, any_exit: bool) -> Vec<Entry> {
    let (r, panels, methods) = (lay.r, &lay.panels, &lay.methods);
    let names: Vec<&str> = lay.names.iter().map(String::as_str).collect();
    let mut entries = vec![];
    for group in &lay.groups {
        let i = group[0];
        let mut e = Entry::new(Swatch::Series(lay.styles[i]), group_label(&names, group));
        let total = methods[i].1.len();
        let on: Vec<String> = panels
            .iter()
            .zip(&lay.fronts)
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
            if let Some(g) = lay.per_panel[k].iter().find(|g| g[1..].contains(&i)) {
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
    entries
}
