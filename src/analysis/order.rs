//! `teq order`: the observed convergence order of x and v against the analytic solution.
//!
//! The method runs at steps `h = T / N` for a log-spaced set of whole numbers N, so every run
//! lands exactly on T. From the errors `e(h)`:
//! - the *round-off floor* of a run is `ROUNDOFF * N * eps * S`, with `S` the size of the exact
//!   solution at T in the component's units (`max(|x(T)|, A(T)/rate)` for positions,
//!   `max(|v(T)|, A(T))` for velocities, A the equation's amplitude norm): relative to the
//!   solution, so a decaying solution keeps its valid small errors;
//! - a point is *usable* when the run finished, its error is finite and below 10% of the
//!   solution's size (not yet in the asymptotic range above that; this also drops runs past a
//!   stability limit), and above its floor;
//! - the *local order* between neighbouring usable points is `ln(e1/e2) / ln(h1/h2)`;
//! - a *window* is a run of neighbouring local orders that agree to within 0.5. The order is
//!   the least-squares slope of `ln e` against `ln h` over the longest window that converges
//!   (mean local order >= 0.5; ties go to the smaller steps), trimmed at its large-step end
//!   while its first local order differs from the median of the others by more than 0.1 (the
//!   pre-asymptotic points of a high-order method);
//! - `exact`: every error is at its floor; `floor`: the errors do not fall with h (a flat
//!   window and no converging one): the method is exact up to a constant error, such as the
//!   inconsistency of a tableau's rounded coefficients, reported with its value; neither is a
//!   slope fitted in noise.

use rayon::prelude::*;
use serde::Serialize;

use super::run::{RunPlan, RunRecord, run};
use crate::equations::{AnyEquation, EquationSummary};
use crate::error::Result;
use crate::methods::Method;
use crate::num::field as num;

/// Local orders within a window may differ by this much.
pub const AGREEMENT: f64 = 0.5;
/// A window's first (largest-step) local order is pre-asymptotic, and dropped, while it differs
/// from the median of the rest by more than this.
pub const TRIM: f64 = 0.1;
/// A window converges when its mean local order is at least this.
pub const CONVERGING: f64 = 0.5;
/// An error above this fraction of the solution's size is outside the asymptotic range.
pub const MAX_RELATIVE_ERROR: f64 = 0.1;
/// The round-off floor is `ROUNDOFF * N * eps * S`.
pub const ROUNDOFF: f64 = 2.0;

/// What a fit found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitKind {
    /// A converging window with a fitted order.
    Order,
    /// Every error at round-off.
    Exact,
    /// Errors that do not fall with h, above round-off.
    Floor,
    /// No asymptotic window.
    None,
}

/// The fit for one component.
#[derive(Clone, Debug, Serialize)]
pub struct OrderFit {
    pub kind: FitKind,
    /// Least-squares slope over the window; null unless `kind` is `order`.
    #[serde(serialize_with = "num::opt")]
    pub order: Option<f64>,
    /// Every error is at round-off (`kind` is `exact`).
    pub exact: bool,
    /// The level of a flat error (`kind` is `floor`, or a flat tail below the window).
    #[serde(serialize_with = "num::opt")]
    pub floor: Option<f64>,
    /// `[dt_min, dt_max]` of the fitted (or flat) window.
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
    pub force_evals: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct OrderResult {
    pub method: String,
    /// The catalogue's claimed order (for this kind of force), for comparison.
    pub claimed: Option<u32>,
    /// The varied parameter's value on this row (`teq order --vary`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parameter: Option<Varied>,
    /// The method's stage order, where it has one (Runge-Kutta methods): under stiffness the
    /// order can fall to it (order reduction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stage_order: Option<u32>,
    pub x: OrderFit,
    /// Null for a first-order equation, whose state is reported as x.
    pub v: Option<OrderFit>,
    pub points: Vec<OrderPoint>,
}

#[derive(Clone, Debug, Serialize)]
pub struct OrderReport {
    pub teq: &'static str,
    /// The command line that made the report (after `teq`), so that `teq check --baseline`
    /// can measure it again.
    pub command: Vec<String>,
    pub equation: EquationSummary,
    #[serde(serialize_with = "num::f64")]
    pub t_end: f64,
    /// The parameter varied over the rows (`teq order --vary`), with its values; absent
    /// otherwise. `equation` is then the equation at the first value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vary: Option<VaryInfo>,
    pub results: Vec<OrderResult>,
}

/// A row's value of the varied parameter.
#[derive(Clone, Debug, Serialize)]
pub struct Varied {
    pub name: String,
    #[serde(serialize_with = "num::f64")]
    pub value: f64,
}

/// The parameter an order study varies, and its values.
#[derive(Clone, Debug, Serialize)]
pub struct VaryInfo {
    pub name: String,
    pub values: Vec<num::Num>,
}

/// `count` values from `a` to `b` spaced evenly in `ln |v|` (both ends exact), for a range that
/// does not cross or touch zero: order reduction is a function of the stiffness `|lambda| h`,
/// which such a grid steps by equal factors.
pub fn log_values(a: f64, b: f64, count: usize) -> Vec<f64> {
    // In decades, so that a range of whole decades gives exact powers of ten.
    let (la, lb) = (a.abs().log10(), b.abs().log10());
    let sign = a.signum();
    (0..count)
        .map(|i| match i {
            0 => a,
            i if i + 1 == count => b,
            i => sign * 10f64.powf(la + (lb - la) * i as f64 / (count - 1) as f64),
        })
        .collect()
}

/// Step counts N (descending dt) with `T / N` in `[dt_min, dt_max]`, log spaced; `Err` when no
/// whole N puts a step in the range (the range is narrower than one step count apart).
pub fn step_counts(t_end: f64, dt_min: f64, dt_max: f64, points: usize) -> Result<Vec<u64>> {
    super::check_range(dt_min, dt_max)?;
    let n_lo = (t_end / dt_max).ceil().max(1.0);
    let n_hi = (t_end / dt_min).floor();
    if n_hi.partial_cmp(&n_lo).is_none_or(|o| o.is_lt()) || !n_hi.is_finite() || n_hi > 1.8e19 {
        return Err(crate::Error::invalid(
            "--dt",
            format!("{}:{}", crate::num::Num(dt_min), crate::num::Num(dt_max)),
            format!(
                "steps T/N for whole N within the range; with T = {} there is none (widen the range or change --t-end)",
                crate::num::Num(t_end)
            ),
        ));
    }
    // Rounding in T / dt can put the end counts one off: step them inward until T / N is in
    // the range as computed.
    let (mut n_lo, mut n_hi) = (n_lo, n_hi);
    while t_end / n_lo > dt_max && n_lo < n_hi {
        n_lo += 1.0;
    }
    while t_end / n_hi < dt_min && n_hi > n_lo {
        n_hi -= 1.0;
    }
    if points > crate::analysis::POINTS_MAX {
        return Err(crate::Error::invalid(
            "--points",
            points,
            format!("from 2 to {} step sizes", crate::analysis::POINTS_MAX),
        ));
    }
    let pts = points.max(2);
    let mut ns: Vec<u64> = (0..pts)
        .map(|i| {
            let f = i as f64 / (pts - 1) as f64;
            (n_lo.ln() + f * (n_hi / n_lo).ln())
                .exp()
                .round()
                .clamp(n_lo, n_hi) as u64
        })
        .collect();
    ns.dedup();
    if ns.len() < 2 {
        return Err(crate::Error::invalid(
            "--dt",
            format!("{}:{}", crate::num::Num(dt_min), crate::num::Num(dt_max)),
            format!(
                "a range holding at least two steps T/N for whole N (T = {}); it holds only \
                 dt = {}: widen the range",
                crate::num::Num(t_end),
                crate::num::Num(t_end / ns[0] as f64)
            ),
        ));
    }
    Ok(ns)
}

/// Run each method at each step count and fit the orders.
pub fn order(
    methods: &[Method],
    eq: &AnyEquation,
    t_end: f64,
    counts: &[u64],
) -> Result<OrderReport> {
    eq.require_exact("an order study")?;
    let results = methods
        .par_iter()
        .map(|m| order_one(m, eq, t_end, counts))
        .collect::<Result<Vec<_>>>()?;
    Ok(OrderReport {
        teq: crate::VERSION,
        command: Vec::new(), // cli records the command line that asked for the report
        equation: eq.summary(),
        t_end,
        vary: None,
        results,
    })
}

/// The order study repeated over the values of one equation parameter (`name`, the equations
/// `eqs` built at `values`), with the same end time and step counts for every value, so that
/// the stiffness grows along the rows. One row per method and value, the methods in order and
/// each method's values in order; in parallel across all rows.
pub fn order_varied(
    methods: &[Method],
    name: &str,
    values: &[f64],
    eqs: &[AnyEquation],
    t_end: f64,
    counts: &[u64],
) -> Result<OrderReport> {
    let first = eqs.first().ok_or_else(|| {
        crate::Error::invalid("--vary", name, "at least one value of the parameter")
    })?;
    for eq in eqs {
        eq.require_exact("an order study")?;
    }
    let rows: Vec<(usize, usize)> = (0..methods.len())
        .flat_map(|i| (0..eqs.len()).map(move |k| (i, k)))
        .collect();
    // Under stiffness a Runge-Kutta method's order can fall to its stage order: shown beside.
    let stage: Vec<Option<u32>> = methods
        .iter()
        .map(|m| {
            m.tableau()
                .map(|t| crate::methods::algebra::orders(t).stage_order)
        })
        .collect();
    let results = rows
        .par_iter()
        .map(|&(i, k)| {
            let mut r = order_one(&methods[i], &eqs[k], t_end, counts)?;
            r.stage_order = stage[i];
            r.parameter = Some(Varied {
                name: name.to_string(),
                value: values[k],
            });
            Ok(r)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(OrderReport {
        teq: crate::VERSION,
        command: Vec::new(),
        equation: first.summary(),
        t_end,
        vary: Some(VaryInfo {
            name: name.to_string(),
            values: values.iter().map(|&v| num::Num(v)).collect(),
        }),
        results,
    })
}

/// A point of a fit: `(h, error, finished, floor)`.
pub type FitPoint = (f64, f64, bool, f64);

pub fn order_one(m: &Method, eq: &AnyEquation, t_end: f64, counts: &[u64]) -> Result<OrderResult> {
    let runs: Vec<(f64, u64, RunRecord)> = counts
        .iter()
        .map(|&n| {
            let h = t_end / n as f64;
            Ok((h, n, run(m, eq, &RunPlan::new(h, n))?))
        })
        .collect::<Result<_>>()?;
    let rate = eq.rate().unwrap_or(1.0);
    let first_order = eq.is_first_order();
    let scale = runs.iter().map(|r| r.2.scale).fold(0.0, f64::max);
    let fit_of = |v_block: bool| {
        let pts: Vec<FitPoint> = runs
            .iter()
            .map(|(h, n, o)| {
                let (sx, sv, amp) = o.final_scale;
                let size = match (first_order, v_block) {
                    (true, _) => sv,
                    (false, false) => sx.max(amp / rate),
                    (false, true) => sv.max(amp),
                };
                let floor = ROUNDOFF * *n as f64 * f64::EPSILON * size;
                let e = if v_block {
                    o.error_v.unwrap_or(f64::NAN)
                } else {
                    o.error_x
                };
                (*h, e, o.failure.is_none(), floor.max(f64::MIN_POSITIVE))
            })
            .collect();
        fit(&pts, scale)
    };
    let x = fit_of(false);
    let v = (!first_order).then(|| fit_of(true));
    Ok(OrderResult {
        method: m.name.clone(),
        claimed: if eq.damped() { m.order_damped } else { m.order },
        parameter: None,
        stage_order: None,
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
                force_evals: o.counts.force_evals,
            })
            .collect(),
    })
}

/// Fit points given in descending h; `scale` is the solution's size over the runs.
pub fn fit(pts: &[FitPoint], scale: f64) -> OrderFit {
    let n = pts.len();
    let exact = n > 0
        && pts
            .iter()
            .all(|&(_, e, ok, floor)| ok && e.is_finite() && e <= floor);
    let empty = |kind| OrderFit {
        kind,
        order: None,
        exact: kind == FitKind::Exact,
        floor: None,
        window: None,
        local: vec![None; n.saturating_sub(1)],
    };
    if exact {
        return empty(FitKind::Exact);
    }
    let usable: Vec<bool> = pts
        .iter()
        .map(|&(_, e, ok, floor)| {
            ok && e.is_finite()
                && e > floor
                && e <= MAX_RELATIVE_ERROR * scale.max(f64::MIN_POSITIVE)
        })
        .collect();
    let local: Vec<Option<f64>> = (0..n.saturating_sub(1))
        .map(|i| {
            (usable[i] && usable[i + 1])
                .then(|| (pts[i].1 / pts[i + 1].1).ln() / (pts[i].0 / pts[i + 1].0).ln())
        })
        .collect();
    // Windows: runs of consecutive local orders that agree. The longest converging one wins
    // (later, smaller h, on ties); a flat one counts only when nothing converges.
    let mut best: Option<(usize, usize)> = None;
    let mut flat: Option<(usize, usize)> = None;
    for i in 0..local.len() {
        let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for (j, p) in local.iter().enumerate().skip(i) {
            let Some(p) = *p else { break };
            lo = lo.min(p);
            hi = hi.max(p);
            sum += p;
            if hi - lo > AGREEMENT {
                break;
            }
            let mean = sum / (j - i + 1) as f64;
            let slot = if mean >= CONVERGING {
                &mut best
            } else if mean.abs() < CONVERGING {
                &mut flat
            } else {
                continue;
            };
            if slot.is_none_or(|(a, b)| j - i >= b - a) {
                *slot = Some((i, j));
            }
        }
    }
    let window = |(i, j): (usize, usize)| {
        let w = &pts[i..=j + 1];
        (w, [w[w.len() - 1].0, w[0].0])
    };
    let local_out: Vec<Option<num::Num>> = local.iter().map(|p| p.map(num::Num)).collect();
    let median_error = |w: &[FitPoint]| {
        let mut e: Vec<f64> = w.iter().map(|p| p.1).collect();
        e.sort_by(f64::total_cmp);
        e[e.len() / 2]
    };
    let best = best.map(|(mut i, j)| {
        while j - i >= 2 {
            let mut rest: Vec<f64> = local[i + 1..=j].iter().flatten().copied().collect();
            rest.sort_by(f64::total_cmp);
            let median = rest[rest.len() / 2];
            if (local[i].unwrap_or(median) - median).abs() <= TRIM {
                break;
            }
            i += 1;
        }
        (i, j)
    });
    match (best, flat) {
        (Some(b), f) => {
            let (w, range) = window(b);
            let (xs, ys): (Vec<f64>, Vec<f64>) = w.iter().map(|p| (p.0.ln(), p.1.ln())).unzip();
            // A flat tail below the converging window: the floor the errors reach.
            let tail = f
                .filter(|&(i, _)| i > b.1)
                .map(|f| median_error(window(f).0));
            OrderFit {
                kind: FitKind::Order,
                order: Some(slope(&xs, &ys)),
                exact: false,
                floor: tail,
                window: Some(range),
                local: local_out,
            }
        }
        (None, Some(f)) => {
            let (w, range) = window(f);
            OrderFit {
                kind: FitKind::Floor,
                order: None,
                exact: false,
                floor: Some(median_error(w)),
                window: Some(range),
                local: local_out,
            }
        }
        (None, None) => OrderFit {
            local: local_out,
            ..empty(FitKind::None)
        },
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
        assert_eq!(f.kind, FitKind::Order);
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
        assert!(f.exact && f.order.is_none() && f.kind == FitKind::Exact);
    }

    #[test]
    fn a_flat_error_is_a_floor_not_order_zero() {
        // A tableau whose rounded coefficients leave a constant error of 8.6e-8.
        let pts: Vec<_> = [0.3, 0.1, 0.03, 0.01, 0.003]
            .iter()
            .enumerate()
            .map(|(i, &h)| (h, 8.6e-8 * (1.0 + 1e-3 * i as f64), true, 1e-14))
            .collect();
        let f = fit(&pts, 1.0);
        assert_eq!(f.kind, FitKind::Floor, "{f:?}");
        assert!(f.order.is_none());
        assert!((f.floor.unwrap() / 8.6e-8 - 1.0).abs() < 1e-2);
        // A converging part before the floor is still fitted, and the floor reported.
        let pts: Vec<_> = [0.3, 0.1, 0.03, 0.01, 0.003, 0.001, 3e-4]
            .iter()
            .map(|&h: &f64| (h, (h.powi(4)).max(1e-7), true, 1e-15))
            .collect();
        let f = fit(&pts, 1.0);
        assert_eq!(f.kind, FitKind::Order);
        assert!((f.order.unwrap() - 4.0).abs() < 0.1, "{f:?}");
    }

    #[test]
    fn step_counts_land_on_t_and_stay_in_range() {
        let ns = step_counts(10.0, 1e-3, 0.3, 8).unwrap();
        assert_eq!(ns[0], 34);
        assert_eq!(*ns.last().unwrap(), 10_000);
        for n in &ns {
            let h = 10.0 / *n as f64;
            assert!((1e-3..=0.3).contains(&h), "{h}");
        }
        // A range between two whole step counts has no step.
        assert!(step_counts(10.0, 0.3226, 0.33, 5).is_err());
        // One whole count is not a fit.
        assert!(step_counts(10.0, 0.5, 0.5, 5).is_err());
        // Every count lands inside ranges whose ends are themselves T/N.
        for (t, lo, hi) in [
            (1.0, 0.1, 0.3),
            (3.0, 0.3, 0.6),
            (0.7, 0.07, 0.35),
            (10.0, 1e-3, 0.1),
        ] {
            for n in step_counts(t, lo, hi, 9).unwrap() {
                let h = t / n as f64;
                assert!(h >= lo && h <= hi, "{t} {lo} {hi}: {h}");
            }
        }
        assert!(step_counts(10.0, 1e-3, 0.3, 1_000_000_000).is_err());
    }
}
