//! Dense LU and Cholesky factorizations generic over the number type, for the Newton matrices
//! of implicit stages (and, in double-double, of the probed one-step maps).
//!
//! Gaussian elimination with partial pivoting and the Cholesky factorization `A = L L^T` as in
//! Golub and Van Loan, *Matrix Computations*, 4th ed., 3.4 and 4.2. Both factor in place into
//! storage allocated when the factor is made, so that refactoring (a nonlinear Newton
//! iteration) allocates nothing.

use crate::real::Real;

/// A factorization failed: a zero or non-finite pivot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Singular;

/// `P A = L U` of an n x n matrix, row-major.
#[derive(Clone, Debug)]
pub struct DenseLu<T> {
    n: usize,
    a: Vec<T>,
    piv: Vec<usize>,
}

impl<T: Real> DenseLu<T> {
    pub fn new(n: usize) -> Self {
        DenseLu {
            n,
            a: vec![T::zero(); n * n],
            piv: (0..n).collect(),
        }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// The matrix to factor, row-major; fill it, then call [`DenseLu::factor`].
    pub fn matrix_mut(&mut self) -> &mut [T] {
        &mut self.a
    }

    /// Factor the matrix held in place.
    pub fn factor(&mut self) -> Result<(), Singular> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best.is_finite() && best > T::zero()) {
                return Err(Singular);
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let pivot = a[k * n + k];
            for i in k + 1..n {
                let l = a[i * n + k] / pivot;
                a[i * n + k] = l;
                if l != T::zero() {
                    for j in k + 1..n {
                        let u = a[k * n + j];
                        a[i * n + j] -= l * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve `A x = b` in place.
    pub fn solve(&self, b: &mut [T]) {
        let (n, a) = (self.n, &self.a);
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for j in 0..i {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s / a[i * n + i];
        }
    }
}

/// `A = L L^T` of a symmetric positive definite matrix, row-major (the lower triangle is read).
#[derive(Clone, Debug)]
pub struct DenseCholesky<T> {
    n: usize,
    l: Vec<T>,
}

impl<T: Real> DenseCholesky<T> {
    pub fn new(n: usize) -> Self {
        DenseCholesky {
            n,
            l: vec![T::zero(); n * n],
        }
    }

    pub fn matrix_mut(&mut self) -> &mut [T] {
        &mut self.l
    }

    /// Factor in place; `Err` when the matrix is not (numerically) positive definite.
    pub fn factor(&mut self) -> Result<(), Singular> {
        let (n, l) = (self.n, &mut self.l);
        for j in 0..n {
            let mut d = l[j * n + j];
            for k in 0..j {
                d -= l[j * n + k] * l[j * n + k];
            }
            if !(d.is_finite() && d > T::zero()) {
                return Err(Singular);
            }
            let d = d.sqrt();
            l[j * n + j] = d;
            for i in j + 1..n {
                let mut s = l[i * n + j];
                for k in 0..j {
                    s -= l[i * n + k] * l[j * n + k];
                }
                l[i * n + j] = s / d;
            }
        }
        Ok(())
    }

    pub fn solve(&self, b: &mut [T]) {
        let (n, l) = (self.n, &self.l);
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i * n + k] * b[k];
            }
            b[i] = s / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= l[k * n + i] * b[k];
            }
            b[i] = s / l[i * n + i];
        }
    }
}

/// Cholesky when the matrix is symmetric and positive definite (cheaper, and stable without
/// pivoting), LU with partial pivoting otherwise.
#[derive(Clone, Debug)]
pub struct DenseFactor<T> {
    n: usize,
    lu: DenseLu<T>,
    cholesky: DenseCholesky<T>,
    /// Which of the two holds the current factorization.
    use_cholesky: bool,
    /// Where [`DenseFactor::factor_with`] builds the matrix.
    scratch: Vec<T>,
}

impl<T: Real> DenseFactor<T> {
    /// Storage for n x n factorizations, allocated once: refactoring allocates nothing.
    pub fn new(n: usize) -> Self {
        DenseFactor {
            n,
            lu: DenseLu::new(n),
            cholesky: DenseCholesky::new(n),
            use_cholesky: false,
            scratch: vec![T::zero(); n * n],
        }
    }

    /// Factor `m` (row-major n x n).
    pub fn factor_from(&mut self, m: &[T]) -> Result<(), Singular> {
        let n = self.n;
        debug_assert_eq!(m.len(), n * n);
        let symmetric = (0..n).all(|i| (0..i).all(|j| m[i * n + j] == m[j * n + i]));
        if symmetric {
            self.cholesky.matrix_mut().copy_from_slice(m);
            if self.cholesky.factor().is_ok() {
                self.use_cholesky = true;
                return Ok(());
            }
        }
        self.use_cholesky = false;
        self.lu.matrix_mut().copy_from_slice(m);
        self.lu.factor()
    }

    /// Factor the matrix that `fill` writes (row-major n x n, every entry) into storage held
    /// here, so that a Newton iteration's refactoring allocates nothing.
    pub fn factor_with(&mut self, fill: impl FnOnce(&mut [T])) -> Result<(), Singular> {
        let mut m = std::mem::take(&mut self.scratch);
        fill(&mut m);
        let r = self.factor_from(&m);
        self.scratch = m;
        r
    }

    pub fn solve(&self, b: &mut [T]) {
        if self.use_cholesky {
            self.cholesky.solve(b)
        } else {
            self.lu.solve(b)
        }
    }

    pub fn is_cholesky(&self) -> bool {
        self.use_cholesky
    }

    pub fn n(&self) -> usize {
        self.n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::Dd;

    #[test]
    fn lu_solves_with_pivoting() {
        // A zero leading pivot needs a row swap.
        let mut f = DenseLu::<f64>::new(3);
        f.matrix_mut()
            .copy_from_slice(&[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0]);
        f.factor().unwrap();
        let mut b = [5.0, 3.0, 4.0]; // x = (1, 2, 1)
        f.solve(&mut b);
        for (got, want) in b.iter().zip([1.0, 2.0, 1.0]) {
            assert!((got - want).abs() < 1e-14, "{b:?}");
        }
        let mut s = DenseLu::<f64>::new(2);
        s.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(s.factor(), Err(Singular));
    }

    #[test]
    fn cholesky_is_chosen_for_spd_and_lu_otherwise() {
        let spd = [4.0, 1.0, 1.0, 3.0];
        let mut f = DenseFactor::<f64>::new(2);
        f.factor_from(&spd).unwrap();
        assert!(f.is_cholesky());
        let mut b = [1.0, 2.0];
        f.solve(&mut b);
        assert!((4.0 * b[0] + b[1] - 1.0).abs() < 1e-15 && (b[0] + 3.0 * b[1] - 2.0).abs() < 1e-15);
        // Symmetric indefinite: Cholesky fails, LU takes over.
        f.factor_from(&[1.0, 2.0, 2.0, 1.0]).unwrap();
        assert!(!f.is_cholesky());
        let mut b = [3.0, 3.0];
        f.solve(&mut b);
        assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn double_double_lu_keeps_its_precision() {
        // Hilbert 4x4 is ill-conditioned (cond ~ 1.5e4): dd leaves residuals near 1e-28.
        let n = 4;
        let mut f = DenseLu::<Dd>::new(n);
        for i in 0..n {
            for j in 0..n {
                f.matrix_mut()[i * n + j] = Dd::one() / Dd::from_f64((i + j + 1) as f64);
            }
        }
        let h: Vec<Dd> = f.matrix_mut().to_vec();
        f.factor().unwrap();
        let mut b = vec![Dd::one(); n];
        f.solve(&mut b);
        for i in 0..n {
            let mut r = Dd::zero();
            for j in 0..n {
                r += h[i * n + j] * b[j];
            }
            assert!((r - Dd::one()).abs().to_f64() < 1e-27);
        }
    }
}
