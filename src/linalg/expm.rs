//! Exact solution of linear constant-coefficient systems `y' = J y`.
//!
//! Two building blocks:
//!
//! * [`expm`]: the matrix exponential by **scaling and squaring with diagonal
//!   Padé approximants** `r_m`, `m ∈ {3, 5, 7, 9, 13}`, chosen from `‖A‖₁` with
//!   the backward-error thresholds `θ_m` of N. J. Higham, *The scaling and
//!   squaring method for the matrix exponential revisited*, SIAM J. Matrix
//!   Anal. Appl. 26(4):1179–1193, 2005 (Algorithm 2.3). The degree-13
//!   approximant is evaluated with the paper's 6-multiplication scheme and
//!   `r_m = q_m⁻¹ p_m` is obtained from one LU solve.
//! * [`LinearExact`]: `y(t) = exp(tJ) y₀` at arbitrary `t`. It picks once, at
//!   construction, between a modal (eigenvector) representation, `O(n²)` per
//!   evaluation, and a fresh `expm(tJ) y₀`, `O(n³)` per evaluation, following
//!   the advice of C. Moler & C. Van Loan, *Nineteen dubious ways to compute
//!   the exponential of a matrix, twenty-five years later*, SIAM Review
//!   45(1):3–49, 2003: the eigenvector method ("method 14") is only trusted
//!   when the eigenvector matrix is well conditioned; otherwise scaling and
//!   squaring ("method 3") is used.
//!
//! # The modal representation
//!
//! `J = Q T Qᵀ` (real Schur form from nalgebra, `T` quasi upper triangular).
//! For every eigenvalue `λ` of a 1×1 block, and for the eigenvalue with
//! `Im λ > 0` of every 2×2 block, an eigenvector of `T` is computed by block
//! back-substitution in complex arithmetic (tiny pivots replaced by
//! `smin = max(u·|λ|, smallnum)`, as in LAPACK's `xTREVC`), normalised to unit
//! 2-norm and mapped back with `Q`. The conjugate partner is never computed:
//! `v = p + i q` and `v̄` are represented by the real pair of columns `(p, q)`,
//! which satisfies `J [p q] = [p q] [[μ, ν], [−ν, μ]]` for `λ = μ + iν`. So the
//! conjugate pairs are consistent by construction and everything stored is
//! real: `J = W Λ W⁻¹` with `W` real and `Λ` real block diagonal, and
//!
//! `y(t) = W exp(tΛ) c`,  `c = W⁻¹ y₀`,
//!
//! where each 2×2 block contributes `e^{μt} [[cos νt, sin νt], [−sin νt, cos νt]]`.
//! Since `V = [v, v̄, …] = W · diag([[1, 1], [i, −i]])` and that factor is
//! `√2` times a unitary matrix, `κ₂(V) = κ₂(W)`: conditioning `W` is
//! conditioning `V`.
//!
//! **Strategy threshold.** The modal representation is used when
//! `κ₁(W) = ‖W‖₁ ‖W⁻¹‖₁ ≤` [`EIGEN_COND_MAX`] `= 1e6` (computed from the
//! explicit inverse, which the refinement below needs anyway). Its error is
//! bounded by about `u · κ(W) · Σ_k |w_k| |c_k| e^{Re λ_k t}`, i.e. at most
//! ~`1e-10` relative at the threshold and far less for the well-conditioned
//! matrices it is meant for. Defective matrices (Jordan blocks), tight
//! clusters of non-normal eigenvalues and strongly non-normal matrices have
//! `κ` of order `1/u` or `1/√u` and go to `expm`. If nalgebra's QR iteration
//! does not converge, `expm` is used as well.
//!
//! **Refinement (long horizons, nearly defective pairs).** A backward-stable
//! eigenvalue has `|λ̂ − λ| ≈ u‖J‖`, which becomes a phase error `u‖J‖t`
//! growing without bound (`≈ 2e-9` after 1e4 periods of the 10-mass chain),
//! and nalgebra's 2×2 standardisation leaves a backward error far above
//! `u‖J‖` for nearly equal real eigenvalues. So the decomposition is refined
//! against `J` itself (Newton-type first-order perturbation sweeps, at most
//! three, stopped once the correction is below `1e-6`):
//! the residual `R = J W − W Λ` is computed in compensated arithmetic
//! (Dekker's error-free product and Knuth's two-sum, i.e. the `Dot2` scheme
//! of Ogita, Rump & Oishi 2005, so it is accurate to about `u²‖J‖‖W‖`),
//! `E = W⁻¹ R`, the diagonal blocks of `E` give the eigenvalue corrections
//! (`δλ = (e₁₁+e₂₂)/2 + i(e₁₂−e₂₁)/2` for a pair), stored as the low word of
//! a double-double eigenvalue, and the Sylvester equations
//! `Λ_i F_ik − F_ik Λ_k = −E_ik` between blocks (plus an intra-pair term that
//! keeps every 2×2 block in the form `[[μ, ν], [−ν, μ]]`) give
//! `W ← W (I + F)`, `W⁻¹ ← (I + F)⁻¹ W⁻¹` (Neumann series). Couplings with
//! `|F_ik| > 0.1` (tight clusters, where first-order theory fails) are left
//! alone. At evaluation `λt` is formed as an exact product plus correction
//! and reduced modulo `2π` in double-double, so the phase stays accurate to
//! ~`1e-15` for `|νt|` up to ~`1e15` instead of drifting by `u‖J‖t`.
//!
//! **Accuracy measure.** Errors are stated relative to
//! `max(‖y(t)‖∞, e^{α t} ‖y₀‖∞)` with `α` the spectral abscissa; this is the
//! natural scale of the solution (it does not penalise cancellation in a
//! decaying or oscillating component).

use nalgebra::{Complex, DMatrix, DVector};
use std::fmt;

mod action;
mod modal;
pub use action::{ExpAction, M_MAX};
use modal::{EigenAttempt, EigenRep, Mode, try_eigen};

/// Largest supported dimension; larger matrices give [`ExactError::TooLarge`].
pub const MAX_DIM: usize = 4000;

/// The modal (`"eigen"`) strategy is used when the 1-norm condition number of
/// the (unit-column) eigenvector matrix is at most this value.
pub const EIGEN_COND_MAX: f64 = 1e6;

/// Errors of [`expm`] and [`LinearExact::new`].
#[derive(Debug, Clone, PartialEq)]
pub enum ExactError {
    /// The matrix or the initial value contains NaN or ±∞.
    NonFinite,
    /// The dimension exceeds [`MAX_DIM`].
    TooLarge { n: usize },
    /// Shape mismatch or a numerical failure (e.g. singular Padé denominator).
    Numerical(String),
}

impl fmt::Display for ExactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExactError::NonFinite => write!(f, "matrix or vector has non-finite entries"),
            ExactError::TooLarge { n } => {
                write!(f, "dimension {n} exceeds the supported maximum {MAX_DIM}")
            }
            ExactError::Numerical(s) => write!(f, "numerical failure: {s}"),
        }
    }
}

impl std::error::Error for ExactError {}

// ---------------------------------------------------------------------------
// Padé scaling and squaring (Higham 2005)
// ---------------------------------------------------------------------------

/// Coefficients `b_j` of the numerator `p_m(x) = Σ b_j x^j` of the `[m/m]`
/// Padé approximant to `e^x` (the denominator is `p_m(−x)`), Higham 2005 eq. (2.2)
/// scaled to integers.
const PADE3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE7: [f64; 8] = [
    17_297_280.0,
    8_648_640.0,
    1_995_840.0,
    277_200.0,
    25_200.0,
    1_512.0,
    56.0,
    1.0,
];
const PADE9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3_960.0,
    90.0,
    1.0,
];
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// `θ_m` for `m = 3, 5, 7, 9, 13` (Higham 2005, Table 2.3): the largest
/// `‖A‖₁` for which `r_m(A)` has backward error at most `u = 2⁻⁵³`.
const THETA: [(usize, f64); 4] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068e0),
];
const THETA13: f64 = 5.371_920_351_148_152;

fn pade_coeffs(m: usize) -> &'static [f64] {
    match m {
        3 => &PADE3,
        5 => &PADE5,
        7 => &PADE7,
        9 => &PADE9,
        _ => &PADE13,
    }
}

/// Degree and number of squarings for `‖A‖₁ = eta` (Higham 2005, Alg. 2.3).
fn pade_degree_and_scaling(eta: f64) -> (usize, i32) {
    for &(m, th) in &THETA {
        if eta <= th {
            return (m, 0);
        }
    }
    let mut s = ((eta / THETA13).log2().ceil() as i32).max(0);
    while eta * 2f64.powi(-s) > THETA13 {
        s += 1;
    }
    (13, s)
}

fn norm1(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Even powers of a matrix `B` (those needed by the chosen Padé degree).
struct Powers {
    b: DMatrix<f64>,
    b2: DMatrix<f64>,
    b4: Option<DMatrix<f64>>,
    b6: Option<DMatrix<f64>>,
    b8: Option<DMatrix<f64>>,
    norm1: f64,
}

impl Powers {
    /// Powers `B², B⁴, B⁶` (and `B⁸` if `with_b8`), as many as degree `max_m` needs.
    fn new(b: DMatrix<f64>, max_m: usize, with_b8: bool) -> Powers {
        let norm1 = norm1(&b);
        let b2 = &b * &b;
        let b4 = (max_m >= 5).then(|| &b2 * &b2);
        let b6 = (max_m >= 7).then(|| b4.as_ref().expect("B^4 present for m >= 7") * &b2);
        let b8 = (with_b8 || max_m == 9).then(|| {
            let b4 = b4.as_ref().expect("B^4 present when B^8 requested");
            b4 * b4
        });
        Powers {
            b,
            b2,
            b4,
            b6,
            b8,
            norm1,
        }
    }

    fn n(&self) -> usize {
        self.b.nrows()
    }
}

/// `out += c · m` (same shape).
fn add_scaled(out: &mut DMatrix<f64>, c: f64, m: &DMatrix<f64>) {
    for (o, &x) in out.as_mut_slice().iter_mut().zip(m.as_slice()) {
        *o += c * x;
    }
}

/// `Σ coeff_i · M_i + diag · I`.
fn lincomb(n: usize, terms: &[(f64, &DMatrix<f64>)], diag: f64) -> DMatrix<f64> {
    let mut out = DMatrix::<f64>::zeros(n, n);
    for (c, m) in terms {
        add_scaled(&mut out, *c, m);
    }
    for i in 0..n {
        out[(i, i)] += diag;
    }
    out
}

/// `exp(τ B)` from the precomputed powers of `B` (Higham 2005, Algorithm 2.3,
/// with `A = τB`, `‖A‖₁ = |τ|‖B‖₁`).
fn exp_from_powers(p: &Powers, tau: f64) -> Result<DMatrix<f64>, ExactError> {
    let n = p.n();
    let (m, s) = pade_degree_and_scaling(tau.abs() * p.norm1);
    let sigma = tau * 2f64.powi(-s);
    let (c2, c4) = (sigma * sigma, sigma.powi(4));
    let (c6, c8) = (sigma.powi(6), sigma.powi(8));
    let b = pade_coeffs(m);
    let need = |o: &Option<DMatrix<f64>>| -> Result<(), ExactError> {
        o.as_ref()
            .map(|_| ())
            .ok_or_else(|| ExactError::Numerical("internal: missing matrix power".into()))
    };
    let (u, v) = if m == 13 {
        need(&p.b4)?;
        need(&p.b6)?;
        let (b4, b6) = (p.b4.as_ref().unwrap(), p.b6.as_ref().unwrap());
        let xu = lincomb(
            n,
            &[(b[13] * c6, b6), (b[11] * c4, b4), (b[9] * c2, &p.b2)],
            0.0,
        );
        let mut uin = b6 * xu;
        uin *= c6;
        add_scaled(&mut uin, b[7] * c6, b6);
        add_scaled(&mut uin, b[5] * c4, b4);
        add_scaled(&mut uin, b[3] * c2, &p.b2);
        for i in 0..n {
            uin[(i, i)] += b[1];
        }
        let mut u = &p.b * uin;
        u *= sigma;
        let xv = lincomb(
            n,
            &[(b[12] * c6, b6), (b[10] * c4, b4), (b[8] * c2, &p.b2)],
            0.0,
        );
        let mut v = b6 * xv;
        v *= c6;
        add_scaled(&mut v, b[6] * c6, b6);
        add_scaled(&mut v, b[4] * c4, b4);
        add_scaled(&mut v, b[2] * c2, &p.b2);
        for i in 0..n {
            v[(i, i)] += b[0];
        }
        (u, v)
    } else {
        let mut uterms: Vec<(f64, &DMatrix<f64>)> = vec![(b[3] * c2, &p.b2)];
        let mut vterms: Vec<(f64, &DMatrix<f64>)> = vec![(b[2] * c2, &p.b2)];
        if m >= 5 {
            need(&p.b4)?;
            let b4 = p.b4.as_ref().unwrap();
            uterms.push((b[5] * c4, b4));
            vterms.push((b[4] * c4, b4));
        }
        if m >= 7 {
            need(&p.b6)?;
            let b6 = p.b6.as_ref().unwrap();
            uterms.push((b[7] * c6, b6));
            vterms.push((b[6] * c6, b6));
        }
        if m >= 9 {
            need(&p.b8)?;
            let b8 = p.b8.as_ref().unwrap();
            uterms.push((b[9] * c8, b8));
            vterms.push((b[8] * c8, b8));
        }
        let uin = lincomb(n, &uterms, b[1]);
        let mut u = &p.b * uin;
        u *= sigma;
        let v = lincomb(n, &vterms, b[0]);
        (u, v)
    };
    let num = &v + &u;
    let den = v - u;
    let mut r = den
        .lu()
        .solve(&num)
        .ok_or_else(|| ExactError::Numerical("singular Pade denominator".into()))?;
    for _ in 0..s {
        r = &r * &r;
    }
    Ok(r)
}

fn check_square(a: &DMatrix<f64>) -> Result<usize, ExactError> {
    let (r, c) = a.shape();
    if r != c {
        return Err(ExactError::Numerical(format!(
            "matrix is {r} x {c}, not square"
        )));
    }
    if r > MAX_DIM {
        return Err(ExactError::TooLarge { n: r });
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(ExactError::NonFinite);
    }
    Ok(r)
}

/// `exp(A)` by scaling and squaring with Padé approximants of degree 3, 5, 7,
/// 9 or 13 chosen from `‖A‖₁` (Higham 2005, Algorithm 2.3, with the `θ_m`
/// thresholds of Table 2.3: 1.50e-2, 2.54e-1, 9.50e-1, 2.10, 5.37).
///
/// For `‖A‖₁ ≤ θ_m` (`m ≤ 9`) no scaling is done; otherwise `A` is scaled by
/// `2^{-s}` so that `‖A/2^s‖₁ ≤ θ₁₃`, `r₁₃` is evaluated and squared `s` times.
/// Cost about `(2π_m + 8/3 + 2s) n³` flops with `π_m` = 2, 3, 4, 5, 6 matrix
/// products. Errors: non-square, `n > 4000`, non-finite entries.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, ExactError> {
    let n = check_square(a)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let (m, _) = pade_degree_and_scaling(norm1(a));
    let p = Powers::new(a.clone(), m, false);
    exp_from_powers(&p, 1.0)
}

// ---------------------------------------------------------------------------
// Error-free transformations (Dekker 1971; Ogita, Rump & Oishi 2005)
// ---------------------------------------------------------------------------

#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let h = c - (c - a);
    (h, a - h)
}

#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// A double-double number `hi + lo` (unnormalised; `|lo| ≪ |hi|` in practice).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

const TWO_PI_HI: f64 = std::f64::consts::TAU;
const TWO_PI_LO: f64 = 2.449_293_598_294_706_4e-16;

/// `exp(λ t)` for a double-double `λ`: `λ_hi t` is split exactly, the small
/// remainder enters to first order.
#[inline]
fn exp_dd(lam: Dd, t: f64) -> f64 {
    let (p, e) = two_prod(lam.hi, t);
    let d = e + lam.lo * t;
    p.exp() * (1.0 + d)
}

/// `(sin νt, cos νt)` with `νt` formed exactly and reduced modulo `2π` in
/// double-double arithmetic.
#[inline]
fn sin_cos_dd(nu: Dd, t: f64) -> (f64, f64) {
    let (p, e) = two_prod(nu.hi, t);
    let e2 = e + nu.lo * t;
    let k = (p / TWO_PI_HI).round();
    let (m, me) = two_prod(k, TWO_PI_HI);
    let theta = (((p - m) - me) - k * TWO_PI_LO) + e2;
    theta.sin_cos()
}

// ---------------------------------------------------------------------------
// Small complex helpers
// ---------------------------------------------------------------------------

type C64 = Complex<f64>;

#[inline]
fn cabs1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// `a / b` by Smith's algorithm (no intermediate over/underflow of `|b|²`).
#[inline]
fn cdiv(a: C64, b: C64) -> C64 {
    if b.re.abs() >= b.im.abs() {
        let r = b.im / b.re;
        let d = b.re + b.im * r;
        C64::new((a.re + a.im * r) / d, (a.im - a.re * r) / d)
    } else {
        let r = b.re / b.im;
        let d = b.re * r + b.im;
        C64::new((a.re * r + a.im) / d, (a.im * r - a.re) / d)
    }
}

/// Replace a pivot smaller than `smin` by `smin` (LAPACK xTREVC/xLALN2 style).
#[inline]
fn guard(p: C64, smin: f64) -> C64 {
    if cabs1(p) < smin {
        C64::new(smin, 0.0)
    } else {
        p
    }
}

/// Solve the complex 2×2 system `M z = r` by Gaussian elimination with
/// complete pivoting, perturbing tiny pivots to `smin`.
fn solve2(m: [[C64; 2]; 2], r: [C64; 2], smin: f64) -> [C64; 2] {
    // Find the largest entry.
    let mut best = (0usize, 0usize);
    for i in 0..2 {
        for j in 0..2 {
            if cabs1(m[i][j]) > cabs1(m[best.0][best.1]) {
                best = (i, j);
            }
        }
    }
    let (pi, pj) = best;
    let (oi, oj) = (1 - pi, 1 - pj);
    let piv = guard(m[pi][pj], smin);
    let l = cdiv(m[oi][pj], piv);
    let u22 = guard(m[oi][oj] - l * m[pi][oj], smin);
    let r2 = r[oi] - l * r[pi];
    let z_oj = cdiv(r2, u22);
    let z_pj = cdiv(r[pi] - m[pi][oj] * z_oj, piv);
    let mut z = [C64::new(0.0, 0.0); 2];
    z[pj] = z_pj;
    z[oj] = z_oj;
    z
}

#[derive(Debug)]
struct ExpmRep {
    powers: Powers,
    /// `D J D⁻¹ = rho · B` with `rho` a power of two and `‖B‖₁ ≤ 1`.
    rho: f64,
    y0: DVector<f64>,
    /// `D = diag(2^scale_i)`, the balancing of `J` ([`balance`]).
    scale: Vec<i32>,
}

/// `x 2^e` without overflowing an intermediate power of two.
fn ldexp(x: f64, e: i32) -> f64 {
    let mut x = x;
    let mut e = e;
    while e != 0 {
        let step = e.clamp(-1000, 1000);
        x *= 2f64.powi(step);
        e -= step;
    }
    x
}

/// Balancing by a diagonal similarity of powers of two, `B = D J D⁻¹` with
/// `D = diag(2^k_i)` (Osborne's iteration as in LAPACK's `xGEBAL` scaling step,
/// Parlett & Reinsch 1969): each index in turn has the off-diagonal norms of its
/// row and column equalized. Exact in floating point.
///
/// Scaling and squaring loses a strongly non-normal `J` such as
/// `[[-1, 1e20], [0, -1]]`: `‖J‖` of 1e20 needs 67 squarings of an `r(2⁻⁶⁷ J)`
/// whose diagonal `e^{-2⁻⁶⁷}` rounds to 1, so the decay `e^{-t}` is lost (the
/// exact solution came out as 2e21 for the true `1e20/e`). Balanced, `B =
/// [[-1, 1], [0, -1]]` needs none. `xGEBAL` leaves a row or column whose
/// off-diagonal part is zero (a triangular J) alone; here such a norm is
/// floored at the largest diagonal entry, so that a coupling is scaled down to
/// the size of the rates it couples and no further (it stays an O(1) part of
/// B, neither lost nor dominant).
pub fn balance(j: &DMatrix<f64>) -> (DMatrix<f64>, Vec<i32>) {
    let n = j.nrows();
    let mut b = j.clone();
    let mut k = vec![0i32; n];
    let diag = (0..n).fold(0.0f64, |m, i| m.max(j[(i, i)].abs()));
    let floor = if diag > 0.0 {
        diag
    } else {
        // No diagonal: the smallest nonzero off-diagonal entry sets the scale.
        j.iter()
            .filter(|v| **v != 0.0)
            .fold(f64::INFINITY, |m, v| m.min(v.abs()))
    };
    if !floor.is_finite() || n < 2 {
        return (b, k);
    }
    for _ in 0..200 {
        let mut changed = false;
        for i in 0..n {
            let c = (0..n)
                .filter(|&r| r != i)
                .map(|r| b[(r, i)].abs())
                .sum::<f64>();
            let r = (0..n)
                .filter(|&c| c != i)
                .map(|c| b[(i, c)].abs())
                .sum::<f64>();
            if c == 0.0 && r == 0.0 {
                continue;
            }
            let (ce, re) = (c.max(floor), r.max(floor));
            // f = 2^e with c f ~ r / f.
            let e = ((re / ce).log2() / 2.0).round() as i32;
            if e == 0 {
                continue;
            }
            let f = ldexp(1.0, e);
            if ce * f + re / f >= 0.95 * (ce + re) {
                continue;
            }
            // Column i times f, row i divided by f: B = D J D^-1 with d_i = 2^-e ... kept as
            // exponents of D, so that the scaled entries stay exact.
            for r in 0..n {
                if r != i {
                    b[(r, i)] = ldexp(b[(r, i)], e);
                    b[(i, r)] = ldexp(b[(i, r)], -e);
                }
            }
            k[i] -= e;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    (b, k)
}

#[derive(Debug)]
enum Rep {
    Eigen(EigenRep),
    Expm(Box<ExpmRep>),
}

impl fmt::Debug for Powers {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Powers {{ n: {}, norm1: {} }}", self.n(), self.norm1)
    }
}

/// The exact solution `y(t) = exp(tJ) y₀` of `y' = J y`, `y(0) = y₀`, for any
/// real `n × n` matrix `J` and any real `t` (positive or negative).
///
/// Method (see the module documentation): the real Schur form of `J` gives a
/// real modal basis `W` (eigenvectors by back-substitution, conjugate pairs
/// as real 2-column blocks) with refined double-double eigenvalues; if
/// `κ₁(W) ≤` [`EIGEN_COND_MAX`] (`1e6`) the solution is `W exp(tΛ) W⁻¹ y₀`
/// (`"eigen"`, `2n²` flops per evaluation), otherwise each evaluation computes
/// `expm(tJ) y₀` by Higham's (2005) scaling and squaring (`"expm"`, `O(n³)`),
/// reusing the powers `J², J⁴, J⁶, J⁸` computed once (Moler & Van Loan 2003).
#[derive(Debug)]
pub struct LinearExact {
    n: usize,
    rep: Rep,
    cond: f64,
}

impl LinearExact {
    /// Chooses once how to evaluate:
    /// - `"eigen"` when `J` is diagonalizable with a well-conditioned
    ///   eigenvector matrix: `κ₁(W) = ‖W‖₁‖W⁻¹‖₁ ≤ 1e6` for the unit-column
    ///   modal matrix `W` (`κ₂(W) = κ₂(V)` for the complex eigenvector matrix
    ///   `V`). Cost of `new`: real Schur (~`25n³`), back-substitution, `W = QX`,
    ///   LU inverse and the compensated residual (~`17n³`).
    /// - `"expm"` otherwise (defective, clustered non-normal, ill-conditioned
    ///   eigenvectors, or QR non-convergence).
    ///
    /// Errors: `J` not square or `y0.len() != n` (`Numerical`), `n > 4000`
    /// (`TooLarge`), non-finite entries (`NonFinite`).
    pub fn new(j: &DMatrix<f64>, y0: &[f64]) -> Result<LinearExact, ExactError> {
        Self::with_cond_max(j, y0, EIGEN_COND_MAX)
    }

    /// As [`LinearExact::new`] with a different threshold on `κ₁(W)` for the
    /// `"eigen"` strategy (`0` forces `"expm"`; the modal error grows like
    /// `u·κ`, so values above `1e6` trade accuracy for speed).
    pub fn with_cond_max(
        j: &DMatrix<f64>,
        y0: &[f64],
        cond_max: f64,
    ) -> Result<LinearExact, ExactError> {
        let n = check_square(j)?;
        if y0.len() != n {
            return Err(ExactError::Numerical(format!(
                "y0 has length {} but J is {n} x {n}",
                y0.len()
            )));
        }
        if y0.iter().any(|v| !v.is_finite()) {
            return Err(ExactError::NonFinite);
        }
        if n == 0 {
            return Ok(LinearExact {
                n,
                rep: Rep::Eigen(EigenRep {
                    w: DMatrix::zeros(0, 0),
                    modes: vec![],
                }),
                cond: 1.0,
            });
        }
        let cond = match try_eigen(j, y0, cond_max) {
            EigenAttempt::Ok(rep, cond) => {
                return Ok(LinearExact {
                    n,
                    rep: Rep::Eigen(rep),
                    cond,
                });
            }
            EigenAttempt::Rejected(cond) => cond,
        };
        // exp(tJ) = D^-1 exp(t B) D with B = D J D^-1 balanced (exact: D is powers of two).
        let (jb, scale) = balance(j);
        let nj = norm1(&jb);
        let rho = if nj > 0.0 {
            2f64.powi(nj.log2().ceil() as i32)
        } else {
            1.0
        };
        let b = jb * (1.0 / rho);
        let powers = Powers::new(b, 13, true);
        Ok(LinearExact {
            n,
            rep: Rep::Expm(Box::new(ExpmRep {
                powers,
                rho,
                y0: DVector::from_column_slice(y0),
                scale,
            })),
            cond,
        })
    }

    /// `"eigen"` or `"expm"`.
    pub fn strategy(&self) -> &'static str {
        match self.rep {
            Rep::Eigen(_) => "eigen",
            Rep::Expm(_) => "expm",
        }
    }

    /// Dimension `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The 1-norm condition estimate of the modal matrix that decided the
    /// strategy (`∞` when `J` is numerically defective or QR failed).
    pub fn eigen_condition(&self) -> f64 {
        self.cond
    }

    /// Cost per evaluation in floating-point operations, for a work budget.
    ///
    /// `"eigen"`: `2n² + 4n` plus 40 flops per mode for `exp`/`sin`/`cos`.
    /// `"expm"`: the degree-13 cost with 10 squarings (`‖tJ‖₁ ≈ 5.5e3`):
    /// `(6 + 2/3 + 2 + 2·10) n³ + 2n²`; use [`LinearExact::flops_per_eval_at`]
    /// for the exact count at a given `t`.
    pub fn flops_per_eval(&self) -> f64 {
        match &self.rep {
            Rep::Eigen(e) => {
                let n = self.n as f64;
                2.0 * n * n + 4.0 * n + 40.0 * e.modes.len() as f64
            }
            Rep::Expm(_) => Self::expm_flops(self.n, 13, 10),
        }
    }

    /// Cost of one evaluation at time `t` (equal to
    /// [`LinearExact::flops_per_eval`] for `"eigen"`).
    pub fn flops_per_eval_at(&self, t: f64) -> f64 {
        match &self.rep {
            Rep::Eigen(_) => self.flops_per_eval(),
            Rep::Expm(x) => {
                let (m, s) = pade_degree_and_scaling((t * x.rho).abs() * x.powers.norm1);
                Self::expm_flops(self.n, m, s)
            }
        }
    }

    fn expm_flops(n: usize, m: usize, s: i32) -> f64 {
        let n = n as f64;
        let products = if m == 13 { 3.0 } else { 1.0 };
        let combos = if m == 13 { 14.0 } else { m as f64 + 1.0 };
        (2.0 * products + 2.0 / 3.0 + 2.0 + 2.0 * s as f64) * n * n * n
            + (combos * 2.0 + 2.0) * n * n
    }

    /// Writes `y(t)` into `out` (`out.len()` must equal `n`; panics otherwise).
    /// A non-finite `t` gives NaN.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.n, "output length must equal the dimension");
        if !t.is_finite() {
            out.fill(f64::NAN);
            return;
        }
        match &self.rep {
            Rep::Eigen(e) => eval_eigen(e, t, out),
            Rep::Expm(x) => match exp_from_powers(&x.powers, t * x.rho) {
                Ok(m) => {
                    // y_i = sum_j exp(tB)_ij 2^(k_j - k_i) y0_j.
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = (0..self.n)
                            .map(|j| ldexp(m[(i, j)] * x.y0[j], x.scale[j] - x.scale[i]))
                            .sum();
                    }
                }
                Err(_) => out.fill(f64::NAN),
            },
        }
    }
}

fn eval_eigen(e: &EigenRep, t: f64, out: &mut [f64]) {
    let n = out.len();
    let mut s = vec![0.0; n];
    for mode in &e.modes {
        match *mode {
            Mode::Real { col, lam, c } => {
                if c != 0.0 {
                    s[col] = c * exp_dd(lam, t);
                }
            }
            Mode::Pair {
                col,
                mu,
                nu,
                c1,
                c2,
            } => {
                if c1 != 0.0 || c2 != 0.0 {
                    let a = exp_dd(mu, t);
                    let (sn, cs) = sin_cos_dd(nu, t);
                    s[col] = a * (cs * c1 + sn * c2);
                    s[col + 1] = a * (cs * c2 - sn * c1);
                }
            }
        }
    }
    out.fill(0.0);
    let ws = e.w.as_slice();
    for (k, &sk) in s.iter().enumerate() {
        if sk == 0.0 {
            continue;
        }
        let col = &ws[k * n..(k + 1) * n];
        for (o, &wv) in out.iter_mut().zip(col) {
            *o += wv * sk;
        }
    }
}

#[cfg(test)]
mod tests;
