//! What every figure shares: the palette, the style of each series (colour, dash, marker),
//! curves that coincide, and text that fits where it is drawn.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::methods::{all_names, figure_colour, is_catalogue_name};

/// The font family. PNG text is drawn with DejaVu Sans embedded in the binary, registered under
/// this name; an SVG names the same font first, then fonts with its metrics, then the generic
/// family, so that it renders alike wherever DejaVu Sans is installed.
pub const FAMILY: &str = "DejaVu Sans, Bitstream Vera Sans, Verdana, sans-serif";

/// Sizes in a figure: nominal sizes are pixels of a 1600 x 1000 figure, scaled with the figure
/// (the smaller of the two ratios) and with the supersampling of a PNG. Text never gets smaller
/// than [`MIN_FONT`] pixels of the written image.
#[derive(Clone, Copy, Debug)]
pub struct Ctx {
    /// Drawing pixels per nominal pixel.
    pub s: f64,
    /// Drawing pixels per pixel of the written image (the PNG supersampling factor).
    pub ss: f64,
}

/// The smallest text in a written image, in pixels.
pub const MIN_FONT: f64 = 10.0;
/// The size of a figure whose nominal sizes are pixels.
pub const NOMINAL: (f64, f64) = (1600.0, 1000.0);

impl Ctx {
    /// The sizes of a `width x height` image drawn `ss` times larger.
    pub fn new(width: u32, height: u32, ss: u32) -> Ctx {
        let s = (width as f64 / NOMINAL.0).min(height as f64 / NOMINAL.1);
        Ctx {
            s: s * ss as f64,
            ss: ss as f64,
        }
    }
    /// A nominal length in drawing pixels.
    pub fn px(&self, nominal: f64) -> f64 {
        nominal * self.s
    }
    /// A nominal length in whole drawing pixels, at least one.
    pub fn ipx(&self, nominal: f64) -> i32 {
        (nominal * self.s).round().max(1.0) as i32
    }
    /// A nominal font size in drawing pixels.
    pub fn font_px(&self, nominal: f64) -> f64 {
        (nominal * self.s).max(MIN_FONT * self.ss)
    }
    /// The text style of a nominal size, black, anchored at its top left.
    pub fn font(&self, nominal: f64) -> TextStyle<'static> {
        self.font_sized(self.font_px(nominal))
    }
    /// The text style of a size in drawing pixels.
    pub fn font_sized(&self, px: f64) -> TextStyle<'static> {
        TextStyle {
            font: (FAMILY, px).into_font(),
            color: BLACK.to_backend_color(),
            pos: Pos::new(HPos::Left, VPos::Top),
        }
    }
}

/// A text style in another colour.
pub fn colored(style: &TextStyle<'static>, color: RGBColor) -> TextStyle<'static> {
    TextStyle {
        font: style.font.clone(),
        color: color.to_backend_color(),
        pos: style.pos,
    }
}

/// A text style with another anchor.
pub fn anchored(style: &TextStyle<'static>, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle {
        font: style.font.clone(),
        color: style.color,
        pos: Pos::new(h, v),
    }
}

/// Text as it may be drawn: control characters (which XML 1.0 forbids, and fonts do not draw)
/// become a space (tab, line breaks) or U+FFFD, as do the non-characters U+FFFE and U+FFFF.
/// The SVG writer escapes `<`, `>`, `&` and quotes itself.
pub fn clean(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\t' | '\n' | '\r' => ' ',
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => '\u{FFFD}',
            c => c,
        })
        .collect()
}

// The colour of each built-in method is part of its description (`methods::figure_colour`),
// the same in every figure; each series also has its own dash and marker by its position
// (see [`series_styles`]).

/// Colours of methods that are not built in (tableau files), in the order they appear in a
/// figure: Tol's medium-contrast dark yellow, dark red and light blue, a dark grey and Tol's
/// dark blue. No built-in method has any of them.
pub const USER_COLORS: [RGBColor; 5] = [
    RGBColor(0x99, 0x77, 0x00),
    RGBColor(0x99, 0x44, 0x55),
    RGBColor(0x66, 0x99, 0xCC),
    RGBColor(0x55, 0x55, 0x55),
    RGBColor(0x00, 0x44, 0x88),
];

/// Grey of reference marks (slope triangles, ρ = 1).
pub const REFERENCE: RGBColor = RGBColor(0x77, 0x77, 0x77);

/// The colour of a built-in method by name (Newmark with any parameters is Newmark).
pub fn builtin_color(name: &str) -> Option<RGBColor> {
    figure_colour(name).map(|[r, g, b]| RGBColor(r, g, b))
}

/// The colours of the built-in methods, in catalogue order.
pub fn builtin_colors() -> Vec<RGBColor> {
    all_names().into_iter().filter_map(builtin_color).collect()
}

/// Whether a name is a built-in method's (the catalogue's names).
pub fn is_builtin(name: &str) -> bool {
    is_catalogue_name(name)
}

/// The colour of each series: a built-in method's own colour; a user's method (`custom`, or
/// a name the catalogue does not know when `custom` is empty) the next of [`USER_COLORS`]
/// (two series of the same user method share it).
pub fn series_colors(names: &[&str], custom: &[bool]) -> Vec<RGBColor> {
    let mut users: Vec<&str> = vec![];
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let user = custom.get(i).copied().unwrap_or_else(|| !is_builtin(name));
            match builtin_color(name) {
                Some(c) if !user => c,
                _ => {
                    let k = users.iter().position(|u| u == name).unwrap_or_else(|| {
                        users.push(name);
                        users.len() - 1
                    });
                    USER_COLORS[k % USER_COLORS.len()]
                }
            }
        })
        .collect()
}

/// Dash patterns, on and off lengths in nominal pixels (empty: solid).
pub const DASHES: [&[f64]; 6] = [
    &[],
    &[14.0, 6.0],
    &[3.0, 5.0],
    &[14.0, 5.0, 3.0, 5.0],
    &[24.0, 7.0],
    &[14.0, 4.0, 3.0, 4.0, 3.0, 4.0],
];

/// Marker shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Cross,
    Plus,
    Star,
}

pub const MARKERS: [Marker; 8] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Cross,
    Marker::Plus,
    Marker::Star,
];

/// How one series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeriesStyle {
    pub color: RGBColor,
    pub dash: &'static [f64],
    pub marker: Marker,
}

/// The style of each series of a figure: its method's colour, and the dash pattern and marker
/// of its position, so that series of one figure differ in all three (for the first 24 series
/// the pair of dash and marker is unique).
pub fn series_styles(names: &[&str], custom: &[bool]) -> Vec<SeriesStyle> {
    series_colors(names, custom)
        .into_iter()
        .enumerate()
        .map(|(i, color)| SeriesStyle {
            color,
            dash: DASHES[i % DASHES.len()],
            marker: MARKERS[i % MARKERS.len()],
        })
        .collect()
}

/// Two plotted values closer than this fraction of their axis cannot be told apart.
pub const COINCIDENCE_TOL: f64 = 1e-3;

/// Series that coincide in a figure, as groups of indices (each group's first member is the
/// one drawn). Each series is given as its plotted values, each already expressed as a fraction
/// of its axis (`(value - low) / (high - low)`, in log units on a log axis), NaN where there is
/// no point; values beyond the axis are clamped just outside it, since the figure shows them all
/// at its border. Two series coincide when they have the same length, NaN at the same places,
/// and every other pair of values differs by at most `tol`. Coincidence is judged against the
/// group's first member.
pub fn coincident_groups(series: &[Vec<f64>], tol: f64) -> Vec<Vec<usize>> {
    let clamp = |v: f64| v.clamp(-0.01, 1.01);
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(&p, &q)| match (p.is_nan(), q.is_nan()) {
                    (true, true) => true,
                    (false, false) => (clamp(p) - clamp(q)).abs() <= tol,
                    _ => false,
                })
    };
    let mut groups: Vec<Vec<usize>> = vec![];
    for (i, s) in series.iter().enumerate() {
        match groups.iter_mut().find(|g| same(&series[g[0]], s)) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// A group's legend label: `first (= second, third)`.
pub fn group_label(names: &[&str], group: &[usize]) -> String {
    let first = names[group[0]].to_string();
    if group.len() == 1 {
        return first;
    }
    let rest: Vec<&str> = group[1..].iter().map(|&i| names[i]).collect();
    format!("{first} (= {})", rest.join(", "))
}

/// Where markers go on a curve of `n` points drawn as series `k` of `count`: every point of a
/// short curve, else about `per_curve` evenly spaced points, shifted by series so that
/// coinciding stretches of two curves show both markers.
pub fn marker_indices(n: usize, k: usize, count: usize, per_curve: usize) -> Vec<usize> {
    if n <= per_curve * 2 {
        return (0..n).collect();
    }
    let step = n as f64 / per_curve as f64;
    let shift = step * (k as f64 + 0.5) / count.max(1) as f64;
    (0..per_curve)
        .map(|j| (j as f64 * step + shift) as usize)
        .filter(|&i| i < n)
        .collect()
}

type Area<DB> = DrawingArea<DB, Shift>;

pub fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

/// Cut a pixel polyline into the dashes of `pattern` (on, off, on, ... lengths in drawing
/// pixels, an even count; empty: one solid run).
pub fn dash_runs(points: &[(f64, f64)], pattern: &[f64]) -> Vec<Vec<(f64, f64)>> {
    if pattern.is_empty() || pattern.iter().sum::<f64>() <= 0.0 || points.len() < 2 {
        return vec![points.to_vec()];
    }
    let mut out = vec![];
    let (mut k, mut left) = (0usize, pattern[0]);
    let mut cur = vec![points[0]];
    for w in points.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while len > left {
            let f = left / len;
            let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if k % 2 == 0 {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![p];
            }
            len -= left;
            a = p;
            k = (k + 1) % pattern.len();
            left = pattern[k].max(1e-9);
        }
        left -= len;
        if k % 2 == 0 {
            cur.push(b);
        }
    }
    if k % 2 == 0 && cur.len() > 1 {
        out.push(cur);
    }
    out
}

fn ipt(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// Draw a polyline in drawing pixels with a dash pattern in nominal pixels.
pub fn polyline<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    points: &[(f64, f64)],
    color: RGBColor,
    width: f64,
    dash: &[f64],
) -> anyhow::Result<()> {
    let pattern: Vec<f64> = dash.iter().map(|d| ctx.px(*d)).collect();
    let style = color.stroke_width(ctx.ipx(width) as u32);
    for run in dash_runs(points, &pattern) {
        if run.len() > 1 {
            area.draw(&PathElement::new(
                run.into_iter().map(ipt).collect::<Vec<_>>(),
                style,
            ))
            .map_err(err)?;
        }
    }
    Ok(())
}

/// Draw a marker centred at `p` (drawing pixels), `r` nominal pixels from centre to edge.
pub fn marker<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    m: Marker,
    p: (f64, f64),
    r: f64,
    color: RGBColor,
) -> anyhow::Result<()> {
    let r = ctx.px(r);
    let (x, y) = p;
    let fill = color.filled();
    let poly = |pts: &[(f64, f64)]| {
        Polygon::new(
            pts.iter()
                .map(|&(dx, dy)| ipt((x + dx * r, y + dy * r)))
                .collect::<Vec<_>>(),
            fill,
        )
    };
    let stroke = color.stroke_width(ctx.ipx(2.5) as u32);
    let line = |a: (f64, f64), b: (f64, f64)| {
        PathElement::new(
            vec![
                ipt((x + a.0 * r, y + a.1 * r)),
                ipt((x + b.0 * r, y + b.1 * r)),
            ],
            stroke,
        )
    };
    match m {
        Marker::Circle => area
            .draw(&Circle::new(ipt(p), r.round().max(1.0) as i32, fill))
            .map_err(err),
        Marker::Square => {
            let q = 0.85;
            area.draw(&poly(&[(-q, -q), (q, -q), (q, q), (-q, q)]))
                .map_err(err)
        }
        Marker::TriangleUp => area
            .draw(&poly(&[(0.0, -1.2), (1.1, 0.75), (-1.1, 0.75)]))
            .map_err(err),
        Marker::TriangleDown => area
            .draw(&poly(&[(0.0, 1.2), (1.1, -0.75), (-1.1, -0.75)]))
            .map_err(err),
        Marker::Diamond => area
            .draw(&poly(&[(0.0, -1.25), (1.0, 0.0), (0.0, 1.25), (-1.0, 0.0)]))
            .map_err(err),
        Marker::Cross => {
            area.draw(&line((-1.0, -1.0), (1.0, 1.0))).map_err(err)?;
            area.draw(&line((-1.0, 1.0), (1.0, -1.0))).map_err(err)
        }
        Marker::Plus => {
            area.draw(&line((-1.2, 0.0), (1.2, 0.0))).map_err(err)?;
            area.draw(&line((0.0, -1.2), (0.0, 1.2))).map_err(err)
        }
        Marker::Star => {
            let pts: Vec<(f64, f64)> = (0..10)
                .map(|i| {
                    let a = std::f64::consts::PI * (i as f64 / 5.0 - 0.5);
                    let k = if i % 2 == 0 { 1.3 } else { 0.55 };
                    (k * a.cos(), k * a.sin())
                })
                .collect();
            area.draw(&poly(&pts)).map_err(err)
        }
    }
}

/// A triangle that marks where a curve leaves the plot: apex at `p` (on the border), pointing
/// up or down, its body inside the plot.
pub fn exit_marker<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    p: (f64, f64),
    up: bool,
    color: RGBColor,
) -> anyhow::Result<()> {
    let (h, w) = (ctx.px(14.0), ctx.px(8.0));
    let d = if up { h } else { -h };
    area.draw(&Polygon::new(
        vec![ipt(p), ipt((p.0 - w, p.1 + d)), ipt((p.0 + w, p.1 + d))],
        color.filled(),
    ))
    .map_err(err)
}

/// A black ring of radius `r` nominal pixels around `p` (drawing pixels), drawn under a
/// marker to single its point out.
pub fn ring<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    p: (f64, f64),
    r: f64,
) -> anyhow::Result<()> {
    area.draw(&Circle::new(
        ipt(p),
        ctx.ipx(r),
        BLACK.stroke_width(ctx.ipx(2.5) as u32),
    ))
    .map_err(err)
}

/// Width of a text in drawing pixels.
pub fn text_width<DB: DrawingBackend>(area: &Area<DB>, text: &str, style: &TextStyle) -> f64 {
    area.estimate_text_size(text, style)
        .map(|(w, _)| w as f64)
        .unwrap_or(text.chars().count() as f64 * style.font.get_size() * 0.6)
}

/// Break a text at spaces into lines no wider than `max` (a word wider than `max` stands on its
/// own line).
pub fn wrap<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    style: &TextStyle,
    max: f64,
) -> Vec<String> {
    let mut lines: Vec<String> = vec![];
    let mut cur = String::new();
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let cand = if cur.is_empty() {
            word.to_string()
        } else {
            format!("{cur} {word}")
        };
        if cur.is_empty() || text_width(area, &cand, style) <= max {
            cur = cand;
        } else {
            lines.push(std::mem::replace(&mut cur, word.to_string()));
        }
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Cut a single line to `max` pixels, ending it with an ellipsis when it was cut.
pub fn truncate<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    style: &TextStyle,
    max: f64,
) -> String {
    if text_width(area, text, style) <= max {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let cand: String = chars[..mid].iter().collect::<String>() + "…";
        if text_width(area, &cand, style) <= max {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    chars[..lo].iter().collect::<String>() + "…"
}

/// Lines of `text` that fit `max_w` x `max_lines`: the largest font from `nominal` down to the
/// smallest allowed at which the wrapped text fits, the last line cut if even that does not.
pub fn fit_lines<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    text: &str,
    nominal: f64,
    max_w: f64,
    max_lines: usize,
) -> (TextStyle<'static>, Vec<String>) {
    let top = ctx.font_px(nominal);
    let bottom = (MIN_FONT * ctx.ss).min(top);
    let mut px = top;
    loop {
        let style = ctx.font_sized(px);
        let mut lines = wrap(area, text, &style, max_w);
        let widest = lines
            .iter()
            .map(|l| text_width(area, l, &style))
            .fold(0.0, f64::max);
        if (lines.len() <= max_lines && widest <= max_w) || px <= bottom {
            if lines.len() > max_lines {
                let rest = lines[max_lines - 1..].join(" ");
                lines.truncate(max_lines - 1);
                lines.push(rest);
            }
            let lines = lines
                .iter()
                .map(|l| truncate(area, l, &style, max_w))
                .collect();
            return (style, lines);
        }
        px = (px * 0.92).max(bottom);
    }
}

/// The title, centred in a band at the top of `area`; returns the rest of the area.
pub fn title<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    text: &str,
) -> anyhow::Result<Area<DB>> {
    let (w, _) = area.dim_in_pixel();
    let (style, lines) = fit_lines(area, ctx, text, 30.0, w as f64 - ctx.px(40.0), 2);
    let lh = style.font.get_size() * 1.25;
    let style = anchored(&style, HPos::Center, VPos::Top);
    let mut y = ctx.px(8.0);
    for line in &lines {
        area.draw(&Text::new(
            line.clone(),
            ((w / 2) as i32, y.round() as i32),
            style.clone(),
        ))
        .map_err(err)?;
        y += lh;
    }
    let band = (y + ctx.px(10.0)).round() as u32;
    Ok(area.split_vertically(band).1)
}

/// What a legend entry shows beside its label.
#[derive(Clone, Debug)]
pub enum Swatch {
    /// A series: a line in its dash, and its marker.
    Series(SeriesStyle),
    /// A plain line.
    Line {
        color: RGBColor,
        dash: &'static [f64],
        width: f64,
    },
    /// A filled box (an area colour).
    Fill(RGBColor),
    /// A triangle outline (slope triangles).
    Triangle(RGBColor),
    /// A filled triangle pointing up (a curve that left the plot).
    Exit(RGBColor),
    /// A black ring (a point on the Pareto front).
    Ring,
    /// A marker alone (a point of the data, such as a scene's mode).
    Marker(Marker, RGBColor),
}

#[derive(Clone, Debug)]
pub struct Entry {
    pub swatch: Swatch,
    pub label: String,
    /// Further lines, smaller and grey.
    pub details: Vec<String>,
}

impl Entry {
    pub fn new(swatch: Swatch, label: impl Into<String>) -> Entry {
        Entry {
            swatch,
            label: label.into(),
            details: vec![],
        }
    }
}

/// Split off the legend column: the right quarter.
pub fn split_legend<DB: DrawingBackend>(area: &Area<DB>) -> (Area<DB>, Area<DB>) {
    let (w, _) = area.dim_in_pixel();
    area.split_horizontally(w * 3 / 4)
}

fn draw_swatch<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    swatch: &Swatch,
    (x0, x1, y): (f64, f64, f64),
) -> anyhow::Result<()> {
    let mid = (0.5 * (x0 + x1), y);
    match swatch {
        Swatch::Series(st) => {
            polyline(area, ctx, &[(x0, y), (x1, y)], st.color, 3.0, st.dash)?;
            marker(area, ctx, st.marker, mid, 6.0, st.color)
        }
        Swatch::Line { color, dash, width } => {
            polyline(area, ctx, &[(x0, y), (x1, y)], *color, *width, dash)
        }
        Swatch::Fill(c) => {
            let h = ctx.px(9.0);
            area.draw(&Rectangle::new(
                [ipt((x0, y - h)), ipt((x1, y + h))],
                c.filled(),
            ))
            .map_err(err)?;
            area.draw(&Rectangle::new(
                [ipt((x0, y - h)), ipt((x1, y + h))],
                RGBColor(150, 150, 150).stroke_width(1),
            ))
            .map_err(err)
        }
        Swatch::Triangle(c) => {
            let h = ctx.px(10.0);
            let pts = vec![
                ipt((x0 + ctx.px(6.0), y + h)),
                ipt((x1 - ctx.px(6.0), y + h)),
                ipt((x1 - ctx.px(6.0), y - h)),
                ipt((x0 + ctx.px(6.0), y + h)),
            ];
            area.draw(&PathElement::new(pts, c.stroke_width(ctx.ipx(2.0) as u32)))
                .map_err(err)
        }
        Swatch::Exit(c) => exit_marker(area, ctx, (mid.0, y - ctx.px(7.0)), true, *c),
        Swatch::Ring => ring(area, ctx, mid, 11.0),
        Swatch::Marker(m, c) => marker(area, ctx, *m, mid, 6.0, *c),
    }
}

/// The legend, in its own column so that it never hides data. Labels wrap to the column; when
/// the entries do not fit its height the text gets smaller, down to the smallest size.
pub fn legend<DB: DrawingBackend>(
    area: &Area<DB>,
    ctx: &Ctx,
    entries: &[Entry],
) -> anyhow::Result<()> {
    let (w, h) = area.dim_in_pixel();
    let (sw0, sw1, gap) = (ctx.px(10.0), ctx.px(56.0), ctx.px(10.0));
    let text_w = (w as f64 - sw1 - gap - ctx.px(24.0)).max(ctx.px(40.0));
    let layout = |k: f64| {
        let main = ctx.font_sized(ctx.font_px(20.0 * k));
        let detail = colored(&ctx.font_sized(ctx.font_px(16.0 * k)), RGBColor(60, 60, 60));
        let mut rows = vec![];
        let mut y = ctx.px(20.0);
        for e in entries {
            let lines = wrap(area, &e.label, &main, text_w);
            let details: Vec<String> = e
                .details
                .iter()
                .flat_map(|d| wrap(area, d, &detail, text_w))
                .collect();
            let first_h = main.font.get_size() * 1.2;
            rows.push((y, lines.clone(), details.clone()));
            y += first_h * lines.len() as f64
                + detail.font.get_size() * 1.2 * details.len() as f64
                + ctx.px(14.0) * k.max(0.5);
        }
        (main, detail, rows, y)
    };
    let mut k = 1.0;
    let (main, detail, rows) = loop {
        let (main, detail, rows, bottom) = layout(k);
        if bottom <= h as f64 || ctx.font_px(16.0 * k) <= MIN_FONT * ctx.ss {
            break (main, detail, rows);
        }
        k *= 0.9;
    };
    let x_text = sw1 + gap;
    for (e, (y, lines, details)) in entries.iter().zip(rows) {
        let lh = main.font.get_size() * 1.2;
        draw_swatch(area, ctx, &e.swatch, (sw0, sw1, y + 0.55 * lh))?;
        let mut yy = y;
        for l in &lines {
            area.draw(&Text::new(
                l.clone(),
                (x_text.round() as i32, yy.round() as i32),
                main.clone(),
            ))
            .map_err(err)?;
            yy += lh;
        }
        for d in &details {
            area.draw(&Text::new(
                d.clone(),
                (x_text.round() as i32, yy.round() as i32),
                detail.clone(),
            ))
            .map_err(err)?;
            yy += detail.font.get_size() * 1.2;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_method_has_its_own_colour_and_users_never_take_one() {
        let builtin = builtin_colors();
        for (i, c) in builtin.iter().enumerate() {
            assert!(!builtin[..i].contains(c), "{:?} twice", c);
        }
        for c in USER_COLORS {
            assert!(!builtin.contains(&c), "user colour {c:?} is a built-in's");
        }
        // Every catalogue name has a colour.
        for n in all_names() {
            assert!(builtin_color(n).is_some(), "{n}");
        }
    }

    #[test]
    fn a_user_tableau_never_takes_a_built_in_colour() {
        let c = series_colors(&["forward-euler", "ssprk54", "rk4", "dopri5"], &[]);
        assert_eq!(c[0], RGBColor(0x00, 0x72, 0xB2));
        assert_eq!(c[2], RGBColor(0xCC, 0x79, 0xA7));
        assert_eq!(c[1], USER_COLORS[0]);
        assert_eq!(c[3], USER_COLORS[1]);
        // A tableau file that calls itself rk4 is still a user's method.
        let c = series_colors(&["rk4", "rk4"], &[false, true]);
        assert_eq!(c[0], RGBColor(0xCC, 0x79, 0xA7));
        assert_eq!(c[1], USER_COLORS[0]);
        // Newmark with parameters is Newmark.
        assert_eq!(
            series_colors(&["newmark(beta=0.3,gamma=0.6)"], &[]),
            vec![RGBColor(0xCC, 0x66, 0x77)]
        );
    }

    #[test]
    fn series_of_a_figure_differ_in_dash_and_marker() {
        let names: Vec<String> = (0..24).map(|i| format!("m{i}")).collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let st = series_styles(&refs, &[]);
        for i in 0..st.len() {
            for j in 0..i {
                assert!(
                    st[i].dash != st[j].dash || st[i].marker != st[j].marker,
                    "{i} and {j}"
                );
            }
        }
    }

    #[test]
    fn coincident_series_are_grouped_and_named_together() {
        let a = vec![0.1, 0.5, f64::NAN, 0.9];
        let b = vec![0.1 + 1e-5, 0.5, f64::NAN, 0.9];
        let c = vec![0.1, 0.52, f64::NAN, 0.9];
        let d = vec![0.1, 0.5, 0.7, 0.9];
        // Beyond the border on the same side: drawn alike.
        let e = vec![0.1, 0.5, f64::NAN, 3.0];
        let f = vec![0.1, 0.5, f64::NAN, 7.0];
        let groups = coincident_groups(&[a, b, c, d, e, f], COINCIDENCE_TOL);
        assert_eq!(groups, vec![vec![0, 1], vec![2], vec![3], vec![4, 5]]);
        let names = ["trapezoidal", "newmark", "rk4", "rk3", "x", "y"];
        assert_eq!(group_label(&names, &groups[0]), "trapezoidal (= newmark)");
        assert_eq!(
            group_label(&names, &[0, 1, 2]),
            "trapezoidal (= newmark, rk4)"
        );
        assert_eq!(group_label(&names, &groups[1]), "rk4");
    }

    #[test]
    fn text_is_cleaned_of_what_xml_forbids() {
        assert_eq!(clean("a\u{1}b\tc\n"), "a\u{FFFD}b c ");
        assert_eq!(clean("<&>"), "<&>");
        assert_eq!(clean("x\u{FFFF}\u{7f}"), "x\u{FFFD}\u{FFFD}");
    }

    #[test]
    fn dashes_cut_a_line_into_runs() {
        let runs = dash_runs(&[(0.0, 0.0), (30.0, 0.0)], &[10.0, 5.0]);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(0.0, 0.0), (10.0, 0.0)]);
        assert_eq!(runs[1], vec![(15.0, 0.0), (25.0, 0.0)]);
        assert_eq!(dash_runs(&[(0.0, 0.0), (3.0, 4.0)], &[]).len(), 1);
    }

    #[test]
    fn markers_are_staggered_by_series() {
        assert_eq!(marker_indices(5, 0, 2, 10), vec![0, 1, 2, 3, 4]);
        let a = marker_indices(300, 0, 3, 10);
        let b = marker_indices(300, 1, 3, 10);
        assert_eq!(a.len(), 10);
        assert!(a.iter().all(|i| !b.contains(i)));
    }
}
