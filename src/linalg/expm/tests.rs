//! Deterministic tests. Each accuracy test prints the error it reached
//! (`cargo test --release -- --nocapture` to see them).

use super::*;
use nalgebra::DMatrix;
use nalgebra::linalg::Schur;

// ------------------------------------------------------------------ helpers

/// SplitMix64, uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn matrix(&mut self, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| self.next())
    }
    fn vector(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.next()).collect()
    }
}

fn rel_mat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    norm1(&(a - b)) / norm1(b)
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn diff_inf(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// Spectral abscissa (nalgebra's unbounded `complex_eigenvalues` can loop
/// forever on e.g. permutation matrices, so the iteration count is bounded).
fn spectral_abscissa(j: &DMatrix<f64>) -> f64 {
    let schur = Schur::try_new(j.clone(), f64::EPSILON, 100 * j.nrows() + 100)
        .expect("QR iteration converged in the test helper");
    schur
        .complex_eigenvalues()
        .iter()
        .fold(f64::NEG_INFINITY, |m, z| m.max(z.re))
}

/// Error of `y` against `yref`, relative to `max(‖y_ref‖∞, e^{αt}‖y0‖∞)`.
fn rel_err(y: &[f64], yref: &[f64], alpha: f64, t: f64, y0: &[f64]) -> f64 {
    let scale = inf_norm(yref).max((alpha * t).exp() * inf_norm(y0));
    diff_inf(y, yref) / scale
}

fn expm_times(j: &DMatrix<f64>, t: f64, y0: &[f64]) -> Vec<f64> {
    let e = expm(&(j * t)).unwrap();
    (e * DVector::from_column_slice(y0)).as_slice().to_vec()
}

fn eval(le: &LinearExact, t: f64) -> Vec<f64> {
    let mut out = vec![0.0; le.dim()];
    le.eval(t, &mut out);
    out
}

/// Double-double numbers for reference solutions (test only).
#[derive(Clone, Copy, Debug)]
struct D2(f64, f64);
fn quick_two_sum(a: f64, b: f64) -> D2 {
    let s = a + b;
    D2(s, b - (s - a))
}
fn dd_add(a: D2, b: D2) -> D2 {
    let (s, e) = two_sum(a.0, b.0);
    quick_two_sum(s, e + a.1 + b.1)
}
fn dd_mul(a: D2, b: D2) -> D2 {
    let (p, e) = two_prod(a.0, b.0);
    quick_two_sum(p, e + a.0 * b.1 + a.1 * b.0)
}
fn dd_div_f(a: D2, b: f64) -> D2 {
    let q1 = a.0 / b;
    let (p, e) = two_prod(q1, b);
    let r = ((a.0 - p) - e) + a.1;
    quick_two_sum(q1, r / b)
}
const DD_PI: D2 = D2(std::f64::consts::PI, 1.224_646_799_147_353_2e-16);
fn dd_sin(x: D2) -> D2 {
    let x2 = dd_mul(x, x);
    let mut term = x;
    let mut sum = x;
    for k in 1..40 {
        let d = (2 * k) as f64 * (2 * k + 1) as f64;
        term = dd_div_f(dd_mul(term, x2), -d);
        sum = dd_add(sum, term);
        if term.0.abs() < 1e-40 {
            break;
        }
    }
    sum
}
/// `ω t` reduced modulo 2π, with `ω` in double-double.
fn dd_phase(omega: D2, t: f64) -> f64 {
    let ph = dd_mul(omega, D2(t, 0.0));
    let k = (ph.0 / std::f64::consts::TAU).round();
    let two_pi = D2(TWO_PI_HI, TWO_PI_LO);
    let r = dd_add(ph, dd_mul(D2(-k, 0.0), two_pi));
    r.0 + r.1
}

/// First-order Jacobian of an `m`-mass chain (unit masses and springs, fixed
/// ends): state `(x, v)`, `J = [[0, I], [−K, 0]]`, `K = tridiag(−1, 2, −1)`.
fn chain_jacobian(m: usize) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(2 * m, 2 * m);
    for i in 0..m {
        j[(i, m + i)] = 1.0;
        j[(m + i, i)] = -2.0;
        if i > 0 {
            j[(m + i, i - 1)] = 1.0;
        }
        if i + 1 < m {
            j[(m + i, i + 1)] = 1.0;
        }
    }
    j
}

/// Modal solution of the chain with frequencies `ω_k = 2 sin(kπ/(2(m+1)))`
/// computed in double-double and phases reduced in double-double.
fn chain_reference(m: usize, y0: &[f64], t: f64) -> Vec<f64> {
    let np1 = (m + 1) as f64;
    let mut y = vec![0.0; 2 * m];
    for k in 1..=m {
        let omega_dd = dd_mul(
            D2(2.0, 0.0),
            dd_sin(dd_div_f(dd_mul(DD_PI, D2(k as f64, 0.0)), 2.0 * np1)),
        );
        let omega = omega_dd.0;
        let theta = dd_phase(omega_dd, t);
        let (sn, cs) = theta.sin_cos();
        let norm = (2.0 / np1).sqrt();
        let phi: Vec<f64> = (1..=m)
            .map(|i| norm * (i as f64 * k as f64 * std::f64::consts::PI / np1).sin())
            .collect();
        let a: f64 = (0..m).map(|i| phi[i] * y0[i]).sum();
        let b: f64 = (0..m).map(|i| phi[i] * y0[m + i]).sum();
        for i in 0..m {
            y[i] += phi[i] * (a * cs + b / omega * sn);
            y[m + i] += phi[i] * (-a * omega * sn + b * cs);
        }
    }
    y
}

fn chain_y0(m: usize) -> Vec<f64> {
    (0..2 * m)
        .map(|i| {
            let x = i as f64;
            if i < m {
                (1.3 * x).sin() + 0.3
            } else {
                (2.1 * x).cos()
            }
        })
        .collect()
}

// ------------------------------------------------------------------ expm

#[test]
fn pade_coefficients_follow_the_recurrence() {
    // b_m = 1, b_{j} = b_{j+1} (j+1)(2m−j) / (m−j), exact in integers.
    for m in [3usize, 5, 7, 9, 13] {
        let mut b = vec![0u128; m + 1];
        b[m] = 1;
        for j in (0..m).rev() {
            let num = b[j + 1] * (j as u128 + 1) * (2 * m as u128 - j as u128);
            assert_eq!(num % (m as u128 - j as u128), 0);
            b[j] = num / (m as u128 - j as u128);
        }
        let have = pade_coeffs(m);
        for j in 0..=m {
            assert_eq!(have[j], b[j] as f64, "m = {m}, j = {j}");
        }
    }
}

#[test]
fn degree_selection_matches_thresholds() {
    assert_eq!(pade_degree_and_scaling(0.0), (3, 0));
    assert_eq!(pade_degree_and_scaling(0.01), (3, 0));
    assert_eq!(pade_degree_and_scaling(0.1), (5, 0));
    assert_eq!(pade_degree_and_scaling(0.9), (7, 0));
    assert_eq!(pade_degree_and_scaling(2.0), (9, 0));
    assert_eq!(pade_degree_and_scaling(5.0), (13, 0));
    assert_eq!(pade_degree_and_scaling(6.0), (13, 1));
    let (_, s) = pade_degree_and_scaling(1e4);
    assert!(1e4 * 2f64.powi(-s) <= THETA13 && 1e4 * 2f64.powi(1 - s) > THETA13);
}

#[test]
fn expm_zero_and_scaled_identity() {
    for n in [1usize, 2, 5] {
        let e = expm(&DMatrix::zeros(n, n)).unwrap();
        assert_eq!(e, DMatrix::identity(n, n));
    }
    assert_eq!(expm(&DMatrix::zeros(0, 0)).unwrap().shape(), (0, 0));
    let mut worst: f64 = 0.0;
    for c in [-30.0, -3.0, -1e-9, 0.5, 1.0, 7.0, 40.0] {
        let a = DMatrix::<f64>::identity(4, 4) * c;
        let e = expm(&a).unwrap();
        let r = rel_mat(&e, &(DMatrix::<f64>::identity(4, 4) * f64::exp(c)));
        worst = worst.max(r);
    }
    eprintln!("expm c*I: max rel err {worst:.2e}");
    assert!(worst < 1e-13);
}

#[test]
fn expm_diagonal() {
    let d = [-20.0, -5.0, -1.0, 0.0, 0.3, 2.0, 10.0];
    let a = DMatrix::from_diagonal(&DVector::from_column_slice(&d));
    let e = expm(&a).unwrap();
    let r = rel_mat(
        &e,
        &DMatrix::from_diagonal(&DVector::from_iterator(7, d.iter().map(|x| x.exp()))),
    );
    // Element-wise: every diagonal entry to high relative accuracy.
    let elem = d
        .iter()
        .enumerate()
        .map(|(i, x)| ((e[(i, i)] - x.exp()) / x.exp()).abs())
        .fold(0.0, f64::max);
    eprintln!("expm diagonal: rel err {r:.2e}, worst entry {elem:.2e}");
    assert!(r < 1e-13 && elem < 1e-12);
}

#[test]
fn expm_nilpotent_jordan() {
    // exp(αN) for the 5x5 shift N: Σ_k α^k N^k / k!.
    let mut worst: f64 = 0.0;
    for alpha in [1e-3, 1.0, 10.0, 1e3] {
        let n = 5;
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n - 1 {
            a[(i, i + 1)] = alpha;
        }
        let e = expm(&a).unwrap();
        let exact = DMatrix::from_fn(n, n, |i, j| {
            if j < i {
                0.0
            } else {
                let k = (j - i) as i32;
                alpha.powi(k) / (1..=k).map(f64::from).product::<f64>()
            }
        });
        worst = worst.max(rel_mat(&e, &exact));
    }
    eprintln!("expm nilpotent: max rel err {worst:.2e}");
    assert!(worst < 1e-13);
}

#[test]
fn expm_rotation() {
    let mut worst: f64 = 0.0;
    for wt in [1e-8, 1.0, 1e3, 6.28e4] {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, wt, -wt, 0.0]);
        let e = expm(&a).unwrap();
        let (s, c) = f64::sin_cos(wt);
        let exact = DMatrix::from_row_slice(2, 2, &[c, s, -s, c]);
        let r = rel_mat(&e, &exact);
        eprintln!("expm rotation wt = {wt:e}: rel err {r:.2e}");
        worst = worst.max(r);
    }
    assert!(worst < 1e-10);
}

#[test]
fn expm_jordan_2x2_nonnormal() {
    let mut worst: f64 = 0.0;
    for k in 0..=50 {
        let t = k as f64;
        let a = DMatrix::from_row_slice(2, 2, &[-t, 100.0 * t, 0.0, -t]);
        let e = expm(&a).unwrap();
        let et = (-t).exp();
        let exact = DMatrix::from_row_slice(2, 2, &[et, 100.0 * t * et, 0.0, et]);
        worst = worst.max(rel_mat(&e, &exact));
    }
    eprintln!("expm [[-1,100],[0,-1]] t = 0..50: max rel err {worst:.2e}");
    assert!(worst < 1e-12);
}

#[test]
fn expm_jordan_3x3() {
    let lam = -0.5;
    let mut worst: f64 = 0.0;
    for t in [0.1, 1.0, 10.0, 30.0] {
        let a = DMatrix::from_row_slice(3, 3, &[lam, 1.0, 0.0, 0.0, lam, 1.0, 0.0, 0.0, lam]) * t;
        let e = expm(&a).unwrap();
        let el = (lam * t).exp();
        let exact = DMatrix::from_row_slice(
            3,
            3,
            &[el, t * el, t * t / 2.0 * el, 0.0, el, t * el, 0.0, 0.0, el],
        );
        worst = worst.max(rel_mat(&e, &exact));
    }
    eprintln!("expm 3x3 Jordan: max rel err {worst:.2e}");
    assert!(worst < 1e-12);
}

#[test]
fn expm_large_norm_known_exponential() {
    // B = diag(rotation block (a, w = 1e4), Jordan block (λ, 50)); A = S B S⁻¹ with
    // S = P·diag(powers of two), so A is exact and exp(A) = S exp(B) S⁻¹ exactly.
    let (a0, w, lam, off): (f64, f64, f64, f64) = (-2.0, 1e4, -1.0, 50.0);
    let mut b = DMatrix::zeros(4, 4);
    b[(0, 0)] = a0;
    b[(1, 1)] = a0;
    b[(0, 1)] = w;
    b[(1, 0)] = -w;
    b[(2, 2)] = lam;
    b[(3, 3)] = lam;
    b[(2, 3)] = off;
    let (s, c) = w.sin_cos();
    let ea = a0.exp();
    let el = lam.exp();
    let mut eb = DMatrix::zeros(4, 4);
    eb[(0, 0)] = ea * c;
    eb[(0, 1)] = ea * s;
    eb[(1, 0)] = -ea * s;
    eb[(1, 1)] = ea * c;
    eb[(2, 2)] = el;
    eb[(3, 3)] = el;
    eb[(2, 3)] = off * el;
    let d = [8.0, 0.25, 32.0, 0.0625];
    let perm = [2usize, 0, 3, 1];
    let sim = |m: &DMatrix<f64>| {
        DMatrix::from_fn(4, 4, |i, j| {
            let (pi, pj) = (perm[i], perm[j]);
            d[pi] * m[(pi, pj)] / d[pj]
        })
    };
    let a = sim(&b);
    let exact = sim(&eb);
    let e = expm(&a).unwrap();
    let r1 = rel_mat(&e, &exact);
    // Non-normal triangular: exp([[x, y], [0, z]]) = [[e^x, y (e^x − e^z)/(x − z)], [0, e^z]].
    let (x, y, z): (f64, f64, f64) = (1.0, 1e4, -3.0);
    let a2 = DMatrix::from_row_slice(2, 2, &[x, y, 0.0, z]);
    let ex2 = DMatrix::from_row_slice(
        2,
        2,
        &[x.exp(), y * (x.exp() - z.exp()) / (x - z), 0.0, z.exp()],
    );
    let r2 = rel_mat(&expm(&a2).unwrap(), &ex2);
    eprintln!(
        "expm ||A||~1e4: similarity-transformed blocks {r1:.2e} (norm {:.1e}), triangular {r2:.2e}",
        norm1(&a)
    );
    assert!(r1 < 1e-10 && r2 < 1e-12);
}

#[test]
fn expm_inverse_identity_random() {
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    for &n in &[3usize, 8, 20, 50] {
        for _ in 0..3 {
            let a = rng.matrix(n) * (2.0 / (n as f64).sqrt());
            let e = expm(&a).unwrap();
            let ei = expm(&(-&a)).unwrap();
            let prod = &e * &ei;
            let err = norm1(&(prod - DMatrix::<f64>::identity(n, n)));
            // Scale by the conditioning of the product.
            let r = err / (norm1(&e) * norm1(&ei)).max(1.0);
            worst = worst.max(r);
        }
    }
    eprintln!("expm(A) expm(-A) - I: max scaled err {worst:.2e}");
    assert!(worst < 1e-14);
}

#[test]
fn expm_errors() {
    let mut a = DMatrix::<f64>::zeros(3, 3);
    a[(1, 2)] = f64::NAN;
    assert_eq!(expm(&a), Err(ExactError::NonFinite));
    a[(1, 2)] = f64::INFINITY;
    assert_eq!(expm(&a), Err(ExactError::NonFinite));
    assert!(matches!(
        expm(&DMatrix::zeros(2, 3)),
        Err(ExactError::Numerical(_))
    ));
    let big = DMatrix::<f64>::zeros(4001, 4001);
    assert_eq!(expm(&big), Err(ExactError::TooLarge { n: 4001 }));
    assert_eq!(
        LinearExact::new(&big, &vec![0.0; 4001]).err(),
        Some(ExactError::TooLarge { n: 4001 })
    );
}

// ------------------------------------------------------------------ LinearExact

#[test]
fn damped_oscillators_use_eigen() {
    // Underdamped k = 4, d = 0.5 and overdamped k = 1, d = 3: closed forms.
    let y0 = [0.7, -1.1];
    let (x0, v0) = (y0[0], y0[1]);
    let mut worst: f64 = 0.0;
    for (k, d) in [(4.0f64, 0.5f64), (1.0, 3.0), (100.0, 0.01)] {
        let j = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k, -d]);
        let le = LinearExact::new(&j, &y0).unwrap();
        assert_eq!(le.strategy(), "eigen", "k = {k}, d = {d}");
        let alpha = spectral_abscissa(&j);
        for t in [0.0, 0.1, 1.0, 7.5, 40.0, -0.3] {
            let y = eval(&le, t);
            let disc = d * d / 4.0 - k;
            let (x, v) = if disc < 0.0 {
                let w = (-disc).sqrt();
                let g = (-d * t / 2.0).exp();
                let (s, c) = (w * t).sin_cos();
                let b = (v0 + d * x0 / 2.0) / w;
                let x = g * (x0 * c + b * s);
                let v = g * (-d / 2.0 * (x0 * c + b * s) + (-x0 * w * s + b * w * c));
                (x, v)
            } else {
                let r = disc.sqrt();
                let (l1, l2) = (-d / 2.0 + r, -d / 2.0 - r);
                // x = A e^{l1 t} + B e^{l2 t}
                let bb = (v0 - l1 * x0) / (l2 - l1);
                let aa = x0 - bb;
                let x = aa * (l1 * t).exp() + bb * (l2 * t).exp();
                let v = aa * l1 * (l1 * t).exp() + bb * l2 * (l2 * t).exp();
                (x, v)
            };
            let e = rel_err(&y, &[x, v], alpha, t, &y0);
            let e2 = rel_err(&y, &expm_times(&j, t, &y0), alpha, t, &y0);
            worst = worst.max(e).max(e2);
        }
    }
    eprintln!("damped oscillators (eigen) vs closed form and expm: {worst:.2e}");
    assert!(worst < 1e-12);
}

#[test]
fn chain_uses_eigen() {
    let j = chain_jacobian(10);
    let le = LinearExact::new(&j, &chain_y0(10)).unwrap();
    assert_eq!(le.strategy(), "eigen");
    eprintln!("chain 20x20: kappa_1(W) = {:.2e}", le.eigen_condition());
    assert!(le.eigen_condition() < 1e3);
    assert!(le.flops_per_eval() < 2.0 * 400.0 + 4.0 * 20.0 + 40.0 * 20.0 + 1.0);
}

#[test]
fn defective_matrices_use_expm() {
    let crit = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -2.0]);
    let jord = DMatrix::from_row_slice(2, 2, &[-1.0, 100.0, 0.0, -1.0]);
    let y0 = [0.4, -0.9];
    let lc = LinearExact::new(&crit, &y0).unwrap();
    let lj = LinearExact::new(&jord, &y0).unwrap();
    assert_eq!(lc.strategy(), "expm");
    assert_eq!(lj.strategy(), "expm");
    eprintln!(
        "kappa estimates: critically damped {:.1e}, Jordan {:.1e}",
        lc.eigen_condition(),
        lj.eigen_condition()
    );
    assert!(lc.flops_per_eval() > 2.0 * 4.0 * 4.0);
    let mut worst: f64 = 0.0;
    for k in 0..=50 {
        let t = k as f64;
        let et = (-t).exp();
        // x'' + 2x' + x = 0: x = e^{-t}(x0 + (v0 + x0) t).
        let (x0, v0) = (y0[0], y0[1]);
        let xc = et * (x0 + (v0 + x0) * t);
        let vc = et * (v0 - (v0 + x0) * t);
        worst = worst.max(rel_err(&eval(&lc, t), &[xc, vc], -1.0, t, &y0));
        let yj = [et * (y0[0] + 100.0 * t * y0[1]), et * y0[1]];
        worst = worst.max(rel_err(&eval(&lj, t), &yj, -1.0, t, &y0));
    }
    eprintln!("defective (expm) t = 0..50 vs closed form: {worst:.2e}");
    assert!(worst < 1e-12);
}

#[test]
fn eigen_agrees_with_expm_random_stable_6x6() {
    let mut rng = Rng(2024);
    let mut worst: f64 = 0.0;
    let mut n_eigen = 0;
    let trials = 20;
    for _ in 0..trials {
        let g = rng.matrix(6);
        let shift = spectral_abscissa(&g) + 0.2;
        let j = g - DMatrix::<f64>::identity(6, 6) * shift;
        let y0 = rng.vector(6);
        let le = LinearExact::new(&j, &y0).unwrap();
        if le.strategy() == "eigen" {
            n_eigen += 1;
        }
        let alpha = spectral_abscissa(&j);
        for t in [0.0, 0.05, 0.7, 3.0, 12.0, 60.0, -0.4] {
            let e = rel_err(&eval(&le, t), &expm_times(&j, t, &y0), alpha, t, &y0);
            worst = worst.max(e);
        }
    }
    eprintln!("random stable 6x6: {n_eigen}/{trials} eigen, max rel diff to expm {worst:.2e}");
    assert_eq!(n_eigen, trials);
    assert!(worst < 1e-11);
}

#[test]
fn satisfies_the_ode() {
    // Fourth-order central difference of y(t) against J y(t).
    let mut rng = Rng(99);
    let g = rng.matrix(6) - DMatrix::<f64>::identity(6, 6) * 1.5;
    let cases = vec![
        (chain_jacobian(10), chain_y0(10)),
        (
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.5]),
            vec![1.0, 0.0],
        ),
        (g, rng.vector(6)),
        (
            DMatrix::from_row_slice(2, 2, &[-1.0, 100.0, 0.0, -1.0]),
            vec![0.3, 1.0],
        ),
    ];
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for (j, y0) in &cases {
        let le = LinearExact::new(j, y0).unwrap();
        for t in [0.0, 0.5, 3.0, 17.0] {
            let y = DVector::from_vec(eval(&le, t));
            let ym2 = DVector::from_vec(eval(&le, t - 2.0 * h));
            let ym1 = DVector::from_vec(eval(&le, t - h));
            let yp1 = DVector::from_vec(eval(&le, t + h));
            let yp2 = DVector::from_vec(eval(&le, t + 2.0 * h));
            let fd = (ym2 - yp2 + (yp1 - ym1) * 8.0) / (12.0 * h);
            let jy = j * &y;
            let scale = jy.amax().max(y.amax() * norm1(j));
            let e = (fd - jy).amax() / scale;
            worst = worst.max(e);
        }
    }
    eprintln!("ODE residual (4th-order central difference, h = 1e-3): {worst:.2e}");
    assert!(worst < 1e-9);
}

#[test]
fn long_horizon_rotation() {
    let w = 1.3;
    let j = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
    let y0 = [0.6, -0.8];
    let le = LinearExact::new(&j, &y0).unwrap();
    assert_eq!(le.strategy(), "eigen");
    let t_end = 1e4 * std::f64::consts::TAU / w;
    let mut worst: f64 = 0.0;
    let mut worst_expm: f64 = 0.0;
    for t in [t_end, t_end + 0.37, 0.5 * t_end + 1.1, 1e-3 * t_end] {
        let th = dd_phase(D2(w, 0.0), t);
        let (s, c) = th.sin_cos();
        let yref = [c * y0[0] + s * y0[1], -s * y0[0] + c * y0[1]];
        worst = worst.max(rel_err(&eval(&le, t), &yref, 0.0, t, &y0));
        worst_expm = worst_expm.max(rel_err(&expm_times(&j, t, &y0), &yref, 0.0, t, &y0));
    }
    eprintln!("rotation, 1e4 periods: eigen {worst:.2e}, expm {worst_expm:.2e}");
    assert!(worst < 1e-12);
    assert!(worst_expm < 1e-10);
}

#[test]
fn long_horizon_chain() {
    let m = 10;
    let j = chain_jacobian(m);
    let y0 = chain_y0(m);
    let le = LinearExact::new(&j, &y0).unwrap();
    assert_eq!(le.strategy(), "eigen");
    // Reference check at moderate t against expm as well.
    let mut worst_mod: f64 = 0.0;
    for t in [0.3, 5.0, 50.0] {
        let r = chain_reference(m, &y0, t);
        worst_mod = worst_mod
            .max(rel_err(&eval(&le, t), &r, 0.0, t, &y0))
            .max(rel_err(&expm_times(&j, t, &y0), &r, 0.0, t, &y0));
    }
    let omega1 = 2.0 * (std::f64::consts::PI / 22.0).sin();
    let t_end = 1e4 * std::f64::consts::TAU / omega1;
    let mut worst: f64 = 0.0;
    for t in [t_end, t_end - 3.3, 0.7 * t_end] {
        let r = chain_reference(m, &y0, t);
        worst = worst.max(rel_err(&eval(&le, t), &r, 0.0, t, &y0));
    }
    eprintln!(
        "chain 20x20: t <= 50 {worst_mod:.2e}; 1e4 slowest periods (t = {t_end:.4e}) {worst:.2e}"
    );
    assert!(worst_mod < 1e-12);
    assert!(worst < 1e-10);
}

#[test]
fn negative_time_and_t_zero() {
    let mut rng = Rng(5);
    let j = rng.matrix(5);
    let y0 = rng.vector(5);
    let le = LinearExact::new(&j, &y0).unwrap();
    assert!(diff_inf(&eval(&le, 0.0), &y0) / inf_norm(&y0) < 1e-13);
    let alpha = -spectral_abscissa(&(-&j));
    for t in [-0.5, -2.0] {
        let e = rel_err(&eval(&le, t), &expm_times(&j, t, &y0), alpha, t, &y0);
        assert!(e < 1e-11, "t = {t}: {e:e}");
    }
    let mut out = vec![0.0; 5];
    le.eval(f64::NAN, &mut out);
    assert!(out.iter().all(|v| v.is_nan()));
}

#[test]
fn linear_exact_errors() {
    let j = DMatrix::<f64>::identity(3, 3);
    let mut bad = j.clone();
    bad[(0, 2)] = f64::NAN;
    assert_eq!(
        LinearExact::new(&bad, &[1.0, 2.0, 3.0]).err(),
        Some(ExactError::NonFinite)
    );
    assert_eq!(
        LinearExact::new(&j, &[1.0, f64::INFINITY, 3.0]).err(),
        Some(ExactError::NonFinite)
    );
    assert!(matches!(
        LinearExact::new(&j, &[1.0]),
        Err(ExactError::Numerical(_))
    ));
    assert!(matches!(
        LinearExact::new(&DMatrix::zeros(2, 3), &[1.0, 2.0]),
        Err(ExactError::Numerical(_))
    ));
}

#[test]
fn diagonalizable_with_repeated_eigenvalues() {
    // Identity and a normal matrix with a double eigenvalue: eigen, exact.
    let j = DMatrix::<f64>::identity(4, 4) * -0.5;
    let y0 = [1.0, 2.0, -3.0, 0.5];
    let le = LinearExact::new(&j, &y0).unwrap();
    assert_eq!(le.strategy(), "eigen");
    for t in [1.0f64, 30.0] {
        let yr: Vec<f64> = y0.iter().map(|v| v * (-0.5 * t).exp()).collect();
        assert!(rel_err(&eval(&le, t), &yr, -0.5, t, &y0) < 1e-14);
    }
}

#[test]
fn long_horizon_chain_200() {
    // 100 masses (n = 200): 1e4 periods of the slowest mode is t ≈ 2.0e6,
    // the fastest mode turns through ≈ 4e6 rad.
    let m = 100;
    let j = chain_jacobian(m);
    let y0 = chain_y0(m);
    let le = LinearExact::new(&j, &y0).unwrap();
    assert_eq!(le.strategy(), "eigen");
    let omega1 = 2.0 * (std::f64::consts::PI / (2.0 * (m as f64 + 1.0))).sin();
    let t_end = 1e4 * std::f64::consts::TAU / omega1;
    let mut worst: f64 = 0.0;
    for t in [1.0, 100.0, t_end, 0.3 * t_end] {
        let r = chain_reference(m, &y0, t);
        let e = rel_err(&eval(&le, t), &r, 0.0, t, &y0);
        eprintln!("  chain 200x200 t = {t:.3e}: {e:.2e}");
        worst = worst.max(e);
    }
    eprintln!(
        "chain 200x200 (kappa {:.1e}): up to 1e4 slowest periods (t = {t_end:.3e}) {worst:.2e}",
        le.eigen_condition()
    );
    assert!(worst < 1e-10);
}

#[test]
fn nonnormal_diagonalizable_uses_eigen() {
    // [[-1, 100], [0, -2]]: distinct eigenvalues, strongly non-normal.
    let j = DMatrix::from_row_slice(2, 2, &[-1.0, 100.0, 0.0, -2.0]);
    let y0 = [0.5, -0.7];
    let le = LinearExact::new(&j, &y0).unwrap();
    assert_eq!(le.strategy(), "eigen");
    let mut worst: f64 = 0.0;
    for t in [0.0f64, 0.01, 0.7, 3.0, 20.0, 60.0] {
        let (e1, e2) = ((-t).exp(), (-2.0 * t).exp());
        let yr = [e1 * y0[0] + 100.0 * y0[1] * (e1 - e2), e2 * y0[1]];
        worst = worst.max(rel_err(&eval(&le, t), &yr, -1.0, t, &y0));
    }
    eprintln!(
        "[[-1,100],[0,-2]] (kappa {:.1e}) vs closed form: {worst:.2e}",
        le.eigen_condition()
    );
    assert!(worst < 1e-12);
}

#[test]
fn near_critical_damping_sweep() {
    // d = 2 ± δ, k = 1: eigenvalues m ± r with m = −d/2, r² = d²/4 − 1 (a nearly
    // equal real pair for +δ, a complex pair with tiny imaginary part for −δ);
    // κ grows like δ^{-1/2}. Closed form
    //   x = e^{mt} [x0 ch + (v0 − m x0) sh],  v = e^{mt} [v0 ch + (m v0 − x0 (m² − r²)) sh]
    // with ch = cosh(rt), sh = sinh(rt)/r (cos and sin(ωt)/ω for r = iω).
    let y0 = [1.0, -0.3];
    let mut worst: f64 = 0.0;
    for sign in [1.0, -1.0] {
        for delta in [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14] {
            let d: f64 = 2.0 + sign * delta;
            let j = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -d]);
            let le = LinearExact::new(&j, &y0).unwrap();
            let mm = -d / 2.0;
            // r² exactly for the stored d (d/2 − 1 is exact).
            let r2 = (d / 2.0 - 1.0) * (d / 2.0 + 1.0);
            let r = r2.abs().sqrt();
            let mut w: f64 = 0.0;
            for t in [0.5f64, 3.0, 10.0, 40.0] {
                let rt = r * t;
                let (ch, sh) = if rt < 1e-3 {
                    // Series in r² t² (valid for both signs of r²).
                    let z = r2 * t * t;
                    (
                        1.0 + z / 2.0 + z * z / 24.0,
                        t * (1.0 + z / 6.0 + z * z / 120.0),
                    )
                } else if r2 > 0.0 {
                    (rt.cosh(), rt.sinh() / r)
                } else {
                    (rt.cos(), rt.sin() / r)
                };
                let em = (mm * t).exp();
                let (x0, v0) = (y0[0], y0[1]);
                let x = em * (x0 * ch + (v0 - mm * x0) * sh);
                let v = em * (v0 * ch + (mm * v0 - x0 * (mm * mm - r2)) * sh);
                let alpha = mm + if r2 > 0.0 { r } else { 0.0 };
                w = w.max(rel_err(&eval(&le, t), &[x, v], alpha, t, &y0));
            }
            eprintln!(
                "near-critical d = 2 {} {delta:.0e}: {} (kappa {:.1e}), rel err {w:.2e}",
                if sign > 0.0 { "+" } else { "-" },
                le.strategy(),
                le.eigen_condition()
            );
            worst = worst.max(w);
        }
    }
    assert!(worst < 1e-10);
}

#[test]
fn cyclic_permutation_and_mixed_spectrum() {
    // Cyclic shift (eigenvalues on the unit circle) and a block matrix with a
    // zero eigenvalue, a real pair and a complex pair: any strategy, checked
    // against expm and against the ODE.
    let n = 6;
    let mut p = DMatrix::zeros(n, n);
    for i in 0..n {
        p[((i + 1) % n, i)] = 1.0;
    }
    let mut rng = Rng(31);
    let mut mixed = DMatrix::zeros(5, 5);
    mixed[(1, 1)] = -0.5;
    mixed[(2, 2)] = 0.1;
    mixed[(3, 3)] = -0.2;
    mixed[(4, 4)] = -0.2;
    mixed[(3, 4)] = 3.0;
    mixed[(4, 3)] = -3.0;
    let q = expm(&(rng.matrix(5) - rng.matrix(5).transpose())).unwrap(); // orthogonal
    let mixed = &q * mixed * q.transpose();
    // The cyclic shift has spectral abscissa 1 (eigenvalues: 6th roots of unity).
    for (j, alpha) in [(p, 1.0), (mixed, 0.1)] {
        let y0 = rng.vector(j.nrows());
        let le = LinearExact::new(&j, &y0).unwrap();
        let mut w: f64 = 0.0;
        for t in [0.3, 2.0, 15.0] {
            w = w.max(rel_err(
                &eval(&le, t),
                &expm_times(&j, t, &y0),
                alpha,
                t,
                &y0,
            ));
        }
        eprintln!(
            "{}x{}: {} (kappa {:.1e}), vs expm {w:.2e}",
            j.nrows(),
            j.nrows(),
            le.strategy(),
            le.eigen_condition()
        );
        assert!(w < 1e-11);
    }
}

#[test]
fn scalar_and_forced_expm() {
    let j = DMatrix::from_element(1, 1, -0.3);
    let le = LinearExact::new(&j, &[2.0]).unwrap();
    assert_eq!(le.strategy(), "eigen");
    let y = eval(&le, 10.0);
    assert!((y[0] - 2.0 * (-3.0f64).exp()).abs() < 1e-16);
    // The same chain through both strategies.
    let j = chain_jacobian(10);
    let y0 = chain_y0(10);
    let a = LinearExact::new(&j, &y0).unwrap();
    let b = LinearExact::with_cond_max(&j, &y0, 0.0).unwrap();
    assert_eq!((a.strategy(), b.strategy()), ("eigen", "expm"));
    assert!(b.flops_per_eval() > 100.0 * a.flops_per_eval());
    assert!(b.flops_per_eval_at(1.0) < b.flops_per_eval_at(1e4));
    let mut worst: f64 = 0.0;
    for t in [0.1, 2.0, 30.0, 400.0] {
        worst = worst.max(rel_err(&eval(&a, t), &eval(&b, t), 0.0, t, &y0));
    }
    eprintln!("chain: eigen vs forced expm up to t = 400: {worst:.2e}");
    assert!(worst < 1e-11);
}
