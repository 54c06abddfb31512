//! The full one-step map of a system, probed through the method's own stepper in
//! double-double (like a mode's, see [`spectral`](super::spectral)), and its spectrum in `f64`.
//!
//! This is the second of the two ways a system's limits are measured: the modal reduction is
//! exact when the modes decouple, and the full map checks it (their agreement is reported), or
//! decides when they do not (non-proportional damping, a defective Jacobian). It is feasible for
//! small systems only: its cost grows like `n^3` per step size.
//!
//! **Second-order systems** are analysed in their modal basis ([`analyze_modal`]): the map
//! `T^-1 A T` (double-double, `T = diag(Phi / omega, Phi, Phi omega)`) has unit-size blocks
//! whatever the grading of K, splits into the modes' blocks where it decouples (each decided in
//! closed form, a free mode's rest displacement deflated exactly so that its Jordan block at 1
//! is the exact flow's), and is reduced by the Schur iteration only where modes couple. What
//! follows is the general path (first-order systems, or a basis that does not fit the map).
//!
//! The map is `m x m` (`m = 2n`, or `3n` for a scheme that carries the acceleration). Its
//! eigenvalues come from a capped real Schur iteration on the map scaled to unit size (so that
//! no balancing or iteration can overflow or loop). The carried acceleration contributes `n`
//! exact zero eigenvalues, which are deflated: the `n` of smallest modulus are left out. On the
//! unit circle, a cluster of eigenvalues (within `1e-6`) is defective (a Jordan block) when the
//! null space of `M - mu I`, with singular values below a tolerance scaled to the cluster's
//! spread, is smaller than the cluster; a cluster whose centre is real counts as real.
//!
//! **Free modes.** A free (rigid-body) mode has the Jacobian eigenvalue 0 in a Jordan block
//! (`x0 + v0 t`): its map `[[1, h], [0, 1]]` is the exact solution's own, so a defective cluster
//! at `mu = 1` is instability only where it lacks more eigenvectors than the exact flow does
//! there ([`zero_deficiency`] of the Jacobian: the algebraic multiplicity of its eigenvalue 0
//! less the geometric one, 1 per rigid mode, 2 for a nilpotent block of size three). Every consistent method maps `lambda = 0` to `mu = 1`, so this is the only unit
//! eigenvalue the exact solution's structure excuses; a defective eigenvalue anywhere else on
//! the unit circle is instability.
//!
//! **Accuracy.** The `f64` eigenvalues of a strongly non-normal map carry errors up to
//! `eps ||M|| kappa` (`kappa` the eigenvalue's condition number), which the tolerance `tol`
//! covers; an eigenvalue within `tol` of the unit circle is refined in double-double from the
//! probed map (a Newton step with its right and left eigenvectors), so that the verdict near
//! the limit is the exact map's: the limits of `[[-1, 1000], [0, -2]]` are those of its
//! diagonal (the eigenvalues of `R(hJ)` are `R(-h)` and `R(-2h)` exactly) to the bisection's
//! 1e-10.

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use super::spectral::probe_counted;
use crate::equations::AnyEquation;
use crate::error::{Error, Result};
use crate::methods::Method;
use crate::num::field as num;
use crate::real::{Dd, Real};
use crate::{with_equation, with_stepper};

/// Systems up to this many degrees of freedom get their full map analysed.
pub const FULL_MAP_MAX: usize = 32;
/// Eigenvalues up to this far outside the unit circle in `f64` (beyond its tolerance) are
/// refined in double-double before they count as growth: near a free mode's Jordan block the
/// `f64` eigenvalues of neutral modes are off by more than the tolerance.
pub const REFINE_ABOVE: f64 = 1e-6;

/// The spectrum of a full map.
#[derive(Clone, Debug)]
pub struct FullMap {
    pub eigenvalues: Vec<Complex<f64>>,
    pub radius: f64,
    pub defective_unit: bool,
    pub tol: f64,
    pub matrix: DMatrix<f64>,
    /// The verdicts (stable, monotone) of the modal analysis, when it decided
    /// ([`analyze_modal`]).
    pub modal: Option<(bool, bool)>,
}

impl FullMap {
    /// A map with an entry that is not finite: its radius is infinite and it decides nothing
    /// more.
    fn overflowed(matrix: DMatrix<f64>) -> FullMap {
        FullMap {
            eigenvalues: vec![],
            radius: f64::INFINITY,
            defective_unit: false,
            tol: 0.0,
            matrix,
            modal: None,
        }
    }

    pub fn is_stable(&self) -> bool {
        if let Some((stable, _)) = self.modal {
            return stable;
        }
        self.radius.is_finite() && self.radius <= 1.0 + self.tol && !self.defective_unit
    }

    /// Every eigenvalue real (clusters with a real centre count) in [0, 1].
    pub fn is_monotone(&self) -> bool {
        if let Some((_, monotone)) = self.modal {
            return monotone;
        }
        if !self.is_stable() {
            return false;
        }
        let e = &self.eigenvalues;
        e.iter().all(|z| {
            let real = z.im.abs() <= 1e-7 * z.norm().max(1e-300)
                || z.norm() < 1e-10
                || e.iter()
                    .any(|w| (w - z.conj()).norm() <= 1e-6 && z.im.abs() <= 1e-6 && w != z);
            real && z.re >= -self.tol && z.re <= 1.0 + self.tol
        })
    }
}

/// Probe the full map of `method` on `eq` at step `dt`, in double-double; None when the step
/// cannot be taken (a singular Newton matrix).
pub fn full_map(method: &Method, eq: &AnyEquation, dt: f64) -> Result<Option<FullMap>> {
    full_map_with(method, eq, dt, free_blocks(eq))
}

/// The deficiency of the eigenvalue 0 of `eq`'s Jacobian ([`zero_deficiency`]): how many
/// eigenvectors the exact flow itself lacks at 1, which a method's map may lack too (see the
/// module documentation).
pub fn free_blocks(eq: &AnyEquation) -> usize {
    eq.jacobian_matrix().map_or(0, |j| zero_deficiency(&j))
}

/// [`full_map`] with the exact flow's deficiency `free` at 1 given.
pub fn full_map_with(
    method: &Method,
    eq: &AnyEquation,
    dt: f64,
    free: usize,
) -> Result<Option<FullMap>> {
    with_equation!(eq, e => {
        let st = method.stepper::<_, Dd>(e)?;
        with_stepper!(st, st => match probe_counted(e, &mut st, dt) {
            Ok((a, m, cached, counts)) => {
                let explicit = counts.linear_solves == 0 && counts.factorizations == 0;
                let f: Vec<f64> = a.iter().map(|v| v.to_f64()).collect();
                let scaled = dt * eq.rate().unwrap_or(1.0);
                if let AnyEquation::System(sys) = eq
                    && let Some(basis) = modal_basis(sys)
                    && let Some(map) = analyze_modal(
                        DMatrix::from_row_slice(m, m, &f),
                        &a,
                        &basis,
                        dt,
                        scaled,
                        cached,
                        explicit,
                    )
                {
                    return Ok(Some(map));
                }
                Ok(Some(analyze_full_dd(
                    DMatrix::from_row_slice(m, m, &f),
                    Some((&a, scaled)),
                    cached,
                    free,
                )?))
            }
            Err(_) => Ok(None),
        })
    })
}

/// The deficiency (algebraic less geometric multiplicity) of the eigenvalue 0 of `j` (see
/// [`crate::linalg::free::zero_structure`]): for a system, one per free mode that `D` leaves
/// undamped.
pub fn zero_deficiency(j: &DMatrix<f64>) -> usize {
    crate::linalg::free::zero_structure(j).1
}

/// Eigenvalues and structure of a full map with `cached` structural zeros (no free modes, no
/// double-double refinement).
pub fn analyze_full(a: DMatrix<f64>, cached: usize) -> Result<FullMap> {
    analyze_full_dd(a, None, cached, 0)
}

/// Eigenvalues and structure of a full map `a` (`dd`: the same map in double-double, row
/// major, and the scaled step it was probed at, to refine eigenvalues near the unit circle)
/// with `cached` structural zeros and `free` Jordan blocks at 1 that the exact flow has too.
pub fn analyze_full_dd(
    a: DMatrix<f64>,
    dd: Option<(&[Dd], f64)>,
    cached: usize,
    free: usize,
) -> Result<FullMap> {
    let m = a.nrows();
    if a.iter().any(|v| !v.is_finite()) {
        return Ok(FullMap::overflowed(a));
    }
    let mut eig = map_eigenvalues(&a).ok_or_else(|| {
        Error::Numerical(format!(
            "the Schur iteration did not converge on the {m} x {m} one-step map"
        ))
    })?;
    // Deflate the carried zeros: the `cached` eigenvalues of smallest modulus.
    eig.sort_by(|p, q| p.norm().total_cmp(&q.norm()));
    let eig: Vec<Complex<f64>> = eig.into_iter().skip(cached.min(m)).collect();
    let tol = 1e-12 * (1.0 + a.amax()).powi(2).min(1e6);
    let unit = unit_circle(&a, &eig, tol, free);
    // The radius over the eigenvalues that decide: a free cluster at 1 by its centre (its
    // members split by sqrt(eps) in f64), an eigenvalue within `tol` of the unit circle by its
    // double-double refinement.
    let mut radius = unit.free_centre.map_or(0.0, |c| c.norm());
    for (i, z) in eig.iter().enumerate() {
        if unit.free_members.contains(&i) {
            continue;
        }
        let r = z.norm();
        let refined = match dd {
            Some((dd, scaled)) if r >= 1.0 - tol && r <= 1.0 + tol.max(REFINE_ABOVE) => {
                refine(&a, dd, scaled, *z)
            }
            _ => None,
        };
        radius = radius.max(match refined {
            // Decided in double-double: just above 1 is unstable, within the bound is 1.
            Some((excess, bound)) if excess > bound => 1.0 + tol * 2.0 + excess,
            Some(_) => r.min(1.0),
            None => r,
        });
    }
    let defective_unit = unit.defective;
    Ok(FullMap {
        eigenvalues: eig,
        radius,
        defective_unit,
        tol,
        matrix: a,
        modal: None,
    })
}

/// The eigenvalues of a finite square map. The map is first split into its irreducible
/// diagonal blocks (the strongly connected components of its nonzero pattern: in their
/// topological order the matrix is block triangular, so its eigenvalues are theirs): a system
/// whose modes decouple in the coordinates (`diag(1e13, 1, 4)`) gives one block per mode, and
/// no block carries another's scale, which left the Schur iteration unconverged on graded maps.
/// Each block is divided by its largest entry, balanced (Parlett-Reinsch, powers of two) and
/// reduced by a capped real Schur iteration; when that does not converge, unbalanced and then
/// transposed (the same eigenvalues) before giving up (None).
fn map_eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let m = a.nrows();
    // reach[i][j]: j is reachable from i through nonzero entries (reflexive).
    let mut reach = vec![vec![false; m]; m];
    for i in 0..m {
        for j in 0..m {
            reach[i][j] = i == j || a[(i, j)] != 0.0;
        }
    }
    for k in 0..m {
        let via = reach[k].clone();
        for row in reach.iter_mut() {
            if row[k] {
                for (r, &v) in row.iter_mut().zip(&via) {
                    *r |= v;
                }
            }
        }
    }
    let mut done = vec![false; m];
    let mut eig = Vec::with_capacity(m);
    for i in 0..m {
        if done[i] {
            continue;
        }
        let block: Vec<usize> = (0..m).filter(|&j| reach[i][j] && reach[j][i]).collect();
        for &j in &block {
            done[j] = true;
        }
        let sub = DMatrix::from_fn(block.len(), block.len(), |r, c| a[(block[r], block[c])]);
        eig.extend(block_eigenvalues(&sub)?);
    }
    Some(eig)
}

fn block_eigenvalues(b: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let m = b.nrows();
    if m == 1 {
        return Some(vec![Complex::new(b[(0, 0)], 0.0)]);
    }
    let scale = b.amax().max(f64::MIN_POSITIVE);
    let unit = b / scale;
    let schur = |x: DMatrix<f64>| {
        nalgebra::Schur::try_new(x, f64::EPSILON, 100 * m + 1000)
            .map(|s| s.complex_eigenvalues().iter().map(|z| z * scale).collect())
    };
    let mut balanced = unit.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    schur(balanced).or_else(|| schur(unit.clone())).or_else(|| {
        let mut t = unit.transpose();
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut t);
        schur(t)
    })
}

/// `|mu| - 1` of the eigenvalue near `mu` of the map (`dd` in double-double, row major), by a
/// Newton step `mu + y^H (M - mu I) x / (y^H x)` with its right and left eigenvectors `x`, `y`
/// (inverse iteration in `f64`) and the residual formed in double-double; with a bound on its
/// error. None when the eigenvalue is too ill-conditioned to refine (a Jordan block).
///
/// The bound is the probe's own rounding, `4096 u (1 + s)^2 max(1, max|M|)` at scaled step `s`
/// as for a mode's map (docs/limits.md), times the eigenvalue's condition number, plus the
/// Newton step's second-order term.
fn refine(a: &DMatrix<f64>, dd: &[Dd], scaled: f64, mu: Complex<f64>) -> Option<(f64, f64)> {
    type C = Complex<f64>;
    let n = a.nrows();
    if dd.len() != n * n {
        return None;
    }
    let shift = mu + C::new(1.0, 1.0) * (1e-10 * mu.norm().max(1.0) * a.amax().max(1.0));
    let s = DMatrix::from_fn(n, n, |r, c| {
        C::new(a[(r, c)], 0.0) - if r == c { shift } else { C::new(0.0, 0.0) }
    });
    let iterate = |m: DMatrix<C>| -> Option<nalgebra::DVector<C>> {
        let lu = m.lu();
        // A start without symmetry: a constant vector is a free chain's rigid mode, orthogonal
        // to every other mode.
        let mut x = nalgebra::DVector::from_fn(n, |i, _| {
            let t = i as f64 + 1.0;
            C::new((0.7 * t).sin() + 1.3, (1.9 * t).cos())
        });
        for _ in 0..3 {
            x = lu.solve(&x)?;
            let norm = x.norm();
            if !norm.is_finite() || norm == 0.0 {
                return None;
            }
            x /= C::new(norm, 0.0);
        }
        Some(x)
    };
    let x = iterate(s.clone())?;
    let y = iterate(s.adjoint())?;
    let yx = y.dotc(&x);
    let kappa = 1.0 / yx.norm();
    if !kappa.is_finite() || kappa > 1e10 {
        return None;
    }
    // r = (M - mu I) x in double-double.
    let (mr, mi) = (Dd::from_f64(mu.re), Dd::from_f64(mu.im));
    let r: nalgebra::DVector<C> = nalgebra::DVector::from_fn(n, |i, _| {
        let (mut re, mut im) = (Dd::zero(), Dd::zero());
        for k in 0..n {
            let m = dd[i * n + k];
            re += m * Dd::from_f64(x[k].re);
            im += m * Dd::from_f64(x[k].im);
        }
        let (xr, xi) = (Dd::from_f64(x[i].re), Dd::from_f64(x[i].im));
        re -= mr * xr - mi * xi;
        im -= mr * xi + mi * xr;
        C::new(re.to_f64(), im.to_f64())
    });
    let delta = y.dotc(&r) / yx;
    if !delta.re.is_finite() || !delta.im.is_finite() {
        return None;
    }
    let re = Dd::from_f64(mu.re) + Dd::from_f64(delta.re);
    let im = Dd::from_f64(mu.im) + Dd::from_f64(delta.im);
    let g = (re * re + im * im - Dd::one()).to_f64();
    let excess = g / (1.0 + (1.0 + g).max(0.0).sqrt());
    let rounding = 4096.0 * Dd::EPS * (1.0 + scaled).powi(2) * a.amax().max(1.0);
    let bound = rounding * kappa + 10.0 * kappa * delta.norm_sqr();
    Some((excess, bound))
}

/// What the unit circle holds: a defective cluster the exact flow does not have, and the
/// accepted free cluster at 1 (its members' indices and its centre).
struct UnitCircle {
    defective: bool,
    free_members: Vec<usize>,
    free_centre: Option<Complex<f64>>,
}

fn unit_circle(a: &DMatrix<f64>, eig: &[Complex<f64>], tol: f64, free: usize) -> UnitCircle {
    let mut out = UnitCircle {
        defective: false,
        free_members: Vec::new(),
        free_centre: None,
    };
    let n = a.nrows();
    let scale = a.amax().max(1.0);
    // A Jordan block `[[1, h], [0, 1]]` splits by about `sqrt(eps h)` in `f64`; a block of
    // size b by `(eps h)^(1/b)`, and the exact flow's blocks at 1 have size at most `free + 1`
    // (a nilpotent block of size three splits by about 6e-6 at h = 1).
    let width = if free >= 2 {
        let b = (free + 1) as f64;
        1e-6f64.max(8.0 * (f64::EPSILON * scale).powf(1.0 / b))
    } else {
        1e-6f64.max(2e-7 * scale.sqrt())
    };
    let index: Vec<usize> = (0..eig.len())
        .filter(|&i| (eig[i].norm() - 1.0).abs() <= width)
        .collect();
    let near: Vec<Complex<f64>> = index.iter().map(|&i| eig[i]).collect();
    let mut used = vec![false; near.len()];
    for i in 0..near.len() {
        if used[i] {
            continue;
        }
        let members: Vec<usize> = (i..near.len())
            .filter(|&j| !used[j] && (near[j] - near[i]).norm() <= width)
            .collect();
        for &j in &members {
            used[j] = true;
        }
        if members.len() < 2 {
            continue;
        }
        let mu = members.iter().map(|&j| near[j]).sum::<Complex<f64>>() / members.len() as f64;
        if (mu.norm() - 1.0).abs() > tol.max(1e-9) {
            continue;
        }
        let spread = members
            .iter()
            .map(|&j| (near[j] - mu).norm())
            .fold(0.0, f64::max);
        let shifted = DMatrix::from_fn(n, n, |r, c| {
            Complex::new(a[(r, c)], 0.0) - if r == c { mu } else { Complex::new(0.0, 0.0) }
        });
        let Some(sv) = crate::linalg::singular_values(&shifted) else {
            // An iteration that does not converge decides nothing: no Jordan block claimed.
            continue;
        };
        let small = sv
            .iter()
            .filter(|&&s| s <= (100.0 * spread).max(1e-9 * scale))
            .count();
        // At 1, the exact flow's own Jordan blocks (free modes) are no instability.
        let at_one = (mu - 1.0).norm() <= width;
        let allowed = if at_one { free } else { 0 };
        if small + allowed < members.len() {
            out.defective = true;
        } else if at_one && small < members.len() {
            out.free_members = members.iter().map(|&j| index[j]).collect();
            out.free_centre = Some(mu);
        }
    }
    out
}

/// The undamped modes of a second-order system, `Phi` (M-orthonormal columns) and `omega`.
pub struct ModalBasis {
    /// `phi[j]` is mode j's vector.
    pub phi: Vec<Vec<f64>>,
    pub omega: Vec<f64>,
}

/// A mode whose `omega^2` is below this fraction of its local stiffness is free (see
/// [`modal_basis`]).
pub const FREE_OMEGA2: f64 = 1e-10;

/// The modal basis of `sys`: its decomposition's when the modes decouple, else the undamped
/// modes of `(K, M)` (Jacobi's method on a graded spectrum, see [`dense_modes`]). None when
/// they cannot be computed (the general path decides then).
///
/// [`dense_modes`]: crate::linalg::modes::dense_modes
pub fn modal_basis(sys: &crate::equations::SecondOrder) -> Option<ModalBasis> {
    use crate::equations::system::Decomposition;
    let n = sys.n;
    let (omega2, phi) = match &sys.decomposition {
        Decomposition::Full { omega2, phi, .. } if phi.len() == n => (omega2.clone(), phi.clone()),
        _ => {
            let modes = crate::linalg::modes::dense_modes(
                n,
                &sys.k.to_dense(),
                &sys.mass.to_matrix().to_dense(),
                true,
            )
            .ok()?;
            (modes.omega2, modes.vectors)
        }
    };
    if phi.len() != n || phi.iter().any(|p| p.len() != n) || omega2.len() != n {
        return None;
    }
    // A free mode's omega^2 is rounding: about eps times the stiffness where the mode lives,
    // `phi^T diag(K) phi` (the eigensolver's relative accuracy is to that local scale, not
    // to the stiffest mode's), so it is zero when below FREE_OMEGA2 of it.
    let k = sys.k.to_dense();
    let omega: Vec<f64> = omega2
        .iter()
        .zip(&phi)
        .map(|(&w2, p)| {
            let local: f64 = (0..n).map(|i| p[i] * p[i] * k[i * n + i].abs()).sum();
            if w2 <= FREE_OMEGA2 * local || w2 <= 0.0 {
                0.0
            } else {
                w2.sqrt()
            }
        })
        .collect();
    if omega
        .iter()
        .chain(phi.iter().flatten())
        .any(|v| !v.is_finite())
    {
        return None;
    }
    Some(ModalBasis { phi, omega })
}

/// Off-diagonal blocks of the modal map whose products `|B_ij| |B_ji|` (largest entries, relative
/// to the blocks' sizes) are at most this are dropped: that moves an eigenvalue by at most its
/// square root, 1e-12 (for coincident eigenvalues; by the product over the gap for separated
/// ones). The modal vectors' own rounding (`eps` in `Phi`) couples the blocks at about 1e-13
/// and 1e-15 (the product 1e-28): an exact similarity, which moves no eigenvalue.
pub const MODAL_COUPLING: f64 = 1e-24;

/// The spectrum of the full map `a` (`dd`: the same in double-double, row major) of a
/// second-order system in its modal basis, `B = T^-1 A T` with `T = diag(Phi C^-1, Phi, Phi C)`
/// over the blocks `x`, `v` (and the carried `a`), `C = diag(omega_i)` (`1 / h` for a free mode),
/// formed in double-double (`T^-1` by an LU of `Phi`, so that `B` is similar to the probed map,
/// not only close to it). In these coordinates every mode's block is of unit size whatever the
/// grading of K (`omega` from 1 to 1e10 gives map entries from 1e-10 to 1e10 in `x, v`), and
/// with `D = 0` or proportional damping the map is block diagonal: its spectrum is the union of
/// the modes' blocks, each solved in closed form in double-double (the roots of its
/// characteristic polynomial; a carried acceleration's exact zero deflated from the cubic).
/// A free mode's block is the exact flow's `[[1, h], [0, 1]]`, whose double root 1 is the
/// exact solution's own polynomial growth: its radius is 1, not a defect. Modes that the map
/// couples (non-proportional damping) are solved together: their block is reduced by the real
/// Schur iteration after deflating the free modes' displacements (exact eigenvectors for the
/// eigenvalue 1: a rigid displacement at rest stays), and its radius near 1 refined in
/// double-double. None when the basis does not fit the map (the general path decides).
fn analyze_modal(
    a: DMatrix<f64>,
    dd: &[Dd],
    basis: &ModalBasis,
    h: f64,
    scaled: f64,
    cached: usize,
    explicit: bool,
) -> Option<FullMap> {
    let m = a.nrows();
    let n = basis.omega.len();
    if n == 0 || m % n != 0 || dd.len() != m * m || !(h > 0.0 && h.is_finite()) {
        return None;
    }
    let blocks = m / n;
    // A carried acceleration is one exact zero per mode, or (the generalized-alpha family)
    // none: each mode's block is then a full cubic.
    if !(blocks == 2 || blocks == 3) || !(cached == (blocks - 2) * n || cached == 0) {
        return None;
    }
    let per_mode = cached / n;
    if a.iter().any(|v| !v.is_finite()) {
        return Some(FullMap::overflowed(a));
    }
    let bdd = modal_map(dd, basis, h, m, blocks)?;
    let bf = DMatrix::from_fn(m, m, |r, k| bdd[r * m + k].to_f64());
    let size = mode_sizes(&bf, n, blocks);
    // The probe's own rounding (as for a mode's map at the system's scaled step): coupling
    // at that level is noise, as large as the rounding of the blocks themselves.
    let noise = |i: usize| super::spectral::entry_rounding(Dd::EPS, scaled, size[i], explicit);
    // The probe's rounding in its own coordinates, `u (1 + s)^2 max|A|`, moves a product of
    // couplings by its square whatever the diagonal scaling (which cancels in the product).
    let probe_noise =
        n as f64 * super::spectral::entry_rounding(Dd::EPS, scaled, a.amax().max(1.0), explicit);
    // The modes the map couples: union of pairs whose coupling is above rounding.
    let mut group = coupled_groups(&bf, n, blocks, &size, noise, probe_noise);
    let tol = 1e-12
        * (1.0 + size.iter().fold(0.0f64, |x, &v| x.max(v)))
            .powi(2)
            .min(1e6);
    let mut eig = Vec::with_capacity(m);
    let mut radius = 0.0f64;
    let (mut stable, mut monotone) = (true, true);
    let mut done = vec![false; n];
    for i in 0..n {
        if done[i] {
            continue;
        }
        let r = root(&mut group, i);
        let modes: Vec<usize> = (0..n).filter(|&j| root(&mut group, j) == r).collect();
        for &j in &modes {
            done[j] = true;
        }
        let idx: Vec<usize> = (0..blocks)
            .flat_map(|b| modes.iter().map(move |&j| b * n + j))
            .collect();
        if modes.len() == 1 && basis.omega[i] == 0.0 && per_mode == blocks - 2 {
            // A free mode: a displacement at rest stays (see `free_mode_block`).
            let bound = noise(i).max(probe_noise) * blocks as f64;
            if let Some((ok, mono, mu)) = free_mode_block(&bdd, m, &idx, blocks, bound, tol) {
                stable &= ok;
                monotone &= mono;
                radius = radius.max(1.0f64.max(mu.abs()));
                eig.extend([Complex::new(1.0, 0.0), Complex::new(mu, 0.0)]);
                continue;
            }
        }
        if modes.len() == 1 {
            // One mode: its block is the mode's own map, decided in closed form.
            let bref = &bdd;
            let block: Vec<Dd> = idx
                .iter()
                .flat_map(|&r| idx.iter().map(move |&k| bref[r * m + k]))
                .collect();
            let (ok, mono, r, eigenvalues) = single_mode_block(
                &block,
                blocks,
                per_mode,
                scaled,
                explicit,
                basis.omega[i] == 0.0,
                tol,
            );
            stable &= ok;
            monotone &= mono;
            radius = radius.max(r);
            eig.extend(eigenvalues);
            continue;
        }
        let free: Vec<usize> = modes
            .iter()
            .enumerate()
            .filter(|&(_, &j)| basis.omega[j] == 0.0)
            .map(|(p, _)| p)
            .collect();
        let gtol = tol.max(modes.iter().map(|&j| noise(j)).fold(0.0, f64::max));
        let (roots, rho) = coupled_block_roots(&bdd, m, &idx, &free, per_mode, scaled, gtol)?;
        radius = radius.max(rho);
        stable &= rho.is_finite() && rho <= 1.0 + gtol;
        monotone &= roots.iter().all(|z| {
            let real = z.im.abs() <= 1e-7 * z.norm().max(1e-300) || z.norm() < 1e-10;
            real && z.re >= -gtol && z.re <= 1.0 + gtol
        });
        eig.extend(roots);
    }
    Some(FullMap {
        eigenvalues: eig,
        radius,
        defective_unit: false,
        tol,
        matrix: a,
        modal: Some((stable, stable && monotone)),
    })
}

/// `B = T^-1 A T` in double-double (row major, `m x m`, `blocks` blocks of the modes) of the map
/// `dd`: `Y = A T`, then each row block of `Y` solved with `Phi` and scaled. None when `Phi` is
/// singular or `B` not finite.
fn modal_map(dd: &[Dd], basis: &ModalBasis, h: f64, m: usize, blocks: usize) -> Option<Vec<Dd>> {
    let n = basis.omega.len();
    let c: Vec<f64> = basis
        .omega
        .iter()
        .map(|&w| if w > 0.0 { w } else { 1.0 / h })
        .collect();
    // Column scale of coordinate (block b, mode j): x = Phi q / c, v = Phi v, a = Phi a c.
    let scale = |b: usize, j: usize| match b {
        0 => 1.0 / c[j],
        1 => 1.0,
        _ => c[j],
    };
    let phi = |k: usize, j: usize| basis.phi[j][k];
    // Y = A T in double-double.
    let mut y = vec![Dd::zero(); m * m];
    for r in 0..m {
        for b in 0..blocks {
            for j in 0..n {
                let mut s = Dd::zero();
                for k in 0..n {
                    let p = phi(k, j);
                    if p != 0.0 {
                        s += dd[r * m + b * n + k] * Dd::from_f64(p);
                    }
                }
                y[r * m + b * n + j] = s * Dd::from_f64(scale(b, j));
            }
        }
    }
    // B = T^-1 Y: each row block solved with Phi, then scaled.
    let mut lu = crate::linalg::DenseLu::<Dd>::new(n);
    for i in 0..n {
        for k in 0..n {
            lu.matrix_mut()[i * n + k] = Dd::from_f64(phi(i, k));
        }
    }
    lu.factor().ok()?;
    let mut bdd = vec![Dd::zero(); m * m];
    let mut col = vec![Dd::zero(); n];
    for b in 0..blocks {
        for cidx in 0..m {
            for i in 0..n {
                col[i] = y[(b * n + i) * m + cidx];
            }
            lu.solve(&mut col);
            for i in 0..n {
                bdd[(b * n + i) * m + cidx] = col[i] / Dd::from_f64(scale(b, i));
            }
        }
    }
    if bdd.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some(bdd)
}

/// The size of each mode's block of the modal map `bf`: its largest entry, at least 1.
fn mode_sizes(bf: &DMatrix<f64>, n: usize, blocks: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let mut s = 1.0f64;
            for p in 0..blocks {
                for q in 0..blocks {
                    s = s.max(bf[(p * n + i, q * n + i)].abs());
                }
            }
            s
        })
        .collect()
}

/// The root of mode `i` in the union-find forest `g` (halving its path).
fn root(g: &mut [usize], mut i: usize) -> usize {
    while g[i] != i {
        g[i] = g[g[i]];
        i = g[i];
    }
    i
}

/// The modes the map `bf` couples: union of the pairs whose coupling is above rounding (the
/// modes' `size`, their rounding `noise` and the probe's `probe_noise`); a forest for [`root`].
fn coupled_groups(
    bf: &DMatrix<f64>,
    n: usize,
    blocks: usize,
    size: &[f64],
    noise: impl Fn(usize) -> f64,
    probe_noise: f64,
) -> Vec<usize> {
    let coupling = |i: usize, j: usize| {
        let mut s = 0.0f64;
        for p in 0..blocks {
            for q in 0..blocks {
                s = s.max(bf[(p * n + i, q * n + j)].abs());
            }
        }
        s
    };
    let mut group: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in i + 1..n {
            let floor = (MODAL_COUPLING * size[i] * size[j])
                .max(noise(i) * noise(j))
                .max(probe_noise * probe_noise);
            if coupling(i, j) * coupling(j, i) > floor {
                let (ri, rj) = (root(&mut group, i), root(&mut group, j));
                group[ri] = rj;
            }
        }
    }
    group
}

/// The block of a free mode (rows and columns `idx` of `bdd`), when its displacement column is
/// near `e_q`: its stability, monotonicity and velocity eigenvalue `mu` (the other is 1).
///
/// A free mode: a displacement at rest stays (the column of q is e_q: structural,
/// as the force and velocity are zero every stage of every method sees the same
/// state), so its block is triangular after that eigenvector, and the other
/// eigenvalue is the velocity's (with a carried acceleration, the trace of the
/// trailing 2 x 2 less its carried zero). Undamped, both are 1 in a Jordan block:
/// the exact flow's own `x0 + v0 t`, no instability. The column is not required to
/// be e_q to the probe's rounding bound: at scaled steps of 1e7 an implicit stage's
/// solve (a Newton matrix of condition `h^2 ||K||` = 1e14) leaves 1e-6 in it, while
/// the velocity's entry stays at 1e-11; only a column far from it (a wrong basis)
/// is refused.
fn free_mode_block(
    bdd: &[Dd],
    m: usize,
    idx: &[usize],
    blocks: usize,
    bound: f64,
    tol: f64,
) -> Option<(bool, bool, f64)> {
    let e = |r: usize, k: usize| bdd[idx[r] * m + idx[k]];
    let fixed =
        (e(0, 0) - Dd::one()).to_f64().abs() <= 0.5 && (1..blocks).all(|r| e(r, 0).is_finite());
    if !fixed {
        return None;
    }
    let mu = if blocks == 2 {
        e(1, 1)
    } else {
        e(1, 1) + e(2, 2)
    };
    let excess = (mu.abs() - Dd::one()).to_f64();
    let ok = mu.is_finite() && excess <= bound.max(tol);
    let mu = mu.to_f64();
    Some((ok, ok && mu >= -bound.max(tol), mu))
}

/// One mode's `block`: the mode's own map, decided in closed form; its stability,
/// monotonicity, radius and eigenvalues (a `free` mode's double root 1 in a Jordan block is
/// the exact flow's `x0 + v0 t`).
fn single_mode_block(
    block: &[Dd],
    blocks: usize,
    cached: usize,
    scaled: f64,
    explicit: bool,
    free: bool,
    tol: f64,
) -> (bool, bool, f64, Vec<Complex<f64>>) {
    let map = super::spectral::analyze(block, blocks, cached, scaled, false, explicit);
    let mut ok = map.is_stable();
    // A free mode's double root 1 in a Jordan block is the exact flow's `x0 + v0 t`.
    if !ok
        && free
        && map.double
        && map.radius.is_finite()
        && map.excess.abs() <= map.tol.max(tol)
        && map.eigenvalues.iter().all(|z| (z.re - 1.0).abs() <= 1e-6)
    {
        ok = true;
    }
    let monotone = ok && map.real && map.eigenvalues.iter().all(|z| z.re >= -map.tol);
    (ok, monotone, 1.0 + map.excess.max(-1.0), map.eigenvalues)
}

/// The eigenvalues of a block of coupled modes (rows and columns `idx` of `b`), with their
/// largest modulus: the displacements of the free modes (`free`, positions in the block's
/// `x` part) are exact eigenvectors for 1 and deflated (their columns are unit vectors to
/// rounding: checked), the rest reduced by the real Schur iteration, `per_mode` carried zeros
/// per mode left out, and a modulus near 1 refined in double-double.
fn coupled_block_roots(
    b: &[Dd],
    m: usize,
    idx: &[usize],
    free: &[usize],
    per_mode: usize,
    scaled: f64,
    tol: f64,
) -> Option<(Vec<Complex<f64>>, f64)> {
    let g = idx.len();
    let mut keep: Vec<usize> = (0..g).collect();
    let mut roots = Vec::new();
    for &f in free {
        let unit = (0..g).all(|r| {
            let v = b[idx[r] * m + idx[f]].to_f64();
            let want = if r == f { 1.0 } else { 0.0 };
            (v - want).abs() <= 1e-6
        });
        if unit {
            keep.retain(|&k| k != f);
            roots.push(Complex::new(1.0, 0.0));
        }
    }
    let k = keep.len();
    let sub_dd: Vec<Dd> = (0..k * k)
        .map(|p| b[idx[keep[p / k]] * m + idx[keep[p % k]]])
        .collect();
    let sub = DMatrix::from_fn(k, k, |r, c| sub_dd[r * k + c].to_f64());
    let mut eig = map_eigenvalues(&sub)?;
    eig.sort_by(|p, q| p.norm().total_cmp(&q.norm()));
    let modes = g / (per_mode + 2);
    let eig: Vec<Complex<f64>> = eig.into_iter().skip(per_mode * modes).collect();
    let mut radius = roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
    for z in &eig {
        let r = z.norm();
        let refined = if r >= 1.0 - tol && r <= 1.0 + tol.max(REFINE_ABOVE) {
            refine(&sub, &sub_dd, scaled, *z)
        } else {
            None
        };
        radius = radius.max(match refined {
            Some((excess, bound)) if excess > bound => 1.0 + tol * 2.0 + excess,
            Some(_) => r.min(1.0),
            None => r,
        });
    }
    roots.extend(eig);
    Some((roots, radius))
}

/// The largest transient amplification of the map, `max_n ||M^n||_2` for n up to `max_n` (or
/// until the powers have decayed to 1e-3 of their peak), with the n where it occurs.
pub fn transient_growth(map: &DMatrix<f64>, max_n: usize) -> (f64, usize) {
    // A map with a non-finite entry (NaN included: `f64::max` would skip it) is unbounded.
    if map.iter().any(|v| !v.is_finite()) {
        return (f64::INFINITY, 1);
    }
    let mut p = map.clone();
    let (mut best, mut at) = (p.norm().max(0.0), 1);
    best = best.min(spectral_norm(&p));
    for n in 1..=max_n {
        if n > 1 {
            p = &p * map;
        }
        let f = p.norm();
        if !f.is_finite() || p.iter().any(|v| !v.is_finite()) {
            return (f64::INFINITY, n);
        }
        // The Frobenius norm bounds the spectral norm: only candidates get an SVD.
        if f > best {
            let s = spectral_norm(&p);
            if s > best {
                best = s;
                at = n;
            }
        }
        if n > 2 * at && f < 1e-3 * best {
            break;
        }
    }
    (best, at)
}

/// `||m||_2`; infinite when it cannot be computed (a map with non-finite entries is unbounded).
fn spectral_norm(m: &DMatrix<f64>) -> f64 {
    crate::linalg::singular_values(m).map_or(f64::INFINITY, |sv| sv.into_iter().fold(0.0, f64::max))
}

/// The transient growth of a run and of the exact flow, for a non-normal Jacobian.
#[derive(Clone, Debug, Serialize)]
pub struct TransientGrowth {
    /// The step at which the map was taken.
    #[serde(serialize_with = "num::f64")]
    pub dt: f64,
    /// `max_n ||M^n||_2` of the method's one-step map.
    #[serde(serialize_with = "num::f64")]
    pub map: f64,
    /// The power n where it occurs.
    pub at_step: usize,
    /// `max_t ||exp(tJ)||_2` of the exact flow (sampled), for comparison.
    #[serde(serialize_with = "num::opt")]
    pub exact: Option<f64>,
}

/// `max_t ||exp(t J)||_2` for t up to `t_max`: the best of 400 log-spaced samples, refined by
/// a golden-section search between its neighbours.
pub fn exact_transient_growth(j: &DMatrix<f64>, t_max: f64) -> Option<f64> {
    let n = 400;
    let lo = t_max * 1e-4;
    let at = |t: f64| -> Option<f64> {
        crate::linalg::expm::expm(&(j * t))
            .ok()
            .map(|e| spectral_norm(&e))
    };
    let ts: Vec<f64> = (0..=n)
        .map(|i| lo * (t_max / lo).powf(i as f64 / n as f64))
        .collect();
    let mut best = (1.0f64, 0usize);
    for (i, &t) in ts.iter().enumerate() {
        let g = at(t)?;
        if g > best.0 {
            best = (g, i);
        }
    }
    if best.1 == 0 {
        return Some(best.0);
    }
    let (mut a, mut b) = (ts[best.1 - 1], ts[(best.1 + 1).min(n)]);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if at(c)? > at(d)? { b = d } else { a = c }
    }
    Some(best.0.max(at(0.5 * (a + b))?))
}

/// Whether the full map of `method` on `eq` at `dt` is stable or monotone.
/// `free`: the Jordan blocks of the Jacobian at 0 ([`free_blocks`]).
pub fn holds(
    method: &Method,
    eq: &AnyEquation,
    dt: f64,
    monotone: bool,
    free: usize,
) -> Result<bool> {
    Ok(full_map_with(method, eq, dt, free)?.is_some_and(|m| {
        if monotone {
            m.is_monotone()
        } else {
            m.is_stable()
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jordan_block_on_the_unit_circle_is_defective() {
        let j = DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.0, -1.0]);
        let s = analyze_full(j, 0).unwrap();
        assert!(s.defective_unit && !s.is_stable());
        let d = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]);
        let s = analyze_full(d, 0).unwrap();
        assert!(!s.defective_unit && s.is_stable());
    }

    #[test]
    fn permutation_and_non_finite_maps_do_not_hang() {
        let p = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
        let s = analyze_full(p, 0).unwrap();
        assert!((s.radius - 1.0).abs() < 1e-12 && s.is_stable(), "{s:?}");
        let bad = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert!(!analyze_full(bad, 0).unwrap().is_stable());
        let huge = DMatrix::from_row_slice(2, 2, &[1e200, 1e-200, 0.0, 1e300]);
        assert!(!analyze_full(huge, 0).unwrap().is_stable());
    }

    #[test]
    fn transient_growth_of_a_non_normal_map() {
        // Forward Euler on J = [[-1, 100], [0, -1]] at h = 0.1: max ||M^n|| = 38.7459 at n = 9.
        let m = DMatrix::from_row_slice(2, 2, &[0.9, 10.0, 0.0, 0.9]);
        let (g, at) = transient_growth(&m, 10_000);
        assert!((g - 38.745_922_717_546_98).abs() < 1e-9, "{g}");
        assert_eq!(at, 9);
    }
}

#[cfg(test)]
mod free_tests {
    use super::*;

    /// J = [[0, I], [-K, -alpha I]] of a free-free chain of n unit masses.
    fn free_chain_j(n: usize, alpha: f64) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            j[(i, n + i)] = 1.0;
            j[(n + i, n + i)] = -alpha;
            let d = if i == 0 || i == n - 1 { 1.0 } else { 2.0 };
            j[(n + i, i)] = -d;
            if i + 1 < n {
                j[(n + i, i + 1)] = 1.0;
                j[(n + i + 1, i)] = 1.0;
            }
        }
        j
    }

    #[test]
    fn jordan_blocks_at_zero_are_counted() {
        let nil = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        assert_eq!(zero_deficiency(&nil), 1);
        assert_eq!(zero_deficiency(&DMatrix::zeros(3, 3)), 0);
        let diag = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        assert_eq!(zero_deficiency(&diag), 0);
        // A neutral (semisimple) zero: y' = [[0, 0], [0, -1]] y.
        let neutral = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, -1.0]);
        assert_eq!(zero_deficiency(&neutral), 0);
        for n in [2, 5, 9] {
            // One rigid mode: a Jordan block undamped, none with mass-proportional damping.
            assert_eq!(zero_deficiency(&free_chain_j(n, 0.0)), 1, "n = {n}");
            assert_eq!(zero_deficiency(&free_chain_j(n, 0.7)), 0, "n = {n}");
        }
    }
}

#[cfg(test)]
mod refine_tests {
    use super::*;

    #[test]
    fn refinement_recovers_the_double_double_eigenvalue() {
        // A rotation by 0.3 (|mu| = 1) and a triangular map with an exact eigenvalue -1 - 1e-14.
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let rot = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 0.5];
        let a = DMatrix::from_row_slice(3, 3, &rot);
        let dd: Vec<Dd> = rot.iter().map(|&v| Dd::from_f64(v)).collect();
        let (e, b) = refine(&a, &dd, 0.3, Complex::new(c, s)).unwrap();
        assert!(e.abs() <= b.max(1e-15), "{e} {b}");
        let t = [-1.0 - 1e-14, 1000.0, 0.0, 0.3];
        let a = DMatrix::from_row_slice(2, 2, &t);
        let dd: Vec<Dd> = t.iter().map(|&v| Dd::from_f64(v)).collect();
        let (e, b) = refine(&a, &dd, 1.0, Complex::new(-1.0 - 1e-14, 0.0)).unwrap();
        assert!((e - (-t[0] - 1.0)).abs() < 1e-25 && b < 1e-16, "{e} {b}");
    }
}
