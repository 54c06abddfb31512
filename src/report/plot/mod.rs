//! PNG and SVG figures of every analysis, drawn with plotters; one file per figure kind.
//!
//! What every figure shares ([`style`]): each method keeps its colour in every figure (a
//! colour-blind-safe palette; a user's tableau never takes a built-in method's colour), and each
//! series of a figure has its own dash and marker too. Curves that coincide on the figure are
//! drawn once and named together in the legend, `trapezoidal (= newmark)`. Sizes scale with the
//! figure; the legend has its own column and wraps to it; no label is drawn over data.
//!
//! Text is rendered with DejaVu Sans embedded in the binary (assets/fonts, its licence beside
//! it), so a PNG renders the same on a machine without fonts; an SVG names that font first.
//! A PNG is drawn at two or three times its size and averaged down: plotters' bitmap backend
//! draws lines without anti-aliasing, and this gives smooth edges (figures above 6.5
//! megapixels are drawn at their size, without it). Files are written whole or not at all: the
//! figure is drawn in memory (PNG encoded with the png crate, SVG into a string), then written
//! through [`Sink`], which renames its temporary file over the target only once everything
//! succeeded, and removes it on an error or a signal. Values outside an axis range are never clamped onto the border: lines
//! stop at the border and a triangle marks where a curve left the figure. Ticks are computed
//! here for any range ([`axis`]), so no axis range makes drawing hang.

mod amplification;
mod axis;
mod convergence;
mod order_reduction;
mod region;
pub mod style;
mod trajectory;
mod work;

use std::path::Path;
use std::sync::Once;

use std::io::Write;

use anyhow::{Context, anyhow, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

pub use axis::MAX_DECADES;
pub use region::{Window, fit_window, panel_aspect};

use crate::analysis::figures::{AmplificationFigure, Plane, RegionFigure, TrajectoryFigure};
use crate::analysis::order::OrderReport;
use crate::analysis::work::{CostMeasure, WorkResult};
use crate::report::output::Sink;
use style::{Ctx, FAMILY, clean};

/// The embedded font.
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Smallest and largest width or height of a figure, in pixels.
pub const MIN_SIDE: u32 = 100;
pub const MAX_SIDE: u32 = 10_000;

/// Size and title of a figure.
#[derive(Clone, Debug)]
pub struct PlotOptions {
    pub width: u32,
    pub height: u32,
    pub title: Option<String>,
    /// For each method of the figure, in order: whether it is the user's (a tableau file)
    /// rather than built in. Empty: decided by name.
    pub custom: Vec<bool>,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            width: 1600,
            height: 1000,
            title: None,
            custom: vec![],
        }
    }
}

/// A figure to draw.
pub enum Figure<'a> {
    Trajectory {
        data: &'a TrajectoryFigure,
        velocity: bool,
    },
    Convergence(&'a OrderReport),
    /// Measured order against a varied equation parameter (`teq order --vary`).
    OrderReduction(&'a OrderReport),
    Amplification(&'a AmplificationFigure),
    Region(&'a RegionFigure),
    /// A work-precision diagram with one panel per cost.
    Work {
        data: &'a WorkResult,
        panels: &'a [CostMeasure],
    },
}

fn register_font() -> anyhow::Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            if plotters::style::register_font(FAMILY, style, FONT).is_err() {
                result = Err(anyhow!("the embedded font could not be loaded"));
            }
        }
    });
    result
}

/// How many times larger a PNG of this size is drawn before it is averaged down.
pub fn supersampling(width: u32, height: u32) -> u32 {
    let pixels = width as u64 * height as u64;
    if pixels <= 2_500_000 {
        3
    } else if pixels <= 6_500_000 {
        2
    } else {
        1
    }
}

/// Check a figure's size: each side from [`MIN_SIDE`] to [`MAX_SIDE`] pixels.
pub fn check_size(width: u32, height: u32) -> crate::Result<()> {
    for (flag, v) in [("--width", width), ("--height", height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(crate::Error::invalid(
                flag,
                v,
                format!("from {MIN_SIDE} to {MAX_SIDE} pixels"),
            ));
        }
    }
    Ok(())
}

/// The file format of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    Png,
    Svg,
}

impl ImageFormat {
    /// The format a file name asks for: `.png` or `.svg` (any case); anything else is refused.
    pub fn of(path: &Path) -> anyhow::Result<ImageFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("svg") => Ok(ImageFormat::Svg),
            _ => bail!(
                "invalid value '{}' for --output: a plot is written as FILE.png or FILE.svg",
                crate::text::shown_path(path)
            ),
        }
    }
}

/// Open the file a figure goes to, before anything is computed: the format from its name,
/// the size checked, and a [`Sink`] that writes nothing until [`write_figure`] finishes it (so
/// that a plot that fails, or is interrupted, leaves no file and no temporary file).
pub fn open(path: &Path, opts: &PlotOptions) -> anyhow::Result<(ImageFormat, Sink)> {
    let format = ImageFormat::of(path)?;
    check_size(opts.width, opts.height)?;
    Ok((format, Sink::create(Some(path))?))
}

/// Draw a figure to `path` (`.png` or `.svg`, by extension), whole or not at all.
pub fn plot(figure: &Figure, path: &Path, opts: &PlotOptions) -> anyhow::Result<()> {
    let (format, sink) = open(path, opts)?;
    write_figure(figure, format, opts, sink)
}

/// Render a figure and write it to a sink opened by [`open`], making it final.
pub fn write_figure(
    figure: &Figure,
    format: ImageFormat,
    opts: &PlotOptions,
    mut sink: Sink,
) -> anyhow::Result<()> {
    let bytes = render(figure, format, opts)?;
    sink.write_all(&bytes).with_context(|| sink.describe())?;
    sink.finish()
}

/// A figure as the bytes of a PNG or SVG file, drawn in memory.
pub fn render(figure: &Figure, format: ImageFormat, opts: &PlotOptions) -> anyhow::Result<Vec<u8>> {
    check_size(opts.width, opts.height)?;
    register_font()?;
    let (w, h) = (opts.width, opts.height);
    let title = clean(&opts.title.clone().unwrap_or_else(|| default_title(figure)));
    let failed = |e: &dyn std::fmt::Display| anyhow!("could not draw the figure: {e}");
    match format {
        ImageFormat::Png => {
            let ss = supersampling(w, h);
            let (bw, bh) = (w * ss, h * ss);
            let mut buf = vec![0u8; bw as usize * bh as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (bw, bh)).into_drawing_area();
                draw(figure, &root, &title, &Ctx::new(w, h, ss), &opts.custom)?;
                root.present().map_err(|e| failed(&e))?;
            }
            let small = downsample(&buf, bw as usize, bh as usize, ss as usize);
            encode_png(&small, w, h)
        }
        ImageFormat::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
                draw(figure, &root, &title, &Ctx::new(w, h, 1), &opts.custom)?;
                root.present().map_err(|e| failed(&e))?;
            }
            Ok(name_font(&text).into_bytes())
        }
    }
}

/// An RGB image as a PNG file.
fn encode_png(rgb: &[u8], w: u32, h: u32) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::with_capacity(rgb.len() / 4);
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().context("could not encode the PNG")?;
        writer
            .write_image_data(rgb)
            .context("could not encode the PNG")?;
        writer.finish().context("could not encode the PNG")?;
    }
    Ok(out)
}

/// Name the shipped font in an SVG: every text already asks for [`style::FAMILY`] (DejaVu
/// Sans first); a style sheet declares the face as the locally installed DejaVu Sans, and a
/// description says which font the figure was drawn with and where it ships. Embedding the
/// font (760 kB) in every figure would make each SVG a megabyte.
fn name_font(svg: &str) -> String {
    let Some(open) = svg.find("<svg") else {
        return svg.to_string();
    };
    let Some(close) = svg[open..].find('>') else {
        return svg.to_string();
    };
    let at = open + close + 1;
    let head = "\n<desc>Text set in DejaVu Sans (assets/fonts/DejaVuSans.ttf in teq, Bitstream Vera \
                licence).</desc>\n<style>@font-face { font-family: \"DejaVu Sans\"; src: \
                local(\"DejaVu Sans\"), local(\"DejaVuSans\"); }</style>";
    format!("{}{head}{}", &svg[..at], &svg[at..])
}

/// Average `f x f` blocks of an RGB image `w x h`.
fn downsample(buf: &[u8], w: usize, h: usize, f: usize) -> Vec<u8> {
    if f == 1 {
        return buf.to_vec();
    }
    let (ow, oh) = (w / f, h / f);
    let mut out = vec![0u8; ow * oh * 3];
    let n = (f * f) as u32;
    for y in 0..oh {
        for x in 0..ow {
            let mut acc = [0u32; 3];
            for dy in 0..f {
                let row = ((y * f + dy) * w + x * f) * 3;
                for px in buf[row..row + 3 * f].chunks_exact(3) {
                    acc[0] += px[0] as u32;
                    acc[1] += px[1] as u32;
                    acc[2] += px[2] as u32;
                }
            }
            let o = (y * ow + x) * 3;
            for c in 0..3 {
                out[o + c] = ((acc[c] + n / 2) / n) as u8;
            }
        }
    }
    out
}

fn default_title(figure: &Figure) -> String {
    match figure {
        Figure::Trajectory { data, .. } => {
            format!("{}; dt = {}", data.equation.description, data.dt)
        }
        Figure::Convergence(r) => format!(
            "error against dt: {}; T = {}",
            r.equation.description,
            crate::report::num::human(r.t_end)
        ),
        Figure::OrderReduction(r) => {
            let h = crate::report::num::human;
            match &r.vary {
                Some(v) => format!(
                    "order reduction on {}: {} from {} to {}; T = {}",
                    r.equation.name,
                    v.name,
                    h(v.values.first().map_or(f64::NAN, |n| n.0)),
                    h(v.values.last().map_or(f64::NAN, |n| n.0)),
                    h(r.t_end)
                ),
                None => format!("order reduction on {}", r.equation.name),
            }
        }
        Figure::Amplification(a) => format!("amplification: {}", a.equation.description),
        Figure::Work { data, .. } => format!(
            "work-precision: {}; T = {}",
            data.equation.description,
            crate::report::num::human(data.t_end)
        ),
        Figure::Region(r) => match r.plane {
            Plane::Complex => "stability regions |R(h λ)| ≤ 1 of x' = λ x".to_string(),
            Plane::SecondOrder => {
                "behaviour on a = -K x - D v in the (dt √K, dt D) plane".to_string()
            }
        },
    }
}

fn draw<DB: DrawingBackend>(
    figure: &Figure,
    root: &DrawingArea<DB, Shift>,
    title: &str,
    ctx: &Ctx,
    custom: &[bool],
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(style::err)?;
    let body = style::title(root, ctx, title)?;
    match figure {
        Figure::Trajectory { data, velocity } => {
            trajectory::draw(&body, ctx, data, *velocity, custom)
        }
        Figure::Convergence(r) => convergence::draw(&body, ctx, r, custom),
        Figure::OrderReduction(r) => order_reduction::draw(&body, ctx, r, custom),
        Figure::Amplification(a) => amplification::draw(&body, ctx, a, custom),
        Figure::Region(r) => region::draw(&body, ctx, r),
        Figure::Work { data, panels } => work::draw(&body, ctx, data, panels, custom),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn supersampling_keeps_the_buffer_bounded() {
        for (w, h) in [
            (100, 100),
            (1600, 1000),
            (2500, 1000),
            (4000, 2500),
            (10_000, 10_000),
        ] {
            let f = supersampling(w, h) as u64;
            assert!(f >= 1);
            assert!(w as u64 * h as u64 * f * f <= 100_000_000, "{w}x{h}");
        }
        assert_eq!(supersampling(1600, 1000), 3);
    }

    #[test]
    fn downsampling_averages_blocks() {
        let buf = [0, 0, 0, 255, 255, 255, 255, 255, 255, 0, 0, 0];
        assert_eq!(downsample(&buf, 2, 2, 2), vec![128, 128, 128]);
    }

    #[test]
    fn sizes_are_bounded() {
        assert!(check_size(1600, 1000).is_ok());
        let e = check_size(20_000, 1000).unwrap_err().to_string();
        assert!(e.contains("--width") && e.contains("20000"), "{e}");
        assert!(
            check_size(800, 50)
                .unwrap_err()
                .to_string()
                .contains("--height")
        );
    }
}
