//! The size of a sparse factorization before it is done: the entries of the Cholesky factor of a
//! sparsity pattern under the same fill-reducing ordering as [`super::modes::SparseFactor`]
//! (faer's approximate minimum degree), and the multiply-adds of factoring and of one solve.
//! The work budget charges a sparse stage matrix by these instead of by its size: a 2D grid
//! of 99 856 masses factors in about 4e8 multiply-adds, not `n^3 / 3 = 3.3e14`.

use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::cholesky::{
    SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};

use super::Csr;

/// The work of a sparse factor, in multiply-adds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FactorSize {
    /// Entries of the lower-triangular factor `L` (its diagonal included).
    pub entries: f64,
    /// Multiply-adds of the numeric factorization.
    pub factor: f64,
    /// Multiply-adds of one solve (`L y = b`, then `L^T x = y`): twice the entries.
    pub solve: f64,
}

/// The Cholesky factor's size and work for the symmetrized pattern of `a` (`a + a^T` with its
/// diagonal: an LU of a nonsymmetric matrix of that pattern holds about twice the entries
/// and does about twice the work). `None` when the symbolic analysis is refused (too large).
///
/// A supernode of `w` columns with `r` rows below its diagonal block costs `w^3/6`
/// (its dense Cholesky) `+ r w^2/2` (the triangular solve below it) `+ r^2 w/2` (its update
/// of the rest), and a simplicial column of `c` entries `c^2/2` (George & Liu, *Computer
/// Solution of Large Sparse Positive Definite Systems*, 1981, ch. 2).
pub fn cholesky_size(a: &Csr) -> Option<FactorSize> {
    let n = a.rows;
    if n == 0 || a.rows != a.cols {
        return None;
    }
    let mut t = Vec::with_capacity(2 * a.nnz() + n);
    for i in 0..n {
        t.push((i, i, 1.0));
        for p in a.indptr[i]..a.indptr[i + 1] {
            let j = a.indices[p];
            t.push((i, j, 1.0));
            t.push((j, i, 1.0));
        }
    }
    let pattern = Csr::from_triplets(n, n, &t);
    let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.indptr, None, &pattern.indices);
    let symbolic = factorize_symbolic_cholesky(
        sym,
        faer::Side::Lower,
        SymmetricOrdering::Amd,
        Default::default(),
    )
    .ok()?;
    let (entries, factor) = match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            let mut work = 0.0;
            for c in s.col_ptr().windows(2) {
                let c = (c[1] - c[0]) as f64;
                work += 0.5 * c * c;
            }
            (s.len_val() as f64, work)
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            let (begin, end, rows) = (
                s.supernode_begin(),
                s.supernode_end(),
                s.col_ptr_for_row_idx(),
            );
            let (mut entries, mut work) = (0.0, 0.0);
            for k in 0..s.n_supernodes() {
                let w = (end[k] - begin[k]) as f64;
                let r = (rows[k + 1] - rows[k]) as f64;
                entries += w * (w + 1.0) / 2.0 + r * w;
                work += w * w * w / 6.0 + r * w * w / 2.0 + r * r * w / 2.0;
            }
            (entries, work)
        }
    };
    Some(FactorSize {
        entries,
        factor,
        solve: 2.0 * entries,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(n: usize) -> Csr {
        let mut t = Vec::new();
        for i in 0..n {
            t.push((i, i, 2.0));
            if i + 1 < n {
                t.push((i, i + 1, -1.0));
                t.push((i + 1, i, -1.0));
            }
        }
        Csr::from_triplets(n, n, &t)
    }

    fn grid(m: usize) -> Csr {
        let mut t = Vec::new();
        for i in 0..m {
            for j in 0..m {
                let c = i * m + j;
                t.push((c, c, 4.0));
                if j + 1 < m {
                    t.push((c, c + 1, -1.0));
                    t.push((c + 1, c, -1.0));
                }
                if i + 1 < m {
                    t.push((c, c + m, -1.0));
                    t.push((c + m, c, -1.0));
                }
            }
        }
        Csr::from_triplets(m * m, m * m, &t)
    }

    #[test]
    fn a_tridiagonal_matrix_has_no_fill() {
        // L of a tridiagonal matrix is bidiagonal in any minimum-degree order that keeps it a
        // path: 2n - 1 entries, and at most a few multiply-adds a column.
        let f = cholesky_size(&chain(1000)).unwrap();
        assert!(f.entries >= 1999.0 && f.entries <= 2.0 * 1999.0, "{f:?}");
        assert!(f.factor <= 10.0 * 1000.0, "{f:?}");
        assert_eq!(f.solve, 2.0 * f.entries);
    }

    #[test]
    fn a_grid_fills_like_nested_dissection() {
        // An m x m grid: at least its own lower triangle (3 m^2 - 2 m entries), at most the
        // band of width m (m^3 entries, m^4 multiply-adds); a minimum-degree order reaches
        // O(m^2 log m) entries and O(m^3) work (George 1973), far below the band.
        for m in [20usize, 60] {
            let f = cholesky_size(&grid(m)).unwrap();
            let (m2, m3) = ((m * m) as f64, (m * m * m) as f64);
            assert!(f.entries >= 3.0 * m2 - 2.0 * m as f64, "{m}: {f:?}");
            assert!(f.entries <= 0.5 * m3, "{m}: {f:?}");
            assert!(f.factor <= 0.2 * m3 * m as f64, "{m}: {f:?}");
            assert!(f.factor >= m3 / 6.0, "{m}: the last separator alone: {f:?}");
        }
    }
}
