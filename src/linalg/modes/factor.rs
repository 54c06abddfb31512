//! The sparse factorization [`SparseFactor`]: Cholesky or LU of a sparse square matrix,
//! verified by one test solve, solved in place without allocating.

use std::fmt;

use super::{EigenError, PAR, SPARSE_FACTOR_MEMORY_LIMIT, SYM_TOL, unit_hash};
use crate::linalg::csr::Csr;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Side};

enum FactorKind {
    Empty,
    Llt {
        symbolic: SymbolicCholesky<usize>,
        values: Vec<f64>,
    },
    Lu {
        symbolic: SymbolicLu<usize>,
        numeric: NumericLu<usize, f64>,
    },
}

/// A factorization of a sparse square matrix, done once; solves in place without allocating
/// (faer's scratch memory is preallocated in the struct).
///
/// * symmetric (tolerance [`SYM_TOL`]) with a positive diagonal: sparse Cholesky `P A Pᵀ = L Lᵀ`
///   with faer's approximate-minimum-degree ordering (supernodal or simplicial as faer decides);
/// * otherwise, or if Cholesky meets a non-positive pivot: sparse LU with partial pivoting
///   `P A Q = L U`, `Q` a COLAMD column ordering (Golub & Van Loan §3.4, §11.1; Davis, *Direct
///   Methods for Sparse Linear Systems*).
///
/// After factoring, one verification solve with a known solution is made; a non-finite result
/// or a relative error above 1e-2 (all digits lost: condition number ≳ 1e14) is reported as
/// `NotPositiveDefinite` ("singular"). All work is sequential.
pub struct SparseFactor {
    n: usize,
    kind: FactorKind,
    mem: MemBuffer,
    mem_cols: usize,
}

impl fmt::Debug for SparseFactor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SparseFactor")
            .field("n", &self.n)
            .field("cholesky", &self.is_cholesky())
            .finish()
    }
}

impl SparseFactor {
    /// Cholesky (LLT, with faer's fill-reducing ordering) when `a` is symmetric and positive
    /// definite, else sparse LU with pivoting; `Err` when singular or non-finite.
    pub fn new(a: &Csr) -> Result<SparseFactor, EigenError> {
        a.validate("the matrix to factor")?;
        if a.rows != a.cols {
            return Err(EigenError::NotSymmetric {
                what: format!(
                    "the matrix to factor is {} x {}, not square",
                    a.rows, a.cols
                ),
            });
        }
        let n = a.rows;
        if n == 0 {
            return Ok(SparseFactor {
                n,
                kind: FactorKind::Empty,
                mem: MemBuffer::new(StackReq::EMPTY),
                mem_cols: usize::MAX,
            });
        }
        let diag_positive = a.diagonal_entries().iter().all(|&d| d > 0.0);
        let mut f = if diag_positive && a.is_symmetric(SYM_TOL) {
            Self::cholesky(a)?
        } else {
            None
        };
        if f.is_none() {
            f = Some(Self::lu(a)?);
        }
        let mut f = f.expect("set above");
        f.verify(a)?;
        Ok(f)
    }

    /// Sparse Cholesky of the symmetric `a` (lower triangle read); `Ok(None)` when a pivot is not
    /// positive (i.e. `a` is not numerically positive definite).
    pub(super) fn cholesky(a: &Csr) -> Result<Option<SparseFactor>, EigenError> {
        let n = a.rows;
        // For a symmetric matrix the CSR arrays are also its CSC arrays.
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &a.indptr, None, &a.indices);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| EigenError::TooLarge {
            what: format!("the symbolic Cholesky analysis of an n = {n} sparse matrix"),
            estimate: format!("more memory ({e:?})"),
        })?;
        let len = symbolic.len_val();
        if (len as f64) * 8.0 > SPARSE_FACTOR_MEMORY_LIMIT {
            return Err(EigenError::TooLarge {
                what: format!("the sparse Cholesky factor of an n = {n} matrix"),
                estimate: format!(
                    "{len} nonzeros = {:.1} GiB (limit {:.0} GiB)",
                    len as f64 * 8.0 / 1073741824.0,
                    SPARSE_FACTOR_MEMORY_LIMIT / 1073741824.0
                ),
            });
        }
        let mut values = vec![0.0f64; len];
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()),
        )
        .map_err(|_| EigenError::TooLarge {
            what: format!("the sparse Cholesky of an n = {n} matrix"),
            estimate: "more scratch memory".into(),
        })?;
        let mat = SparseColMatRef::new(sym, &a.values);
        let ok = symbolic
            .factorize_numeric_llt(
                &mut values,
                mat,
                Side::Lower,
                LltRegularization::default(),
                PAR,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .is_ok();
        drop(mem);
        if !ok {
            return Ok(None);
        }
        let req = symbolic.solve_in_place_scratch::<f64>(1, PAR);
        Ok(Some(SparseFactor {
            n,
            kind: FactorKind::Llt { symbolic, values },
            mem: MemBuffer::new(req),
            mem_cols: 1,
        }))
    }

    fn lu(a: &Csr) -> Result<SparseFactor, EigenError> {
        let n = a.rows;
        let (ptr, idx, val) = a.transpose_arrays(); // CSC of a
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &ptr, None, &idx);
        let symbolic =
            factorize_symbolic_lu(sym, Default::default()).map_err(|e| EigenError::TooLarge {
                what: format!("the symbolic LU analysis of an n = {n} sparse matrix"),
                estimate: format!("more memory ({e:?})"),
            })?;
        let mut numeric = NumericLu::new();
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_lu_scratch::<f64>(PAR, Default::default()),
        )
        .map_err(|_| EigenError::TooLarge {
            what: format!("the sparse LU of an n = {n} matrix"),
            estimate: "more scratch memory".into(),
        })?;
        let mat = SparseColMatRef::new(sym, &val);
        if let Err(e) = symbolic.factorize_numeric_lu(
            &mut numeric,
            mat,
            PAR,
            MemStack::new(&mut mem),
            Default::default(),
        ) {
            return Err(EigenError::NotPositiveDefinite {
                what: format!(
                    "the {n} x {n} matrix is singular: sparse LU found no usable pivot ({e:?})"
                ),
            });
        }
        drop(mem);
        let req = symbolic.solve_in_place_scratch::<f64>(1, PAR);
        Ok(SparseFactor {
            n,
            kind: FactorKind::Lu { symbolic, numeric },
            mem: MemBuffer::new(req),
            mem_cols: 1,
        })
    }

    /// One solve with a known solution; rejects factors that lost all accuracy.
    fn verify(&mut self, a: &Csr) -> Result<(), EigenError> {
        let n = self.n;
        let x: Vec<f64> = (0..n).map(|i| 0.5 + unit_hash(i as u64, 0x5eed)).collect();
        let mut b = vec![0.0; n];
        a.matvec(&x, &mut b);
        self.solve_in_place(&mut b);
        let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x.iter().zip(&b).fold(0.0f64, |m, (u, v)| {
            if v.is_finite() {
                m.max((u - v).abs())
            } else {
                f64::INFINITY
            }
        });
        if err.is_nan() || err > 1e-2 * xmax {
            return Err(EigenError::NotPositiveDefinite {
                what: format!(
                    "the {n} x {n} matrix is singular to working precision: a test solve with the {} factor has relative error {:.2e}",
                    if self.is_cholesky() { "Cholesky" } else { "LU" },
                    err / xmax
                ),
            });
        }
        Ok(())
    }

    /// `true` for a Cholesky factor, `false` for LU.
    pub fn is_cholesky(&self) -> bool {
        matches!(self.kind, FactorKind::Llt { .. } | FactorKind::Empty)
    }

    /// Solves `A x = rhs` in place (no allocation).
    ///
    /// # Panics
    /// If `rhs.len() != self.n()`.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        self.solve_many_in_place(rhs, 1);
    }

    /// Solves `A X = B` in place for `ncols` right-hand sides stored column after column in
    /// `rhs`. Allocates (once) only when `ncols` exceeds every earlier `ncols`.
    ///
    /// # Panics
    /// If `rhs.len() != self.n() * ncols`.
    pub fn solve_many_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        assert_eq!(
            rhs.len(),
            self.n * ncols,
            "solve: right-hand side has the wrong length"
        );
        if self.n == 0 || ncols == 0 {
            return;
        }
        if ncols > self.mem_cols {
            let req = match &self.kind {
                FactorKind::Empty => StackReq::EMPTY,
                FactorKind::Llt { symbolic, .. } => {
                    symbolic.solve_in_place_scratch::<f64>(ncols, PAR)
                }
                FactorKind::Lu { symbolic, .. } => {
                    symbolic.solve_in_place_scratch::<f64>(ncols, PAR)
                }
            };
            self.mem = MemBuffer::new(req);
            self.mem_cols = ncols;
        }
        let b = MatMut::from_column_major_slice_mut(rhs, self.n, ncols);
        let stack = MemStack::new(&mut self.mem);
        match &self.kind {
            FactorKind::Empty => {}
            FactorKind::Llt { symbolic, values } => {
                LltRef::new(symbolic, values).solve_in_place_with_conj(Conj::No, b, PAR, stack)
            }
            FactorKind::Lu { symbolic, numeric } => {
                // SAFETY: `numeric` was produced by `symbolic.factorize_numeric_lu` on the matrix
                // whose pattern built `symbolic` (see `SparseFactor::lu`).
                let lu = unsafe { LuRef::new_unchecked(symbolic, numeric) };
                lu.solve_in_place_with_conj(Conj::No, b, PAR, stack)
            }
        }
    }

    /// The dimension `n` of the factored `n × n` matrix.
    pub fn n(&self) -> usize {
        self.n
    }
}
