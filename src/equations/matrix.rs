//! The matrices of linear systems, dense or sparse, with the products the steppers need in any
//! number type, and the mass matrix with its solve.

use nalgebra::DMatrix;

use crate::linalg::Csr;
use crate::real::Real;

/// A product with at least this many stored entries runs its rows in parallel
/// ([`Matrix::rows_into`]): about 0.1 ms of one core's work, against the few microseconds rayon
/// takes to share a product out and join it.
pub const PARALLEL_ENTRIES: usize = 1 << 17;

/// Rows per parallel task of a large product.
pub const PARALLEL_ROWS: usize = 2048;

/// A square matrix, dense (row-major) or sparse.
#[derive(Clone, Debug, PartialEq)]
pub enum Matrix {
    Dense { n: usize, data: Vec<f64> },
    Sparse(Csr),
}

impl Matrix {
    pub fn n(&self) -> usize {
        match self {
            Matrix::Dense { n, .. } => *n,
            Matrix::Sparse(c) => c.rows,
        }
    }

    pub fn is_sparse(&self) -> bool {
        matches!(self, Matrix::Sparse(_))
    }

    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self {
            Matrix::Dense { n, data } => data[i * n + j],
            Matrix::Sparse(c) => c.get(i, j),
        }
    }

    /// Stored entries (all of them for a dense matrix).
    pub fn nnz(&self) -> usize {
        match self {
            Matrix::Dense { n, .. } => n * n,
            Matrix::Sparse(c) => c.nnz(),
        }
    }

    /// `y += alpha * A x`, in any number type, allocating nothing.
    #[inline]
    pub fn mul_acc<T: Real>(&self, x: &[T], alpha: f64, y: &mut [T]) {
        let a = T::from_f64(alpha);
        match self {
            Matrix::Dense { n, data } => {
                for (i, yi) in y.iter_mut().enumerate().take(*n) {
                    let row = &data[i * n..(i + 1) * n];
                    let mut s = T::zero();
                    for (aij, xj) in row.iter().zip(x) {
                        if *aij != 0.0 {
                            s += T::from_f64(*aij) * *xj;
                        }
                    }
                    *yi += a * s;
                }
            }
            Matrix::Sparse(c) => {
                for (i, yi) in y.iter_mut().enumerate().take(c.rows) {
                    *yi += a * csr_row(c, i, x);
                }
            }
        }
    }

    /// `(A x)_i`, the row summed left to right over its stored (dense: nonzero) entries, the
    /// sum started from zero: the same operations in the same order as [`Matrix::mul_acc`].
    #[inline(always)]
    fn row_product<T: Real>(&self, i: usize, x: &[T]) -> T {
        let mut s = T::zero();
        match self {
            Matrix::Dense { n, data } => {
                for (aij, xj) in data[i * n..(i + 1) * n].iter().zip(x) {
                    if *aij != 0.0 {
                        s += T::from_f64(*aij) * *xj;
                    }
                }
            }
            Matrix::Sparse(c) => s = csr_row(c, i, x),
        }
        s
    }

    /// `y = A x + B w`, or its negation, in one pass over the rows, with the operations of
    /// `y = 0; y += 1 (A x); y += 1 (B w); y = -y` ([`Matrix::mul_acc`]) in that order, so
    /// bitwise the same; each row reads its rows of `A` and `B` once, and a large product (at
    /// least [`PARALLEL_ENTRIES`] stored entries) runs its rows in parallel, in blocks of
    /// [`PARALLEL_ROWS`]. Every row is summed in its own fixed order whatever the threads, so
    /// the result does not depend on their number.
    pub fn rows_into<T: Real>(
        a: &Matrix,
        x: &[T],
        b: Option<(&Matrix, &[T])>,
        negate: bool,
        y: &mut [T],
    ) {
        let n = y.len().min(a.n());
        y[n..].fill(T::zero());
        let y = &mut y[..n];
        let entries = a.nnz() + b.map_or(0, |(b, _)| b.nnz());
        let parallel = entries >= PARALLEL_ENTRIES && rayon::current_num_threads() > 1;
        // Rows `r0..r0 + ys.len()` into `ys`; the sparse cases, the ones large enough to
        // matter, with their own loops.
        let block = |r0: usize, ys: &mut [T]| match (a, b) {
            (Matrix::Sparse(a), None) => {
                rows_block(ys, r0, negate, |i| csr_row(a, i, x), None::<fn(usize) -> T>)
            }
            (Matrix::Sparse(a), Some((Matrix::Sparse(b), w))) => rows_block(
                ys,
                r0,
                negate,
                |i| csr_row(a, i, x),
                Some(|i| csr_row(b, i, w)),
            ),
            _ => rows_block(
                ys,
                r0,
                negate,
                |i| a.row_product(i, x),
                b.map(|(b, w)| move |i| b.row_product(i, w)),
            ),
        };
        if parallel {
            use rayon::prelude::*;
            y.par_chunks_mut(PARALLEL_ROWS)
                .enumerate()
                .for_each(|(c, ys)| block(c * PARALLEL_ROWS, ys));
        } else {
            block(0, y);
        }
    }

    /// Row-major dense copy.
    pub fn to_dense(&self) -> Vec<f64> {
        match self {
            Matrix::Dense { data, .. } => data.clone(),
            Matrix::Sparse(c) => c.to_dense(),
        }
    }

    pub fn to_nalgebra(&self) -> DMatrix<f64> {
        let n = self.n();
        DMatrix::from_row_slice(n, n, &self.to_dense())
    }

    pub fn to_csr(&self) -> Csr {
        match self {
            Matrix::Dense { n, data } => Csr::from_dense(*n, *n, data),
            Matrix::Sparse(c) => c.clone(),
        }
    }

    /// `max |a_ij - a_ji| <= tol max |a|`; `Err((i, j))` names the first pair that is not.
    pub fn symmetry(&self, tol: f64) -> Result<(), (usize, usize)> {
        match self {
            Matrix::Dense { n, data } => {
                let scale = data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..*n {
                    for j in 0..i {
                        if (data[i * n + j] - data[j * n + i]).abs() > tol * scale {
                            return Err((i, j));
                        }
                    }
                }
                Ok(())
            }
            Matrix::Sparse(c) => match c.first_asymmetry(tol) {
                Some((i, j, _, _)) => Err((i, j)),
                None => Ok(()),
            },
        }
    }

    /// `a A + b B` in the storage of `A` (sparse when either is sparse).
    pub fn combine(a: f64, x: &Matrix, b: f64, y: &Matrix) -> Matrix {
        match (x, y) {
            (Matrix::Dense { n, data: p }, Matrix::Dense { data: q, .. }) => Matrix::Dense {
                n: *n,
                data: p.iter().zip(q).map(|(u, v)| a * u + b * v).collect(),
            },
            _ => Matrix::Sparse(x.to_csr().add_scaled(a, &y.to_csr(), b)),
        }
    }

    /// The first entry that is not finite.
    pub fn first_non_finite(&self) -> Option<(usize, usize, f64)> {
        match self {
            Matrix::Dense { n, data } => data
                .iter()
                .position(|v| !v.is_finite())
                .map(|p| (p / n, p % n, data[p])),
            Matrix::Sparse(c) => (0..c.rows).find_map(|i| {
                (c.indptr[i]..c.indptr[i + 1])
                    .find(|&p| !c.values[p].is_finite())
                    .map(|p| (i, c.indices[p], c.values[p]))
            }),
        }
    }
}

/// `(A x)_i` of a CSR matrix: the row's stored entries summed left to right, from zero.
#[inline(always)]
fn csr_row<T: Real>(c: &Csr, i: usize, x: &[T]) -> T {
    let (lo, hi) = (c.indptr[i], c.indptr[i + 1]);
    let mut s = T::zero();
    for (&j, &a) in c.indices[lo..hi].iter().zip(&c.values[lo..hi]) {
        s += T::from_f64(a) * x[j];
    }
    s
}

/// `ys_k = ±(0 + 1 p(i) + 1 q(i))` for the rows `i = r0 + k`, `p` and `q` a row of each
/// product (the operations of [`Matrix::mul_acc`] twice and a negation).
#[inline(always)]
fn rows_block<T: Real>(
    ys: &mut [T],
    r0: usize,
    negate: bool,
    p: impl Fn(usize) -> T,
    q: Option<impl Fn(usize) -> T>,
) {
    let one = T::one();
    for (k, yi) in ys.iter_mut().enumerate() {
        let i = r0 + k;
        let mut o = T::zero();
        o += one * p(i);
        if let Some(q) = &q {
            o += one * q(i);
        }
        *yi = if negate { -o } else { o };
    }
}

/// The mass matrix: the identity (acceleration form), diagonal (lumped masses), or dense
/// symmetric positive definite with its Cholesky factor `L`.
#[derive(Clone, Debug, PartialEq)]
pub enum Mass {
    Identity(usize),
    Diagonal(Vec<f64>),
    Dense { m: Vec<f64>, l: Vec<f64> },
}

impl Mass {
    pub fn n(&self) -> usize {
        match self {
            Mass::Identity(n) => *n,
            Mass::Diagonal(d) => d.len(),
            Mass::Dense { l, .. } => (l.len() as f64).sqrt().round() as usize,
        }
    }

    /// `y = M^{-1} y` in place.
    #[inline]
    pub fn solve<T: Real>(&self, y: &mut [T]) {
        match self {
            Mass::Identity(_) => {}
            Mass::Diagonal(d) => {
                for (yi, di) in y.iter_mut().zip(d) {
                    *yi /= T::from_f64(*di);
                }
            }
            Mass::Dense { l, .. } => {
                let n = y.len();
                for i in 0..n {
                    let mut s = y[i];
                    for k in 0..i {
                        s -= T::from_f64(l[i * n + k]) * y[k];
                    }
                    y[i] = s / T::from_f64(l[i * n + i]);
                }
                for i in (0..n).rev() {
                    let mut s = y[i];
                    for k in i + 1..n {
                        s -= T::from_f64(l[k * n + i]) * y[k];
                    }
                    y[i] = s / T::from_f64(l[i * n + i]);
                }
            }
        }
    }

    /// `y += M w`.
    #[inline]
    pub fn mul_acc<T: Real>(&self, w: &[T], y: &mut [T]) {
        match self {
            Mass::Identity(_) => {
                for (yi, wi) in y.iter_mut().zip(w) {
                    *yi += *wi;
                }
            }
            Mass::Diagonal(d) => {
                for ((yi, wi), di) in y.iter_mut().zip(w).zip(d) {
                    *yi += T::from_f64(*di) * *wi;
                }
            }
            Mass::Dense { m, .. } => {
                let n = w.len();
                for (i, yi) in y.iter_mut().enumerate() {
                    for j in 0..n {
                        *yi += T::from_f64(m[i * n + j]) * w[j];
                    }
                }
            }
        }
    }

    /// The entry (i, j).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self {
            Mass::Identity(_) => f64::from(u8::from(i == j)),
            Mass::Diagonal(d) => {
                if i == j {
                    d[i]
                } else {
                    0.0
                }
            }
            Mass::Dense { m, .. } => m[i * self.n() + j],
        }
    }

    /// As a matrix (sparse for the identity and a diagonal).
    pub fn to_matrix(&self) -> Matrix {
        let n = self.n();
        match self {
            Mass::Dense { m, .. } => Matrix::Dense { n, data: m.clone() },
            _ => Matrix::Sparse(Csr::from_triplets(
                n,
                n,
                &(0..n).map(|i| (i, i, self.get(i, i))).collect::<Vec<_>>(),
            )),
        }
    }

    pub fn is_diagonal(&self) -> bool {
        !matches!(self, Mass::Dense { .. })
    }

    pub fn describe(&self) -> &'static str {
        match self {
            Mass::Identity(_) => "identity",
            Mass::Diagonal(_) => "diagonal",
            Mass::Dense { .. } => "dense",
        }
    }
}
