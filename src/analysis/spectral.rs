//! The one-step map of a method on one mode, probed through the method's own stepper in
//! double-double arithmetic, and the verdicts of exact arithmetic read from its structure.
//!
//! For a linear mode every method here advances its internal state by a linear map
//! `z1 = M(h) z0`; stepping each basis vector `e_i` gives column i. Nothing here knows a
//! method's formula, so user tableaux are analysed like the built-in methods. The probe runs in
//! double-double ([`Dd`], unit roundoff 5e-32), so its entries carry rounding about 1e16 times
//! smaller than an `f64` probe's, and the verdicts below are those of exact arithmetic except
//! within that rounding of a boundary:
//!
//! - The map of a mode has at most three rows: `[x; v]`, `y`, or `[x; v; a]` for the schemes
//!   that carry the last acceleration. A carried entry is a function of the physical state
//!   after every step: it contributes an exact eigenvalue 0, and the physical eigenvalues are
//!   those of a 2 x 2 map ([`deflate`]), or the roots of the characteristic polynomial with its
//!   structurally zero constant coefficient dropped.
//! - The discriminant, formed from the 2 x 2 entries, decides real or complex. Where it vanishes
//!   within its rounding bound the map has an exactly double real eigenvalue (every Runge-Kutta
//!   map at critical damping does), which rounding would otherwise split into a complex pair of
//!   size sqrt(eps). The double eigenvalue is defective (a Jordan block: linear growth on the
//!   unit circle) when `M - mu I` is not zero beyond rounding.
//! - A complex pair has `|mu|^2 = det`, exactly the product of the pair, with no square root
//!   and no cancellation.
//!
//! Rounding bounds ([`entry_rounding`]): the probed entries of a map at scaled step `s` carry at
//! most about `ENTRY_ROUNDING * u (1 + s)^2 max(1, max |M_ij|)`, `u` the unit roundoff, for a
//! step that solves, because it combines terms up to `s^2` times the state that cancel to O(1)
//! (Backward Euler's `x0 + h v0 + h^2 W`, the trapezoidal rule's `a0 + a1`); an explicit step's
//! terms are at most the larger of `(1 + s)^2` and the entries. The coefficients' bounds follow,
//! and each verdict compares a growth with the bound of that growth: a root of
//! `mu^2 - c1 mu + c2` moves by at most `(|mu| |dc1| + |dc2|) / |mu1 - mu2|`, a complex pair's
//! `|mu| = sqrt(c2)` by `|dc2| / (1 + |mu|)`.

use nalgebra::Complex;
use serde::Serialize;

use super::charpoly;
use crate::equations::{Equation, ModeKind};
use crate::error::Result;
use crate::methods::{Counts, Method, StepError, Stepper};
use crate::real::{Dd, Real};
use crate::{with_equation, with_stepper};

/// Rounding of a probed entry, in units of `u (1 + s)^2 max(1, max|M|)` (generous: the
/// steppers take a few dozen operations per entry).
pub const ENTRY_ROUNDING: f64 = 4096.0;

/// The largest cancellation an explicit step's entries are allowed beyond their own size, in
/// units of the entries (`(1 + s)^2` up to `s = 1e4`).
const EXPLICIT_CANCEL_CAP: f64 = 1e8;

/// The physical eigenvalues of a mode's one-step map and what they decide.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeMap {
    /// The physical eigenvalues (the carried zeros deflated), rounded to `f64`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// `max |mu|`.
    pub radius: f64,
    /// `max |mu| - 1`, formed in the probe's number type before rounding to `f64`, so that a
    /// growth of 1e-20 per step is not rounded away.
    pub excess: f64,
    /// `max |mu|` over the eigenvalues of the decaying part: a damper's position eigenvalue 1
    /// (the Jacobian's neutral eigenvalue 0) is left out.
    pub decaying_radius: f64,
    /// Every eigenvalue real (a double root counts as real).
    pub real: bool,
    /// A double eigenvalue, exactly, to the probe's rounding.
    pub double: bool,
    /// The double eigenvalue is in a Jordan block.
    pub defective: bool,
    /// How far above 1 (and below 0) an eigenvalue may be and still count as on the boundary.
    pub tol: f64,
    /// `|mu|^2 - 1` of a complex pair, kept in double-double precision until here, for the
    /// damping ratio `-ln|mu| / arg mu` of nearly undamped maps.
    pub modulus2_minus_1: Option<f64>,
    /// The eigenvalues are not placed to [`RESOLVED`] (a double root whose split by rounding
    /// could be larger): no monotonicity is read from them.
    pub unresolved: bool,
}

impl ModeMap {
    /// Stable: no eigenvalue outside the unit circle, and none on it in a Jordan block.
    pub fn is_stable(&self) -> bool {
        self.radius.is_finite()
            && self.excess <= self.tol
            && !(self.defective && self.excess >= -self.tol)
    }

    /// Spectrally monotone: every eigenvalue real and in [0, 1] (see docs/limits.md for what
    /// this guarantees when the map is defective).
    /// A map whose eigenvalues are not resolved (`tol` beyond [`RESOLVED`]) is not called
    /// monotone: an eigenvalue near -1 (the trapezoidal rule's on a heavily damped mode) would
    /// be within its allowance of 0.
    pub fn is_monotone(&self) -> bool {
        self.is_stable()
            && self.real
            && self.tol <= RESOLVED
            && !self.unresolved
            && self.eigenvalues.iter().all(|z| z.re >= -self.tol)
    }

    /// The eigenvalue with positive imaginary part, for the damping figures.
    pub fn oscillating(&self) -> Option<Complex<f64>> {
        (!self.real)
            .then(|| self.eigenvalues.iter().copied().find(|z| z.im > 0.0))
            .flatten()
    }

    /// `-ln|mu| / arg mu` of the oscillating eigenvalue.
    pub fn damping_ratio(&self) -> Option<f64> {
        let mu = self.oscillating()?;
        let ln_mod = match self.modulus2_minus_1 {
            Some(d) => 0.5 * d.ln_1p(),
            None => mu.norm().ln(),
        };
        Some(-ln_mod / mu.arg())
    }

    fn unbounded() -> Self {
        ModeMap {
            eigenvalues: Vec::new(),
            radius: f64::INFINITY,
            excess: f64::INFINITY,
            decaying_radius: f64::INFINITY,
            real: false,
            double: false,
            defective: false,
            tol: 0.0,
            modulus2_minus_1: None,
            unresolved: false,
        }
    }
}

/// Probe a stepper's internal map at step `h`: `m x m`, row-major, with the number of carried
/// entries ([`Stepper::cached`]).
pub fn probe<E: Equation, T: Real, S: Stepper<E, T>>(
    eq: &E,
    stepper: &mut S,
    h: f64,
) -> Result<(Vec<T>, usize, usize), StepError> {
    probe_counted(eq, stepper, h).map(|(a, m, cached, _)| (a, m, cached))
}

/// [`probe`], with the work the steps did (an explicit step makes no linear solve).
pub fn probe_counted<E: Equation, T: Real, S: Stepper<E, T>>(
    eq: &E,
    stepper: &mut S,
    h: f64,
) -> Result<(Vec<T>, usize, usize, Counts), StepError> {
    let (a, m, counts) = probe_in(eq, stepper, h, None)?;
    Ok((a, m, stepper.cached(eq), counts))
}

/// [`probe_counted`] in a scaled basis: column i is the step from `scale[i] e_i`, and row r is
/// divided by `scale[r]`, so the map returned is `D^-1 M D`, `D = diag(scale)`: similar to the
/// map, with the same eigenvalues.
pub fn probe_scaled<E: Equation, T: Real, S: Stepper<E, T>>(
    eq: &E,
    stepper: &mut S,
    h: f64,
    scale: &[T],
) -> Result<Vec<T>, StepError> {
    probe_in(eq, stepper, h, Some(scale)).map(|(a, _, _)| a)
}

/// The map column by column, one step from each (scaled) unit vector: the matrix, its size and
/// the work done.
fn probe_in<E: Equation, T: Real, S: Stepper<E, T>>(
    eq: &E,
    stepper: &mut S,
    h: f64,
    scale: Option<&[T]>,
) -> Result<(Vec<T>, usize, Counts), StepError> {
    let mut counts = Counts::default();
    stepper.prepare(eq, h, &mut counts)?;
    let mut z = stepper.new_state(eq);
    let m = z.as_ref().len();
    let mut a = vec![T::zero(); m * m];
    for i in 0..m {
        z.as_mut().fill(T::zero());
        z.as_mut()[i] = scale.map_or(T::one(), |d| d[i]);
        stepper.step(eq, 0.0, &mut z, &mut counts)?;
        for (r, zr) in z.as_ref().iter().enumerate() {
            a[r * m + i] = match scale {
                Some(d) => *zr / d[r],
                None => *zr,
            };
        }
    }
    Ok((a, m, counts))
}

/// The map of `method` on a mode, at the mode's scaled step `s`, probed in the number type `T`
/// on the mode at unit rate ([`ModeKind::normalized`]). None when the step cannot be taken
/// (a singular Newton matrix), which counts as unstable.
pub fn mode_map_in<T: Real>(method: &Method, mode: &ModeKind, s: f64) -> Result<Option<ModeMap>> {
    let Some(unit) = mode.normalized() else {
        return Ok(None);
    };
    let eq = unit.equation();
    // The rounding bound grows with the largest |eigenvalue| times the step, not with the
    // step in units of the rate alone: a heavily damped mode's stepper combines terms up to
    // `(1 + s)(1 + s d)` times the state (the predictor's `h^2 a0 = h^2 d v0`, the
    // trapezoidal rule's `v0 + h a0 / 2`), which at d = 1e40 left no digit of the fast
    // eigenvalue and was read as growth (335 548 substeps at the frame step). The bound at
    // scaled step `r` is `(1 + r)^2`: r is chosen so that it is that product.
    let s_eff = s * fast_rate(&unit);
    let s_round = ((1.0 + s) * (1.0 + s_eff)).sqrt() - 1.0;
    with_equation!(&eq, e => {
        let st = method.stepper::<_, T>(e)?;
        with_stepper!(st, st => match probe_counted(e, &mut st, s) {
            Ok((a, m, cached, counts)) => {
                let explicit = counts.linear_solves == 0 && counts.factorizations == 0;
                let mut map = analyze(&a, m, cached, s_round, unit.neutral(), explicit);
                // The a-priori bound decides where it is tight enough; where the verdict rests on
                // it (a growth within it, or eigenvalues it cannot place) and the probe's number
                // type can hold the cancellation it assumes, the rounding is measured.
                let rests_on_bound = map.excess.abs() <= map.tol || map.tol > RESOLVED;
                let holds_cancellation = (1.0 + s) * (1.0 + s_eff) * T::EPS < 1e-6;
                if rests_on_bound && holds_cancellation && T::EPS < 1e-20 {
                    let alpha = a.iter().fold(1.0f64, |mx, v| mx.max(v.to_f64().abs()));
                    let prior = entry_rounding(T::EPS, s_round, alpha, explicit);
                    let undamped = entry_rounding(T::EPS, s, alpha, explicit);
                    if let Some(e) = posterior_rounding(method, e, s, &a, alpha, undamped)
                        && e < prior
                    {
                        map = analyze_bounded(&a, m, cached, e, unit.neutral());
                    }
                }
                if (map.tol > RESOLVED || map.unresolved)
                    && s > 1.0
                    && (m == 2 || m == 3)
                    && let ModeKind::Second { d, .. } = unit
                    && let Some(scaled) =
                        scaled_map(e, &mut st, s, m, cached, unit.neutral(), d)
                {
                    return Ok(Some(scaled));
                }
                Ok(Some(map))
            }
            Err(_) => Ok(None),
        })
    })
}

/// How far the measured rounding of the double-double entries is trusted: the bound taken is
/// this many times the estimate.
const POSTERIOR_SAFETY: f64 = 1e3;

/// The rounding of a double-double probe's entries `a`, measured rather than bounded a priori:
/// the same map probed in `f64` differs from `a` by the `f64` rounding, `C u64` times the
/// amplification the step applies to it; the double-double entries carry the same
/// amplification of `u_dd`, about `4.4e-16` times the difference. The a-priori bound
/// ([`entry_rounding`]) assumes every term of size `(1 + s)(1 + s d)` cancels, which a step
/// need not do: Backward Euler on a mode damped at `d = 1e6` at `s = 2e8` has entries known to
/// about 1e-30, bounded by 1e-2, and was called non-monotone there. None when the `f64` probe
/// has lost its digits (a difference beyond 1e-3 of the entries: the linear model of rounding
/// no longer holds) or cannot step; the a-priori bound stands then. Never below `floor`, the
/// a-priori bound of the step without its damping factor (`(1 + s)^2` for `(1 + s)(1 + s d)`):
/// only the cancellation of the damping terms is measured, so an undamped mode's verdicts,
/// and a neutral eigenvalue 1 at huge steps, keep their bound. Asked only where the
/// probe's type holds the cancellation the a-priori bound assumes (`(1 + s)(1 + s d) u_dd <
/// 1e-6`): beyond, both probes can lose the same digits (the trapezoidal rule's `v0 + h a0 / 2`
/// at `s d = 1e98` rounds alike in both) and their agreement proves nothing.
fn posterior_rounding<E: Equation, T: Real>(
    method: &Method,
    eq: &E,
    s: f64,
    a: &[T],
    alpha: f64,
    floor: f64,
) -> Option<f64> {
    let st = method.stepper::<_, f64>(eq).ok()?;
    let a64 = with_stepper!(st, st => probe(eq, &mut st, s).ok()?.0);
    if a64.len() != a.len() {
        return None;
    }
    let diff = a
        .iter()
        .zip(&a64)
        .map(|(x, y)| (*x - T::from_f64(*y)).abs().to_f64())
        .fold(0.0f64, f64::max);
    if !diff.is_finite() || diff > 1e-3 * alpha {
        return None;
    }
    let ratio = T::EPS / (f64::EPSILON / 2.0);
    Some((POSTERIOR_SAFETY * ratio * diff).max(floor))
}

/// A map whose entries are known to better than this (relative to 1) places its eigenvalues;
/// beyond it the verdicts are those of the rounding allowance (see [`ModeMap::is_monotone`]).
pub const RESOLVED: f64 = 1e-2;

/// The largest `|lambda|` of a mode at unit rate (1, or the fast root of `mu^2 + d mu + 1` of
/// an overdamped oscillator, about `d`): the scaled step times it is the largest
/// `|lambda| dt` of the mode.
pub fn fast_rate(unit: &ModeKind) -> f64 {
    match *unit {
        ModeKind::Second { k, d } if k > 0.0 && d.abs() > 2.0 => {
            let h = 0.5 * d.abs();
            // h + sqrt(h^2 - 1), without squaring h (d may be 1e300).
            h * (1.0 + ((1.0 - 1.0 / h) * (1.0 + 1.0 / h)).sqrt())
        }
        _ => 1.0,
    }
}

/// Non-power-of-two factors of the scaled bases of [`scaled_map`]: each rounds the step
/// differently, so that growth all of them measure alike is the map's, not rounding's.
const SCALINGS: [f64; 3] = [1.0, 1.37, 0.61];

/// The map in a basis where its entries are O(1), at a scaled step `s > 1` where the
/// unit-basis probe cannot resolve it (a solving step loses `u s^2` of its entries, Newmark's
/// predictor `x0 + h v0 + h^2 a0` in its columns for v0 and a0; at s = 1e28 the conditionally
/// stable Newmark(0.1, 0.6), radius 9, read as stable). The map is probed again in the bases
/// `x0 = 1, v0 = 1/tau, a0 = 1/tau^2`, `tau = c s` for each factor c of [`SCALINGS`], where
/// every term of the predictor is O(1): `D^-1 M D` has the map's eigenvalues. Each basis
/// rounds the step differently, so the bases check one another's rounding bound:
///
/// - growth is taken when each basis measures it beyond its own (relative) rounding and all
///   agree to 1e-9;
/// - otherwise a map each basis places (`tol` within [`RESOLVED`], no double root) is
///   taken, stable or not, when their excesses agree within the sum of their bounds:
///   the largest excess is the one returned. The unit basis of Newmark(0.1, 0.6) on a mode
///   damped at d = 1e5, at its limit s = 5e4, has entries from 3e-10 to 8e8, and its
///   eigenvalues 0.615 and -1 + 4e-7 merged within that basis's bound into a "double root"
///   -0.19 (the limit read 2.6e-6 high, and from d ~ 1e7 on it was unresolved altogether).
///
/// None otherwise (the unit-basis verdict stands).
#[allow(clippy::too_many_arguments)]
fn scaled_map<E: Equation, T: Real, S: Stepper<E, T>>(
    eq: &E,
    stepper: &mut S,
    s: f64,
    m: usize,
    cached: usize,
    neutral: bool,
    damping: f64,
) -> Option<ModeMap> {
    let mut maps = Vec::with_capacity(SCALINGS.len());
    let mut probes: Vec<(Vec<T>, Vec<T>)> = Vec::with_capacity(SCALINGS.len());
    for c in SCALINGS {
        let tau = c * s;
        let scale: Vec<T> = [1.0, 1.0 / tau, 1.0 / (tau * tau)][..m]
            .iter()
            .map(|v| T::from_f64(*v))
            .collect();
        if scale.iter().any(|v| v.to_f64() == 0.0 || !v.is_finite()) {
            return None;
        }
        let a = probe_scaled(eq, stepper, s, &scale).ok()?;
        // The predictor's terms are O(1) in this basis; the damping force `d v` is not: it
        // enters the velocity as `h d v0 = s d` times `v0` (the trapezoidal rule's `v1 = v0 +
        // h (W1 + W2) / 2`), so the entries are known to `C u (1 + s |d|) max|M|`: the
        // solving step's bound `C u (1 + r)^2 max|M|` at `r = sqrt(s |d|)`, which is at least
        // that.
        let map = analyze(&a, m, cached, (s * damping.abs()).sqrt(), neutral, false);
        if !(map.radius.is_finite() && map.excess.is_finite()) {
            return None;
        }
        maps.push(map);
        probes.push((a, scale));
    }
    let decisive = maps
        .iter()
        .all(|m| m.excess > GROWTH_BEYOND_DOUBT && m.excess > 1e3 * m.tol);
    let (lo, hi) = maps.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), m| {
        (lo.min(m.radius), hi.max(m.radius))
    });
    if decisive && hi <= lo * (1.0 + 1e-9) {
        return Some(maps.swap_remove(0));
    }
    // A double root is left to the unit basis: a pair on the unit circle whose split is at
    // the rounding (the trapezoidal rule's `e^{+-i(pi - 2/s)}` at s = 1e14) cannot be told
    // from a Jordan block in either basis, and the unit basis's verdict knows that.
    let placed = |maps: &[ModeMap]| {
        maps.iter()
            .all(|m| m.tol <= RESOLVED && !m.unresolved && !m.double)
    };
    let agree = |maps: &[ModeMap]| {
        maps.iter().all(|a| {
            maps.iter()
                .all(|b| (a.excess - b.excess).abs() <= a.tol + b.tol)
        })
    };
    let top = |mut maps: Vec<ModeMap>| {
        let i = (0..maps.len())
            .max_by(|&i, &j| maps[i].excess.total_cmp(&maps[j].excess))
            .unwrap_or(0);
        maps.swap_remove(i)
    };
    // The a-priori bound assumes that terms of size `s d` cancel, which the step need not do
    // (Newmark's `a1 = -(d (v0 + h (1 - gamma) a0) + x0 + ...) / (1 + h d gamma + ...)` has
    // only O(1) terms in this basis). The bases measure it: each map taken back to the
    // first basis (`B_1 = R B_c R^-1`, `R = diag(scale_c / scale_1)`, exact up to `u`) differs
    // from the first only by rounding, and the largest difference, times POSTERIOR_SAFETY, is
    // the bound taken, never below the basis's bound without damping (`C u max|M|`) nor
    // above the a-priori one. Newmark(0.1, 0.6) on d = 1e11 at its limit s = 5e10: a-priori
    // bound 1e-6 (the limit read 7.7e-5 high), measured 1e-26.
    let (base, base_scale) = &probes[0];
    let back: Vec<Vec<T>> = probes
        .iter()
        .map(|(a, scale)| {
            let ratio: Vec<T> = scale.iter().zip(base_scale).map(|(c, b)| *c / *b).collect();
            (0..m * m)
                .map(|k| a[k] * ratio[k / m] / ratio[k % m])
                .collect()
        })
        .collect();
    let spread = back
        .iter()
        .flat_map(|b| b.iter().zip(base).map(|(x, y)| (*x - *y).abs().to_f64()))
        .fold(0.0f64, f64::max);
    let alpha = base.iter().fold(1.0f64, |mx, v| mx.max(v.to_f64().abs()));
    let floor = entry_rounding(T::EPS, 0.0, alpha, false);
    let prior = entry_rounding(T::EPS, (s * damping.abs()).sqrt(), alpha, false);
    let e = (POSTERIOR_SAFETY * spread).max(floor);
    if spread.is_finite() && e < prior {
        let measured: Vec<ModeMap> = back
            .iter()
            .map(|b| analyze_bounded(b, m, cached, e, neutral))
            .collect();
        if placed(&measured) && agree(&measured) {
            return Some(top(measured));
        }
    }
    (placed(&maps) && agree(&maps)).then(|| top(maps))
}

/// The least growth per step [`scaled_map`] takes as the map's.
const GROWTH_BEYOND_DOUBT: f64 = 1e-6;

/// [`mode_map`] probed in the basis `x0 = 1, v0 = 1/s, a0 = 1/s^2` of the mode at unit rate,
/// where every term of a solving step is O(1) and the rounding bound is that of the basis
/// (as in [`scaled_map`]): the map `D^-1 M D` has the map's eigenvalues, placed where the
/// unit basis's bound (growing as `s^4`) would merge two distinct ones into a double root at
/// their mean. For rho_inf of the full cubic maps at scaled steps up to 1e14.
pub fn mode_map_scaled(method: &Method, mode: &ModeKind, s: f64) -> Result<Option<ModeMap>> {
    let Some(unit) = mode.normalized() else {
        return Ok(None);
    };
    let ModeKind::Second { d, .. } = unit else {
        return mode_map(method, mode, s);
    };
    if method.history() > 0 {
        // A multistep map has no predictor `x0 + h v0 + h^2 a0` of a carried acceleration:
        // its entries lose no more than `u s` in the unit basis, which resolves it.
        return mode_map(method, mode, s);
    }
    let eq = unit.equation();
    with_equation!(&eq, e => {
        let st = method.stepper::<_, Dd>(e)?;
        with_stepper!(st, st => {
            let z = st.new_state(e);
            let m = AsRef::<[Dd]>::as_ref(&z).len();
            let cached = st.cached(e);
            let scale: Vec<Dd> = [1.0, 1.0 / s, 1.0 / (s * s)][..m.min(3)]
                .iter()
                .map(|v| Dd::from_f64(*v))
                .collect();
            if m > 3 || scale.iter().any(|v| v.to_f64() == 0.0 || !v.is_finite()) {
                return Ok(None);
            }
            Ok(probe_scaled(e, &mut st, s, &scale)
                .ok()
                .map(|a| analyze(&a, m, cached, (s * d.abs()).sqrt(), unit.neutral(), false)))
        })
    })
}

/// [`mode_map_in`] in double-double: the measurement.
pub fn mode_map(method: &Method, mode: &ModeKind, s: f64) -> Result<Option<ModeMap>> {
    mode_map_in::<Dd>(method, mode, s)
}

/// The rounding bound of a probed entry (see the module documentation): an implicit step
/// combines terms up to `s^2` times the state into entries of any size, `C u (1 + s)^2 alpha`;
/// an explicit step forms polynomials in `s` whose terms cancel to O(1) at moderate `s` (where
/// they are at most about `(1 + s)^2`) and are dominated by the top degree, the size of the
/// entries, at large `s`: `C u ((1 + s)^2 + alpha)`. `alpha = max(1, max |M_ij|)`.
pub fn entry_rounding(eps: f64, s: f64, alpha: f64, explicit: bool) -> f64 {
    let cancel = (1.0 + s).powi(2);
    ENTRY_ROUNDING
        * eps
        * if explicit {
            // Lower-degree terms that cancel are at most about (1 + s)^2 at moderate s; at
            // large s they are dominated by the top degree, whose size is that of the entries:
            // the cancelling part never exceeds max(EXPLICIT_CANCEL_CAP, alpha). Without the
            // cap Forward Euler's (1 + s)^2 = s^2 outgrew its growth s (a bound of relative
            // size 1 at s = 1e27) and the map was called stable.
            cancel.min(EXPLICIT_CANCEL_CAP.max(alpha)) + alpha
        } else {
            cancel * alpha
        }
}

/// The physical 2 x 2 map of a 3 x 3 map that carries one entry: after every step the carried
/// row is a combination `c^T` of the first two rows `Tp`, so `M = [I; c^T] Tp`, and the nonzero
/// eigenvalues of M, with their Jordan blocks, are those of `P = Tp [I; c^T] = A + B c^T`
/// (those of XY and YX coincide away from 0). `c` is solved from the best-conditioned pair of
/// columns. Returns P and the rounding bound of its entries, or None when the first two rows
/// are of rank below 2 within rounding (then M has at most one nonzero eigenvalue).
fn deflate<T: Real>(a: &[T], e: f64) -> Option<([T; 4], f64)> {
    let at = |i: usize, j: usize| a[i * 3 + j];
    let g_max = (0..2)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .fold(0.0f64, |mx, (i, j)| mx.max(at(i, j).to_f64().abs()));
    let (j, k) = [(0, 1), (0, 2), (1, 2)]
        .into_iter()
        .max_by(|p, q| {
            let det =
                |(j, k): (usize, usize)| (at(0, j) * at(1, k) - at(0, k) * at(1, j)).to_f64().abs();
            det(*p).total_cmp(&det(*q))
        })
        .expect("three pairs");
    let det = at(0, j) * at(1, k) - at(0, k) * at(1, j);
    if det.to_f64().abs() <= 64.0 * e * g_max.max(1.0) {
        return None;
    }
    // The carried row is c0 row0 + c1 row1; solved on columns j, k (Cramer's rule).
    let (r0, r1) = (at(2, j), at(2, k));
    let c = [
        (r0 * at(1, k) - r1 * at(1, j)) / det,
        (at(0, j) * r1 - at(0, k) * r0) / det,
    ];
    // P = A + B c^T: A the physical columns of Tp, B its carried column.
    let b = [at(0, 2), at(1, 2)];
    let p = [
        at(0, 0) + b[0] * c[0],
        at(0, 1) + b[0] * c[1],
        at(1, 0) + b[1] * c[0],
        at(1, 1) + b[1] * c[1],
    ];
    let c_abs = c[0].to_f64().abs() + c[1].to_f64().abs();
    let g_inv = 2.0 * g_max / det.to_f64().abs();
    let b_max = b[0].to_f64().abs().max(b[1].to_f64().abs());
    let ep = e * (1.0 + c_abs) * (1.0 + b_max * g_inv);
    ep.is_finite().then_some((p, ep))
}

/// Eigenvalues and structure of an `m x m` map (m <= 3) with `cached` structural zeros, probed
/// at scaled step `s` by an explicit step or not (see [`entry_rounding`]).
pub fn analyze<T: Real>(
    a: &[T],
    m: usize,
    cached: usize,
    s: f64,
    neutral: bool,
    explicit: bool,
) -> ModeMap {
    let alpha = a.iter().fold(1.0f64, |mx, v| mx.max(v.to_f64().abs()));
    analyze_bounded(
        a,
        m,
        cached,
        entry_rounding(T::EPS, s, alpha, explicit),
        neutral,
    )
}

/// [`analyze`] with the rounding bound `e` of every entry given.
fn analyze_bounded<T: Real>(a: &[T], m: usize, cached: usize, e: f64, neutral: bool) -> ModeMap {
    if a.iter().any(|v| !v.is_finite()) || m == 0 || m > 4 || (m == 4 && cached != 0) {
        return ModeMap::unbounded();
    }
    let alpha = a.iter().fold(1.0f64, |mx, v| mx.max(v.to_f64().abs()));
    if m == 4 {
        return full_quartic(a, e, alpha, neutral);
    }
    let p = m - cached.min(m - 1);
    if p == 1 {
        // One physical eigenvalue: the trace (the others are the carried zeros).
        let c1 = (0..m).fold(T::zero(), |acc, i| acc + a[i * m + i]);
        return linear_factor(c1, m as f64 * e, neutral);
    }
    if m == 2 {
        return roots(entry_quadratic([a[0], a[1], a[2], a[3]], e), neutral);
    }
    if cached == 0 {
        return full_cubic(a, e, alpha, neutral);
    }
    // Both forms bound the same discriminant: the tighter bound decides.
    let carried = carried_quadratic(a, e, alpha);
    let q = match deflate(a, e).map(|(pm, ep)| entry_quadratic(pm, ep)) {
        Some(q) if q.d_disc < carried.d_disc => q,
        _ => carried,
    };
    roots(q, neutral)
}

/// Eigenvalues and structure of a 3 x 3 map that carries nothing: a scheme that carries an
/// acceleration which is not a function of the physical state (the generalized-alpha family),
/// whose third eigenvalue is the spurious root. The characteristic polynomial
/// `mu^3 - c1 mu^2 + c2 mu - c3` (trace, principal minors, determinant, formed in the probe's
/// number type) has a real root `r`, found by Newton's iteration in that type from the `f64`
/// estimate (exactly 1 for a neutral mode: the position's); the other two are the roots of the
/// quadratic left by deflating it, `mu^2 - (c1 - r) mu + q2`, which decide real or complex,
/// double and defective as for a 2 x 2 map.
fn full_cubic<T: Real>(a: &[T], e: f64, alpha: f64, neutral: bool) -> ModeMap {
    let at = |i: usize, j: usize| a[i * 3 + j];
    let c1 = at(0, 0) + at(1, 1) + at(2, 2);
    let minor = |i: usize, j: usize| at(i, i) * at(j, j) - at(i, j) * at(j, i);
    let c2 = minor(0, 1) + minor(0, 2) + minor(1, 2);
    let c3 = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1))
        - at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0))
        + at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
    let p = |mu: T| ((mu - c1) * mu + c2) * mu - c3;
    let dp = |mu: T| (T::from_f64(3.0) * mu - (c1 + c1)) * mu + c2;
    let r = if neutral {
        T::one()
    } else {
        let mut r = T::from_f64(real_cubic_root(c1.to_f64(), c2.to_f64(), c3.to_f64()));
        let mut last = p(r).abs();
        for _ in 0..200 {
            let d = dp(r);
            if d.to_f64() == 0.0 {
                break;
            }
            let next = r - p(r) / d;
            let pn = p(next).abs();
            if pn.partial_cmp(&last) != Some(std::cmp::Ordering::Less) {
                break;
            }
            (r, last) = (next, pn);
        }
        r
    };
    let q1 = c1 - r;
    let q2 = if r.abs() > T::one() {
        c3 / r
    } else {
        c2 - r * q1
    };
    let rf = r.to_f64().abs();
    let (d1, d2) = (
        3.0 * e * (1.0 + rf),
        18.0 * alpha * e * (1.0 + rf) * (1.0 + rf),
    );
    // A double root mu of the quadratic is a Jordan block when M - mu I has rank 2 beyond
    // rounding (and mu is not r).
    let mu = q1 * T::from_f64(0.5);
    let shifted = |i: usize, j: usize| at(i, j) - if i == j { mu } else { T::zero() };
    let d_rank = 64.0 * (e + d1);
    let mut defective = false;
    for (r0, r1) in [(0, 1), (0, 2), (1, 2)] {
        for (k0, k1) in [(0, 1), (0, 2), (1, 2)] {
            let det = shifted(r0, k0) * shifted(r1, k1) - shifted(r0, k1) * shifted(r1, k0);
            defective |= det.to_f64().abs() > 64.0 * alpha * d_rank;
        }
    }
    let q = Quadratic {
        c1: q1,
        c2: q2,
        disc: q1 * q1 - T::from_f64(4.0) * q2,
        d1,
        d2,
        d_disc: 2.0 * q1.to_f64().abs() * d1 + 4.0 * d2,
        defective_if_double: defective,
    };
    let mut out = roots(q, false);
    let pair_radius = out.radius;
    // The real root moves by at most the polynomial's rounding over its slope.
    let slope = dp(r).to_f64().abs();
    let poly_err = 18.0 * alpha * e * (1.0 + rf).powi(3);
    let tol_r = poly_err / slope.max(poly_err.sqrt());
    out.tol = out.tol.max(tol_r);
    out.excess = out.excess.max((r.abs() - T::one()).to_f64());
    out.eigenvalues.push(Complex::new(r.to_f64(), 0.0));
    out.radius = pair_radius.max(rf);
    out.decaying_radius = if neutral { pair_radius } else { out.radius };
    out
}

/// Eigenvalues and structure of a 4 x 4 map that carries nothing: a two-step method's map of
/// a mode on `(y(n), y(n-1))`, with two roots at each Jacobian eigenvalue (the principal and
/// the spurious one). The roots of its characteristic polynomial are refined in the probe's
/// number type ([`charpoly::roots`]); each moves by at most the polynomial's rounding over its
/// slope (the square root of it at a double root). Listed by decreasing modulus, a complex
/// pair with its positive imaginary part first, so that the oscillating eigenvalue
/// ([`ModeMap::oscillating`]) is the principal one (the larger root of each Jacobian
/// eigenvalue: BDF2's `(2 + sqrt(1 + 2z)) / (3 - 2z)` has `|2 + w| >= |2 - w|` for
/// `Re w >= 0`). A neutral mode's position eigenvalue is exactly 1: the root nearest 1 is
/// taken as 1 and left out of the decaying radius. A double root on the unit circle is
/// called defective (a two-step map of a Jordan block of `J` at 0 is one, as the exact flow).
fn full_quartic<T: Real>(a: &[T], e: f64, alpha: f64, neutral: bool) -> ModeMap {
    let Some((_, mut r)) = super::charpoly::roots(a, 4) else {
        return ModeMap::unbounded();
    };
    let rf = r
        .iter()
        .map(|z| z.re.to_f64().hypot(z.im.to_f64()))
        .fold(0.0f64, f64::max);
    let poly_err = 36.0 * alpha * alpha * e * (1.0 + rf).powi(4);
    let tol_of = |z: &charpoly::Root<T>| poly_err / z.slope.max(poly_err.sqrt());
    let one_at = if neutral {
        r.iter()
            .enumerate()
            .min_by(|p, q| {
                let d = |z: &charpoly::Root<T>| (z.re.to_f64() - 1.0).hypot(z.im.to_f64());
                d(p.1).total_cmp(&d(q.1))
            })
            .map(|(i, _)| i)
    } else {
        None
    };
    if let Some(i) = one_at {
        r[i].re = T::one();
        r[i].im = T::zero();
    }
    // A pair within rounding of the real axis is real (a double root split by rounding).
    let mut real = true;
    for z in r.iter_mut() {
        if z.im.to_f64().abs() <= 4.0 * tol_of(z) {
            z.im = T::zero();
        } else {
            real = false;
        }
    }
    let modulus2 = |z: &charpoly::Root<T>| z.re * z.re + z.im * z.im;
    let mut order: Vec<usize> = (0..4).collect();
    order.sort_by(|&i, &j| {
        let (mi, mj) = (modulus2(&r[i]).to_f64(), modulus2(&r[j]).to_f64());
        mj.total_cmp(&mi)
            .then(r[j].im.to_f64().total_cmp(&r[i].im.to_f64()))
    });
    let tol = r.iter().map(tol_of).fold(0.0f64, f64::max);
    let mut excess = f64::NEG_INFINITY;
    let (mut radius, mut decaying) = (0.0f64, 0.0f64);
    let mut eigenvalues = Vec::with_capacity(4);
    for &i in &order {
        let z = &r[i];
        let m2 = modulus2(z);
        excess = excess.max(((m2 - T::one()) / (m2.sqrt() + T::one())).to_f64());
        let w = Complex::new(z.re.to_f64(), z.im.to_f64());
        radius = radius.max(w.norm());
        if one_at != Some(i) {
            decaying = decaying.max(w.norm());
        }
        eigenvalues.push(w);
    }
    // Two roots on the unit circle within their rounding of each other: a Jordan block.
    let mut double = false;
    let mut defective = false;
    for p in 0..4 {
        for q in p + 1..4 {
            let gap = (eigenvalues[p] - eigenvalues[q]).norm();
            if gap <= 2.0 * (tol_of(&r[order[p]]) + tol_of(&r[order[q]])) {
                double = true;
                // As for a 2 x 2 map: where the roots are not placed (tol beyond RESOLVED) a
                // pair inside the circle is no Jordan block (BDF2 on d = 1e20 at s = 500: its
                // pair at 2e-23 with a tolerance of 2.6 was "on the unit circle", and the
                // A-stable method stable only to 450); one outside stays defective.
                let on_circle = (eigenvalues[p].norm() - 1.0).abs() <= tol.max(1e-12);
                let outside = eigenvalues[p].norm().max(eigenvalues[q].norm()) > 1.0;
                defective |= on_circle && (tol <= RESOLVED || outside);
            }
        }
    }
    let oscillating = order
        .iter()
        .find(|&&i| r[i].im.to_f64() > 0.0)
        .map(|&i| (modulus2(&r[i]) - T::one()).to_f64());
    ModeMap {
        eigenvalues,
        radius,
        excess,
        decaying_radius: decaying,
        real,
        double,
        defective,
        tol,
        modulus2_minus_1: oscillating,
        unresolved: tol > RESOLVED,
    }
}

/// A real root of `mu^3 - c1 mu^2 + c2 mu - c3` in `f64` (Cardano; of the three real roots,
/// the largest in modulus), the start of Newton's iteration.
fn real_cubic_root(c1: f64, c2: f64, c3: f64) -> f64 {
    let (a, b, c) = (-c1, c2, -c3);
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let disc = 0.25 * q * q + p * p * p / 27.0;
    let t = if disc >= 0.0 {
        let s = disc.sqrt();
        (-0.5 * q + s).cbrt() + (-0.5 * q - s).cbrt()
    } else {
        let m = 2.0 * (-p / 3.0).sqrt();
        let th = (3.0 * q / (p * m)).clamp(-1.0, 1.0).acos() / 3.0;
        (0..3)
            .map(|k| m * (th - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos())
            .max_by(|x, y| (x - a / 3.0).abs().total_cmp(&(y - a / 3.0).abs()))
            .unwrap_or(0.0)
    };
    let r = t - a / 3.0;
    if r.is_finite() { r } else { 0.0 }
}

/// The physical quadratic of a 3 x 3 map with one carried zero when it cannot be deflated
/// ([`deflate`]): `mu^2 - c1 mu + c2` with `c1` the trace and `c2` the sum of the principal
/// 2 x 2 minors (the constant coefficient, `det M`, is structurally zero); a double root is a
/// Jordan block when `M - mu I` has rank 2 beyond rounding, read from its 2 x 2 minors.
fn carried_quadratic<T: Real>(a: &[T], e: f64, alpha: f64) -> Quadratic<T> {
    let at = |i: usize, j: usize| a[i * 3 + j];
    let c1 = at(0, 0) + at(1, 1) + at(2, 2);
    let minor = |i: usize, j: usize| at(i, i) * at(j, j) - at(i, j) * at(j, i);
    let c2 = minor(0, 1) + minor(0, 2) + minor(1, 2);
    let (d1, d2) = (3.0 * e, 18.0 * alpha * e);
    let mu = c1 * T::from_f64(0.5);
    let shifted = |i: usize, j: usize| at(i, j) - if i == j { mu } else { T::zero() };
    let d_rank = 64.0 * (e + d1);
    let mut defective = false;
    for (r0, r1) in [(0, 1), (0, 2), (1, 2)] {
        for (k0, k1) in [(0, 1), (0, 2), (1, 2)] {
            let det = shifted(r0, k0) * shifted(r1, k1) - shifted(r0, k1) * shifted(r1, k0);
            defective |= det.to_f64().abs() > 64.0 * alpha * d_rank;
        }
    }
    Quadratic {
        c1,
        c2,
        disc: c1 * c1 - T::from_f64(4.0) * c2,
        d1,
        d2,
        d_disc: 2.0 * c1.to_f64().abs() * d1 + 4.0 * d2,
        defective_if_double: defective,
    }
}

/// A physical quadratic `mu^2 - c1 mu + c2` with the rounding bounds of its coefficients and
/// discriminant, and whether a double root would be in a Jordan block.
struct Quadratic<T> {
    c1: T,
    c2: T,
    disc: T,
    d1: f64,
    d2: f64,
    d_disc: f64,
    defective_if_double: bool,
}

/// The map of one physical eigenvalue `mu` known to `tol`.
fn linear_factor<T: Real>(mu: T, tol: f64, neutral: bool) -> ModeMap {
    let excess = (mu.abs() - T::one()).to_f64();
    let mu = mu.to_f64();
    ModeMap {
        eigenvalues: vec![Complex::new(mu, 0.0)],
        radius: mu.abs(),
        excess,
        decaying_radius: if neutral { 0.0 } else { mu.abs() },
        real: true,
        double: false,
        defective: false,
        tol,
        modulus2_minus_1: None,
        unresolved: false,
    }
}

/// The physical quadratic of a 2 x 2 map `[[a, b], [c, d]]` (row-major) whose entries are
/// known to `e`.
///
/// Characteristic polynomial `mu^2 - c1 mu + c2`, `c1 = a + d`, `c2 = ad - bc`. The
/// discriminant is formed from the entries, `(a - d)^2 + 4bc`, not as `c1^2 - 4 c2`: near a
/// double eigenvalue (the trapezoidal rule's pair near -1 at large steps, every map at critical
/// damping) the latter cancels to the rounding of `c1^2`, the former only to that of the
/// entries. A root's sensitivity is `|d mu| <= (|mu| |dc1| + |dc2|) / |mu1 - mu2|`.
fn entry_quadratic<T: Real>(pm: [T; 4], e: f64) -> Quadratic<T> {
    let [a, b, c, d] = pm;
    let alpha = pm.iter().fold(1.0f64, |mx, v| mx.max(v.to_f64().abs()));
    let amd = a - d;
    let (fa, fb, fc) = (amd.to_f64().abs(), b.to_f64().abs(), c.to_f64().abs());
    // A double root mu = c1 / 2 is a Jordan block when M - mu I, whose entries are
    // +-(a - d)/2, b and c, is not zero beyond rounding.
    let d_rank = 64.0 * 3.0 * e;
    Quadratic {
        c1: a + d,
        c2: a * d - b * c,
        disc: amd * amd + T::from_f64(4.0) * b * c,
        d1: 2.0 * e,
        d2: 8.0 * alpha * e,
        // From the entries' bound e, and the rounding of forming the discriminant.
        d_disc: 4.0 * e * (fa + fb + fc) + 8.0 * e * e + 8.0 * T::EPS * (fa * fa + 4.0 * fb * fc),
        defective_if_double: [0.5 * fa, fb, fc].iter().any(|x| *x > d_rank),
    }
}

/// The roots of a physical quadratic and what they decide.
fn roots<T: Real>(q: Quadratic<T>, neutral: bool) -> ModeMap {
    let Quadratic {
        c1,
        c2,
        disc,
        d1,
        d2,
        d_disc,
        defective_if_double,
    } = q;
    let (c1f, c2f) = (c1.to_f64(), c2.to_f64());
    let mut out = ModeMap {
        eigenvalues: Vec::new(),
        radius: 0.0,
        excess: 0.0,
        decaying_radius: 0.0,
        real: true,
        double: false,
        defective: false,
        tol: 0.0,
        modulus2_minus_1: None,
        unresolved: false,
    };
    if disc.to_f64().abs() <= d_disc {
        // A double real eigenvalue mu = c1 / 2.
        out.defective = defective_if_double;
        out.double = true;
        let mu = c1 * T::from_f64(0.5);
        out.excess = (mu.abs() - T::one()).to_f64();
        let mu = mu.to_f64();
        out.eigenvalues = vec![Complex::new(mu, 0.0); 2];
        // A double root is known to the split rounding can give it, sqrt(d_disc) (the bound of
        // the stability verdict is capped, so that growth is not hidden in it); where that
        // exceeds RESOLVED the eigenvalues are not placed (its value c1 / 2 may be nowhere
        // near either root: Newmark(1/4, 1/2) on d = 1e10 at s = 1e5, roots 1 - 1e-5 and
        // -1 + 4e-15, read as a double root -5e-6 and called monotone).
        let split = d_disc.sqrt();
        out.tol = d1 + split.min(1e-3);
        out.unresolved = split > RESOLVED;
        // Nor can a Jordan block be told from two roots inside the circle that rounding may
        // have merged (Newmark(1/4, 1/2) on d = 1e3 at s = 3e6: roots -0.99875 and -1 + 1e-9,
        // read as a defective double root on the unit circle and called unstable). One
        // outside stays defective (symplectic Euler on d = 1e40 at s = 1e30: |mu| ~ 5e69,
        // within the bound of entries of 1e100).
        out.defective &= !out.unresolved || out.excess > 0.0;
    } else if disc < T::zero() {
        out.real = false;
        let re = 0.5 * c1f;
        let im = 0.5 * (-disc).sqrt().to_f64();
        out.eigenvalues = vec![Complex::new(re, im), Complex::new(re, -im)];
        out.modulus2_minus_1 = Some((c2 - T::one()).to_f64());
        // |mu|^2 = c2 exactly: |mu| - 1 = (c2 - 1) / (sqrt(c2) + 1), without cancellation,
        // and c2's bound d2 moves |mu| by at most d2 / (sqrt(c2) + 1).
        out.radius = c2f.max(0.0).sqrt();
        out.tol = d2 / (1.0 + out.radius);
        out.excess = ((c2 - T::one()) / (c2.abs().sqrt() + T::one())).to_f64();
        out.decaying_radius = out.radius;
        return out;
    } else {
        let sq = disc.sqrt();
        let big = if c1 >= T::zero() {
            (c1 + sq) * T::from_f64(0.5)
        } else {
            (c1 - sq) * T::from_f64(0.5)
        };
        let small = if big != T::zero() {
            c2 / big
        } else {
            T::zero()
        };
        let top = if big.abs() > small.abs() {
            big.abs()
        } else {
            small.abs()
        };
        out.excess = (top - T::one()).to_f64();
        out.eigenvalues = vec![
            Complex::new(big.to_f64(), 0.0),
            Complex::new(small.to_f64(), 0.0),
        ];
        let gap = sq.to_f64().max(d_disc.sqrt());
        out.tol = d1 + (top.to_f64() * d1 + d2) / gap;
    }
    out.radius = out.eigenvalues.iter().map(|z| z.norm()).fold(0.0, f64::max);
    out.decaying_radius = if neutral {
        // The position's eigenvalue is exactly 1; the other is det / 1.
        c2f.abs()
    } else {
        out.radius
    };
    out
}

/// The one-step map of a mode at scaled step `s`, for reports: eigenvalues and radius.
#[derive(Clone, Debug, Serialize)]
pub struct MapSummary {
    #[serde(serialize_with = "crate::num::field::f64")]
    pub scaled: f64,
    #[serde(serialize_with = "crate::num::field::f64")]
    pub radius: f64,
    pub defective: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::MethodOptions;

    fn m(name: &str) -> Method {
        Method::from_name(name, &MethodOptions::default()).unwrap()
    }

    fn crit() -> ModeKind {
        ModeKind::Second { k: 4.0, d: 4.0 }
    }

    #[test]
    fn critical_damping_gives_an_exact_double_eigenvalue() {
        for name in [
            "forward-euler",
            "rk4",
            "trapezoidal",
            "implicit-midpoint",
            "backward-euler",
        ] {
            for s in [0.3, 1.0, 1.9, 2.5, 40.0] {
                let map = mode_map(&m(name), &crit(), s).unwrap().unwrap();
                assert!(map.double && map.real, "{name} at {s}: {map:?}");
                assert!(map.defective, "{name} at {s}: a Jordan block");
            }
        }
    }

    #[test]
    fn distinct_unit_eigenvalues_are_not_a_cluster() {
        // e^{+-ih} for tiny h: distinct, stable (an f64 probe with a cluster tolerance called
        // these defective).
        let spring = ModeKind::Second { k: 1.0, d: 0.0 };
        for name in ["symplectic-euler", "rk4", "trapezoidal"] {
            for s in [1e-8, 1e-7, 3e-7, 1e-5] {
                let map = mode_map(&m(name), &spring, s).unwrap().unwrap();
                assert!(map.is_stable() && !map.double, "{name} at {s}: {map:?}");
            }
        }
    }

    #[test]
    fn carried_acceleration_is_deflated() {
        // Newmark and the staggered scheme carry a: 3 x 3 maps with an exact zero; the
        // physical quadratic is left.
        let damping = ModeKind::Second { k: 0.0, d: 1.0 };
        for name in ["newmark", "staggered-euler"] {
            let map = mode_map(&m(name), &damping, 0.5).unwrap().unwrap();
            assert_eq!(map.eigenvalues.len(), 2, "{name}");
            assert!(
                map.eigenvalues.iter().any(|z| (z.re - 1.0).abs() < 1e-14),
                "{name}: {map:?}"
            );
        }
    }

    #[test]
    fn a_full_cubic_map_gives_its_three_eigenvalues() {
        // A 3 x 3 map with eigenvalues 0.5 +- 0.5i and -0.9, similar to its block form by an
        // upper-triangular change of basis: no carried zero.
        let b = [[0.5, 0.5, 0.0], [-0.5, 0.5, 0.0], [0.0, 0.0, -0.9]];
        let t = [[1.0, 2.0, -1.0], [0.0, 1.0, 3.0], [0.0, 0.0, 1.0]];
        let ti = [[1.0, -2.0, 7.0], [0.0, 1.0, -3.0], [0.0, 0.0, 1.0]];
        let mut a = [Dd::zero(); 9];
        for i in 0..3 {
            for j in 0..3 {
                let mut s = Dd::zero();
                for k in 0..3 {
                    for l in 0..3 {
                        s += Dd::from_f64(t[i][k] * b[k][l] * ti[l][j]);
                    }
                }
                a[i * 3 + j] = s;
            }
        }
        let map = analyze(&a, 3, 0, 1.0, false, false);
        assert_eq!(map.eigenvalues.len(), 3, "{map:?}");
        assert!((map.radius - 0.9).abs() < 1e-15, "{map:?}");
        let mu = map.oscillating().unwrap();
        assert!(
            (mu.re - 0.5).abs() < 1e-15 && (mu.im - 0.5).abs() < 1e-15,
            "{map:?}"
        );
        assert!(
            (map.modulus2_minus_1.unwrap() + 0.5).abs() < 1e-15,
            "{map:?}"
        );
        assert!(map.is_stable() && !map.real);
    }
}
