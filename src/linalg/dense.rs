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

// The four algorithms below are written once, over row-major slices of an n x n matrix, and
// inlined into both the run-time sized factors ([`DenseLu`], [`DenseCholesky`], [`DenseFactor`])
// and the compile-time sized [`FixedFactor`]: the same source, so the same operations in the same
// order, and bitwise the same results (with `n` a constant the loops unroll; a 1 x 1 Cholesky
// solve is two divisions by the square root, as at run time).

/// Gaussian elimination with partial pivoting in place: `P A = L U`, the multipliers below the
/// diagonal, the pivot rows in `piv`.
#[inline(always)]
fn lu_factor<T: Real>(n: usize, a: &mut [T], piv: &mut [usize]) -> Result<(), Singular> {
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
        piv[k] = p;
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

/// Solve `A x = b` in place from [`lu_factor`]'s factors.
#[inline(always)]
fn lu_solve<T: Real>(n: usize, a: &[T], piv: &[usize], b: &mut [T]) {
    for (k, &p) in piv[..n].iter().enumerate() {
        b.swap(k, p);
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

/// `A = L L^T` in place (the lower triangle is read and overwritten by L).
#[inline(always)]
fn cholesky_factor<T: Real>(n: usize, l: &mut [T]) -> Result<(), Singular> {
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

/// Solve `L L^T x = b` in place from [`cholesky_factor`]'s factor.
#[inline(always)]
fn cholesky_solve<T: Real>(n: usize, l: &[T], b: &mut [T]) {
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

/// Whether the row-major n x n `m` is exactly symmetric.
#[inline(always)]
fn symmetric<T: Real>(n: usize, m: &[T]) -> bool {
    (0..n).all(|i| (0..i).all(|j| m[i * n + j] == m[j * n + i]))
}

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
        lu_factor(self.n, &mut self.a, &mut self.piv)
    }

    /// Solve `A x = b` in place.
    pub fn solve(&self, b: &mut [T]) {
        lu_solve(self.n, &self.a, &self.piv, b)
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
        cholesky_factor(self.n, &mut self.l)
    }

    pub fn solve(&self, b: &mut [T]) {
        cholesky_solve(self.n, &self.l, b)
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
        if symmetric(n, m) {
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

/// [`DenseFactor`] of an N x N matrix with N known at compile time: the matrix, its factors and
/// the pivots in arrays (no heap, no run-time sizes), factored and solved by the same code.
#[derive(Clone, Debug)]
pub struct FixedFactor<T, const N: usize> {
    /// The Cholesky factor L or the LU factors, whichever `use_cholesky` says.
    a: [[T; N]; N],
    piv: [usize; N],
    use_cholesky: bool,
}

impl<T: Real, const N: usize> Default for FixedFactor<T, N> {
    fn default() -> Self {
        FixedFactor {
            a: [[T::zero(); N]; N],
            piv: std::array::from_fn(|i| i),
            use_cholesky: false,
        }
    }
}

impl<T: Real, const N: usize> FixedFactor<T, N> {
    /// Factor `m` (row-major N x N) as [`DenseFactor::factor_from`] does.
    #[inline]
    pub fn factor_from(&mut self, m: &[T]) -> Result<(), Singular> {
        debug_assert_eq!(m.len(), N * N);
        let a = self.a.as_flattened_mut();
        if symmetric(N, m) {
            a.copy_from_slice(m);
            if cholesky_factor(N, a).is_ok() {
                self.use_cholesky = true;
                return Ok(());
            }
        }
        self.use_cholesky = false;
        a.copy_from_slice(m);
        lu_factor(N, a, &mut self.piv)
    }

    /// Factor the matrix that `fill` writes (row-major N x N, every entry), built on the stack.
    #[inline]
    pub fn factor_with(&mut self, fill: impl FnOnce(&mut [T])) -> Result<(), Singular> {
        let mut m = [[T::zero(); N]; N];
        fill(m.as_flattened_mut());
        self.factor_from(m.as_flattened())
    }

    #[inline(always)]
    pub fn solve(&self, b: &mut [T]) {
        let a = self.a.as_flattened();
        if self.use_cholesky {
            cholesky_solve(N, a, b)
        } else {
            lu_solve(N, a, &self.piv, b)
        }
    }

    pub fn is_cholesky(&self) -> bool {
        self.use_cholesky
    }
}

/// The stage factor of an equation whose implicit stages have N unknowns each: a
/// [`FixedFactor`] for one stage at a time (every diagonally implicit tableau, Newmark and its
/// family), a [`DenseFactor`] for the `s N` unknowns of coupled stages (a fully implicit
/// tableau such as Gauss-Legendre), whose size is known only at run time.
#[derive(Clone, Debug)]
pub enum SmallFactor<T, const N: usize> {
    Fixed(FixedFactor<T, N>),
    Dense(DenseFactor<T>),
}

impl<T: Real, const N: usize> SmallFactor<T, N> {
    /// Storage for n x n factorizations: fixed when n = N.
    pub fn new(n: usize) -> Self {
        if n == N {
            SmallFactor::Fixed(FixedFactor::default())
        } else {
            SmallFactor::Dense(DenseFactor::new(n))
        }
    }

    pub fn n(&self) -> usize {
        match self {
            SmallFactor::Fixed(_) => N,
            SmallFactor::Dense(f) => f.n(),
        }
    }

    pub fn factor_from(&mut self, m: &[T]) -> Result<(), Singular> {
        match self {
            SmallFactor::Fixed(f) => f.factor_from(m),
            SmallFactor::Dense(f) => f.factor_from(m),
        }
    }

    pub fn factor_with(&mut self, fill: impl FnOnce(&mut [T])) -> Result<(), Singular> {
        match self {
            SmallFactor::Fixed(f) => f.factor_with(fill),
            SmallFactor::Dense(f) => f.factor_with(fill),
        }
    }

    #[inline(always)]
    pub fn solve(&self, b: &mut [T]) {
        match self {
            SmallFactor::Fixed(f) => f.solve(b),
            SmallFactor::Dense(f) => f.solve(b),
        }
    }

    pub fn is_cholesky(&self) -> bool {
        match self {
            SmallFactor::Fixed(f) => f.is_cholesky(),
            SmallFactor::Dense(f) => f.is_cholesky(),
        }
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

    /// The compile-time factor against the run-time one on the same matrices: the same bits
    /// of the solution (same code, same order of operations), on both of its paths: Cholesky
    /// for a symmetric positive definite matrix, LU (with a row swap) for a non-symmetric or
    /// an indefinite one, and the same refusal of a singular one.
    #[test]
    fn fixed_factor_is_bitwise_the_dense_factor() {
        fn both<const N: usize>(m: &[f64], b: &[f64]) -> Option<(bool, Vec<u64>)> {
            let mut dense = DenseFactor::<f64>::new(N);
            let mut fixed = FixedFactor::<f64, N>::default();
            let (d, f) = (dense.factor_from(m), fixed.factor_from(m));
            assert_eq!(d, f, "{m:?}");
            d.ok()?;
            assert_eq!(dense.is_cholesky(), fixed.is_cholesky());
            let (mut bd, mut bf) = (b.to_vec(), b.to_vec());
            dense.solve(&mut bd);
            fixed.solve(&mut bf);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&bd), bits(&bf), "{m:?}");
            Some((fixed.is_cholesky(), bits(&bf)))
        }
        // 1 x 1: Cholesky when positive (r / sqrt(m) / sqrt(m)), LU when negative (r / m).
        let (chol, x) = both::<1>(&[1.0 + 1e-3 * 0.3], &[0.7]).unwrap();
        let l = (1.0f64 + 1e-3 * 0.3).sqrt();
        assert!(chol && x == [(0.7 / l / l).to_bits()]);
        let (chol, x) = both::<1>(&[-3.0], &[0.7]).unwrap();
        assert!(!chol && x == [(0.7f64 / -3.0).to_bits()]);
        assert!(both::<1>(&[0.0], &[1.0]).is_none());
        // 2 x 2: SPD, non-symmetric with a zero leading pivot, symmetric indefinite, singular.
        assert!(both::<2>(&[4.0, 1.0, 1.0, 3.0], &[1.0, 2.0]).unwrap().0);
        assert!(!both::<2>(&[0.0, 2.0, 1.0, 0.3], &[1.0, 2.0]).unwrap().0);
        assert!(!both::<2>(&[1.0, 2.0, 2.0, 1.0], &[3.0, -1.0]).unwrap().0);
        assert!(both::<2>(&[1.0, 2.0, 2.0, 4.0], &[1.0, 1.0]).is_none());
        // The small factor picks the fixed storage for N unknowns only.
        assert!(matches!(
            SmallFactor::<f64, 2>::new(2),
            SmallFactor::Fixed(_)
        ));
        assert!(matches!(
            SmallFactor::<f64, 2>::new(4),
            SmallFactor::Dense(_)
        ));
        assert_eq!(SmallFactor::<f64, 2>::new(4).n(), 4);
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
