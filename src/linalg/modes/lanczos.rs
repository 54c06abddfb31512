//! The block Lanczos process in the `M`-inner product: its Krylov basis with full
//! reorthogonalisation, deflation, thick restarts and Rayleigh–Ritz pairs.

use super::operator::{Mass, Operator};
use super::{PAR, unit_hash};

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef};

/// State of the block Lanczos process.
///
/// `v` holds `s` `M`-orthonormal basis vectors (column-major `n × cap`). The first `a` are
/// *active*: `T` has been applied to them and `T V_a = V_s H[0..s, 0..a]` holds (full
/// reorthogonalisation), so the Rayleigh–Ritz pairs of `H[0..a, 0..a]` have residual norms
/// `‖H[a..s, 0..a] y‖` (Saad §6.3.2, Parlett §13.2). The remaining `s − a` are pending.
pub(super) struct Lanczos {
    pub(super) n: usize,
    pub(super) b: usize,
    pub(super) cap: usize,
    pub(super) keep: usize,
    pub(super) v: Vec<f64>,
    pub(super) h: Vec<f64>,
    pub(super) a: usize,
    pub(super) s: usize,
    pub(super) w: Vec<f64>,
    pub(super) mw: Vec<f64>,
    pub(super) coef: Vec<f64>,
    pub(super) acc: Vec<f64>,
    pub(super) inblock: Vec<f64>,
    pub(super) tmp: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) seed: u64,
    pub(super) ops: usize,
    pub(super) restarts: usize,
}

/// Rayleigh–Ritz data: values `theta`, vectors `y` (column-major `a × a`), residual norms.
pub(super) struct Ritz {
    pub(super) theta: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) rho: Vec<f64>,
}

const DEFLATION_TOL: f64 = 1e-12;

pub(super) fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

impl Lanczos {
    pub(super) fn new(n: usize, b: usize, cap: usize, keep: usize) -> Lanczos {
        Lanczos {
            n,
            b,
            cap,
            keep,
            v: vec![0.0; n * cap],
            h: vec![0.0; cap * cap],
            a: 0,
            s: 0,
            w: vec![0.0; n * b],
            mw: vec![0.0; n * b],
            coef: vec![0.0; cap * b],
            acc: vec![0.0; cap * b],
            inblock: vec![0.0; b * b],
            tmp: vec![0.0; n],
            z: Vec::new(),
            seed: 1,
            ops: 0,
            restarts: 0,
        }
    }

    fn hset(&mut self, i: usize, j: usize, x: f64) {
        self.h[i * self.cap + j] = x;
        self.h[j * self.cap + i] = x;
    }

    pub(super) fn random_column(&mut self, j: usize) {
        let n = self.n;
        let seed = self.seed;
        self.seed += 1;
        for (i, x) in self.w[j * n..(j + 1) * n].iter_mut().enumerate() {
            *x = unit_hash(i as u64, seed);
        }
    }

    /// Classical Gram–Schmidt, twice, of the `cols` columns of `w` against `V[:, 0..s]` in the
    /// `M`-inner product; the coefficients are accumulated in `acc` (`s × cols`).
    fn project_out(&mut self, mass: &Mass, cols: usize, s: usize) {
        let n = self.n;
        self.acc[..s * cols].fill(0.0);
        if s == 0 {
            return;
        }
        for _ in 0..2 {
            mass.apply_block(n, &self.w, &mut self.mw, cols);
            let vref = MatRef::from_column_major_slice(&self.v[..n * s], n, s);
            let mwref = MatRef::from_column_major_slice(&self.mw[..n * cols], n, cols);
            let mut c = MatMut::from_column_major_slice_mut(&mut self.coef[..s * cols], s, cols);
            matmul(
                c.as_mut(),
                Accum::Replace,
                vref.transpose(),
                mwref,
                1.0,
                PAR,
            );
            let wm = MatMut::from_column_major_slice_mut(&mut self.w[..n * cols], n, cols);
            matmul(wm, Accum::Add, vref, c.as_ref(), -1.0, PAR);
            for (x, y) in self.acc[..s * cols].iter_mut().zip(&self.coef[..s * cols]) {
                *x += y;
            }
        }
    }

    /// `M`-normalises column `j` of `w` after orthogonalising it (twice) against the `added`
    /// vectors appended after position `s`; returns the coefficients in `inblock[.., j]` and the
    /// norm, or `None` if the column is numerically dependent (norm below `DEFLATION_TOL · norm0`).
    fn finish_column(
        &mut self,
        mass: &Mass,
        j: usize,
        s: usize,
        added: usize,
        norm0: f64,
        record: bool,
    ) -> Option<f64> {
        let n = self.n;
        let b = self.b;
        for _ in 0..2 {
            if added == 0 {
                break;
            }
            mass.apply(&self.w[j * n..(j + 1) * n], &mut self.tmp);
            for t in 0..added {
                let q = &self.v[(s + t) * n..(s + t + 1) * n];
                let c = dot(&self.tmp, q);
                let (wj, q) = (
                    &mut self.w[j * n..(j + 1) * n],
                    &self.v[(s + t) * n..(s + t + 1) * n],
                );
                for (x, y) in wj.iter_mut().zip(q) {
                    *x -= c * y;
                }
                if record {
                    self.inblock[t * b + j] += c;
                }
            }
        }
        mass.apply(&self.w[j * n..(j + 1) * n], &mut self.tmp);
        let beta = dot(&self.w[j * n..(j + 1) * n], &self.tmp).max(0.0).sqrt();
        if beta.is_finite() && beta > DEFLATION_TOL * norm0 && beta > 0.0 {
            Some(beta)
        } else {
            None
        }
    }

    /// Orthonormalises the `cols` columns of `w` against the basis and appends them as pending
    /// vectors. With `record`, the columns are `T v_{a+j}` and the coefficients go into `H`.
    /// Dependent columns are replaced by fresh pseudo-random vectors (coefficient 0: deflation).
    pub(super) fn append(&mut self, mass: &Mass, cols: usize, record: bool) {
        let n = self.n;
        let b = self.b;
        let s = self.s;
        let limit = n.min(self.cap);
        // Norms before orthogonalisation.
        mass.apply_block(n, &self.w, &mut self.mw, cols);
        let norm0: Vec<f64> = (0..cols)
            .map(|j| {
                dot(&self.w[j * n..(j + 1) * n], &self.mw[j * n..(j + 1) * n])
                    .max(0.0)
                    .sqrt()
            })
            .collect();
        self.project_out(mass, cols, s);
        let acc_copy: Vec<f64> = if record {
            self.acc[..s * cols].to_vec()
        } else {
            Vec::new()
        };
        self.inblock.fill(0.0);
        let mut added = 0;
        for (j, &nrm0) in norm0.iter().enumerate() {
            if s + added >= limit {
                break;
            }
            let (beta, own) = match self.finish_column(mass, j, s, added, nrm0, record) {
                Some(bt) => (bt, bt),
                None => {
                    let mut got = None;
                    for _ in 0..3 {
                        got = self.random_replacement(mass, j, s + added);
                        if got.is_some() {
                            break;
                        }
                    }
                    match got {
                        Some(bt) => (bt, 0.0),
                        None => continue,
                    }
                }
            };
            let dst = (s + added) * n;
            for i in 0..n {
                self.v[dst + i] = self.w[j * n + i] / beta;
            }
            if record {
                self.inblock[added * b + j] = own;
            }
            added += 1;
        }
        if record {
            for j in 0..cols {
                let col = self.a + j;
                for l in 0..s {
                    self.hset(l, col, acc_copy[j * s + l]);
                }
                for t in 0..added {
                    let x = self.inblock[t * b + j];
                    self.hset(s + t, col, x);
                }
            }
        }
        self.s = s + added;
    }

    /// Puts a pseudo-random vector into column `j` of `w`, orthogonalised against
    /// `V[:, 0..upto]`; returns its `M`-norm unless it is numerically dependent.
    fn random_replacement(&mut self, mass: &Mass, j: usize, upto: usize) -> Option<f64> {
        let n = self.n;
        self.random_column(j);
        mass.apply(&self.w[j * n..(j + 1) * n], &mut self.tmp);
        let norm0 = dot(&self.w[j * n..(j + 1) * n], &self.tmp).sqrt();
        // `project_out` works on the leading columns of `w`: move column j to column 0 and back.
        if j != 0 {
            let (first, rest) = self.w.split_at_mut(j * n);
            first[..n].swap_with_slice(&mut rest[..n]);
        }
        self.project_out(mass, 1, upto);
        if j != 0 {
            let (first, rest) = self.w.split_at_mut(j * n);
            first[..n].swap_with_slice(&mut rest[..n]);
        }
        self.finish_column(mass, j, upto, 0, norm0, false)
    }

    /// Starts a new Krylov basis from the `cols` columns of `w` (padded with random vectors).
    pub(super) fn start(&mut self, mass: &Mass, cols: usize) {
        for j in cols..self.b {
            self.random_column(j);
        }
        self.a = 0;
        self.s = 0;
        self.h.fill(0.0);
        self.append(mass, self.b, false);
    }

    /// Applies `T` to the next pending block and extends the basis.
    pub(super) fn step(&mut self, op: &mut Operator, mass: &Mass) {
        let n = self.n;
        let chunk = self.b.min(self.s - self.a);
        let (a, v, w) = (self.a, &self.v, &mut self.w);
        op.apply_block(mass, n, &v[a * n..(a + chunk) * n], w, chunk);
        self.ops += chunk;
        // Invalid (non-finite) operator output cannot be orthogonalised; treat as zero.
        for x in &mut self.w[..chunk * n] {
            if !x.is_finite() {
                *x = 0.0;
            }
        }
        self.append(mass, chunk, true);
        self.a += chunk;
    }

    pub(super) fn ritz(&self) -> Ritz {
        let (a, s, cap) = (self.a, self.s, self.cap);
        let ha = nalgebra::DMatrix::from_fn(a, a, |i, j| {
            0.5 * (self.h[i * cap + j] + self.h[j * cap + i])
        });
        let eig = nalgebra::SymmetricEigen::new(ha);
        let theta: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        let y: Vec<f64> = eig.eigenvectors.as_slice().to_vec(); // column-major a × a
        let rho = (0..a)
            .map(|i| {
                let yi = &y[i * a..(i + 1) * a];
                (a..s)
                    .map(|l| {
                        let r: f64 = (0..a).map(|t| self.h[l * cap + t] * yi[t]).sum();
                        r * r
                    })
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        Ritz { theta, y, rho }
    }

    /// `Z = V_a Y[:, idx]` into `self.z` (column-major `n × idx.len()`).
    pub(super) fn ritz_vectors(&mut self, ritz: &Ritz, idx: &[usize]) {
        let (n, a) = (self.n, self.a);
        let k = idx.len();
        let mut yk = vec![0.0; a * k];
        for (c, &i) in idx.iter().enumerate() {
            yk[c * a..(c + 1) * a].copy_from_slice(&ritz.y[i * a..(i + 1) * a]);
        }
        self.z.resize(n * k, 0.0);
        let vref = MatRef::from_column_major_slice(&self.v[..n * a], n, a);
        let yref = MatRef::from_column_major_slice(&yk, a, k);
        let zm = MatMut::from_column_major_slice_mut(&mut self.z[..n * k], n, k);
        matmul(zm, Accum::Replace, vref, yref, 1.0, PAR);
    }

    /// Thick restart: keep the `keep` best Ritz vectors (in wanted order) and the pending block.
    pub(super) fn restart(&mut self, ritz: &Ritz, order: &[usize]) {
        let (n, a, s, cap) = (self.n, self.a, self.s, self.cap);
        let k = self.keep.min(a);
        let idx = &order[..k];
        self.ritz_vectors(ritz, idx);
        let p = s - a;
        // Coupling of the kept Ritz vectors with the pending block: E Y_k.
        let mut ey = vec![0.0; p * k];
        for l in 0..p {
            for (c, &i) in idx.iter().enumerate() {
                ey[l * k + c] = (0..a)
                    .map(|t| self.h[(a + l) * cap + t] * ritz.y[i * a + t])
                    .sum();
            }
        }
        self.v.copy_within(a * n..s * n, k * n);
        self.v[..k * n].copy_from_slice(&self.z[..k * n]);
        self.h.fill(0.0);
        for (c, &i) in idx.iter().enumerate() {
            self.h[c * cap + c] = ritz.theta[i];
        }
        for l in 0..p {
            for c in 0..k {
                let x = ey[l * k + c];
                self.hset(k + l, c, x);
            }
        }
        self.a = k;
        self.s = k + p;
        self.restarts += 1;
    }
}
