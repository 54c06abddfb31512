//! Data behind the figures of `teq plot`: trajectories, amplification curves and stability
//! regions. Like every analysis these return data; `report::plot` draws them.

use rayon::prelude::*;
use serde::Serialize;

use super::limits::{Analyzer, Boundary, PER_DECADE, Property, SPECTRAL_TOL, boundary, scan_range};
use super::run::{Recording, RunPlan, run};
use super::spectral::mode_map;
use super::sweep::{Status, status_of, steps_for};
use crate::equations::{AnyEquation, EquationSummary, ModeKind, Spectral};
use crate::error::{Error, Result};
use crate::methods::Method;

/// One method's trajectory at one step.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    pub method: String,
    pub recording: Recording,
    /// How the run came out (the sweep's status).
    pub status: Status,
}

#[derive(Clone, Debug, Serialize)]
pub struct TrajectoryFigure {
    pub equation: EquationSummary,
    pub dt: f64,
    pub t_end: f64,
    /// The analytic solution at 2000 intervals of the run (fewer, down to 100, when it is dear:
    /// a large system), its first component only.
    pub exact: Recording,
    pub runs: Vec<Run>,
}

/// Points of a trajectory kept for a figure (every step when there are fewer).
pub const TRAJECTORY_SAMPLES: u64 = 2000;

/// Trajectories of each method at step `dt` up to `t_end`, with the exact solution.
pub fn trajectories(
    methods: &[Method],
    eq: &AnyEquation,
    dt: f64,
    t_end: f64,
) -> Result<TrajectoryFigure> {
    eq.require_exact("a trajectory figure")?;
    let steps = steps_for(t_end, dt)
        .ok_or_else(|| Error::invalid("--t-end", t_end, "fewer than 1.8e19 steps of --dt"))?;
    let t_end = steps as f64 * dt;
    let runs = methods
        .iter()
        .map(|m| {
            let mut plan = RunPlan::new(dt, steps);
            plan.record = true;
            plan.samples = TRAJECTORY_SAMPLES;
            let out = run(m, eq, &plan)?;
            Ok(Run {
                method: m.name.clone(),
                status: status_of(m, eq, &out)?,
                recording: out.recording.unwrap_or_default(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut exact = Recording::default();
    // 2000 intervals, or as many fewer (down to 100) as keep the exact solution's work within
    // the share of the runs' that the samples of a run may take (super::budget::sample_stride).
    let own: f64 = methods
        .iter()
        .map(|m| super::budget::run_work(m, eq, steps))
        .sum();
    let allowance = (super::budget::EXACT_SHARE * own).max(super::budget::EXACT_FREE);
    let mut n = 2000u64;
    while n > 100 && n as f64 * eq.exact_work(t_end / n as f64) > allowance {
        n /= 2;
    }
    let times: Vec<f64> = (0..=n).map(|i| t_end * i as f64 / n as f64).collect();
    // The figure draws the first component: only it is kept (a large system's states would
    // fill the memory).
    let first = |c: &[f64]| c.first().map(|c| vec![*c]).unwrap_or_default();
    let first_order = eq.is_first_order();
    eq.exact_at(&times, |k, x, v| {
        exact.t.push(times[k]);
        if first_order {
            exact.x.push(first(v));
        } else {
            exact.x.push(first(x));
            exact.v.push(first(v));
        }
    });
    Ok(TrajectoryFigure {
        equation: eq.summary(),
        dt,
        t_end,
        exact,
        runs,
    })
}

/// Spectral radius, damping ratio and period error of one method against the scaled step.
#[derive(Clone, Debug, Serialize)]
pub struct AmplificationCurve {
    pub method: String,
    pub radius: Vec<f64>,
    pub damping_ratio: Vec<Option<f64>>,
    pub period_error: Vec<Option<f64>>,
}

#[derive(Clone, Debug, Serialize)]
pub struct AmplificationFigure {
    pub equation: EquationSummary,
    pub scaled: Vec<f64>,
    pub curves: Vec<AmplificationCurve>,
}

/// The standard picture of structural dynamics: for scaled steps from `lo` to `hi` (log
/// spaced), the spectral radius and the oscillating mode's damping ratio and period error.
pub fn amplification(
    methods: &[Method],
    eq: &AnyEquation,
    lo: f64,
    hi: f64,
    points: usize,
) -> Result<AmplificationFigure> {
    let scaled: Vec<f64> = (0..points)
        .map(|i| lo * (hi / lo).powf(i as f64 / (points.max(2) - 1) as f64))
        .collect();
    let curves = methods
        .par_iter()
        .map(|m| {
            let a = Analyzer::new(m, eq);
            let mut c = AmplificationCurve {
                method: m.name.clone(),
                radius: vec![],
                damping_ratio: vec![],
                period_error: vec![],
            };
            for &s in &scaled {
                crate::cancel::check()?;
                match a.oscillation_at(0, s)? {
                    Some(o) => {
                        c.radius.push(o.radius);
                        c.damping_ratio.push(o.mode.map(|m| m.damping_ratio));
                        c.period_error.push(o.mode.map(|m| m.period_error));
                    }
                    None => {
                        c.radius
                            .push(a.mode_map(0, s)?.map_or(f64::INFINITY, |map| map.radius));
                        c.damping_ratio.push(None);
                        c.period_error.push(None);
                    }
                }
            }
            Ok(c)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(AmplificationFigure {
        equation: eq.summary(),
        scaled,
        curves,
    })
}

/// How a cell of a region map behaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cell {
    Unstable,
    /// Stable, but some eigenvalue of the map is complex or negative.
    Oscillating,
    /// Every eigenvalue real in [0, 1].
    Monotone,
}

/// Which plane a region map covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Plane {
    /// `z = h lambda` for `x' = lambda x`: the region |R(z)| <= 1.
    Complex,
    /// `(dt sqrt(K), dt D)` for `a = -K x - D v`.
    SecondOrder,
}

#[derive(Clone, Debug, Serialize)]
pub struct Region {
    pub method: String,
    /// Cell centres along each axis.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Row-major, `y` outer.
    pub cells: Vec<Cell>,
    /// Measured limits on the axes: for the second-order plane the spring's stability limit
    /// (on the dt sqrt(K) axis) and damping's stability and monotonicity limits (on the dt D
    /// axis); for the complex plane the limits on the negative real and imaginary axes.
    pub marks: Vec<(String, f64)>,
    /// How the map behaves at each point of the figure's scene (empty without one).
    pub scene_cells: Vec<Cell>,
}

#[derive(Clone, Debug, Serialize)]
pub struct RegionFigure {
    pub plane: Plane,
    pub regions: Vec<Region>,
    /// A scene's modes at one step, drawn as points of the plane (`teq plot region -e system`).
    pub scene: Option<Scene>,
}

/// A system's modes at the step `dt`, as points of a region map's plane: `(dt sqrt(k), dt d)`
/// of each second-order mode, `dt lambda` of each eigenvalue of a first-order one.
#[derive(Clone, Debug, Serialize)]
pub struct Scene {
    pub dt: f64,
    /// The equation's one-line description.
    pub description: String,
    /// The points, distinct to 1e-12 of the largest, each with how many modes sit there.
    pub points: Vec<(f64, f64, usize)>,
    /// The modes are an estimate (damping that does not decouple the modes).
    pub estimate: bool,
}

impl Scene {
    /// The modes of `eq` at `dt` in `plane`.
    pub fn of(eq: &AnyEquation, plane: Plane, dt: f64) -> Result<Scene> {
        let (modes, estimate) = match eq.spectral() {
            Spectral::Modes(m) => (m, false),
            Spectral::Coupled {
                jacobian: Some(j), ..
            } if plane == Plane::Complex => (j, false),
            Spectral::Coupled { estimate, .. } => (estimate, true),
            _ => (Vec::new(), false),
        };
        let mut raw: Vec<(f64, f64)> = modes
            .iter()
            .filter_map(|m| match (plane, m.kind) {
                (Plane::SecondOrder, ModeKind::Second { k, d }) => {
                    Some((dt * k.max(0.0).sqrt(), dt * d))
                }
                (Plane::Complex, ModeKind::First { re, im }) => Some((dt * re, dt * im)),
                _ => None,
            })
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        raw.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let scale = raw
            .iter()
            .map(|p| p.0.abs().max(p.1.abs()))
            .fold(0.0, f64::max);
        let mut points: Vec<(f64, f64, usize)> = Vec::new();
        for (x, y) in raw {
            let near = |p: &(f64, f64, usize)| {
                (p.0 - x).abs() <= 1e-12 * scale && (p.1 - y).abs() <= 1e-12 * scale
            };
            match points.iter_mut().rev().take(8).find(|p| near(p)) {
                Some(p) => p.2 += 1,
                None => points.push((x, y, 1)),
            }
        }
        Ok(Scene {
            dt,
            description: eq.describe(),
            points,
            estimate,
        })
    }
}

/// How each method's map behaves at each point of a scene (probed as the region map's cells).
pub fn scene_cells(methods: &[Method], plane: Plane, scene: &Scene) -> Result<Vec<Vec<Cell>>> {
    methods
        .iter()
        .map(|m| {
            scene
                .points
                .par_iter()
                .map(|&(x, y, _)| classify(m, plane, x, y))
                .collect()
        })
        .collect()
}

/// Classify a grid of the plane for each method, from probing its one-step map.
pub fn regions(
    methods: &[Method],
    plane: Plane,
    x: (f64, f64),
    y: (f64, f64),
    n: usize,
) -> Result<RegionFigure> {
    let xs: Vec<f64> = (0..n)
        .map(|i| x.0 + (x.1 - x.0) * (i as f64 + 0.5) / n as f64)
        .collect();
    let ys: Vec<f64> = (0..n)
        .map(|j| y.0 + (y.1 - y.0) * (j as f64 + 0.5) / n as f64)
        .collect();
    let regions = methods
        .iter()
        .map(|m| {
            let cells = ys
                .par_iter()
                .map(|&b| {
                    crate::cancel::check()?;
                    xs.iter()
                        .map(|&a| classify(m, plane, a, b))
                        .collect::<Result<Vec<_>>>()
                })
                .collect::<Result<Vec<_>>>()?
                .concat();
            Ok(Region {
                method: m.name.clone(),
                x: xs.clone(),
                y: ys.clone(),
                cells,
                marks: marks(m, plane)?,
                scene_cells: Vec::new(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(RegionFigure {
        plane,
        regions,
        scene: None,
    })
}

/// The mode of a point of the plane, at step 1.
fn point_mode(plane: Plane, a: f64, b: f64) -> ModeKind {
    match plane {
        Plane::Complex => ModeKind::First { re: a, im: b },
        Plane::SecondOrder => ModeKind::Second {
            k: a * a,
            d: b.max(0.0),
        },
    }
}

fn classify(m: &Method, plane: Plane, a: f64, b: f64) -> Result<Cell> {
    let mode = point_mode(plane, a, b);
    // The map is probed at the mode's scaled step: s = rate at h = 1.
    let Some(s) = mode.rate() else {
        return Ok(Cell::Monotone);
    };
    Ok(match mode_map(m, &mode, s)? {
        Some(map) if map.is_monotone() => Cell::Monotone,
        Some(map) if map.is_stable() => Cell::Oscillating,
        _ => Cell::Unstable,
    })
}

fn axis_limit(m: &Method, mode: ModeKind, p: Property) -> Result<Option<f64>> {
    let b = boundary(
        |s| {
            Ok(mode_map(m, &mode, s)?.is_some_and(|map| match p {
                Property::Stability => map.is_stable(),
                Property::Monotonicity => map.is_monotone(),
            }))
        },
        scan_range(&mode),
        PER_DECADE,
        SPECTRAL_TOL,
    )?;
    Ok(match b {
        Boundary::At(s) => Some(s),
        _ => None,
    })
}

fn marks(m: &Method, plane: Plane) -> Result<Vec<(String, f64)>> {
    let (real_axis, oscillation) = match plane {
        Plane::Complex => (
            ModeKind::First { re: -1.0, im: 0.0 },
            ModeKind::First { re: 0.0, im: 1.0 },
        ),
        Plane::SecondOrder => (
            ModeKind::Second { k: 0.0, d: 1.0 },
            ModeKind::Second { k: 1.0, d: 0.0 },
        ),
    };
    let (stable, monotone) = (
        axis_limit(m, real_axis, Property::Stability)?,
        axis_limit(m, real_axis, Property::Monotonicity)?,
    );
    let mut out = Vec::new();
    match (stable, monotone) {
        (Some(s), Some(t)) if s == t => out.push(("stable, monotone".to_string(), s)),
        _ => {
            out.extend(stable.map(|s| ("stable".to_string(), s)));
            out.extend(monotone.map(|s| ("monotone".to_string(), s)));
        }
    }
    if let Some(s) = axis_limit(m, oscillation, Property::Stability)? {
        out.push(("oscillation".to_string(), s));
    }
    Ok(out)
}

/// Rays from the origin that [`region_extent`] follows: every 3 degrees.
const EXTENT_RAY_DEGREES: f64 = 3.0;
/// Radii probed along a ray per decade, from [`EXTENT_R0`], before bisecting a change.
const EXTENT_PER_DECADE: usize = 12;
const EXTENT_R0: f64 = 1e-2;

/// A place where a region map changes along a ray from the origin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Change {
    pub x: f64,
    pub y: f64,
    /// One side is unstable (else the change is between oscillating and monotone).
    pub stability: bool,
}

/// Where the region map of each method changes (between unstable, oscillating and monotone)
/// along rays from the origin out to `r_max`: one list of changes per method, empty for a
/// region without a scale (the trapezoidal rule's half-plane). The rays cover the whole complex
/// plane, or the quadrant `dt sqrt(K), dt D >= 0`, every 3 degrees (the axes among them); each
/// change is bisected to 0.1 %. A window holding the points shows every boundary the rays meet.
pub fn region_extent(methods: &[Method], plane: Plane, r_max: f64) -> Result<Vec<Vec<Change>>> {
    let sweep = match plane {
        Plane::Complex => 360.0,
        Plane::SecondOrder => 90.0,
    };
    let rays = (sweep / EXTENT_RAY_DEGREES).round() as usize;
    let dirs: Vec<(f64, f64)> = (0..rays + usize::from(plane == Plane::SecondOrder))
        .map(|k| {
            let a = (k as f64 * EXTENT_RAY_DEGREES).to_radians();
            // Exact zeros on the axes, where the limits are.
            let snap = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
            (snap(a.cos()), snap(a.sin()))
        })
        .collect();
    let ratio = 10f64.powf(1.0 / EXTENT_PER_DECADE as f64);
    let steps = ((r_max / EXTENT_R0).log10() * EXTENT_PER_DECADE as f64).ceil() as i32;
    methods
        .iter()
        .map(|m| {
            let found = dirs
                .par_iter()
                .map(|&(c, s)| {
                    crate::cancel::check()?;
                    let at = |r: f64| classify(m, plane, r * c, r * s);
                    let mut out = vec![];
                    let (mut r_prev, mut prev) = (EXTENT_R0, at(EXTENT_R0)?);
                    for k in 1..=steps {
                        let r = EXTENT_R0 * ratio.powi(k);
                        let cell = at(r)?;
                        if cell != prev {
                            let (mut lo, mut hi) = (r_prev, r);
                            while hi - lo > 1e-3 * lo {
                                let mid = 0.5 * (lo + hi);
                                if at(mid)? == prev { lo = mid } else { hi = mid }
                            }
                            out.push(Change {
                                x: hi * c,
                                y: hi * s,
                                stability: (prev == Cell::Unstable) != (cell == Cell::Unstable),
                            });
                        }
                        (r_prev, prev) = (r, cell);
                    }
                    Ok(out)
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(found.into_iter().flatten().collect())
        })
        .collect()
}
