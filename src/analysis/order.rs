//! `teq order`: the observed convergence order of x and v against the analytic solution.
//!
//! The method runs at steps `h = T / N` for a log-spaced set of whole numbers N, so every run
//! lands exactly on T. From the errors `e(h)`:
//! - a point is *usable* when the run finished, its error is finite and below 10% of the
//!   solution's size (not yet in the asymptotic range above that; this also drops runs past a
//!   stability limit), and above the round-off floor `10 N eps |solution|`;
//! - the *local order* between neighbouring usable points is `ln(e1/e2) / ln(h1/h2)`;
//! - the *window* is the longest run of neighbouring usable points whose local orders agree to
//!   within 0.5 (ties go to the smaller steps), and the order is the least-squares slope of
//!   `ln e` against `ln h` over it;
//! - when every error is at the round-off floor the component is reported `exact`, with no
//!   order: there is no slope to fit in noise.

use rayon::prelude::*;
use serde::Serialize;

use super::run::{RunOutcome, integrate};
use crate::equations::{AnyEquation, Equation, EquationSummary};
use crate::error::{Error, Result};
use crate::methods::Method;
use crate::report::num;
use crate::{with_equation, with_stepper};

/// Local orders within a window may differ by this much.
pub const AGREEMENT: f64 = 0.5;
/// An error above this fraction of the solution's size is outside the asymptotic range.
pub const MAX_RELATIVE_ERROR: f64 = 0.1;
/// The round-off floor is `ROUNDOFF * N * eps * |solution|`.
pub const ROUNDOFF: f64 = 10.0;

/// The fit for one component.
#[derive(Clone, Debug, Serialize)]
pub struct OrderFit {
    /// Least-squares slope over the window; null when exact or when too few points are usable.
    #[serde(serialize_with = "num::opt")]
    pub order: Option<f64>,
    /// Every error is at round-off: the method is exact on this equation.
    pub exact: bool,
    /// `[dt_min, dt_max]` of the fitted window.
    #[serde(serialize_with = "num::pair")]
    pub window: Option<[f64; 2]>,
    /// Local orders between neighbouring steps (largest dt first); null where a point of the
    /// pair is not usable.
    pub local: Vec<Option<num::Num>>,
}

/// One run of the order study.
#[derive(Clone, Debug, Serialize)]
pub struct OrderPoint {
    #[serde(serialize_with = "num::f64")]
    pub dt: f64,
    pub steps: u64,
    #[serde(serialize_with = "num::f64")]
    pub error_x: f64,
    #[serde(serialize_with = "num::opt")]
    pub error_v: Option<f64>,
    pub failed: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct OrderResult {
    pub method: String,
    /// The catalogue's claimed order (for this kind of force), for comparison.
    pub claimed: Option<u32>,
    pub x: OrderFit,
    /// Null for a first-order equation, whose state is reported as x.
    pub v: Option<OrderFit>,
    pub points: Vec<OrderPoint>,
}

#[derive(Clone, Debug, Serialize)]
pub struct OrderReport {
    pub teq: &'static str,
    pub equation: EquationSummary,
    #[serde(serialize_with = "num::f64")]
    pub t_end: f64,
    pub results: Vec<OrderResult>,
}

/// Step counts N (descending dt) for steps between `dt_min` and `dt_max` landing on T.
pub fn step_counts(t_end: f64, dt_min: f64, dt_max: f64, points: usize) -> Result<Vec<u64>> {
    super::check_range(dt_min, dt_max)?;
    let n_lo = (t_end / dt_max).ceil().max(1.0);
    let n_hi = (t_end / dt_min).floor().max(n_lo);
    let mut ns: Vec<u64> = (0..points.max(2))
        .map(|i| {
            let f = i as f64 / (points.max(2) - 1) as f64;
            (n_lo.ln() + f * (n_hi / n_lo).ln()).exp().round() as u64
        })
        .collect();
    ns.dedup();
    Ok(ns)
}

/// Whether a force of this equation depends on velocity (then the damped order is claimed).
fn damped(eq: &AnyEquation) -> bool {
    match eq {
        AnyEquation::Oscillator(o) => o.d > 0.0,
        AnyEquation::Drag(_) => true,
        _ => false,
    }
}

/// Run each method at each step count and fit the orders.
pub fn order(
    methods: &[Method],
    eq: &AnyEquation,
    t_end: f64,
    counts: &[u64],
) -> Result<OrderReport> {
    for m in methods {
        with_equation!(eq, e => m.stepper(eq.name(), e.dim_x(), e.dim_v()).map(|_| ()))?;
    }
    let results = methods
        .par_iter()
        .map(|m| order_one(m, eq, t_end, counts))
        .collect::<Result<Vec<_>>>()?;
    Ok(OrderReport {
        teq: crate::VERSION,
        equation: eq.summary(),
        t_end,
        results,
    })
}

pub fn order_one(m: &Method, eq: &AnyEquation, t_end: f64, counts: &[u64]) -> Result<OrderResult> {
    let runs: Vec<(f64, u64, RunOutcome)> = counts
        .iter()
        .map(|&n| {
            let h = t_end / n as f64;
            with_equation!(eq, e => {
                let s = m.stepper(eq.name(), e.dim_x(), e.dim_v())?;
                Ok::<_, Error>((h, n, with_stepper!(s, s => integrate(e, &mut s, h, n, None))))
            })
        })
        .collect::<Result<_>>()?;
    let fit_of = |err: &dyn Fn(&RunOutcome) -> f64| {
        let pts: Vec<(f64, f64, bool, f64)> = runs
            .iter()
            .map(|(h, n, o)| {
                let floor = ROUNDOFF * *n as f64 * f64::EPSILON * o.scale;
                (
                    *h,
                    err(o),
                    o.failure.is_none(),
                    floor.max(f64::MIN_POSITIVE),
                )
            })
            .collect();
        let scale = runs.iter().map(|r| r.2.scale).fold(0.0, f64::max);
        fit(&pts, scale)
    };
    let x = fit_of(&|o| o.error_x);
    let v = (!eq.is_first_order()).then(|| fit_of(&|o| o.error_v.unwrap_or(f64::NAN)));
    Ok(OrderResult {
        method: m.name.clone(),
        claimed: if damped(eq) { m.order_damped } else { m.order },
        x,
        v,
        points: runs
            .iter()
            .map(|(h, n, o)| OrderPoint {
                dt: *h,
                steps: *n,
                error_x: o.error_x,
                error_v: o.error_v,
                failed: o.failure.is_some(),
            })
            .collect(),
    })
}

/// Fit points `(h, error, finished, floor)` given in descending h.
pub fn fit(pts: &[(f64, f64, bool, f64)], scale: f64) -> OrderFit {
    let exact = !pts.is_empty()
        && pts
            .iter()
            .all(|&(_, e, ok, floor)| ok && e.is_finite() && e <= floor);
    if exact {
        return OrderFit {
            order: None,
            exact: true,
            window: None,
            local: vec![None; pts.len().saturating_sub(1)],
        };
    }
    let usable: Vec<bool> = pts
        .iter()
        .map(|&(_, e, ok, floor)| {
            ok && e.is_finite()
                && e > floor
                && e <= MAX_RELATIVE_ERROR * scale.max(f64::MIN_POSITIVE)
        })
        .collect();
    let local: Vec<Option<f64>> = (0..pts.len().saturating_sub(1))
        .map(|i| {
            (usable[i] && usable[i + 1])
                .then(|| (pts[i].1 / pts[i + 1].1).ln() / (pts[i].0 / pts[i + 1].0).ln())
        })
        .collect();
    // Longest run of consecutive local orders that agree; later (smaller h) wins ties.
    let mut best: Option<(usize, usize)> = None;
    for i in 0..local.len() {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (j, p) in local.iter().enumerate().skip(i) {
            let Some(p) = *p else { break };
            lo = lo.min(p);
            hi = hi.max(p);
            if hi - lo > AGREEMENT {
                break;
            }
            if best.is_none_or(|(a, b)| j - i >= b - a) {
                best = Some((i, j));
            }
        }
    }
    let (order, window) = match best {
        Some((i, j)) => {
            let w = &pts[i..=j + 1];
            let (xs, ys): (Vec<f64>, Vec<f64>) = w.iter().map(|p| (p.0.ln(), p.1.ln())).unzip();
            (Some(slope(&xs, &ys)), Some([w[w.len() - 1].0, w[0].0]))
        }
        None => (None, None),
    };
    OrderFit {
        order,
        exact: false,
        window,
        local: local.into_iter().map(|p| p.map(num::Num)).collect(),
    }
}

fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_skips_floor_and_large_errors() {
        // e = h^2 above a floor of 1e-12, with a pre-asymptotic point and a floor point.
        let hs = [0.9, 0.3, 0.1, 0.03, 0.01, 0.003, 1e-7];
        let pts: Vec<_> = hs
            .iter()
            .map(|&h: &f64| {
                (
                    h,
                    if h > 0.5 { 5.0 } else { (h * h).max(1e-14) },
                    true,
                    1e-12,
                )
            })
            .collect();
        let f = fit(&pts, 1.0);
        assert!(!f.exact);
        assert!((f.order.unwrap() - 2.0).abs() < 1e-12, "{f:?}");
        assert_eq!(f.window, Some([0.003, 0.3]));
    }

    #[test]
    fn all_at_floor_is_exact() {
        let pts: Vec<_> = [0.1, 0.01]
            .iter()
            .map(|&h| (h, 1e-16, true, 1e-13))
            .collect();
        let f = fit(&pts, 1.0);
        assert!(f.exact && f.order.is_none());
    }

    #[test]
    fn step_counts_land_on_t() {
        let ns = step_counts(10.0, 1e-3, 0.3, 8).unwrap();
        assert_eq!(ns[0], 34);
        assert_eq!(*ns.last().unwrap(), 10_000);
    }
}
