//! Closed forms, shown beside the measured figures and labelled as theory. Nothing here is used
//! to produce a measured value; tests compare the two.
//!
//! Theory comes from the method's data, never from its name: a Runge-Kutta method's map on a
//! mode has the eigenvalues `R(h lambda)` of its tableau's stability function at the mode's
//! Jacobian eigenvalues (Hairer and Wanner, *Solving ODEs II*, IV.2-3); each partitioned scheme
//! and Newmark has its one-step matrix written out here from its defining formulas
//! (cs533d slides 21-27; Hughes, *The Finite Element Method*, 9.1). The limits follow by the
//! same scan as the measured ones, in `f64`.

use nalgebra::Complex;

use super::spectral::{ModeMap, analyze};
use crate::equations::ModeKind;
use crate::methods::{Method, PartitionedKind, Scheme};
use crate::real::{Dd, Real};

/// Real root of `1 + z + z^2/2 + z^3/6 = 0` (Kutta's RK3 and TVD-RK3 turn negative).
pub const RK3_MONOTONE: f64 = 1.596_071_637_983_321_5;
/// `R(-s) = -1` for the third-order methods.
pub const RK3_REAL: f64 = 2.512_745_326_618_328_6;
/// `R(-s) = 1`: the classic RK4's negative-real-axis limit.
pub const RK4_REAL: f64 = 2.785_293_563_405_282;

/// The map theory gives for `method` on `mode` at its scaled step `s`, with the same verdicts
/// as a measured map ([`ModeMap::is_stable`], [`ModeMap::is_monotone`]); None when the method
/// has no closed form here. Runge-Kutta: the eigenvalues `R(s lambda)` of the stability
/// function; the other schemes: their one-step matrix from the defining formulas. Both in
/// double-double.
pub fn map(method: &Method, mode: &ModeKind, s: f64) -> Option<ModeMap> {
    let unit = mode.normalized()?;
    if let Some(t) = method.tableau() {
        let lambdas = jacobian_eigenvalues(&unit);
        let fast = lambdas.iter().map(|l| l.norm()).fold(1.0, f64::max);
        let (sd, mut excess) = (Dd::from_f64(s), f64::NEG_INFINITY);
        let mut eig = Vec::new();
        // The rounding of R measured against its f64 value, as for the probed maps (see
        // `spectral::posterior_rounding`): None once f64 has lost its digits.
        let mut measured = Some(0.0f64);
        for l in &lambdas {
            let (re, im) = t.stability_function_dd(sd * dd(l.re), sd * dd(l.im))?;
            let r64 = t.stability_function(Complex::new(s * l.re, s * l.im));
            measured = match (measured, r64) {
                (Some(m), Some(r)) => {
                    let diff = (re - dd(r.re)).abs().to_f64() + (im - dd(r.im)).abs().to_f64();
                    (diff.is_finite() && diff <= 1e-3).then_some(m.max(diff))
                }
                _ => None,
            };
            let m2 = re * re + im * im;
            excess = excess.max(((m2 - Dd::one()) / (m2.sqrt() + Dd::one())).to_f64());
            eig.push(Complex::new(re.to_f64(), im.to_f64()));
        }
        let double = lambdas.len() == 2 && lambdas[0] == lambdas[1];
        let real = eig
            .iter()
            .all(|z| z.im.abs() <= 1e-20 * z.norm().max(1e-300));
        let radius = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
        return Some(ModeMap {
            radius,
            excess,
            decaying_radius: decaying_radius(&eig, unit.neutral()),
            real,
            double,
            // R(hJ) of a Jordan block J is a Jordan block wherever R' does not vanish.
            defective: double,
            // `1 + z b^T (I - z A)^-1 e` cancels terms of size `|z|` to O(1): the rounding
            // grows with the largest `s |lambda|` (a mode damped at d = 1e14 at s = 382 read
            // the trapezoidal rule as unstable), as the measured maps' does.
            tol: {
                let prior = TOL * (1.0 + s) * (1.0 + s * fast);
                measured.map_or(prior, |diff| {
                    prior.min(
                        1e3 * (Dd::EPS / (f64::EPSILON / 2.0)) * diff + TOL * (1.0 + s).powi(2),
                    )
                })
            },
            modulus2_minus_1: None,
            unresolved: false,
            eigenvalues: eig,
        });
    }
    let ModeKind::Second { k, d } = unit else {
        return None;
    };
    if let Some(p) = method.alpha() {
        let m = alpha_matrix(p.coefficients::<Dd>(), k, d, s)?;
        return Some(analyze(&m, 3, 0, s, unit.neutral(), false));
    }
    if method.history() == 1 {
        let m = bdf2_matrix(k, d, s)?;
        return Some(analyze(&m, 4, 0, s, unit.neutral(), false));
    }
    let m: [[Dd; 2]; 2] = match method.scheme {
        Scheme::Partitioned(kind) => partitioned_matrix(kind, k, d, s),
        Scheme::ImplicitCompromise => compromise_matrix(k, d, s),
        Scheme::Newmark { beta, gamma } => newmark_matrix(beta, gamma, k, d, s)?,
        Scheme::RungeKutta { .. } | Scheme::Alpha(_) | Scheme::Bdf2 => return None,
    };
    let flat = [m[0][0], m[0][1], m[1][0], m[1][1]];
    // The partitioned schemes are explicit; the compromise and Newmark solve.
    let explicit = matches!(method.scheme, Scheme::Partitioned(_));
    Some(analyze(&flat, 2, 0, s, unit.neutral(), explicit))
}

/// The Jacobian eigenvalues of a mode: `lambda` (and its conjugate), or
/// `-d/2 +- sqrt(d^2/4 - k)` for `a = -k x - d v` (cs533d slide 13).
pub fn jacobian_eigenvalues(mode: &ModeKind) -> Vec<Complex<f64>> {
    match *mode {
        ModeKind::First { re, im: 0.0 } => vec![Complex::new(re, 0.0)],
        ModeKind::First { re, im } => vec![Complex::new(re, im), Complex::new(re, -im)],
        ModeKind::Second { k, d } => {
            // The roots of mu^2 + d mu + k, without squaring d (it may be 1e300) and without
            // cancellation: the larger real root first, the other from the product k. With
            // `-d/2 + sqrt(d^2/4 - k)` the slow root of d = 1e10, k = 1 was 0 (it is -1e-10),
            // and the scan of that mode ended at 1e-4 instead of 1e13, where Newmark(0.1, 0.5)
            // was called unconditionally stable (it is stable to 2.582 at every d).
            let (h, w) = (0.5 * d.abs(), k.sqrt());
            if h > w {
                let fast = -d.signum() * (h + h * ((1.0 - w / h) * (1.0 + w / h)).sqrt());
                vec![Complex::new(k / fast, 0.0), Complex::new(fast, 0.0)]
            } else {
                let im = ((w - h) * (w + h)).sqrt();
                vec![Complex::new(-0.5 * d, im), Complex::new(-0.5 * d, -im)]
            }
        }
    }
}

/// Newmark's stability limit on a damped mode in closed form, as a scaled step (infinite when
/// unconditional); None for other methods, a mode without stiffness, or `gamma < 1/2`. With
/// `xi = d / (2 sqrt k)` (Hughes, *The Finite Element Method*, 9.1.4): unconditional for
/// `2 beta >= gamma >= 1/2`, else `Omega_crit = (xi (gamma - 1/2) + sqrt(gamma/2 - beta +
/// xi^2 (gamma - 1/2)^2)) / (gamma/2 - beta)`. Damping does not move the limit at `gamma = 1/2`
/// and raises it with `gamma > 1/2`. Written out rather than scanned from the one-step matrix:
/// on a heavily damped mode (`d = 1e10`) the matrix's growth `|mu| - 1 ~ 1/d` is below the
/// rounding bound of its entries, and the scan called the pair unconditionally stable.
pub fn newmark_critical(method: &Method, mode: &ModeKind) -> Option<f64> {
    let Scheme::Newmark { beta, gamma } = method.scheme else {
        return None;
    };
    let ModeKind::Second { k: 1.0, d } = mode.normalized()? else {
        return None;
    };
    if gamma < 0.5 || !d.is_finite() || d < 0.0 {
        return None;
    }
    let c = 0.5 * gamma - beta;
    if c <= 0.0 {
        return Some(f64::INFINITY);
    }
    let a = 0.5 * d * (gamma - 0.5);
    Some((a + c.sqrt().hypot(a)) / c)
}

type M2<T> = [[T; 2]; 2];

fn dd(v: f64) -> Dd {
    Dd::from_f64(v)
}

/// The one-step matrix on (x, v) of the explicit partitioned schemes for `a = -k x - d v`.
/// The staggered scheme's running recursion on `(x_n, v_{n-1/2})` is Symplectic Euler's.
fn partitioned_matrix(kind: PartitionedKind, k: f64, d: f64, h: f64) -> M2<Dd> {
    let (k, d, h, one, half) = (dd(k), dd(d), dd(h), Dd::one(), dd(0.5));
    match kind {
        // v1 = -hk x0 + (1 - hd) v0; x1 = x0 + h v1.
        PartitionedKind::SymplecticEuler | PartitionedKind::Staggered => [
            [one - h * h * k, h * (one - h * d)],
            [-(h * k), one - h * d],
        ],
        // x1 = x0 + h v0; v1 = v0 + h (-k x1 - d v0).
        PartitionedKind::SymplecticEulerXv => [[one, h], [-(h * k), one - h * h * k - h * d]],
        // v1 = v0 + h a0; x1 = x0 + h v0 + h^2/2 a0.
        PartitionedKind::CommonExplicit => [
            [one - half * h * h * k, h - half * h * h * d],
            [-(h * k), one - h * d],
        ],
    }
}

/// The implicit compromise: `[[1, -h/2], [hk/2, 1 + hd]] z1 = [[1, h/2], [-hk/2, 1]] z0`.
fn compromise_matrix(k: f64, d: f64, h: f64) -> M2<Dd> {
    let (k, d, h, one, half) = (dd(k), dd(d), dd(h), Dd::one(), dd(0.5));
    let a = [[one, -(half * h)], [half * h * k, one + h * d]];
    let b = [[one, half * h], [-(half * h * k), one]];
    solve_2x2(a, b)
}

/// Newmark on `a = -k x - d v` with a consistent `a0`: `a1` from
/// `a1 (1 + h^2 beta k + h gamma d) = -k (x0 + h v0 + h^2 (1/2 - beta) a0) - d (v0 + h (1 - gamma) a0)`.
fn newmark_matrix(beta: f64, gamma: f64, k: f64, d: f64, h: f64) -> Option<M2<Dd>> {
    let (b, g, k, d, h, one, half) = (dd(beta), dd(gamma), dd(k), dd(d), dd(h), Dd::one(), dd(0.5));
    let den = one + h * h * b * k + h * g * d;
    if den == Dd::zero() {
        return None;
    }
    let col = |x0: Dd, v0: Dd| {
        let a0 = -(k * x0) - d * v0;
        let px = x0 + h * v0 + h * h * (half - b) * a0;
        let pv = v0 + h * (one - g) * a0;
        let a1 = (-(k * px) - d * pv) / den;
        (px + h * h * b * a1, pv + h * g * a1)
    };
    let (c0, c1) = (col(one, Dd::zero()), col(Dd::zero(), one));
    Some([[c0.0, c1.0], [c0.1, c1.1]])
}

fn solve_2x2<T: Real>(a: M2<T>, b: M2<T>) -> M2<T> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let inv = [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ];
    let mut out = [[T::zero(); 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            out[i][j] = inv[i][0] * b[0][j] + inv[i][1] * b[1][j];
        }
    }
    out
}

/// Tolerance of the Runge-Kutta theory verdicts (double-double evaluation of the stability
/// function), times `(1 + s)^2`.
const TOL: f64 = 1e-27;

/// Spectral radius of the decaying part (a damper's position eigenvalue 1 left out).
pub fn decaying_radius(eig: &[Complex<f64>], neutral: bool) -> f64 {
    let mut r: Vec<f64> = eig.iter().map(|z| z.norm()).collect();
    if neutral && !r.is_empty() {
        // Leave out the eigenvalue nearest 1 (the position's, exactly 1).
        let i = eig
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
            .map(|(i, _)| i)
            .unwrap_or(0);
        r.remove(i);
    }
    r.into_iter().fold(0.0, f64::max)
}

/// The one-step matrix on `(x, v, a)` of the generalized-alpha family for `a = -k x - d v`,
/// from its defining formulas (Chung & Hulbert 1993): with `a1` from the balance
/// `(1 - am) a1 + am a0 = -k ((1 - af) x1 + af x0) - d ((1 - af) v1 + af v0)` and Newmark's
/// `x1 = x0 + h v0 + h^2 ((1/2 - b) a0 + b a1)`, `v1 = v0 + h ((1 - g) a0 + g a1)`,
/// `D a1 = -k x0 - (k (1 - af) h + d) v0 - (am + k (1 - af) h^2 (1/2 - b) + d (1 - af) h (1 - g)) a0`,
/// `D = 1 - am + (1 - af) (k b h^2 + d g h)`. Row-major, in double-double.
pub fn alpha_matrix(c: [Dd; 4], k: f64, d: f64, h: f64) -> Option<[Dd; 9]> {
    let [am, af, b, g] = c;
    let (k, d, h, one, half) = (dd(k), dd(d), dd(h), Dd::one(), dd(0.5));
    let f = one - af;
    let den = one - am + f * (k * b * h * h + d * g * h);
    if den.to_f64() == 0.0 {
        return None;
    }
    let ra = [
        -k / den,
        -(k * f * h + d) / den,
        -(am + k * f * h * h * (half - b) + d * f * h * (one - g)) / den,
    ];
    let (h2b, hg) = (h * h * b, h * g);
    Some([
        one + h2b * ra[0],
        h + h2b * ra[1],
        h * h * (half - b) + h2b * ra[2],
        hg * ra[0],
        one + hg * ra[1],
        h * (one - g) + hg * ra[2],
        ra[0],
        ra[1],
        ra[2],
    ])
}

/// BDF2's one-step matrix on `(x(n), v(n), x(n-1), v(n-1))` for `a = -k x - d v`: with
/// `S = I - (2h/3) J`, `J = [[0, 1], [-k, -d]]`, `y(n+1) = S^-1 (4 y(n) - y(n-1)) / 3`, so the
/// map is `[[4/3 S^-1, -1/3 S^-1], [I, 0]]`. Row-major, in double-double.
pub fn bdf2_matrix(k: f64, d: f64, h: f64) -> Option<[Dd; 16]> {
    let (k, d, one) = (dd(k), dd(d), Dd::one());
    let c = dd(2.0) * dd(h) / dd(3.0);
    let det = one + c * d + c * c * k;
    if det.to_f64() == 0.0 {
        return None;
    }
    let si = [[(one + c * d) / det, c / det], [-(c * k) / det, one / det]];
    let (p, q) = (dd(4.0) / dd(3.0), -(one / dd(3.0)));
    let mut m = [Dd::zero(); 16];
    for i in 0..2 {
        for j in 0..2 {
            m[i * 4 + j] = p * si[i][j];
            m[i * 4 + 2 + j] = q * si[i][j];
        }
        m[(2 + i) * 4 + i] = one;
    }
    Some(m)
}

/// rho_inf of a two-step method (BDF2) by the theory, over the modes given: as `h -> infinity`
/// the roots of `(3 - 2z) mu^2 - 4 mu + 1` at a nonzero Jacobian eigenvalue (`z = h lambda ->
/// infinity`) both tend to 0, while a neutral mode's eigenvalue 0 keeps `(3 mu - 1)(mu - 1)`:
/// the position's 1 and the spurious 1/3 at every step. None for the other methods.
pub fn multistep_rho_inf<'a>(
    method: &Method,
    modes: impl IntoIterator<Item = &'a ModeKind>,
) -> Option<f64> {
    if method.history() != 1 {
        return None;
    }
    modes
        .into_iter()
        .filter(|m| m.rate().is_some())
        .map(|m| if m.neutral() { 1.0 / 3.0 } else { 0.0 })
        .reduce(f64::max)
}

/// rho_inf of the generalized-alpha family by the theory on a damper (`a = -d v`, K = 0): in
/// the limit `h -> infinity` the balance becomes `(1 - af) v1 + af v0 = 0` and Newmark's
/// velocity update `g (h a1) = v1 - v0 - (1 - g) (h a0)`, so the limit map of `(v, h a)` is
/// triangular with eigenvalues `-af / (1 - af)` and `-(1 - g) / g` (the position's 1 apart).
pub fn alpha_rho_inf_damper(c: [Dd; 4]) -> Option<f64> {
    let [_, af, _, g] = c;
    let one = Dd::one();
    if g.to_f64() <= 0.0 || af.to_f64() >= 1.0 {
        return None;
    }
    let lv = (af / (one - af)).abs();
    let la = ((one - g) / g).abs();
    Some(lv.to_f64().max(la.to_f64()))
}

/// rho_inf of the generalized-alpha family by the theory: the largest modulus of the
/// eigenvalues of its map's limit as `h -> infinity` on the undamped oscillator. On
/// `(x, h v, h^2 a)` the balance becomes `(1 - af) x1 + af x0 = 0` in the limit, so the limit
/// map is block triangular: the eigenvalue `-af / (1 - af)` of the position, and the pair of
/// `mu^2 - T mu + P`, `T = (2 b - g - 1/2) / b`, `P = (1/2 + b - g) / b`, of `(h v, h^2 a)`
/// (Chung & Hulbert's optimal parameters make the three equal to `-rho_inf`). None where the
/// limit does not exist (`b = 0`, or `af = 1`).
pub fn alpha_rho_inf(c: [Dd; 4]) -> Option<f64> {
    let [_, af, b, g] = c;
    let (one, half) = (Dd::one(), dd(0.5));
    if b.to_f64() <= 0.0 || af.to_f64() >= 1.0 {
        return None;
    }
    let lx = (af / (one - af)).abs();
    let (t, p) = ((b + b - g - half) / b, (half + b - g) / b);
    // In double-double: the optimal sets make the pair a double root, where the discriminant
    // vanishes and its square root would turn f64 rounding into 1e-8.
    let disc = t * t - dd(4.0) * p;
    let pair = if disc < Dd::zero() {
        p.sqrt()
    } else {
        half * (t.abs() + disc.sqrt())
    };
    Some(lx.to_f64().max(pair.to_f64()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::MethodOptions;

    fn m(name: &str) -> Method {
        Method::from_name(name, &MethodOptions::default()).unwrap()
    }

    #[test]
    fn closed_forms_of_the_notes() {
        // Slide 22: symplectic Euler on the spring has |mu| = 1 up to dt sqrt(K) = 2.
        let spring = ModeKind::Second { k: 1.0, d: 0.0 };
        let e = map(&m("symplectic-euler"), &spring, 1.9).unwrap();
        assert!(e.eigenvalues.iter().all(|z| (z.norm() - 1.0).abs() < 1e-12));
        assert!(
            !map(&m("symplectic-euler"), &spring, 2.1)
                .unwrap()
                .is_stable()
        );
        // Slide 25: the common explicit method grows on the spring at every step.
        assert!(
            !map(&m("common-explicit"), &spring, 0.01)
                .unwrap()
                .is_stable()
        );
        // RK4 on the real axis: R(-2.785...) = 1.
        let damping = ModeKind::Second { k: 0.0, d: 1.0 };
        let e = map(&m("rk4"), &damping, RK4_REAL).unwrap();
        assert!((e.decaying_radius - 1.0).abs() < 1e-12);
    }
}
