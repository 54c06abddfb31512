//! Data behind the figures of `teq plot`: trajectories, amplification curves and stability
//! regions. Like every analysis these return data; `report::plot` draws them.

use rayon::prelude::*;
use serde::Serialize;

use super::limits::{Analyzer, monotone_spectrum};
use super::run::{Recording, integrate};
use super::sweep::{Status, steps_for};
use crate::equations::{
    AnyEquation, Complex, Equation, EquationSummary, Oscillator, OscillatorKind, Scalar,
};

use crate::error::Result;
use crate::methods::Method;
use crate::{with_equation, with_stepper};

/// One method's trajectory at one step.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    pub method: String,
    pub recording: Recording,
    /// `ok`, or how the run ended (`overflow at step N`, ...).
    pub status: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct TrajectoryFigure {
    pub equation: EquationSummary,
    pub dt: f64,
    pub t_end: f64,
    /// The analytic solution, densely sampled.
    pub exact: Recording,
    pub runs: Vec<Run>,
}

/// Trajectories of each method at step `dt` up to `t_end`, with the exact solution.
pub fn trajectories(
    methods: &[Method],
    eq: &AnyEquation,
    dt: f64,
    t_end: f64,
) -> Result<TrajectoryFigure> {
    let steps = steps_for(t_end, dt);
    let t_end = steps as f64 * dt;
    let runs = methods
        .iter()
        .map(|m| {
            with_equation!(eq, e => {
                let s = m.stepper(eq.name(), e.dim_x(), e.dim_v())?;
                let mut rec = Recording::default();
                let out = with_stepper!(s, s => integrate(e, &mut s, dt, steps, Some(&mut rec)));
                let status = match out.failure {
                    Some(f) => Status::Failed(f).to_string(),
                    None => "ok".to_string(),
                };
                Ok(Run { method: m.name.clone(), recording: rec, status })
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut exact = Recording::default();
    with_equation!(eq, e => {
        let (mut x, mut v) = (vec![0.0; e.dim_x()], vec![0.0; e.dim_v()]);
        let n = 2000;
        for i in 0..=n {
            let t = t_end * i as f64 / n as f64;
            e.exact(t, &mut x, &mut v);
            exact.t.push(t);
            if e.dim_x() == 0 {
                exact.x.push(v.clone());
            } else {
                exact.x.push(x.clone());
                exact.v.push(v.clone());
            }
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
        .map(|i| lo * (hi / lo).powf(i as f64 / (points - 1) as f64))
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
                match a.oscillation_at(s)? {
                    Some(o) => {
                        c.radius.push(o.radius);
                        c.damping_ratio.push(o.mode.map(|m| m.damping_ratio));
                        c.period_error.push(o.mode.map(|m| m.period_error));
                    }
                    None => {
                        c.radius
                            .push(a.spectrum(s)?.map_or(f64::INFINITY, |sp| sp.radius));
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
}

#[derive(Clone, Debug, Serialize)]
pub struct RegionFigure {
    pub plane: Plane,
    pub regions: Vec<Region>,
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
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(RegionFigure { plane, regions })
}

/// The equation of a point of the plane, at step 1.
fn point_equation(plane: Plane, a: f64, b: f64) -> AnyEquation {
    match plane {
        Plane::Complex => AnyEquation::Scalar(Scalar::new(Complex::new(a, b), 1.0)),
        Plane::SecondOrder => AnyEquation::Oscillator(Oscillator::new(
            OscillatorKind::Oscillator,
            a * a,
            b.max(0.0),
            1.0,
            0.0,
        )),
    }
}

fn classify(m: &Method, plane: Plane, a: f64, b: f64) -> Result<Cell> {
    let eq = point_equation(plane, a, b);
    let an = Analyzer::new(m, &eq);
    // The analyzer scales by the equation's rate: ask for s = rate so that h = 1.
    let s = eq.rate().unwrap_or(1.0);
    Ok(match an.spectrum(s)? {
        Some(sp) if sp.is_stable() && monotone_spectrum(&sp) => Cell::Monotone,
        Some(sp) if sp.is_stable() => Cell::Oscillating,
        _ => Cell::Unstable,
    })
}

fn marks(m: &Method, plane: Plane) -> Result<Vec<(String, f64)>> {
    let (real_axis, oscillation) = match plane {
        Plane::Complex => (
            AnyEquation::Scalar(Scalar::new(Complex::new(-1.0, 0.0), 1.0)),
            AnyEquation::Scalar(Scalar::new(Complex::new(0.0, 1.0), 1.0)),
        ),
        Plane::SecondOrder => (
            AnyEquation::Oscillator(Oscillator::new(OscillatorKind::Damping, 0.0, 1.0, 1.0, 1.0)),
            AnyEquation::Oscillator(Oscillator::new(OscillatorKind::Spring, 1.0, 0.0, 1.0, 0.0)),
        ),
    };
    let a = Analyzer::new(m, &real_axis);
    let (stable, monotone) = (
        a.spectral_stability()?.value(),
        a.spectral_monotonicity()?.value(),
    );
    let mut out = Vec::new();
    match (stable, monotone) {
        (Some(s), Some(t)) if s == t => out.push(("stable, monotone".to_string(), s)),
        _ => {
            out.extend(stable.map(|s| ("stable".to_string(), s)));
            out.extend(monotone.map(|s| ("monotone".to_string(), s)));
        }
    }
    if let Some(s) = Analyzer::new(m, &oscillation).spectral_stability()?.value() {
        out.push(("oscillation".to_string(), s));
    }
    Ok(out)
}
