//! The modal representation of `exp(tJ)`: the real Schur form's blocks, the eigenvectors by
//! block back-substitution, the double-double eigenvalues refined by Sylvester sweeps, and the
//! attempt ([`try_eigen`]) that accepts the representation when its eigenvector matrix is
//! well conditioned (see the parent module's documentation).

use super::{C64, Dd, cabs1, cdiv, guard, norm1, solve2, split, two_prod, two_sum};
use nalgebra::linalg::Schur;
use nalgebra::{DMatrix, DVector};

/// One real invariant subspace of `J`: a real eigenvalue (one column of `W`)
/// or a conjugate pair `μ ± iν`, `ν > 0` (two columns `p`, `q`).
#[derive(Debug, Clone, Copy)]
pub(super) enum Mode {
    Real {
        col: usize,
        lam: Dd,
        c: f64,
    },
    Pair {
        col: usize,
        mu: Dd,
        nu: Dd,
        c1: f64,
        c2: f64,
    },
}

#[derive(Debug, Clone)]
pub(super) struct EigenRep {
    pub(super) w: DMatrix<f64>,
    pub(super) modes: Vec<Mode>,
}

#[derive(Debug, Clone, Copy)]
struct Block {
    start: usize,
    size: usize,
    /// Eigenvalue with non-negative imaginary part.
    lam: C64,
}

/// Outcome of the attempt to build the modal representation.
pub(super) enum EigenAttempt {
    Ok(EigenRep, f64),
    /// Rejected with the condition estimate (∞ when not computable).
    Rejected(f64),
}

/// Parse the diagonal blocks of a real Schur form.
fn schur_blocks(t: &DMatrix<f64>) -> Option<Vec<Block>> {
    let n = t.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if k + 1 < n && t[(k + 1, k)] != 0.0 {
            let (a, b, c, d) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
            let half = 0.5 * (a - d);
            let disc = b * c + half * half;
            if disc >= 0.0 {
                // A 2x2 block with real eigenvalues (not expected from nalgebra).
                return None;
            }
            let mu = 0.5 * (a + d);
            let nu = if half == 0.0 {
                b.abs().sqrt() * c.abs().sqrt()
            } else {
                (-disc).sqrt()
            };
            blocks.push(Block {
                start: k,
                size: 2,
                lam: C64::new(mu, nu),
            });
            k += 2;
        } else {
            blocks.push(Block {
                start: k,
                size: 1,
                lam: C64::new(t[(k, k)], 0.0),
            });
            k += 1;
        }
    }
    Some(blocks)
}

/// Eigenvector (length `start + size`, rest zero) of the quasi-triangular `T`
/// for the eigenvalue of block `bi`, by block back-substitution. Returns
/// `None` on overflow (which only happens for numerically defective `T`).
fn schur_eigenvector(t: &DMatrix<f64>, blocks: &[Block], bi: usize) -> Option<Vec<C64>> {
    let blk = blocks[bi];
    let lam = blk.lam;
    let k = blk.start;
    let len = k + blk.size;
    let smallnum = f64::MIN_POSITIVE * (t.nrows() as f64 / f64::EPSILON);
    let smin = (f64::EPSILON * (lam.re.abs() + lam.im.abs())).max(smallnum);
    let mut x = vec![C64::new(0.0, 0.0); len];
    if blk.size == 1 {
        x[k] = C64::new(1.0, 0.0);
    } else {
        let (a, b, c, d) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
        // (B − λI) x = 0:  x = (b, λ − a)  or  x = (λ − d, c).
        let x1 = [C64::new(b, 0.0), lam - a];
        let x2 = [lam - d, C64::new(c, 0.0)];
        let n1 = cabs1(x1[0]) + cabs1(x1[1]);
        let n2 = cabs1(x2[0]) + cabs1(x2[1]);
        let v = if n1 >= n2 { x1 } else { x2 };
        x[k] = v[0];
        x[k + 1] = v[1];
    }
    // rhs = −T[0..k, k..len] x[k..len]
    let mut rhs_re = vec![0.0; k];
    let mut rhs_im = vec![0.0; k];
    let axpy_col = |rr: &mut [f64], ri: &mut [f64], col: usize, xj: C64, upto: usize| {
        let tc = &t.column(col);
        let tc = &tc.as_slice()[..upto];
        for ((r, i), &tv) in rr.iter_mut().zip(ri.iter_mut()).zip(tc) {
            *r -= tv * xj.re;
            *i -= tv * xj.im;
        }
    };
    for (jj, &xj) in x.iter().enumerate().skip(k) {
        axpy_col(&mut rhs_re, &mut rhs_im, jj, xj, k);
    }
    let mut xmax = x.iter().map(|z| cabs1(*z)).fold(0.0, f64::max);
    for bj in (0..bi).rev() {
        let Block {
            start: i0, size, ..
        } = blocks[bj];
        if size == 1 {
            let piv = guard(C64::new(t[(i0, i0)], 0.0) - lam, smin);
            x[i0] = cdiv(C64::new(rhs_re[i0], rhs_im[i0]), piv);
        } else {
            let m = [
                [
                    C64::new(t[(i0, i0)], 0.0) - lam,
                    C64::new(t[(i0, i0 + 1)], 0.0),
                ],
                [
                    C64::new(t[(i0 + 1, i0)], 0.0),
                    C64::new(t[(i0 + 1, i0 + 1)], 0.0) - lam,
                ],
            ];
            let r = [
                C64::new(rhs_re[i0], rhs_im[i0]),
                C64::new(rhs_re[i0 + 1], rhs_im[i0 + 1]),
            ];
            let z = solve2(m, r, smin);
            x[i0] = z[0];
            x[i0 + 1] = z[1];
        }
        for (jj, &xj) in x.iter().enumerate().skip(i0).take(size) {
            xmax = xmax.max(cabs1(xj));
            if i0 > 0 {
                axpy_col(&mut rhs_re, &mut rhs_im, jj, xj, i0);
            }
        }
        if xmax.is_nan() || xmax >= 1e200 {
            return None;
        }
    }
    // Normalise to unit 2-norm.
    let nrm = x
        .iter()
        .map(|z| (z.re / xmax).powi(2) + (z.im / xmax).powi(2))
        .sum::<f64>()
        .sqrt()
        * xmax;
    if !(nrm > 0.0 && nrm.is_finite()) {
        return None;
    }
    for z in x.iter_mut() {
        *z /= nrm;
    }
    Some(x)
}

/// Compensated residual `J w − Σ_l coef_l · v_l` (rounded once at the end).
/// `jh`, `jl` is the Dekker split of `J` (column-major, `n × n`).
fn compensated_residual(
    jh: &[f64],
    jl: &[f64],
    j: &DMatrix<f64>,
    w: &[f64],
    sub: &[(f64, &[f64])],
) -> Vec<f64> {
    let n = w.len();
    let js = j.as_slice();
    let mut hi = vec![0.0; n];
    let mut lo = vec![0.0; n];
    for (col, &b) in w.iter().enumerate() {
        if b == 0.0 {
            continue;
        }
        let (bh, bl) = split(b);
        let range = col * n..(col + 1) * n;
        let (a, ah, al) = (&js[range.clone()], &jh[range.clone()], &jl[range]);
        for i in 0..n {
            let p = a[i] * b;
            let e = ((ah[i] * bh - p) + ah[i] * bl + al[i] * bh) + al[i] * bl;
            let (s, f) = two_sum(hi[i], p);
            hi[i] = s;
            lo[i] += f + e;
        }
    }
    for &(coef, v) in sub {
        if coef == 0.0 {
            continue;
        }
        for i in 0..n {
            let (p, e) = two_prod(coef, v[i]);
            let (s, f) = two_sum(hi[i], -p);
            hi[i] = s;
            lo[i] += f - e;
        }
    }
    hi.iter().zip(&lo).map(|(h, l)| h + l).collect()
}

/// Solve the Sylvester equation `Λ_i F − F Λ_k = −E` for blocks of size
/// `p, q ≤ 2` (Kronecker form, Gaussian elimination with partial pivoting).
/// Returns `None` when the spectra of `Λ_i` and `Λ_k` are (numerically) not
/// separated.
fn small_sylvester(
    li: &[[f64; 2]; 2],
    p: usize,
    lk: &[[f64; 2]; 2],
    q: usize,
    e: &[[f64; 2]; 2],
) -> Option<[[f64; 2]; 2]> {
    let dim = p * q;
    let idx = |a: usize, b: usize| a + p * b;
    let mut m = [[0.0f64; 5]; 4];
    for b in 0..q {
        for a in 0..p {
            let r = idx(a, b);
            for c in 0..p {
                m[r][idx(c, b)] += li[a][c];
            }
            for c in 0..q {
                m[r][idx(a, c)] -= lk[c][b];
            }
            m[r][4] = -e[a][b];
        }
    }
    let scale = m
        .iter()
        .take(dim)
        .flat_map(|r| r[..dim].iter())
        .fold(0.0f64, |x, v| x.max(v.abs()));
    for col in 0..dim {
        let piv = (col..dim).max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs()))?;
        let pv = m[piv][col].abs();
        if pv.is_nan() || pv <= 1e-14 * scale {
            return None;
        }
        m.swap(col, piv);
        let prow = m[col];
        for row in m.iter_mut().take(dim).skip(col + 1) {
            let l = row[col] / prow[col];
            for (v, &pc) in row.iter_mut().zip(prow.iter()).skip(col) {
                *v -= l * pc;
            }
        }
    }
    let mut f = [0.0f64; 4];
    for r in (0..dim).rev() {
        let mut acc = m[r][4];
        for c in r + 1..dim {
            acc -= m[r][c] * f[c];
        }
        f[r] = acc / m[r][r];
    }
    let mut out = [[0.0; 2]; 2];
    for b in 0..q {
        for a in 0..p {
            out[a][b] = f[idx(a, b)];
        }
    }
    Some(out)
}

/// A diagonal block of `Λ`: real eigenvalue `hi.0 + lo.0` (size 1) or the
/// pair `μ ± iν` with `μ = hi.0 + lo.0`, `ν = hi.1 + lo.1` (size 2).
#[derive(Debug, Clone, Copy)]
struct LamBlock {
    start: usize,
    size: usize,
    hi: (f64, f64),
    lo: (f64, f64),
}

impl LamBlock {
    /// The block of `Λ` in working precision.
    fn matrix(&self) -> [[f64; 2]; 2] {
        if self.size == 1 {
            [[self.hi.0, 0.0], [0.0, 0.0]]
        } else {
            [[self.hi.0, self.hi.1], [-self.hi.1, self.hi.0]]
        }
    }
}

/// Compensated residual `R = J W − W Λ` (Λ in double-double), column by column.
fn residual_matrix(
    jh: &[f64],
    jl: &[f64],
    j: &DMatrix<f64>,
    w: &DMatrix<f64>,
    blocks: &[LamBlock],
) -> DMatrix<f64> {
    let n = w.nrows();
    let mut r = DMatrix::<f64>::zeros(n, n);
    let col = |k: usize| -> &[f64] { &w.as_slice()[k * n..(k + 1) * n] };
    for b in blocks {
        let k = b.start;
        if b.size == 1 {
            let rk = compensated_residual(jh, jl, j, col(k), &[(b.hi.0, col(k)), (b.lo.0, col(k))]);
            r.column_mut(k).copy_from_slice(&rk);
        } else {
            let (p, q) = (col(k), col(k + 1));
            // J p = μ p − ν q,  J q = ν p + μ q.
            let rp = compensated_residual(
                jh,
                jl,
                j,
                p,
                &[(b.hi.0, p), (b.lo.0, p), (-b.hi.1, q), (-b.lo.1, q)],
            );
            let rq = compensated_residual(
                jh,
                jl,
                j,
                q,
                &[(b.hi.1, p), (b.lo.1, p), (b.hi.0, q), (b.lo.0, q)],
            );
            r.column_mut(k).copy_from_slice(&rp);
            r.column_mut(k + 1).copy_from_slice(&rq);
        }
    }
    r
}

/// Largest accepted entry of an eigenvector correction; larger ones mean the
/// two blocks are too close for first-order perturbation theory (a cluster)
/// and are left uncoupled.
const FMAX_ACCEPT: f64 = 0.1;
/// Refinement sweeps are repeated while the correction exceeds this.
const F_CONVERGED: f64 = 1e-6;
const MAX_SWEEPS: usize = 3;

/// One first-order refinement sweep of `J W = W Λ`: with `E = W⁻¹ R`, the
/// diagonal blocks of `E` correct `Λ` (added to the low words) and the
/// solutions of `Λ_i F_ik − F_ik Λ_k = −E_ik` (plus the intra-pair term that
/// keeps each 2×2 block in the form `[[μ, ν], [−ν, μ]]`) give `W ← W (I + F)`.
/// Returns `F` and `max |F_ik|`.
fn refine_sweep(e: &DMatrix<f64>, blocks: &mut [LamBlock], normj: f64) -> (DMatrix<f64>, f64) {
    let n = e.nrows();
    let mut f = DMatrix::<f64>::zeros(n, n);
    let mut fmax: f64 = 0.0;
    let get = |i0: usize, p: usize, k0: usize, q: usize| {
        let mut b = [[0.0; 2]; 2];
        for (a, row) in b.iter_mut().enumerate().take(p) {
            for (c, v) in row.iter_mut().enumerate().take(q) {
                *v = e[(i0 + a, k0 + c)];
            }
        }
        b
    };
    // Eigenvalue corrections and intra-pair eigenvector corrections.
    for b in blocks.iter_mut() {
        let k = b.start;
        let scale = b.hi.0.abs() + b.hi.1.abs() + normj;
        let ok = |d: f64| d.is_finite() && d.abs() <= 1e-6 * scale;
        if b.size == 1 {
            let d = e[(k, k)];
            if ok(d) {
                b.lo.0 += d;
            }
        } else {
            let ekk = get(k, 2, k, 2);
            let dmu = 0.5 * (ekk[0][0] + ekk[1][1]);
            let dnu = 0.5 * (ekk[0][1] - ekk[1][0]);
            if ok(dmu) && ok(dnu) {
                b.lo.0 += dmu;
                b.lo.1 += dnu;
            }
            let nu = b.hi.1;
            let ga = -(ekk[0][0] - ekk[1][1]) / (2.0 * nu);
            let gb = -(ekk[0][1] + ekk[1][0]) / (2.0 * nu);
            if ga.is_finite() && gb.is_finite() && ga.abs().max(gb.abs()) <= FMAX_ACCEPT {
                f[(k, k + 1)] = ga;
                f[(k + 1, k + 1)] = gb;
                fmax = fmax.max(ga.abs()).max(gb.abs());
            }
        }
    }
    // Couplings between different blocks.
    for bk in blocks.iter() {
        let lk = bk.matrix();
        for bi in blocks.iter() {
            if bi.start == bk.start {
                continue;
            }
            let eik = get(bi.start, bi.size, bk.start, bk.size);
            if eik.iter().flatten().all(|v| *v == 0.0) {
                continue;
            }
            let Some(fik) = small_sylvester(&bi.matrix(), bi.size, &lk, bk.size, &eik) else {
                continue;
            };
            let m = fik.iter().flatten().fold(0.0f64, |x, v| x.max(v.abs()));
            if fik.iter().flatten().any(|v| !v.is_finite()) || m > FMAX_ACCEPT {
                continue;
            }
            fmax = fmax.max(m);
            for a in 0..bi.size {
                for c in 0..bk.size {
                    f[(bi.start + a, bk.start + c)] = fik[a][c];
                }
            }
        }
    }
    (f, fmax)
}

/// `(I + F)⁻¹ X` by the Neumann series when `‖F‖₁ ≤ 1/4`, else `None`.
fn neumann_solve(f: &DMatrix<f64>, x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let nf = norm1(f);
    if nf.is_nan() || nf > 0.25 {
        return None;
    }
    let iters = if nf == 0.0 {
        0
    } else {
        ((1e-18f64).ln() / nf.ln()).ceil().max(1.0) as usize
    };
    let mut y = x.clone();
    for _ in 0..iters {
        y = x - f * &y;
    }
    Some(y)
}

pub(super) fn try_eigen(j: &DMatrix<f64>, y0: &[f64], cond_max: f64) -> EigenAttempt {
    let n = j.nrows();
    let max_iter = 40 * n + 100;
    let Some(schur) = Schur::try_new(j.clone(), f64::EPSILON, max_iter) else {
        return EigenAttempt::Rejected(f64::INFINITY);
    };
    let (q, t) = schur.unpack();
    let Some(sblocks) = schur_blocks(&t) else {
        return EigenAttempt::Rejected(f64::INFINITY);
    };

    // Real eigenvector matrix of T: columns Re x (real λ) or Re x, Im x (pairs).
    let mut x = DMatrix::<f64>::zeros(n, n);
    for (bi, blk) in sblocks.iter().enumerate() {
        let Some(v) = schur_eigenvector(&t, &sblocks, bi) else {
            return EigenAttempt::Rejected(f64::INFINITY);
        };
        for (i, z) in v.iter().enumerate() {
            x[(i, blk.start)] = z.re;
            if blk.size == 2 {
                x[(i, blk.start + 1)] = z.im;
            }
        }
    }
    let mut w = &q * &x;
    drop(x);
    if w.iter().any(|v| !v.is_finite()) {
        return EigenAttempt::Rejected(f64::INFINITY);
    }
    let Some(mut winv) = w.clone().lu().try_inverse() else {
        return EigenAttempt::Rejected(f64::INFINITY);
    };
    let cond = norm1(&w) * norm1(&winv);
    if cond.is_nan() || cond > cond_max {
        return EigenAttempt::Rejected(if cond.is_nan() { f64::INFINITY } else { cond });
    }

    // Refinement of Λ and W against the compensated residual of J itself.
    let mut blocks: Vec<LamBlock> = sblocks
        .iter()
        .map(|b| LamBlock {
            start: b.start,
            size: b.size,
            hi: (b.lam.re, b.lam.im),
            lo: (0.0, 0.0),
        })
        .collect();
    let mut jh = vec![0.0; n * n];
    let mut jl = vec![0.0; n * n];
    for (idx, &a) in j.as_slice().iter().enumerate() {
        let (h, l) = split(a);
        jh[idx] = h;
        jl[idx] = l;
    }
    let normj = norm1(j);
    for _ in 0..MAX_SWEEPS {
        let r = residual_matrix(&jh, &jl, j, &w, &blocks);
        let e = &winv * r;
        let (f, fmax) = refine_sweep(&e, &mut blocks, normj);
        if fmax > 0.0 {
            let wf = &w * &f;
            w += wf;
            winv = match neumann_solve(&f, &winv) {
                Some(v) => v,
                None => match w.clone().lu().try_inverse() {
                    Some(v) => v,
                    None => return EigenAttempt::Rejected(f64::INFINITY),
                },
            };
        }
        if fmax <= F_CONVERGED {
            break;
        }
    }
    let cond = norm1(&w) * norm1(&winv);
    if cond.is_nan() || cond > cond_max {
        return EigenAttempt::Rejected(if cond.is_nan() { f64::INFINITY } else { cond });
    }
    // c = W⁻¹ y₀ with one step of iterative refinement.
    let y0v = DVector::from_column_slice(y0);
    let mut c = &winv * &y0v;
    let res = &y0v - &w * &c;
    c += &winv * res;

    let modes = blocks
        .iter()
        .map(|b| {
            let k = b.start;
            if b.size == 1 {
                Mode::Real {
                    col: k,
                    lam: Dd {
                        hi: b.hi.0,
                        lo: b.lo.0,
                    },
                    c: c[k],
                }
            } else {
                Mode::Pair {
                    col: k,
                    mu: Dd {
                        hi: b.hi.0,
                        lo: b.lo.0,
                    },
                    nu: Dd {
                        hi: b.hi.1,
                        lo: b.lo.1,
                    },
                    c1: c[k],
                    c2: c[k + 1],
                }
            }
        })
        .collect();
    EigenAttempt::Ok(EigenRep { w, modes }, cond)
}
