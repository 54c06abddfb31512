//! The eigenvalues of a small map that carries nothing (a two-step method's 4 x 4 map of a
//! mode), as roots of its characteristic polynomial formed in the probe's number type.
//!
//! The polynomial `mu^m + p1 mu^(m-1) + ... + pm` comes from the Faddeev-LeVerrier recursion
//! in `T` (double-double for a probe); its roots start from the `f64` eigenvalues of the map
//! (real Schur) and are refined by Newton's iteration on the polynomial in complex `T`
//! arithmetic, so that they are those of the probed map to the precision of `T` wherever they
//! are simple. Each root comes with its sensitivity `1 / |p'(mu)|` (or `sqrt` of the
//! polynomial's rounding where `p'` vanishes: a double root).

use nalgebra::{Complex, DMatrix};

use crate::real::Real;

/// A root `re + i im` of the characteristic polynomial, in `T`, with `|p'(mu)|` in `f64`.
#[derive(Clone, Copy, Debug)]
pub struct Root<T> {
    pub re: T,
    pub im: T,
    pub slope: f64,
}

/// The coefficients `[1, p1, ..., pm]` of `det(mu I - A)` of the `m x m` row-major `a`.
pub fn coefficients<T: Real>(a: &[T], m: usize) -> Vec<T> {
    let mut c = vec![T::zero(); m + 1];
    c[0] = T::one();
    // M_1 = I; c_k = -tr(A M_k) / k; M_(k+1) = A M_k + c_k I.
    let mut mk = vec![T::zero(); m * m];
    for i in 0..m {
        mk[i * m + i] = T::one();
    }
    let mut am = vec![T::zero(); m * m];
    for (k, ck) in c.iter_mut().enumerate().skip(1) {
        for i in 0..m {
            for j in 0..m {
                let mut s = T::zero();
                for l in 0..m {
                    s += a[i * m + l] * mk[l * m + j];
                }
                am[i * m + j] = s;
            }
        }
        let tr = (0..m).fold(T::zero(), |s, i| s + am[i * m + i]);
        *ck = -tr / T::from_f64(k as f64);
        mk.copy_from_slice(&am);
        for i in 0..m {
            mk[i * m + i] += *ck;
        }
    }
    c
}

/// `p(z)` and `p'(z)` at `z = (re, im)` by Horner's rule in complex `T`.
fn eval<T: Real>(c: &[T], re: T, im: T) -> ((T, T), (T, T)) {
    let (mut p, mut dp) = ((T::zero(), T::zero()), (T::zero(), T::zero()));
    for &ck in c {
        dp = (dp.0 * re - dp.1 * im + p.0, dp.0 * im + dp.1 * re + p.1);
        p = (p.0 * re - p.1 * im + ck, p.0 * im + p.1 * re);
    }
    (p, dp)
}

/// The roots of the characteristic polynomial of `a` (`m x m`, row-major), refined in `T`
/// from the `f64` eigenvalues; None when the `f64` Schur iteration does not converge or an
/// entry is not finite. Roots whose `f64` estimates are real stay real.
pub fn roots<T: Real>(a: &[T], m: usize) -> Option<(Vec<T>, Vec<Root<T>>)> {
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let f = DMatrix::from_fn(m, m, |i, j| a[i * m + j].to_f64());
    let scale = f.amax().max(f64::MIN_POSITIVE);
    let est: Vec<Complex<f64>> = nalgebra::Schur::try_new(f / scale, f64::EPSILON, 1000)?
        .complex_eigenvalues()
        .iter()
        .map(|z| z * scale)
        .collect();
    let c = coefficients(a, m);
    let mut out = Vec::with_capacity(m);
    for z in est {
        let real = z.im == 0.0;
        let (mut re, mut im) = (T::from_f64(z.re), T::from_f64(z.im));
        let size = |p: (T, T)| p.0.to_f64().hypot(p.1.to_f64());
        let mut last = size(eval(&c, re, im).0);
        for _ in 0..100 {
            let (p, dp) = eval(&c, re, im);
            let d2 = dp.0 * dp.0 + dp.1 * dp.1;
            if d2.to_f64() == 0.0 || last == 0.0 {
                break;
            }
            // delta = p / p'.
            let dre = (p.0 * dp.0 + p.1 * dp.1) / d2;
            let dim = (p.1 * dp.0 - p.0 * dp.1) / d2;
            let (nre, nim) = (re - dre, if real { im } else { im - dim });
            let next = size(eval(&c, nre, nim).0);
            if next.partial_cmp(&last) != Some(std::cmp::Ordering::Less) {
                break;
            }
            (re, im, last) = (nre, nim, next);
        }
        let (_, dp) = eval(&c, re, im);
        out.push(Root {
            re,
            im,
            slope: size(dp),
        });
    }
    Some((c, out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::Dd;

    #[test]
    fn a_companion_matrix_gives_its_polynomial_and_roots() {
        // (mu - 0.5)(mu + 0.25)(mu^2 - mu + 0.5): roots 0.5, -0.25, 0.5 +- 0.5i.
        let p = [1.0, -1.25, 0.625, 0.0, -0.0625];
        let mut a = [Dd::zero(); 16];
        for j in 0..4 {
            a[j] = Dd::from_f64(-p[j + 1]);
        }
        for i in 1..4 {
            a[i * 4 + i - 1] = Dd::one();
        }
        let (c, r) = roots(&a, 4).unwrap();
        for (ck, pk) in c.iter().zip(p) {
            assert!((ck.to_f64() - pk).abs() < 1e-30, "{c:?}");
        }
        let mut found: Vec<(f64, f64)> = r.iter().map(|z| (z.re.to_f64(), z.im.to_f64())).collect();
        found.sort_by(|x, y| x.partial_cmp(y).unwrap());
        let want = [(-0.25, 0.0), (0.5, -0.5), (0.5, 0.0), (0.5, 0.5)];
        for (f, w) in found.iter().zip(want) {
            assert!(
                (f.0 - w.0).abs() < 1e-30 && (f.1 - w.1).abs() < 1e-30,
                "{found:?}"
            );
        }
    }
}
