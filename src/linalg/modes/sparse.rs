//! The search for a few extreme modes of sparse `(K, M)` ([`sparse_extreme_modes`]): the checks
//! of its input, the choice and moves of the shift, the iteration of the Lanczos process with
//! its convergence test, and the extraction of the modes (or a dense solve for a small problem).

use super::dense::dense_modes;
use super::factor::SparseFactor;
use super::lanczos::{Lanczos, Ritz, dot};
use super::operator::{Mass, Operator};
use super::types::{Modes, Which, relative_residual};
use super::{
    EigenError, LANCZOS_MAX_OPERATOR_APPLICATIONS, LANCZOS_MAX_RESHIFTS, LANCZOS_MAX_RESTARTS,
    PSD_TOL, SPARSE_DENSE_FALLBACK_N, SYM_TOL,
};
use crate::linalg::csr::Csr;

/// Orders Ritz indices best-first for `which`.
fn wanted_order(op: &Operator, ritz: &Ritz, which: Which) -> Vec<usize> {
    let lam: Vec<f64> = ritz.theta.iter().map(|&t| op.lambda(t)).collect();
    let mut idx: Vec<usize> = (0..ritz.theta.len()).collect();
    match which {
        Which::Softest => idx.sort_by(|&x, &y| lam[x].total_cmp(&lam[y])),
        Which::Stiffest => idx.sort_by(|&x, &y| lam[y].total_cmp(&lam[x])),
    }
    idx
}

/// `count` extreme modes at one end of the spectrum of sparse (K, M). `Which::Stiffest` =
/// largest omega2, `Which::Softest` = smallest.
///
/// # Method
/// Block Lanczos in the `M`-inner product with full (twice-is-enough classical Gram–Schmidt)
/// reorthogonalisation against the whole Krylov basis and thick restarts (Saad §6.3, §6.7;
/// Parlett ch. 13; Wu & Simon 2000), applied to a shift-and-invert operator whose wanted
/// eigenvalues are the largest (Saad §8.5, Parlett §15.8, Ericsson & Ruhe 1980):
///
/// * `Softest`: `T = (K + σM)⁻¹ M`, `θ = 1/(ω² + σ)`, with a sparse Cholesky of `K + σM`.
///   `σ₀ = 1e-8 · max_i kᵢᵢ/mᵢᵢ > 0`, so a singular positive semi-definite `K` (rigid-body
///   modes, `ω² = 0`) is fine; if Cholesky still fails, `σ` is multiplied by 100 (three times)
///   before `K` is declared indefinite.
/// * `Stiffest`: `T = (τM − K)⁻¹ M`, `θ = 1/(τ − ω²)`, with a Cholesky of `τM − K`, where
///   `τ₀ = (1 + 1e-8) ·` the Gershgorin bound of `M^{-1/2} K M^{-1/2}` (`> ω²_max`, so
///   `τM − K` is positive definite). For a non-diagonal `M`, the bound `‖K‖∞ / λ_min(M)` uses
///   the Gershgorin lower bound of `M` when `M` is strictly diagonally dominant; otherwise the
///   iteration starts as plain Lanczos on `T = M⁻¹ K` (Cholesky of `M`) and switches to
///   shift-invert at the first restart whose top Ritz value `θ̂₁` and residual `ρ₁` give a
///   `τ = θ̂₁ + max(ideal, 2ρ₁)` for which `τM − K` passes Cholesky.
/// * Adaptive shift: at a restart (unless the wanted pairs are already at relative residual
///   `< 1e-6`), when the Ritz estimates show the shift is far from the wanted group (distance
///   above 8× the ideal `max(½ spread of the wanted, ⅕ distance to the next, 1e-10 · scale)`) or
///   extremely close (below 1e-4×), the shift is moved to the ideal distance and the operator
///   refactored, and Lanczos restarts from the best Ritz vectors (at most
///   [`LANCZOS_MAX_RESHIFTS`] times). A shift that moves *into* the spectrum's gap (above 0
///   for `Softest`, i.e. `σ < 0`, when the softest `ω²` are far from 0; closer to `ω²_max` for
///   `Stiffest`) keeps twice the Ritz error bound from the extreme estimate and is only
///   accepted when the Cholesky of the shifted matrix succeeds, which proves that the shift is
///   still outside the spectrum (else the distance is multiplied by 8, three tries).
///
/// Block size `b = clamp(count, 2, 8)` (so doubly degenerate modes such as those of a square
/// grid are found), basis of at most `max(2·count + 6b, 40)` vectors, of which
/// `count + (cap − 2b − count)/2` Ritz vectors are kept at each restart. A Ritz pair is
/// converged when its Lanczos residual is below `0.1 · tol · |θ|`; then the true residual
/// (see [`Modes`]) of every returned pair is computed and must be `≤ tol`, otherwise the inner
/// tolerance is tightened (×0.01, down to 1e-15) and the iteration continues. Caps:
/// [`LANCZOS_MAX_OPERATOR_APPLICATIONS`] vector applications of `T` and
/// [`LANCZOS_MAX_RESTARTS`] restarts, after which `NoConvergence` is returned. `ω²` is the
/// Rayleigh quotient `φᵀKφ / φᵀMφ` of the final `M`-normalised vector.
///
/// Small problems (`n ≤` [`SPARSE_DENSE_FALLBACK_N`], or a basis not much smaller than `n`)
/// are solved densely with [`dense_modes`]. `count` is clamped to `n`. The result is in
/// ascending `ω²` for both ends.
///
/// # Errors
/// Malformed, non-square or mismatched matrices, non-symmetric `K`/`M`, non-finite entries or
/// `tol` (must be finite and `> 0`), `M` not positive definite (diagonal entry `≤ 0`, or
/// Cholesky of a non-diagonal `M` fails), `K` not positive semi-definite (a diagonal entry or a
/// computed `ω²` below `−PSD_TOL ·` scale, or `K + σM` not factorable), too large a factor,
/// no convergence.
pub fn sparse_extreme_modes(
    k: &Csr,
    m: &Csr,
    count: usize,
    which: Which,
    tol: f64,
) -> Result<Modes, EigenError> {
    check_input(k, m, tol)?;
    let n = k.rows;
    let count = count.min(n);
    if count == 0 {
        return Ok(Modes::empty());
    }
    let (md, scale) = check_diagonals(k, m)?;

    let b = count.clamp(2, 8);
    let cap = (2 * count + 6 * b).max(40);
    if n <= SPARSE_DENSE_FALLBACK_N || 3 * cap >= n {
        return sparse_via_dense(k, m, count, which, tol);
    }
    let keep = count + (cap - 2 * b - count) / 2;

    let m_diagonal = m.is_diagonal();
    let mass = if m_diagonal {
        Mass::Diagonal(md.clone())
    } else {
        Mass::General(m)
    };
    let m_factor = if m_diagonal {
        None
    } else {
        match SparseFactor::cholesky(m)? {
            Some(f) => Some(f),
            None => {
                return Err(EigenError::NotPositiveDefinite {
                    what: "M is not positive definite: its sparse Cholesky factorization failed"
                        .into(),
                });
            }
        }
    };
    // The Cholesky of a non-diagonal M proved it positive definite; only Stiffest may use it.
    let m_factor = if which == Which::Stiffest {
        m_factor
    } else {
        None
    };
    let k_norm = k.inf_norm();
    let m_norm = m.inf_norm();

    let op = match which {
        Which::Softest => softest_operator(k, m, scale)?,
        Which::Stiffest => stiffest_operator(k, m, &md, m_diagonal, m_factor, scale, k_norm)?,
    };
    let search = Search {
        k,
        m,
        mass,
        count,
        which,
        tol,
        scale,
        k_norm,
        m_norm,
    };
    search.iterate(op, Lanczos::new(n, b, cap, keep))
}

/// The checks of the matrices' shapes and symmetry, and of `tol`.
fn check_input(k: &Csr, m: &Csr, tol: f64) -> Result<(), EigenError> {
    k.validate("K")?;
    m.validate("M")?;
    if k.rows != k.cols {
        return Err(EigenError::NotSymmetric {
            what: format!("K is {} x {}, not square", k.rows, k.cols),
        });
    }
    if m.rows != m.cols {
        return Err(EigenError::NotSymmetric {
            what: format!("M is {} x {}, not square", m.rows, m.cols),
        });
    }
    if k.rows != m.rows {
        return Err(EigenError::NotSymmetric {
            what: format!("K is {0} x {0} but M is {1} x {1}", k.rows, m.rows),
        });
    }
    for (name, a) in [("K", k), ("M", m)] {
        if let Some((i, j, aij, aji)) = a.first_asymmetry(SYM_TOL) {
            return Err(EigenError::NotSymmetric {
                what: format!(
                    "{name} is not symmetric: {name}[{i}][{j}] = {aij} but {name}[{j}][{i}] = {aji}"
                ),
            });
        }
    }
    if !(tol.is_finite() && tol > 0.0) {
        return Err(EigenError::NonFinite {
            what: format!("tol = {tol} (must be a finite number > 0)"),
        });
    }
    Ok(())
}

/// The diagonal of `M` (every entry must be positive) and the scale `max_i k_ii / m_ii` (1 when
/// it is not positive), after checking that no diagonal entry of `K` is negative.
fn check_diagonals(k: &Csr, m: &Csr) -> Result<(Vec<f64>, f64), EigenError> {
    let md = m.diagonal_entries();
    if let Some(i) = md.iter().position(|&d| d <= 0.0) {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "M[{i}][{i}] = {}, but every diagonal mass entry must be > 0",
                md[i]
            ),
        });
    }
    let kd = k.diagonal_entries();
    let scale = kd
        .iter()
        .zip(&md)
        .map(|(a, b)| a / b)
        .fold(0.0f64, f64::max);
    let scale = if scale > 0.0 { scale } else { 1.0 };
    if let Some(i) = kd
        .iter()
        .zip(&md)
        .position(|(&d, &mi)| d < -PSD_TOL * scale * mi)
    {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "K is not positive semi-definite: K[{i}][{i}] = {} < 0",
                kd[i]
            ),
        });
    }
    Ok((md, scale))
}

/// `T = (K + sigma M)^-1 M` for the softest modes, `sigma` from `1e-8 scale` up by factors of
/// 100 until `K + sigma M` passes Cholesky.
fn softest_operator<'a>(k: &'a Csr, m: &'a Csr, scale: f64) -> Result<Operator<'a>, EigenError> {
    let mut sigma = 1e-8 * scale;
    let mut found = None;
    for _ in 0..4 {
        if let Some(f) = SparseFactor::cholesky(&k.add_scaled(1.0, m, sigma))? {
            found = Some(f);
            break;
        }
        sigma *= 100.0;
    }
    match found {
        Some(factor) => Ok(Operator::Softest { sigma, factor }),
        None => Err(EigenError::NotPositiveDefinite {
            what: format!(
                "K is not positive semi-definite: K + sigma M is not positive definite even for sigma = {:.3e}",
                sigma / 100.0
            ),
        }),
    }
}

/// `T = (tau M - K)^-1 M` for the stiffest modes, `tau` just above the Gershgorin bound of
/// `M^-1/2 K M^-1/2` (raised by 1% until `tau M - K` passes Cholesky); without a bound, plain
/// Lanczos on `M^-1 K` with the Cholesky `m_factor` of `M`.
fn stiffest_operator<'a>(
    k: &'a Csr,
    m: &'a Csr,
    md: &[f64],
    m_diagonal: bool,
    m_factor: Option<SparseFactor>,
    scale: f64,
    k_norm: f64,
) -> Result<Operator<'a>, EigenError> {
    let bound = gershgorin_bound(k, m, md, m_diagonal, k_norm);
    let mut chosen = None;
    if bound.is_finite() {
        // K = 0 gives bound = 0: any positive shift works, take the scale.
        let mut tau = if bound > 0.0 {
            bound * (1.0 + 1e-8)
        } else {
            scale
        };
        for _ in 0..4 {
            if let Some(f) = SparseFactor::cholesky(&m.add_scaled(tau, k, -1.0))? {
                chosen = Some(Operator::Stiffest { tau, factor: f });
                break;
            }
            tau *= 1.01;
        }
    }
    match chosen {
        Some(op) => Ok(op),
        None => {
            let Some(mf) = m_factor else {
                return Err(EigenError::NotPositiveDefinite {
                    what: "tau M - K is not positive definite above the Gershgorin bound of M^-1/2 K M^-1/2".into(),
                });
            };
            Ok(Operator::Plain { k, m_factor: mf })
        }
    }
}

/// The Gershgorin bound of `M^-1/2 K M^-1/2` (`> omega^2_max`): for a diagonal `M` directly,
/// else `||K|| / lambda_min(M)` with the Gershgorin lower bound of `M` (NaN when that is not
/// positive).
fn gershgorin_bound(k: &Csr, m: &Csr, md: &[f64], m_diagonal: bool, k_norm: f64) -> f64 {
    let n = k.rows;
    if m_diagonal {
        let sq: Vec<f64> = md.iter().map(|d| d.sqrt()).collect();
        (0..n)
            .map(|i| {
                (k.indptr[i]..k.indptr[i + 1])
                    .map(|p| k.values[p].abs() / (sq[i] * sq[k.indices[p]]))
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    } else {
        let low = (0..n)
            .map(|i| {
                (m.indptr[i]..m.indptr[i + 1])
                    .map(|p| {
                        if m.indices[p] == i {
                            m.values[p]
                        } else {
                            -m.values[p].abs()
                        }
                    })
                    .sum::<f64>()
            })
            .fold(f64::INFINITY, f64::min);
        if low > 0.0 { k_norm / low } else { f64::NAN }
    }
}

/// What the Lanczos iteration of [`sparse_extreme_modes`] searches: `count` modes of `(K, M)` at
/// the end `which`, to relative residual `tol`.
struct Search<'a> {
    k: &'a Csr,
    m: &'a Csr,
    mass: Mass<'a>,
    count: usize,
    which: Which,
    tol: f64,
    scale: f64,
    k_norm: f64,
    m_norm: f64,
}

impl<'a> Search<'a> {
    /// The iteration: steps of the Lanczos process `lz` with `op`, a thick restart (or a move
    /// of the shift) whenever the basis is full, and at each step the convergence test of the
    /// wanted Ritz pairs, first by their Lanczos residuals, then by their true ones.
    fn iterate(&self, mut op: Operator<'a>, mut lz: Lanczos) -> Result<Modes, EigenError> {
        let (count, which, tol, cap) = (self.count, self.which, self.tol, lz.cap);
        let mass = &self.mass;
        lz.start(mass, 0);
        let mut tol_inner = (0.1 * tol).max(1e-15);
        let mut reshifts = 0;
        let mut final_attempts = 0;
        let mut last_resid = f64::INFINITY;
        loop {
            self.check_caps(&lz, last_resid)?;
            let chunk = lz.b.min(lz.s - lz.a).max(1);
            if lz.s + chunk <= cap && lz.s == lz.a {
                // Nothing pending: the basis spans an invariant subspace; continue from a random vector.
                lz.random_column(0);
                lz.append(mass, 1, false);
                if lz.s == lz.a {
                    return Err(self.fail(&lz, last_resid, "Krylov basis exhausted"));
                }
                continue;
            }
            if lz.s + chunk > cap {
                self.full_basis(&mut lz, &mut op, &mut reshifts)?;
                continue;
            }
            lz.step(&mut op, mass);
            if lz.a < count {
                continue;
            }
            let ritz = lz.ritz();
            let order = wanted_order(&op, &ritz, which);
            let wanted = &order[..count];
            let worst = wanted
                .iter()
                .map(|&i| ritz.rho[i] / ritz.theta[i].abs().max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max);
            last_resid = worst;
            if worst.is_nan() || worst > tol_inner {
                continue;
            }
            // Converged in the Lanczos sense: check the true residuals.
            let modes = finalize(
                &mut lz,
                &ritz,
                wanted,
                self.k,
                mass,
                self.k_norm,
                self.m_norm,
            );
            let worst_true = modes.residuals.iter().fold(0.0f64, |a, &r| a.max(r));
            last_resid = worst_true;
            if worst_true <= tol {
                return check_psd(modes, self.scale).map(|mut modes| {
                    zero_rounding_csr(&mut modes, self.k, self.k_norm);
                    modes
                });
            }
            final_attempts += 1;
            if final_attempts > 4 || tol_inner <= 1e-15 {
                return Err(self.fail(
                    &lz,
                    worst_true,
                    &format!("true relative residual {worst_true:.3e} above tol = {tol:.1e}"),
                ));
            }
            tol_inner = (tol_inner * 0.01).max(1e-15);
        }
    }

    /// `NoConvergence` once the caps on operator applications and restarts are reached.
    fn check_caps(&self, lz: &Lanczos, last_resid: f64) -> Result<(), EigenError> {
        if lz.ops >= LANCZOS_MAX_OPERATOR_APPLICATIONS {
            return Err(self.fail(
                lz,
                last_resid,
                &format!(
                    "cap of {LANCZOS_MAX_OPERATOR_APPLICATIONS} operator applications reached"
                ),
            ));
        }
        if lz.restarts >= LANCZOS_MAX_RESTARTS {
            return Err(self.fail(
                lz,
                last_resid,
                &format!("cap of {LANCZOS_MAX_RESTARTS} restarts reached"),
            ));
        }
        Ok(())
    }

    /// The basis is full: move the shift (and start again from the best Ritz vectors) when
    /// [`try_reshift`] finds a better one, else restart thick.
    fn full_basis(
        &self,
        lz: &mut Lanczos,
        op: &mut Operator<'a>,
        reshifts: &mut usize,
    ) -> Result<(), EigenError> {
        let count = self.count;
        let ritz = lz.ritz();
        let order = wanted_order(op, &ritz, self.which);
        if *reshifts < LANCZOS_MAX_RESHIFTS
            && lz.a > count
            && let Some(new_op) = try_reshift(op, &ritz, &order, count, self.scale, self.k, self.m)?
        {
            *op = new_op;
            *reshifts += 1;
            let bb = lz.b.min(order.len());
            let mut idx: Vec<usize> = order[..bb].to_vec();
            // Fold the remaining wanted Ritz vectors into the last start column.
            let extra: Vec<usize> = order[bb..count.max(bb).min(order.len())].to_vec();
            idx.extend(extra.iter().copied());
            lz.ritz_vectors(&ritz, &idx);
            let nn = lz.n;
            lz.w[..bb * nn].copy_from_slice(&lz.z[..bb * nn]);
            for e in 0..extra.len() {
                for i in 0..nn {
                    lz.w[(bb - 1) * nn + i] += lz.z[(bb + e) * nn + i];
                }
            }
            lz.start(&self.mass, bb);
            return Ok(());
        }
        lz.restart(&ritz, &order);
        Ok(())
    }

    /// `NoConvergence` of the search, after `lz.ops` operator applications.
    fn fail(&self, lz: &Lanczos, resid: f64, what: &str) -> EigenError {
        EigenError::NoConvergence {
            what: format!(
                "sparse Lanczos for the {} {} modes of n = {} ({what})",
                self.count,
                if self.which == Which::Softest {
                    "softest"
                } else {
                    "stiffest"
                },
                self.k.rows
            ),
            iterations: lz.ops,
            residual: resid,
        }
    }
}

/// Decides whether to move the shift; returns the new operator (already factored).
fn try_reshift<'a>(
    op: &Operator<'a>,
    ritz: &Ritz,
    order: &[usize],
    count: usize,
    scale: f64,
    k: &'a Csr,
    m: &'a Csr,
) -> Result<Option<Operator<'a>>, EigenError> {
    let lam = |i: usize| op.lambda(ritz.theta[order[i]]);
    let worst = order[..count]
        .iter()
        .map(|&i| ritz.rho[i] / ritz.theta[i].abs().max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    if worst < 1e-6 {
        return Ok(None); // nearly converged: keep going
    }
    let (l1, lc, lnext) = (lam(0), lam(count - 1), lam(count));
    if !(l1.is_finite() && lc.is_finite() && lnext.is_finite()) {
        return Ok(None);
    }
    let floor = 1e-10 * scale;
    let ideal = (0.5 * (lc - l1).abs())
        .max(0.2 * (lnext - l1).abs())
        .max(floor);
    // Distance from the shift to the nearest wanted estimate.
    let dist = match op {
        // Plain Lanczos: switch to shift-invert as soon as a safe shift is known.
        Operator::Plain { .. } => f64::INFINITY,
        Operator::Softest { sigma, .. } => l1 + sigma,
        Operator::Stiffest { tau, .. } => tau - l1,
    };
    let too_far = dist > 8.0 * ideal;
    let too_close = dist < 1e-4 * ideal;
    if !(too_far || too_close) {
        return Ok(None);
    }
    let useful = |new_dist: f64| {
        if too_far {
            new_dist < 0.25 * dist
        } else {
            new_dist > 4.0 * dist
        }
    };
    match op {
        Operator::Softest { .. } if l1 + floor <= ideal => {
            // The ideal shift -sigma is at or below 0: K + sigma M is positive definite.
            let new_sigma = (ideal - l1).max(floor);
            if !useful(new_sigma + l1) {
                return Ok(None);
            }
            Ok(
                SparseFactor::cholesky(&k.add_scaled(1.0, m, new_sigma))?.map(|factor| {
                    Operator::Softest {
                        sigma: new_sigma,
                        factor,
                    }
                }),
            )
        }
        Operator::Softest { .. } => {
            // The spectrum starts well above 0: move the shift -sigma into (0, omega2_min),
            // keeping twice the Ritz error bound below the lowest estimate; success of the
            // Cholesky of K + sigma M proves -sigma < omega2_min.
            let err = op.lambda_error(ritz.theta[order[0]], ritz.rho[order[0]]);
            if !err.is_finite() {
                return Ok(None);
            }
            let mut delta = ideal.max(2.0 * err);
            for _ in 0..3 {
                if !useful(delta) {
                    return Ok(None);
                }
                let new_sigma = delta - l1;
                if let Some(factor) = SparseFactor::cholesky(&k.add_scaled(1.0, m, new_sigma))? {
                    return Ok(Some(Operator::Softest {
                        sigma: new_sigma,
                        factor,
                    }));
                }
                delta *= 8.0;
            }
            Ok(None)
        }
        _ => {
            let err = op.lambda_error(ritz.theta[order[0]], ritz.rho[order[0]]);
            if !err.is_finite() {
                return Ok(None);
            }
            let mut delta = ideal.max(2.0 * err);
            for _ in 0..3 {
                if !useful(delta) {
                    return Ok(None);
                }
                let new_tau = l1 + delta;
                // Success of the Cholesky proves new_tau M - K > 0, i.e. new_tau > omega2_max.
                if let Some(factor) = SparseFactor::cholesky(&m.add_scaled(new_tau, k, -1.0))? {
                    return Ok(Some(Operator::Stiffest {
                        tau: new_tau,
                        factor,
                    }));
                }
                delta *= 8.0;
            }
            Ok(None)
        }
    }
}

/// Forms the wanted Ritz vectors, `M`-normalises them, and computes Rayleigh quotients and
/// true residuals; ascending `ω²`.
fn finalize(
    lz: &mut Lanczos,
    ritz: &Ritz,
    wanted: &[usize],
    k: &Csr,
    mass: &Mass,
    k_norm: f64,
    m_norm: f64,
) -> Modes {
    let n = lz.n;
    lz.ritz_vectors(ritz, wanted);
    let mut kphi = vec![0.0; n];
    let mut mphi = vec![0.0; n];
    let mut out: Vec<(f64, Vec<f64>, f64)> = Vec::with_capacity(wanted.len());
    for c in 0..wanted.len() {
        let mut phi = lz.z[c * n..(c + 1) * n].to_vec();
        mass.apply(&phi, &mut mphi);
        let nrm = dot(&phi, &mphi).max(f64::MIN_POSITIVE).sqrt();
        for x in &mut phi {
            *x /= nrm;
        }
        for x in &mut mphi {
            *x /= nrm;
        }
        k.matvec(&phi, &mut kphi);
        let w2 = dot(&phi, &kphi) / dot(&phi, &mphi);
        let r = kphi
            .iter()
            .zip(&mphi)
            .map(|(a, b)| (a - w2 * b) * (a - w2 * b))
            .sum::<f64>()
            .sqrt();
        let res = relative_residual(r, k_norm, m_norm, w2, dot(&phi, &phi).sqrt());
        out.push((w2, phi, res));
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut modes = Modes::empty();
    for (w2, phi, res) in out {
        modes.omega2.push(w2);
        modes.vectors.push(phi);
        modes.residuals.push(res);
    }
    modes
}

/// [`crate::linalg::free::zero_rounding_modes`] on the modes of a sparse K.
fn zero_rounding_csr(modes: &mut Modes, k: &Csr, k_norm: f64) {
    let row_nnz = (0..k.rows)
        .map(|i| k.indptr[i + 1] - k.indptr[i])
        .max()
        .unwrap_or(0);
    let vectors = &modes.vectors;
    crate::linalg::free::zero_rounding_modes(
        &mut modes.omega2,
        k.rows,
        row_nnz,
        k_norm,
        |i, j| vectors[j][i],
        |x, y| {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = (k.indptr[i]..k.indptr[i + 1])
                    .map(|p| k.values[p].abs() * x[k.indices[p]])
                    .sum();
            }
        },
    );
}

fn check_psd(mut modes: Modes, scale: f64) -> Result<Modes, EigenError> {
    if let Some(&w) = modes.omega2.first()
        && w < -PSD_TOL * scale
    {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "K is not positive semi-definite: it has the eigenvalue omega^2 = {w:.6e} < 0"
            ),
        });
    }
    for w in &mut modes.omega2 {
        if *w < 0.0 {
            *w = 0.0;
        }
    }
    Ok(modes)
}

fn sparse_via_dense(
    k: &Csr,
    m: &Csr,
    count: usize,
    which: Which,
    tol: f64,
) -> Result<Modes, EigenError> {
    let n = k.rows;
    let dense = |a: &Csr| {
        let mut d = vec![0.0; n * n];
        for i in 0..n {
            for p in a.indptr[i]..a.indptr[i + 1] {
                d[i * n + a.indices[p]] = a.values[p];
            }
        }
        d
    };
    let all = dense_modes(n, &dense(k), &dense(m), true)?;
    let range = match which {
        Which::Softest => 0..count,
        Which::Stiffest => n - count..n,
    };
    let modes = Modes {
        omega2: all.omega2[range.clone()].to_vec(),
        vectors: all.vectors[range.clone()].to_vec(),
        residuals: all.residuals[range].to_vec(),
    };
    let worst = modes.residuals.iter().fold(0.0f64, |a, &r| a.max(r));
    if worst > tol {
        return Err(EigenError::NoConvergence {
            what: format!("dense eigensolver used for n = {n}: residual above tol = {tol:.1e}"),
            iterations: 0,
            residual: worst,
        });
    }
    Ok(modes)
}
