//! Axes and plot frames. Tick positions are computed here, never by plotters (whose log-axis
//! key points loop for hours over hundreds of decades): a bounded number of ticks for any range.
//! Data are drawn in pixels, clipped to the frame: a line stops where it crosses the border.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;

use super::style::{Ctx, err, text_width};
use crate::report::num::human;

/// The most decades a log axis spans; a wider data range keeps its lower end (the data beyond
/// leave the plot at the top, marked).
pub const MAX_DECADES: f64 = 24.0;

/// One axis in data units; a log axis is drawn in log10 units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Axis {
    /// A linear axis over `[lo, hi]` (non-finite or empty ranges become `[-1, 1]` around what is
    /// finite).
    pub fn linear(lo: f64, hi: f64) -> Axis {
        let (mut lo, mut hi) = (lo, hi);
        if !lo.is_finite() || !hi.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        if hi <= lo {
            let w = lo.abs().max(1.0) * 1e-3;
            (lo, hi) = (lo - w, lo + w);
        }
        // Keep the span well above the rounding of the values (no absorbed ticks).
        let min_span = 1e-9 * lo.abs().max(hi.abs());
        if hi - lo < min_span {
            let c = 0.5 * (lo + hi);
            (lo, hi) = (c - min_span, c + min_span);
        }
        Axis { lo, hi, log: false }
    }

    /// A log axis over `[lo, hi]`, both > 0, at most [`MAX_DECADES`] wide.
    pub fn log(lo: f64, hi: f64) -> Axis {
        let (mut lo, mut hi) = (lo, hi);
        if !(lo.is_finite() && lo > 0.0) {
            lo = if hi.is_finite() && hi > 0.0 {
                hi / 1e3
            } else {
                1e-3
            };
        }
        if !(hi.is_finite() && hi > lo) {
            hi = lo * 10.0;
        }
        lo = lo.max(f64::MIN_POSITIVE);
        if hi.log10() - lo.log10() > MAX_DECADES {
            hi = lo * 10f64.powf(MAX_DECADES);
        }
        if hi / lo < 1.0 + 1e-9 {
            hi = lo * 1.01;
        }
        Axis { lo, hi, log: true }
    }

    /// A value in axis units (log10 on a log axis; -inf for a value <= 0 there).
    pub fn t(&self, v: f64) -> f64 {
        if self.log {
            if v > 0.0 {
                v.log10()
            } else {
                f64::NEG_INFINITY
            }
        } else {
            v
        }
    }

    /// A value in axis units back in data units.
    pub fn data(&self, t: f64) -> f64 {
        if self.log { 10f64.powf(t) } else { t }
    }

    /// The range in axis units.
    pub fn t_range(&self) -> (f64, f64) {
        (self.t(self.lo), self.t(self.hi))
    }

    /// A value as the fraction of the axis from its low end (NaN stays NaN).
    pub fn frac(&self, v: f64) -> f64 {
        let (a, b) = self.t_range();
        let t = self.t(v);
        if t.is_nan() {
            return f64::NAN;
        }
        if t.is_infinite() {
            return if t > 0.0 { 10.0 } else { -10.0 };
        }
        (t - a) / (b - a)
    }

    /// Ticks with about `max_labels` labels at most.
    pub fn ticks(&self, max_labels: usize) -> Ticks {
        let max_labels = max_labels.clamp(2, 40);
        let (a, b) = self.t_range();
        if self.log {
            let (e0, e1) = ((a - 1e-9).ceil() as i64, (b + 1e-9).floor() as i64);
            if e1 >= e0 {
                let decades = (e1 - e0 + 1) as usize;
                let every = decades.div_ceil(max_labels).max(1) as i64;
                let bold: Vec<f64> = (e0..=e1)
                    .filter(|e| (e - e0) % every == 0)
                    .map(|e| e as f64)
                    .collect();
                let light: Vec<f64> = if every == 1 && b - a <= 12.0 {
                    ((a.floor() as i64)..=e1)
                        .flat_map(|e| (2..=9).map(move |m| e as f64 + (m as f64).log10()))
                        .filter(|t| *t >= a && *t <= b)
                        .collect()
                } else {
                    (e0..=e1)
                        .filter(|e| (e - e0) % every != 0)
                        .map(|e| e as f64)
                        .collect()
                };
                return Ticks {
                    bold,
                    light,
                    step: 1.0,
                    log: true,
                };
            }
            // Less than a decade without a power of ten inside: linear ticks of the values.
            let lin = Axis::linear(self.lo, self.hi).ticks(max_labels.min(5));
            return Ticks {
                bold: lin.bold.iter().map(|v| v.log10()).collect(),
                light: vec![],
                step: lin.step,
                log: true,
            };
        }
        let span = b - a;
        let raw = span / max_labels as f64;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| span / s <= max_labels as f64)
            .unwrap_or(10.0 * mag);
        let (k0, k1) = ((a / step).ceil() as i64, (b / step).floor() as i64);
        let bold: Vec<f64> = (k0..=k1).map(|k| k as f64 * step).collect();
        let fine = step / if step / mag == 2.0 { 4.0 } else { 5.0 };
        let (j0, j1) = ((a / fine).ceil() as i64, (b / fine).floor() as i64);
        let light: Vec<f64> = (j0..=j1)
            .map(|j| j as f64 * fine)
            .filter(|v| bold.iter().all(|b| (b - v).abs() > 1e-6 * step))
            .collect();
        Ticks {
            bold,
            light,
            step,
            log: false,
        }
    }
}

/// Tick positions in axis units: labelled (`bold`) and grid-only (`light`).
#[derive(Clone, Debug)]
pub struct Ticks {
    pub bold: Vec<f64>,
    pub light: Vec<f64>,
    /// Spacing of the labelled ticks (in data units on a linear axis).
    pub step: f64,
    pub log: bool,
}

const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

/// `10⁻³`.
pub fn power_of_ten(e: i64) -> String {
    let digits: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| SUPERSCRIPT[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("10{}{digits}", if e < 0 { "⁻" } else { "" })
}

impl Ticks {
    /// The label of a tick at `t` (axis units).
    pub fn label(&self, t: f64) -> String {
        if self.log {
            if (t - t.round()).abs() < 1e-6 {
                return power_of_ten(t.round() as i64);
            }
            return human(10f64.powf(t));
        }
        linear_label(t, self.step)
    }
}

/// A linear tick label: as many decimals as the spacing needs, never "-0", scientific for
/// large or tiny values.
pub fn linear_label(v: f64, step: f64) -> String {
    let v = if v.abs() < 1e-6 * step { 0.0 } else { v };
    if v == 0.0 {
        return "0".into();
    }
    let big = v.abs() >= 1e5 || step < 1e-4;
    if big {
        let digits = (v.abs().log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
        return format!("{v:.digits$e}");
    }
    let decimals = (-(step.log10() + 1e-9).floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .trim_matches(['0', '.'])
        .is_empty()
    {
        "0".into()
    } else {
        s
    }
}

type Area<DB> = DrawingArea<DB, Shift>;
type Coord = Cartesian2d<Ticked, Ticked>;

/// A linear coordinate (in axis units) whose grid and labels are the given ticks.
#[derive(Clone, Debug)]
pub struct Ticked {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let f = (v - self.lo) / (self.hi - self.lo);
        let len = (limit.1 - limit.0) as f64;
        let p = limit.0 as f64 + len * f;
        p.clamp(-1e9, 1e9).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// How a frame is laid out (nominal pixels).
pub struct FrameSpec<'s> {
    pub x: Axis,
    pub y: Axis,
    pub x_desc: &'s str,
    pub y_desc: &'s str,
    /// Grid lines (off for maps).
    pub grid: bool,
    /// Space around the frame: top, right, bottom, left.
    pub margin: [f64; 4],
    /// Font sizes of tick labels and of the axis descriptions.
    pub label_font: f64,
    pub desc_font: f64,
    /// Force the plot's width/height ratio (letterboxed in the area): equal scales.
    pub aspect: Option<f64>,
}

impl<'s> FrameSpec<'s> {
    pub fn new(x: Axis, y: Axis, x_desc: &'s str, y_desc: &'s str) -> Self {
        FrameSpec {
            x,
            y,
            x_desc,
            y_desc,
            grid: true,
            margin: [14.0, 20.0, 6.0, 6.0],
            label_font: 18.0,
            desc_font: 22.0,
            aspect: None,
        }
    }
}

/// A plot frame: the chart, its ticks, and the map from data to pixels.
pub struct Frame<'a, DB: DrawingBackend> {
    chart: ChartContext<'a, DB, Coord>,
    xt: Ticks,
    yt: Ticks,
    x_desc: String,
    y_desc: String,
    fonts: (f64, f64),
    grid: bool,
    pub x: Axis,
    pub y: Axis,
    /// The plot rectangle in drawing pixels: x0, y0, x1, y1.
    pub rect: (f64, f64, f64, f64),
    /// Where data are drawn (screen pixels).
    pub screen: Area<DB>,
}

/// Room for the tick labels and descriptions of a frame (nominal sizes), in drawing pixels:
/// (left, bottom).
pub fn label_room<DB: DrawingBackend>(area: &Area<DB>, ctx: &Ctx, spec: &FrameSpec) -> (f64, f64) {
    let label = ctx.font(spec.label_font);
    let desc_h = if spec.y_desc.is_empty() {
        0.0
    } else {
        ctx.font_px(spec.desc_font) * 1.4
    };
    let yt = spec.y.ticks(12);
    let widest = yt
        .bold
        .iter()
        .map(|t| text_width(area, &yt.label(*t), &label))
        .fold(0.0, f64::max);
    let left = widest + ctx.px(14.0) + desc_h;
    let bottom = ctx.font_px(spec.label_font) * 1.5
        + ctx.px(8.0)
        + if spec.x_desc.is_empty() {
            0.0
        } else {
            ctx.font_px(spec.desc_font) * 1.4
        };
    (left, bottom)
}

/// Lay out the frame of `spec` in `area` (the axes are drawn by [`Frame::draw_axes`]: before
/// the data for a grid under them, after a map so that it does not cover them).
pub fn frame<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    ctx: &Ctx,
    spec: &FrameSpec,
) -> anyhow::Result<Frame<'a, DB>> {
    let (left, bottom) = label_room(area, ctx, spec);
    let (w, h) = area.dim_in_pixel();
    let [mut mt, mut mr, mut mb, mut ml] = spec.margin.map(|m| ctx.px(m));
    let pw = (w as f64 - ml - mr - left).max(10.0);
    let ph = (h as f64 - mt - mb - bottom).max(10.0);
    if let Some(a) = spec.aspect {
        if pw / ph > a {
            let extra = pw - ph * a;
            ml += extra / 2.0;
            mr += extra / 2.0;
        } else {
            let extra = ph - pw / a;
            mt += extra / 2.0;
            mb += extra / 2.0;
        }
    }
    let pw = (w as f64 - ml - mr - left).max(10.0);
    let ph = (h as f64 - mt - mb - bottom).max(10.0);
    // As many x labels as fit with a gap of two thirds of the widest between them.
    let label = ctx.font(spec.label_font);
    let mut x_labels = ((pw / ctx.px(55.0)) as usize).max(2);
    let xt = loop {
        let t = spec.x.ticks(x_labels);
        let widest = t
            .bold
            .iter()
            .map(|v| text_width(area, &t.label(*v), &label))
            .fold(0.0, f64::max);
        if x_labels <= 2 || (widest * 1.67) * t.bold.len() as f64 <= pw {
            break t;
        }
        x_labels -= 1;
    };
    let y_labels = ((ph / ctx.px(45.0)) as usize).max(2);
    let yt = spec.y.ticks(y_labels);
    let (x0, x1) = spec.x.t_range();
    let (y0, y1) = spec.y.t_range();
    let chart = ChartBuilder::on(area)
        .margin_top(mt.round() as u32)
        .margin_right(mr.round() as u32)
        .margin_bottom(mb.round() as u32)
        .margin_left(ml.round() as u32)
        .x_label_area_size(bottom.round() as u32)
        .y_label_area_size(left.round() as u32)
        .build_cartesian_2d(
            Ticked {
                lo: x0,
                hi: x1,
                bold: xt.bold.clone(),
                light: xt.light.clone(),
            },
            Ticked {
                lo: y0,
                hi: y1,
                bold: yt.bold.clone(),
                light: yt.light.clone(),
            },
        )
        .map_err(err)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let rect = (
        xr.start as f64,
        yr.start as f64,
        (xr.end - 1) as f64,
        (yr.end - 1) as f64,
    );
    let screen = chart.plotting_area().strip_coord_spec().use_screen_coord();
    Ok(Frame {
        chart,
        xt,
        yt,
        x_desc: spec.x_desc.to_string(),
        y_desc: spec.y_desc.to_string(),
        fonts: (spec.label_font, spec.desc_font),
        grid: spec.grid,
        x: spec.x,
        y: spec.y,
        rect,
        screen,
    })
}

impl<DB: DrawingBackend> Frame<'_, DB> {
    /// Draw the axes, tick labels, descriptions and (unless turned off) the grid.
    pub fn draw_axes(&mut self, ctx: &Ctx) -> anyhow::Result<()> {
        let (xt, yt) = (self.xt.clone(), self.yt.clone());
        let xf = move |v: &f64| xt.label(*v);
        let yf = move |v: &f64| yt.label(*v);
        let mut mesh = self.chart.configure_mesh();
        mesh.x_desc(self.x_desc.as_str())
            .y_desc(self.y_desc.as_str())
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(ctx.font(self.fonts.0))
            .axis_desc_style(ctx.font(self.fonts.1))
            .axis_style(BLACK.stroke_width(ctx.ipx(1.2) as u32))
            .set_all_tick_mark_size(ctx.ipx(6.0))
            .bold_line_style(RGBColor(205, 205, 205).stroke_width(ctx.ipx(1.0) as u32))
            .light_line_style(RGBColor(238, 238, 238).stroke_width(ctx.ipx(1.0) as u32));
        if !self.grid {
            mesh.disable_mesh();
        }
        mesh.draw().map_err(err)
    }
}

/// Where a polyline left the plot: the border point (pixels), whether upwards, and its x in
/// data units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exit {
    pub at: (f64, f64),
    pub up: bool,
    pub x: f64,
}

/// A polyline clipped to the plot: runs inside (pixels) and every exit.
#[derive(Clone, Debug, Default)]
pub struct Clipped {
    pub runs: Vec<Vec<(f64, f64)>>,
    pub exits: Vec<Exit>,
}

impl<DB: DrawingBackend> Frame<'_, DB> {
    /// Axis units to pixels.
    pub fn px_t(&self, (tx, ty): (f64, f64)) -> (f64, f64) {
        let (x0, x1) = self.x.t_range();
        let (y0, y1) = self.y.t_range();
        let (a, b, c, d) = self.rect;
        (
            a + (tx - x0) / (x1 - x0) * (c - a),
            d - (ty - y0) / (y1 - y0) * (d - b),
        )
    }

    /// Data to pixels.
    pub fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        self.px_t((self.x.t(x), self.y.t(y)))
    }

    /// Whether a data point lies in the plot.
    pub fn inside(&self, (x, y): (f64, f64)) -> bool {
        let (tx, ty) = (self.x.t(x), self.y.t(y));
        let (x0, x1) = self.x.t_range();
        let (y0, y1) = self.y.t_range();
        tx >= x0 && tx <= x1 && ty >= y0 && ty <= y1
    }

    /// Clip a data polyline to the plot. A NaN value breaks the line and counts as leaving
    /// upwards (a run that blew up); infinite values lie beyond the border.
    pub fn clip(&self, points: &[(f64, f64)]) -> Clipped {
        let (x0, x1) = self.x.t_range();
        let (y0, y1) = self.y.t_range();
        let big = 1e3 * ((x1 - x0).abs() + (y1 - y0).abs());
        let tf = |(x, y): (f64, f64)| {
            let (tx, ty) = (self.x.t(x), self.y.t(y));
            let c = |v: f64, lo: f64, hi: f64| {
                if v.is_nan() {
                    v
                } else {
                    v.clamp(lo - big, hi + big)
                }
            };
            (c(tx, x0, x1), c(ty, y0, y1))
        };
        let inside = |(tx, ty): (f64, f64)| tx >= x0 && tx <= x1 && ty >= y0 && ty <= y1;
        let mut out = Clipped::default();
        let mut cur: Vec<(f64, f64)> = vec![];
        let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Clipped| {
            if !cur.is_empty() {
                out.runs.push(std::mem::take(cur));
            }
        };
        let mut prev: Option<(f64, f64)> = None;
        for &p in points {
            let t = tf(p);
            if t.0.is_nan() || t.1.is_nan() {
                if let Some(q) = prev.filter(|q| inside(*q)) {
                    out.exits.push(Exit {
                        at: self.px_t(q),
                        up: true,
                        x: self.x.data(q.0),
                    });
                }
                flush(&mut cur, &mut out);
                prev = None;
                continue;
            }
            match prev {
                None => {
                    if inside(t) {
                        cur.push(self.px_t(t));
                    }
                }
                Some(q) => {
                    if let Some((u0, u1)) = clip_segment(q, t, (x0, x1, y0, y1)) {
                        let at = |u: f64| (q.0 + u * (t.0 - q.0), q.1 + u * (t.1 - q.1));
                        if u0 > 0.0 || cur.is_empty() {
                            flush(&mut cur, &mut out);
                            cur.push(self.px_t(at(u0)));
                        }
                        cur.push(self.px_t(at(u1)));
                        if u1 < 1.0 {
                            let e = at(u1);
                            out.exits.push(Exit {
                                at: self.px_t(e),
                                up: t.1 > e.1,
                                x: self.x.data(e.0),
                            });
                            flush(&mut cur, &mut out);
                        }
                    } else if inside(q) {
                        // Numerically on the border: leaves here.
                        out.exits.push(Exit {
                            at: self.px_t(q),
                            up: t.1 > q.1,
                            x: self.x.data(q.0),
                        });
                        flush(&mut cur, &mut out);
                    }
                }
            }
            prev = Some(t);
        }
        flush(&mut cur, &mut out);
        out
    }
}

/// Liang-Barsky: the parameters `[u0, u1]` of the part of segment `a -> b` inside the box.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut u0, mut u1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                u0 = u0.max(r);
            } else {
                u1 = u1.min(r);
            }
        }
    }
    (u0 <= u1).then_some((u0, u1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_labels() {
        assert_eq!(linear_label(-1e-17, 0.5), "0");
        assert_eq!(linear_label(0.25, 0.05), "0.25");
        assert_eq!(linear_label(2.0, 1.0), "2");
        assert_eq!(linear_label(-0.5, 0.5), "-0.5");
        assert_eq!(linear_label(3e6, 1e6), "3e6");
    }

    #[test]
    fn decade_ticks() {
        let t = Axis::log(1e-3, 1.0).ticks(10);
        assert_eq!(t.bold, vec![-3.0, -2.0, -1.0, 0.0]);
        assert_eq!(t.label(-3.0), "10⁻³");
        assert_eq!(t.label(2.0), "10²");
        assert_eq!(t.light.len(), 8 * 3);
    }

    #[test]
    fn every_range_has_a_bounded_number_of_ticks() {
        for (lo, hi) in [
            (1e-300, 1e300),
            (1e-10, 1e300),
            (f64::MIN_POSITIVE, f64::MAX),
            (0.3, 0.9),
            (1.0, 1.0),
        ] {
            let a = Axis::log(lo, hi);
            assert!((a.hi / a.lo).log10() <= MAX_DECADES + 1e-9);
            let t = a.ticks(30);
            assert!(!t.bold.is_empty() && t.bold.len() <= 40, "{lo}:{hi}");
            assert!(t.light.len() <= 40 * 9, "{lo}:{hi}");
        }
        for (lo, hi) in [
            (-1e300, 1e300),
            (1e16, 1e16 + 2.0),
            (0.0, 0.0),
            (f64::NAN, 1.0),
            (-f64::INFINITY, 0.0),
        ] {
            let a = Axis::linear(lo, hi);
            assert!(a.hi > a.lo);
            let t = a.ticks(30);
            assert!(t.bold.len() <= 41 && t.light.len() <= 41 * 5, "{lo}:{hi}");
        }
    }

    #[test]
    fn segments_clip_to_the_box() {
        let b = (0.0, 1.0, 0.0, 1.0);
        assert_eq!(
            clip_segment((0.5, 0.5), (0.5, 2.0), b),
            Some((0.0, 1.0 / 3.0))
        );
        assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), b), None);
    }
}
