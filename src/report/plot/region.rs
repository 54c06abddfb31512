//! Region maps, one panel per method: the complex plane `h λ` (stable or not), or the
//! (dt √K, dt D) plane of `a = -K x - D v` (unstable, oscillating, monotone), with the measured
//! limits on the axes. The window fits the methods ([`fit_window`]), and the complex plane has
//! equal scales on both axes.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Axis, FrameSpec, frame};
use super::style::{
    Ctx, Entry, Marker, NOMINAL, Swatch, anchored, clean, colored, err, fit_lines, legend, marker,
    polyline, split_legend,
};
use crate::analysis::figures::{Cell, Change, Plane, Region, RegionFigure, Scene};
use crate::report::num::human;

type Area<DB> = DrawingArea<DB, Shift>;

/// The part of a plane a region map covers: x (Re z, or dt √K) and y (Im z, or dt D) ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

/// Rows and columns of `n` panels.
pub fn grid(n: usize) -> (usize, usize) {
    let n = n.max(1);
    let cols = (n as f64).sqrt().ceil() as usize;
    (n.div_ceil(cols), cols)
}

// Nominal layout of a panel (pixels of a 1600 x 1000 figure): title band, caption (method and
// one or two lines of limits), and the room of tick labels and axis descriptions.
const TITLE_BAND: f64 = 56.0;
const CAPTION_NAME: f64 = 22.0;
const CAPTION_LIMITS: f64 = 15.0;
const LABEL_FONT: f64 = 16.0;
const DESC_FONT: f64 = 20.0;

/// The width/height ratio of each panel's plot in a `width x height` figure of `n` methods,
/// estimated from the layout (the drawing letterboxes the exact remainder).
pub fn panel_aspect(width: u32, height: u32, n: usize) -> f64 {
    let s = (width as f64 / NOMINAL.0).min(height as f64 / NOMINAL.1);
    let (rows, cols) = grid(n);
    let pw = 0.75 * width as f64 / cols as f64;
    let ph = (height as f64 - TITLE_BAND * s) / rows as f64;
    let caption = (CAPTION_NAME * 1.3 + 2.0 * CAPTION_LIMITS * 1.25 + 10.0) * s;
    let left = (40.0 + 14.0 + DESC_FONT * 1.4 + 18.0) * s;
    let bottom = (LABEL_FONT * 1.5 + 8.0 + DESC_FONT * 1.4 + 8.0) * s;
    ((pw - left) / (ph - caption - bottom)).clamp(0.3, 4.0)
}

/// Round up to a multiple of half a power of ten (2.4 -> 2.5, 0.31 -> 0.35).
fn round_up(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let half = 10f64.powf(v.log10().floor()) / 2.0;
    (v / half - 1e-9).ceil() * half
}

/// The changes of the methods' maps that a window shows. Every change on an axis (the measured
/// limits) is shown. Off the axes, a method's changes out to one and a half times their median distance
/// from the origin, so that a boundary running off to infinity does not stretch the window over
/// everything else; and when some change is on an axis or of stability, changes between
/// oscillating and monotone only out to 2.5 times the farthest of those (the implicit
/// compromise's parabola beside the explicit methods' regions).
pub fn shown_features(features: &[Vec<Change>]) -> Vec<(f64, f64)> {
    let r = |c: &Change| c.x.hypot(c.y);
    let on_axis = |c: &Change| c.x == 0.0 || c.y == 0.0;
    let capped: Vec<Vec<Change>> = features
        .iter()
        .map(|f| {
            let mut radii: Vec<f64> = f.iter().map(r).filter(|r| r.is_finite()).collect();
            radii.sort_by(f64::total_cmp);
            let cap = radii.get(radii.len() / 2).map_or(0.0, |m| 1.5 * m);
            f.iter()
                .copied()
                .filter(|c| on_axis(c) || r(c) <= cap)
                .collect()
        })
        .collect();
    let scale = capped
        .iter()
        .flatten()
        .filter(|c| on_axis(c) || c.stability)
        .map(r)
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    capped
        .iter()
        .flatten()
        .filter(|c| on_axis(c) || c.stability || scale.is_none_or(|s| r(c) <= 2.5 * s))
        .map(|c| (c.x, c.y))
        .collect()
}

/// The window of a region figure: the box around the origin and the places where the methods'
/// maps change (`features`, one list per method from `analysis::figures::region_extent`; see
/// [`shown_features`]), with a margin; for the complex plane widened to the panels' aspect so
/// that both axes have equal scales. Without features (regions without a scale) the notes'
/// window: Re -3..1 by Im -2..2, or 0..4 by 0..4.
pub fn fit_window(plane: Plane, features: &[Vec<Change>], aspect: f64) -> Window {
    let pts = shown_features(features);
    let bbox = pts.iter().fold(None, |b: Option<[f64; 4]>, &(x, y)| {
        Some(match b {
            None => [x, x, y, y],
            Some([a, b, c, d]) => [a.min(x), b.max(x), c.min(y), d.max(y)],
        })
    });
    match plane {
        Plane::Complex => {
            let [x0, x1, y0, y1] = bbox
                .map(|[a, b, c, d]| [a.min(0.0), b.max(0.0), c.min(0.0), d.max(0.0)])
                .unwrap_or([-3.0, 1.0, -2.0, 2.0]);
            let pad = (0.12 * (x1 - x0).max(y1 - y0)).max(0.25);
            let (mut x0, mut x1, mut y0, mut y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
            let aspect = if aspect.is_finite() && aspect > 0.0 {
                aspect
            } else {
                1.0
            };
            let (w, h) = (x1 - x0, y1 - y0);
            if w / h < aspect {
                let extra = h * aspect - w;
                (x0, x1) = (x0 - extra / 2.0, x1 + extra / 2.0);
            } else {
                let extra = w / aspect - h;
                (y0, y1) = (y0 - extra / 2.0, y1 + extra / 2.0);
            }
            Window {
                x: (x0, x1),
                y: (y0, y1),
            }
        }
        Plane::SecondOrder => {
            let (bx, by) = bbox.map_or((0.0, 0.0), |f| (f[1].max(0.0), f[3].max(0.0)));
            let (bx, by) = match (bx > 0.0, by > 0.0) {
                (false, false) => {
                    return Window {
                        x: (0.0, 4.0),
                        y: (0.0, 4.0),
                    };
                }
                (true, false) => (bx, bx),
                (false, true) => (by, by),
                _ => (bx, by),
            };
            Window {
                x: (0.0, round_up(1.2 * bx)),
                y: (0.0, round_up(1.2 * by)),
            }
        }
    }
}

/// The measured limits of a panel, as its caption says them; an axis without a finite limit
/// (stable or unstable all along it, as the map shows) is not named.
pub fn limits_caption(plane: Plane, marks: &[(String, f64)]) -> String {
    let (real, imag) = match plane {
        Plane::Complex => ("real axis", "imaginary axis"),
        Plane::SecondOrder => ("damping", "spring"),
    };
    let along: Vec<String> = marks
        .iter()
        .filter(|(l, _)| l != "oscillation")
        .map(|(l, s)| match plane {
            Plane::Complex => format!("{l} to −{}", human(*s)),
            Plane::SecondOrder => format!("{l} below {}", human(*s)),
        })
        .collect();
    let across: Vec<String> = marks
        .iter()
        .filter(|(l, _)| l == "oscillation")
        .map(|(_, s)| match plane {
            Plane::Complex => format!("stable to ±{}", human(*s)),
            Plane::SecondOrder => format!("stable below {}", human(*s)),
        })
        .collect();
    let mut parts = vec![];
    // The spring's axis (dt √K, horizontal) first in the second-order plane.
    let (first, second) = match plane {
        Plane::Complex => ((real, along), (imag, across)),
        Plane::SecondOrder => ((imag, across), (real, along)),
    };
    for (name, items) in [first, second] {
        if !items.is_empty() {
            parts.push(format!("{name}: {}", items.join(", ")));
        }
    }
    if parts.is_empty() {
        // Stable on both axes or unstable on them: the map shows which.
        return "no finite limit on the axes".into();
    }
    parts.join("; ")
}

// Colours of the maps: Tol's light set (distinct in lightness and hue for every common
// colour-vision deficiency).
const C_UNSTABLE: RGBColor = RGBColor(0xDD, 0xDD, 0xDD);
const C_OSCILLATING: RGBColor = RGBColor(0xEE, 0xDD, 0x88);
const C_MONOTONE: RGBColor = RGBColor(0x77, 0xAA, 0xDD);
const C_STABLE: RGBColor = RGBColor(0xBB, 0xCC, 0xEE);
const C_BOUNDARY: RGBColor = RGBColor(0x1A, 0x2A, 0x6C);
const DASH_STABLE: &[f64] = &[9.0, 6.0];
const DASH_MONOTONE: &[f64] = &[2.5, 4.5];
const DASH_BOTH: &[f64] = &[12.0, 4.0, 2.5, 4.0];

fn cell_color(plane: Plane, c: Cell) -> RGBColor {
    match (plane, c) {
        (Plane::Complex, Cell::Unstable) => WHITE,
        (Plane::Complex, _) => C_STABLE,
        (_, Cell::Unstable) => C_UNSTABLE,
        (_, Cell::Oscillating) => C_OSCILLATING,
        (_, Cell::Monotone) => C_MONOTONE,
    }
}

pub(super) fn draw<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    r: &RegionFigure,
) -> anyhow::Result<()> {
    let (plots, leg) = split_legend(area);
    let (rows, cols) = grid(r.regions.len());
    let areas = plots.split_evenly((rows, cols));
    let (xl, yl) = match r.plane {
        Plane::Complex => ("Re(h λ)", "Im(h λ)"),
        Plane::SecondOrder => ("dt·√K", "dt·D"),
    };
    // Captions first: every panel gets the band of the longest, so the plots line up.
    let name_font = ctx.font(CAPTION_NAME);
    let captions: Vec<(String, TextStyle<'static>, Vec<String>)> = r
        .regions
        .iter()
        .zip(&areas)
        .map(|(reg, a)| {
            let (w, _) = a.dim_in_pixel();
            let mut text = limits_caption(r.plane, &reg.marks);
            if let Some(sc) = &r.scene {
                text.push_str(&scene_caption(sc, &reg.scene_cells));
            }
            let (style, lines) =
                fit_lines(a, ctx, &text, CAPTION_LIMITS, w as f64 - ctx.px(16.0), 2);
            (clean(&reg.method), style, lines)
        })
        .collect();
    let band = captions
        .iter()
        .map(|(_, st, lines)| st.font.get_size() * 1.25 * lines.len() as f64)
        .fold(0.0, f64::max)
        + name_font.font.get_size() * 1.3
        + ctx.px(10.0);
    let mut any = (false, false, false);
    for ((reg, area), (name, style, lines)) in r.regions.iter().zip(&areas).zip(&captions) {
        let (cap, body) = area.split_vertically(band.round() as u32);
        let (cw, _) = cap.dim_in_pixel();
        let cx = (cw / 2) as i32;
        let (fitted, _) = fit_lines(&cap, ctx, name, CAPTION_NAME, cw as f64 - ctx.px(16.0), 1);
        cap.draw(&Text::new(
            super::style::truncate(&cap, name, &fitted, cw as f64 - ctx.px(16.0)),
            (cx, ctx.ipx(4.0)),
            anchored(&fitted, HPos::Center, VPos::Top),
        ))
        .map_err(err)?;
        let mut y = ctx.px(4.0) + name_font.font.get_size() * 1.3;
        let limits = colored(
            &anchored(style, HPos::Center, VPos::Top),
            RGBColor(50, 50, 50),
        );
        for l in lines {
            cap.draw(&Text::new(
                l.clone(),
                (cx, y.round() as i32),
                limits.clone(),
            ))
            .map_err(err)?;
            y += style.font.get_size() * 1.25;
        }
        let u = panel(&body, ctx, r.plane, reg, (xl, yl), r.scene.as_ref())?;
        any = (any.0 || u.0, any.1 || u.1, any.2 || u.2);
    }
    legend(&leg, ctx, &legend_entries(r, any))
}

/// The legend: the cells' colours, the boundary, the scene's modes and the limit lines drawn
/// (`any`: stability, monotonicity, both).
fn legend_entries(r: &RegionFigure, any: (bool, bool, bool)) -> Vec<Entry> {
    let mut entries = match r.plane {
        Plane::Complex => vec![
            Entry::new(Swatch::Fill(C_STABLE), "stable |R(h λ)| ≤ 1"),
            Entry::new(Swatch::Fill(WHITE), "unstable"),
        ],
        Plane::SecondOrder => vec![
            Entry::new(Swatch::Fill(C_UNSTABLE), "unstable"),
            Entry::new(Swatch::Fill(C_OSCILLATING), "stable, oscillating"),
            Entry::new(Swatch::Fill(C_MONOTONE), "monotone"),
        ],
    };
    entries.push(Entry::new(
        Swatch::Line {
            color: C_BOUNDARY,
            dash: &[],
            width: 2.0,
        },
        "boundary of the stable set",
    ));
    if let Some(sc) = &r.scene {
        let dt = human(sc.dt);
        let what = if sc.estimate {
            "a mode of the scene (an estimate: the damping couples them)"
        } else {
            "a mode of the scene"
        };
        entries.push(Entry::new(
            Swatch::Marker(Marker::Circle, BLACK),
            format!("{what} at dt = {dt}"),
        ));
        entries.push(Entry::new(
            Swatch::Marker(Marker::Cross, BLACK),
            "a mode outside the stable set",
        ));
    }
    let mut first = true;
    for (used, dash, label) in [
        (any.0, DASH_STABLE, "measured stability limit on an axis"),
        (
            any.1,
            DASH_MONOTONE,
            "measured monotonicity limit on an axis",
        ),
        (
            any.2,
            DASH_BOTH,
            "stability and monotonicity limit at one step",
        ),
    ] {
        if used {
            let mut e = Entry::new(
                Swatch::Line {
                    color: BLACK,
                    dash,
                    width: 2.0,
                },
                label,
            );
            if std::mem::take(&mut first) {
                e.details.push("values above each panel".into());
            }
            entries.push(e);
        }
    }
    entries
}

/// One panel: the map, its boundary, the limit lines, the axes. Returns which kinds of limit
/// lines it drew (stability, monotonicity, both).
fn panel<DB: DrawingBackend>(
    body: &Area<DB>,
    ctx: &Ctx,
    plane: Plane,
    reg: &Region,
    (xl, yl): (&str, &str),
    scene: Option<&Scene>,
) -> anyhow::Result<(bool, bool, bool)> {
    let (nx, ny) = (reg.x.len(), reg.y.len());
    let dx = if nx > 1 { reg.x[1] - reg.x[0] } else { 1.0 };
    let dy = if ny > 1 { reg.y[1] - reg.y[0] } else { 1.0 };
    let (x0, x1) = (reg.x[0] - dx / 2.0, reg.x[nx - 1] + dx / 2.0);
    let (y0, y1) = (reg.y[0] - dy / 2.0, reg.y[ny - 1] + dy / 2.0);
    let mut spec = FrameSpec::new(Axis::linear(x0, x1), Axis::linear(y0, y1), xl, yl);
    spec.grid = false;
    spec.margin = [4.0, 16.0, 14.0, 4.0];
    spec.label_font = LABEL_FONT;
    spec.desc_font = DESC_FONT;
    if plane == Plane::Complex {
        spec.aspect = Some((x1 - x0) / (y1 - y0));
    }
    let mut fr = frame(body, ctx, &spec)?;
    let xe: Vec<i32> = (0..=nx)
        .map(|i| fr.px((x0 + i as f64 * dx, y0)).0.round() as i32)
        .collect();
    let ye: Vec<i32> = (0..=ny)
        .map(|j| fr.px((x0, y0 + j as f64 * dy)).1.round() as i32)
        .collect();
    // Runs of equal cells along a row become one rectangle (small SVG files).
    for j in 0..ny {
        let mut i = 0;
        while i < nx {
            let c = reg.cells[j * nx + i];
            let mut e = i;
            while e + 1 < nx && reg.cells[j * nx + e + 1] == c {
                e += 1;
            }
            fr.screen
                .draw(&Rectangle::new(
                    [(xe[i], ye[j + 1]), (xe[e + 1], ye[j])],
                    cell_color(plane, c).filled(),
                ))
                .map_err(err)?;
            i = e + 1;
        }
    }
    // The boundary of the stable set: the cell edges between stable and unstable cells.
    let stable = |i: usize, j: usize| reg.cells[j * nx + i] != Cell::Unstable;
    let edge = C_BOUNDARY.stroke_width(ctx.ipx(2.0) as u32);
    for j in 0..ny {
        for i in 0..nx {
            if i + 1 < nx && stable(i + 1, j) != stable(i, j) {
                fr.screen
                    .draw(&PathElement::new(
                        vec![(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])],
                        edge,
                    ))
                    .map_err(err)?;
            }
            if j + 1 < ny && stable(i, j + 1) != stable(i, j) {
                fr.screen
                    .draw(&PathElement::new(
                        vec![(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])],
                        edge,
                    ))
                    .map_err(err)?;
            }
        }
    }
    // Measured limits on the axes, as lines across the panel (their values are in the caption).
    let mut used = (false, false, false);
    for (label, s) in &reg.marks {
        let dash = match label.as_str() {
            "stable" | "oscillation" => {
                used.0 = true;
                DASH_STABLE
            }
            "monotone" => {
                used.1 = true;
                DASH_MONOTONE
            }
            _ => {
                used.2 = true;
                DASH_BOTH
            }
        };
        let lines: Vec<[(f64, f64); 2]> = match (plane, label.as_str()) {
            (Plane::SecondOrder, "oscillation") => vec![[(*s, y0), (*s, y1)]],
            (Plane::SecondOrder, _) => vec![[(x0, *s), (x1, *s)]],
            (Plane::Complex, "oscillation") => {
                vec![[(x0, *s), (x1, *s)], [(x0, -*s), (x1, -*s)]]
            }
            (Plane::Complex, _) => vec![[(-*s, y0), (-*s, y1)]],
        };
        for l in lines {
            for run in fr.clip(&l).runs {
                polyline(&fr.screen, ctx, &run, BLACK, 2.0, dash)?;
            }
        }
    }
    // The scene's modes at its step: a dot where the map is stable, a cross where not.
    if let Some(sc) = scene {
        for (&(x, y, _), cell) in sc.points.iter().zip(&reg.scene_cells) {
            if !fr.inside((x, y)) {
                continue;
            }
            let p = fr.px((x, y));
            if *cell == Cell::Unstable {
                marker(&fr.screen, ctx, Marker::Cross, p, 7.0, BLACK)?;
            } else {
                marker(&fr.screen, ctx, Marker::Circle, p, 3.5, BLACK)?;
            }
        }
    }
    fr.draw_axes(ctx)?;
    Ok(used)
}

/// How many of a scene's modes lie outside a method's stable set, and how many the window
/// leaves out.
fn scene_caption(sc: &Scene, cells: &[Cell]) -> String {
    let total: usize = sc.points.iter().map(|p| p.2).sum();
    let unstable: usize = sc
        .points
        .iter()
        .zip(cells)
        .filter(|(_, c)| **c == Cell::Unstable)
        .map(|(p, _)| p.2)
        .sum();
    format!(
        "; at dt = {}: {unstable} of {total} modes outside the stable set",
        human(sc.dt)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(pts: &[(f64, f64)], stability: bool) -> Vec<Change> {
        pts.iter()
            .map(|&(x, y)| Change { x, y, stability })
            .collect()
    }

    #[test]
    fn the_complex_window_holds_the_features_with_equal_scales() {
        // SSPRK(5,4) reaches -5.33 on the real axis.
        let w = fit_window(
            Plane::Complex,
            &[ch(&[(-5.33, 0.0), (0.2, 3.9), (0.2, -3.9)], true)],
            1.0,
        );
        assert!(w.x.0 < -5.33 - 0.3 && w.x.1 > 0.2);
        assert!(w.y.0 < -3.9 && w.y.1 > 3.9);
        assert!(((w.x.1 - w.x.0) / (w.y.1 - w.y.0) - 1.0).abs() < 1e-12);
        let w = fit_window(
            Plane::Complex,
            &[ch(&[(-2.0, 0.0), (-1.0, 1.0), (-1.0, -1.0)], true)],
            1.6,
        );
        assert!(((w.x.1 - w.x.0) / (w.y.1 - w.y.0) - 1.6).abs() < 1e-12);
        assert!(w.x.0 < -2.0 && w.x.1 > 0.0 && w.y.0 < -1.0 && w.y.1 > 1.0);
        // No features: the notes' window, to the aspect.
        let w = fit_window(Plane::Complex, &[vec![]], 1.0);
        assert!(w.x.0 < -3.0 && w.x.1 > 1.0);
    }

    #[test]
    fn the_second_order_window_starts_at_zero_and_holds_the_features() {
        let w = fit_window(
            Plane::SecondOrder,
            &[ch(&[(2.0, 0.0), (0.0, 2.0), (1.0, 1.0)], true)],
            1.0,
        );
        assert_eq!(
            w,
            Window {
                x: (0.0, 2.5),
                y: (0.0, 2.5)
            }
        );
        let w = fit_window(
            Plane::SecondOrder,
            &[ch(&[(1.9, 3.7), (0.0, 2.0)], false), vec![]],
            1.0,
        );
        assert_eq!(
            w,
            Window {
                x: (0.0, 2.5),
                y: (0.0, 4.5)
            }
        );
        let w = fit_window(Plane::SecondOrder, &[], 1.0);
        assert_eq!(
            w,
            Window {
                x: (0.0, 4.0),
                y: (0.0, 4.0)
            }
        );
        // A boundary that runs off to infinity does not stretch the window: the implicit
        // compromise's parabola between monotone and oscillating, as measured.
        let parabola = ch(
            &[
                (0.23, 0.52),
                (0.54, 1.39),
                (0.89, 2.74),
                (1.33, 4.97),
                (1.93, 9.07),
                (2.84, 17.9),
                (4.55, 43.3),
                (9.44, 180.1),
            ],
            false,
        );
        let alone = fit_window(Plane::SecondOrder, std::slice::from_ref(&parabola), 1.0);
        assert!(alone.y.1 >= 9.07 && alone.y.1 < 17.9, "{alone:?}");
        let symplectic = ch(&[(2.0, 0.0), (0.0, 2.0), (1.4, 1.0)], true);
        let w = fit_window(Plane::SecondOrder, &[symplectic, parabola], 1.0);
        assert_eq!(
            w,
            Window {
                x: (0.0, 2.5),
                y: (0.0, 3.5)
            }
        );
    }

    #[test]
    fn captions_name_every_limit() {
        let marks = vec![
            ("stable".to_string(), 2.5127),
            ("monotone".to_string(), 1.5961),
            ("oscillation".to_string(), 1.7320508),
        ];
        assert_eq!(
            limits_caption(Plane::Complex, &marks),
            "real axis: stable to −2.513, monotone to −1.596; imaginary axis: stable to ±1.732"
        );
        let marks = vec![("stable, monotone".to_string(), 2.0)];
        assert_eq!(
            limits_caption(Plane::SecondOrder, &marks),
            "damping: stable, monotone below 2.000"
        );
        assert_eq!(
            limits_caption(Plane::Complex, &[]),
            "no finite limit on the axes"
        );
    }

    #[test]
    fn panels_are_wider_than_tall_in_a_wide_figure_of_one() {
        assert!(panel_aspect(1600, 1000, 1) > 1.0);
        // Side by side, two panels are taller than one alone.
        assert!(panel_aspect(1600, 1000, 2) < panel_aspect(1600, 1000, 1));
    }
}
