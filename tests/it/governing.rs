//! Issue 15 §1-2: the modal limit is the minimum over every mode (mass-proportional damping
//! lets the softest mode govern), a lightly damped mode's scan starts where its decay is
//! resolved, free (rigid-body) modes are not instability on the full map, and the full map of a
//! non-normal triangular J is as accurate as its exact eigenvalues. Every expected value is a
//! closed form computed here, per mode, from the chain's known frequencies (an independent
//! 2n x 2n reference is tests/ref/chain_limits.py).

use crate::systems::{method, omegas, system};
use nalgebra::Complex;
use teq::analysis::limits::{Analyzer, LimitKind};
use teq::equations::{AnyEquation, Params};
use teq::input::parse_matrix;

/// A tridiagonal n x n matrix, inline.
fn tridiag(n: usize, diag: f64, off: f64, ends: f64) -> String {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let r: Vec<String> = (0..n)
                .map(|j| {
                    let v = if i == j {
                        if i == 0 || i == n - 1 { ends } else { diag }
                    } else if i.abs_diff(j) == 1 {
                        off
                    } else {
                        0.0
                    };
                    format!("{v:?}")
                })
                .collect();
            format!("[{}]", r.join(","))
        })
        .collect();
    format!("[{}]", rows.join(","))
}

/// The Jacobian eigenvalues `-d/2 +- sqrt(d^2/4 - w^2)` of `a = -w^2 x - d v`.
fn mus(w: f64, d: f64) -> [Complex<f64>; 2] {
    let s = Complex::new(d * d / 4.0 - w * w, 0.0).sqrt();
    let c = Complex::new(-d / 2.0, 0.0);
    [c + s, c - s]
}

/// Forward Euler on one mode: `|1 + h mu| <= 1` for both eigenvalues.
fn fe_mode(w: f64, d: f64) -> f64 {
    if d * d / 4.0 < w * w {
        d / (w * w) // |1 + h mu|^2 = 1 - h d + h^2 w^2
    } else {
        2.0 / (d / 2.0 + (d * d / 4.0 - w * w).sqrt()) // 2 / |mu_fast|
    }
}

/// Symplectic Euler on one mode (Jury: |trace| <= 1 + det, det = 1 - h d).
fn se_mode(w: f64, d: f64) -> f64 {
    4.0 / (d + (d * d + 4.0 * w * w).sqrt())
}

/// The first h > 0 with `|R(h mu)| > 1` for a polynomial stability function R (Taylor of
/// degree p), by a fine scan and bisection.
fn rk_mode(w: f64, d: f64, p: usize) -> f64 {
    let r = |z: Complex<f64>| {
        let (mut t, mut s) = (Complex::new(1.0, 0.0), Complex::new(1.0, 0.0));
        for q in 1..=p {
            t = t * z / q as f64;
            s += t;
        }
        s.norm()
    };
    mus(w, d)
        .iter()
        .map(|&mu| {
            let step = 1e-4 / mu.norm();
            let mut h = step;
            while r(mu * (h + step)) <= 1.0 {
                h += step;
            }
            let (mut lo, mut hi) = (h, h + step);
            for _ in 0..100 {
                let m = 0.5 * (lo + hi);
                if r(mu * m) <= 1.0 { lo = m } else { hi = m }
            }
            lo
        })
        .fold(f64::INFINITY, f64::min)
}

/// The limit of the minimum over the modes, with the 1-based index of the governing mode.
fn governing(
    omegas: &[f64],
    d: impl Fn(f64) -> f64,
    lim: impl Fn(f64, f64) -> f64,
) -> (f64, usize) {
    omegas
        .iter()
        .enumerate()
        .map(|(i, &w)| (lim(w, d(w)), i + 1))
        .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
}

fn assert_limit(eq: &AnyEquation, name: &str, want: f64, mode: Option<usize>, what: &str) {
    let m = method(name);
    let l = Analyzer::new(&m, eq).stability(false).unwrap();
    assert_eq!(l.kind, LimitKind::Conditional, "{what} {name}: {l:?}");
    let dt = l.dt.unwrap();
    assert!(
        (dt / want - 1.0).abs() < 1e-8,
        "{what} {name}: {dt} against the closed form {want}"
    );
    if let Some(j) = mode {
        let label = l.mode.clone().unwrap();
        assert!(
            label.starts_with(&format!("mode {j} of")),
            "{what} {name}: {label}"
        );
    }
    if let Some(two) = &l.two_ways {
        if let Some(a) = two.agreement {
            assert!(a < 1e-8, "{what} {name}: the full map differs by {a}");
        }
        assert!(l.note.is_none(), "{what} {name}: {:?}", l.note);
    }
}

#[test]
fn mass_proportional_damping_lets_the_softest_mode_govern() {
    // D = alpha M: every mode has d = alpha, and the softest mode is the most overdamped, with
    // the fastest eigenvalue -d/2 - sqrt(d^2/4 - w^2). Chains of 5 .. 40 masses (over 32 the
    // modes alone decide), several alphas, Forward Euler, RK4, Heun (RK2) and symplectic Euler.
    for (n, alpha) in [(7, 5.0), (5, 3.0), (12, 4.0), (20, 6.5), (40, 4.5)] {
        let eq = system(&tridiag(n, 2.0, -1.0, 2.0), |p| {
            p.rayleigh = Some((alpha, 0.0))
        });
        let w = omegas(n);
        let what = format!("n = {n}, alpha = {alpha}");
        let (fe, j) = governing(&w, |_| alpha, fe_mode);
        assert_eq!(j, 1, "{what}: the closed form's own governing mode");
        assert_limit(&eq, "forward-euler", fe, Some(j), &what);
        let (heun, j) = governing(&w, |_| alpha, |w, d| rk_mode(w, d, 2));
        assert_limit(&eq, "heun", heun, Some(j), &what);
        let (se, j) = governing(&w, |_| alpha, se_mode);
        assert_limit(&eq, "symplectic-euler", se, Some(j), &what);
    }
    for (n, alpha) in [(7, 2.2), (9, 2.0), (15, 2.5)] {
        let eq = system(&tridiag(n, 2.0, -1.0, 2.0), |p| {
            p.rayleigh = Some((alpha, 0.0))
        });
        let (rk4, j) = governing(&omegas(n), |_| alpha, |w, d| rk_mode(w, d, 4));
        assert_limit(
            &eq,
            "rk4",
            rk4,
            Some(j),
            &format!("n = {n}, alpha = {alpha}"),
        );
    }
}

#[test]
fn the_issue_chains_have_their_closed_form_limits() {
    // 7 masses, --rayleigh 5,0: FE 0.40247 (mode 1), not 0.42199 (mode 3); RK4 at alpha 2.2:
    // 1.30859 (mode 1), not 1.33421 (mode 7). 400 masses at alpha 4.5: FE 0.44445 (mode 1).
    let eq = system(&tridiag(7, 2.0, -1.0, 2.0), |p| {
        p.rayleigh = Some((5.0, 0.0))
    });
    let w1 = omegas(7)[0];
    let mu_fast = 2.5 + (6.25 - w1 * w1).sqrt();
    assert_limit(&eq, "forward-euler", 2.0 / mu_fast, Some(1), "7 masses");
    assert!((2.0 / mu_fast - 0.402_47).abs() < 5e-6);
    let eq = system(&tridiag(400, 2.0, -1.0, 2.0), |p| {
        p.rayleigh = Some((4.5, 0.0))
    });
    let w1 = omegas(400)[0];
    let want = 2.0 / (2.25 + (2.25f64.powi(2) - w1 * w1).sqrt());
    assert_limit(&eq, "forward-euler", want, Some(1), "400 masses");
    assert!((want - 0.444_45).abs() < 5e-6);
}

#[test]
fn lightly_damped_modes_are_scanned_from_where_their_decay_is_resolved() {
    // Consistent mass and D = beta K: |1 + h mu|^2 = 1 - h w^2 (beta - h) for every
    // underdamped mode, so Forward Euler is stable exactly for dt < beta, whatever the mode
    // (the scan of a slow mode used to start at 1e-2 / w, above beta: "never").
    for (n, beta) in [(10, 1e-3), (40, 1e-3), (150, 2e-4), (400, 1e-3)] {
        let k = tridiag(n, 2.0, -1.0, 2.0);
        let m = tridiag(n, 4.0 / 6.0, 1.0 / 6.0, 4.0 / 6.0);
        let eq = system(&k, |p| {
            p.mass = Some(parse_matrix("--mass", &m).unwrap());
            p.rayleigh = Some((0.0, beta));
        });
        assert_limit(
            &eq,
            "forward-euler",
            beta,
            None,
            &format!("n = {n}, beta = {beta}"),
        );
    }
    // Lumped mass, D = beta K with alpha: the modes' own minimum.
    for (n, alpha, beta) in [(8, 0.01, 0.002), (30, 0.002, 0.0005)] {
        let eq = system(&tridiag(n, 2.0, -1.0, 2.0), |p| {
            p.rayleigh = Some((alpha, beta))
        });
        let (fe, _) = governing(&omegas(n), |w| alpha + beta * w * w, fe_mode);
        assert_limit(
            &eq,
            "forward-euler",
            fe,
            None,
            &format!("n = {n}, alpha = {alpha}, beta = {beta}"),
        );
    }
}

#[test]
fn free_modes_are_not_instability_on_the_full_map() {
    // A free-free chain (K with ends 1) has a rigid mode, omega = 0, whose map [[1, h], [0, 1]]
    // is the exact solution x0 + v0 t: the full map must agree with the modes, conditional at
    // 2 / omega_max (symplectic Euler) and 2 sqrt 2 / omega_max (RK4), with
    // omega_max = 2 sin((n - 1) pi / (2 n)).
    for n in [3, 6, 9] {
        let eq = system(&tridiag(n, 2.0, -1.0, 1.0), |_| {});
        let w_max = 2.0 * ((n as f64 - 1.0) * std::f64::consts::PI / (2.0 * n as f64)).sin();
        let what = format!("free-free n = {n}");
        assert_limit(&eq, "symplectic-euler", 2.0 / w_max, Some(n), &what);
        assert_limit(&eq, "rk4", 8f64.sqrt() / w_max, Some(n), &what);
        // With mass-proportional damping the rigid mode decays (no Jordan block): the modes'
        // minimum of the closed forms, on the full map too.
        let alpha = 1.5;
        let eq = system(&tridiag(n, 2.0, -1.0, 1.0), |p| {
            p.rayleigh = Some((alpha, 0.0))
        });
        let w: Vec<f64> = (0..n)
            .map(|j| 2.0 * (j as f64 * std::f64::consts::PI / (2.0 * n as f64)).sin())
            .collect();
        let lim = |w: f64, d: f64| if w == 0.0 { 2.0 / d } else { fe_mode(w, d) };
        let (fe, _) = governing(&w, |_| alpha, lim);
        assert_limit(
            &eq,
            "forward-euler",
            fe,
            None,
            &format!("{what}, alpha {alpha}"),
        );
        let (se, _) = governing(&w, |_| alpha, se_mode);
        assert_limit(
            &eq,
            "symplectic-euler",
            se,
            None,
            &format!("{what}, alpha {alpha}"),
        );
    }
}

#[test]
fn a_non_normal_triangular_jacobian_has_its_diagonal_limits_on_the_full_map() {
    // J = [[-a, c], [0, -b]]: R(hJ) is triangular with R(-ha), R(-hb) on its diagonal, exact.
    // Forward Euler and Heun: 2 / max(a, b); RK4: 2.785293563405282 / max(a, b).
    for (a, b, c) in [(1.0, 2.0, 1000.0), (3.0, 1.0, 500.0), (1.0, 4.0, 1e4)] {
        let j = format!("[[{}, {c}], [0, {}]]", -a, -b);
        let p = Params {
            jacobian: Some(parse_matrix("--jacobian", &j).unwrap()),
            ..Params::default()
        };
        let eq = AnyEquation::from_name("linear", &p).unwrap();
        let fast = f64::max(a, b);
        for (name, want) in [
            ("forward-euler", 2.0 / fast),
            ("heun", 2.0 / fast),
            ("rk4", 2.785_293_563_405_282 / fast),
        ] {
            let m = method(name);
            let l = Analyzer::new(&m, &eq).stability(false).unwrap();
            let two = l.two_ways.clone().unwrap();
            let full = two.full_map_dt.unwrap();
            assert!(
                (full / want - 1.0).abs() < 1e-9,
                "J = [[-{a}, {c}], [0, -{b}]] {name}: full map {full} against {want}"
            );
            assert!((l.dt.unwrap() / want - 1.0).abs() < 1e-9, "{name}: {l:?}");
            assert!(l.note.is_none(), "{name}: {:?}", l.note);
        }
    }
}

/// Whether the full one-step map of `name` on `eq` at `dt` is stable.
fn full_stable(eq: &AnyEquation, name: &str, dt: f64) -> bool {
    let m = method(name);
    teq::analysis::fullmap::full_map(&m, eq, dt)
        .unwrap()
        .is_some_and(|f| f.is_stable())
}

/// The full map at a closed-form limit: stable just below it, unstable just above (1e-8).
fn assert_full_limit(eq: &AnyEquation, name: &str, want: f64, what: &str) {
    assert!(
        full_stable(eq, name, want * (1.0 - 1e-8)),
        "{what} {name}: the full map is unstable below the closed form {want}"
    );
    assert!(
        !full_stable(eq, name, want * (1.0 + 1e-8)),
        "{what} {name}: the full map is stable above the closed form {want}"
    );
}

const A_STABLE: [&str; 4] = [
    "trapezoidal",
    "implicit-midpoint",
    "backward-euler",
    "newmark",
];

#[test]
fn graded_coupled_stiffness_has_the_modal_limits_on_the_full_map() {
    // K = tridiag(-1, 2, -1) with K[0][0] = R (coupled to the chain, or not): omega_max^2 = R
    // to 1/R^2 relative, so symplectic Euler's limit is 2 / sqrt(R), RK4's 2 sqrt(2) / sqrt(R)
    // (the undamped 2 x 2 mode maps), Forward Euler is never stable undamped, and the A-stable
    // methods are stable at every step. These were refused (Schur did not converge on the
    // 2n x 2n map) or given 9.35e-9 for 2e-8 at R = 1e16.
    for n in [3, 5, 8, 12] {
        for r in [1e8f64, 1e12, 1e14, 1e16, 1e20] {
            for coupled in [true, false] {
                let mut k = tridiag(n, 2.0, -1.0, 2.0);
                k = k.replacen(
                    "[2.0,-1.0",
                    &format!("[{r:?},{}", if coupled { "-1.0" } else { "0.0" }),
                    1,
                );
                if !coupled {
                    k = k.replacen("[-1.0,2.0", "[0.0,2.0", 1);
                }
                let eq = system(&k, |_| {});
                let what = format!("n = {n}, R = {r:e}, coupled = {coupled}");
                let w = r.sqrt();
                assert_full_limit(&eq, "symplectic-euler", 2.0 / w, &what);
                assert_full_limit(&eq, "rk4", 2.0 * 2f64.sqrt() / w, &what);
                for s in [1e-3, 0.5, 10.0] {
                    assert!(
                        !full_stable(&eq, "forward-euler", s / w),
                        "{what} fe at {s}"
                    );
                }
                for name in A_STABLE {
                    for s in [0.01, 1.0, 2.0, 100.0, 1e4] {
                        assert!(full_stable(&eq, name, s / w), "{what} {name} at scaled {s}");
                    }
                }
            }
        }
    }
}

/// A free-free chain of n unit masses (K singular: one rigid-body mode).
fn free_free(n: usize) -> String {
    tridiag(n, 2.0, -1.0, 1.0)
}

#[test]
fn free_free_chains_keep_their_modal_limits_on_the_full_map() {
    // omega_k = 2 sin(k pi / (2 n)), k = 0 .. n-1 (k = 0 the rigid mode). Undamped, the rigid
    // mode's block is the exact flow's [[1, h], [0, 1]]: not instability. With D = alpha M the
    // rigid mode has d = alpha (Forward Euler and symplectic Euler on it: 2 / alpha), with
    // D = beta K it stays undamped. Closed forms per mode, minimum over the modes.
    for n in 3..=12 {
        let w: Vec<f64> = (0..n)
            .map(|k| 2.0 * (k as f64 * std::f64::consts::PI / (2.0 * n as f64)).sin())
            .collect();
        let wmax = w[n - 1];
        for (alpha, beta) in [(0.0, 0.0), (1.5, 0.0), (0.3, 0.0), (0.0, 0.1), (0.0, 0.02)] {
            let eq = system(&free_free(n), |p| {
                if alpha != 0.0 || beta != 0.0 {
                    p.rayleigh = Some((alpha, beta))
                }
            });
            let what = format!("free-free n = {n}, alpha = {alpha}, beta = {beta}");
            let d = |w: f64| alpha + beta * w * w;
            let (se, _) = governing(&w, d, se_mode);
            assert_full_limit(&eq, "symplectic-euler", se, &what);
            let (rk4, _) = governing(&w, d, |w, d| rk_mode(w, d, 4));
            assert_full_limit(&eq, "rk4", rk4, &what);
            if alpha > 0.0 || beta > 0.0 {
                let (fe, _) = governing(&w, d, fe_mode);
                assert_full_limit(&eq, "forward-euler", fe, &what);
            } else {
                assert!(!full_stable(&eq, "forward-euler", 0.01 / wmax), "{what}");
            }
            for name in A_STABLE {
                for s in [0.01, 1.0, 2.0, 50.0, 1e3] {
                    assert!(
                        full_stable(&eq, name, s / wmax),
                        "{what} {name} at scaled {s}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_stable_methods_stay_stable_on_coupled_full_maps() {
    // Non-proportional damping couples the modes (the Schur path after the free displacement is
    // deflated): the Jacobian's eigenvalues have Re <= 0 (K PSD, D >= 0), so every A-stable
    // Runge-Kutta map is stable at every step; the free-free chains keep their rigid mode
    // (undamped when D 1 = 0, damped otherwise). (A graded K with non-proportional damping,
    // K[0][0] = 1e16 and D = diag(0.1, 0, 0, 0, 0.2), is still refused: the Schur iteration
    // does not converge on the coupled block.)
    let mut cases: Vec<(String, String)> = Vec::new();
    for n in [4usize, 7, 10] {
        let mut d = vec![vec![0.0; n]; n];
        d[0][0] = 0.5;
        d[0][1] = -0.5;
        d[1][0] = -0.5;
        d[1][1] = 0.5;
        cases.push((free_free(n), format!("{d:?}")));
        d[n - 1][n - 1] = 0.3;
        cases.push((free_free(n), format!("{d:?}")));
    }
    for (k, d) in &cases {
        let eq = system(k, |p| {
            p.damping = Some(parse_matrix("--damping", d).unwrap())
        });
        let wmax = omegas_of(&eq);
        for name in ["backward-euler", "trapezoidal", "implicit-midpoint"] {
            for s in [0.01, 1.0, 2.0, 50.0, 1e3] {
                assert!(
                    full_stable(&eq, name, s / wmax),
                    "K = {k}, D = {d}: {name} at scaled {s}"
                );
            }
        }
    }
}

/// The equation's rate (its stiffest mode's).
fn omegas_of(eq: &AnyEquation) -> f64 {
    eq.rate().unwrap()
}

#[test]
fn a_rigid_mode_is_free_not_a_rounding_rate() {
    // A free-free chain's rigid mode has K phi = 0 exactly; the eigensolver returns its omega^2
    // as rounding (6e-17 on 3 masses, omega 1.2e-8), which taken as a rate put a false full-map
    // limit near dt omega = 1 (dt = 1.4e8) on unconditional methods, and a simulated
    // "growth" from the rounding random walk of the free velocity. The rigid mode is free:
    // omega^2 = 0 exactly, the next one is 2 sin(pi / 2n) (unit masses), and the A-stable
    // methods are unconditional on every measure, with no note.
    use teq::linalg::modes::{Which, dense_modes, sparse_extreme_modes};
    for n in [3usize, 4, 5, 7, 10, 16, 32] {
        let k: Vec<f64> = (0..n * n)
            .map(|e| {
                let (i, j) = (e / n, e % n);
                match i.abs_diff(j) {
                    0 if i == 0 || i == n - 1 => 1.0,
                    0 => 2.0,
                    1 => -1.0,
                    _ => 0.0,
                }
            })
            .collect();
        let eye: Vec<f64> = (0..n * n)
            .map(|e| if e / n == e % n { 1.0 } else { 0.0 })
            .collect();
        let modes = dense_modes(n, &k, &eye, true).unwrap();
        assert_eq!(modes.omega2[0], 0.0, "n = {n}: {:?}", &modes.omega2[..2]);
        let w1 = 2.0 * (std::f64::consts::PI / (2.0 * n as f64)).sin();
        assert!(
            (modes.omega2[1] / (w1 * w1) - 1.0).abs() < 1e-10,
            "n = {n}: omega_1^2 = {} against {}",
            modes.omega2[1],
            w1 * w1
        );
        let csr = teq::linalg::Csr::from_dense(n, n, &k);
        let sparse = sparse_extreme_modes(
            &csr,
            &teq::linalg::Csr::identity(n),
            2.min(n),
            Which::Softest,
            1e-10,
        )
        .unwrap();
        assert_eq!(sparse.omega2[0], 0.0, "sparse n = {n}: {:?}", sparse.omega2);
        // Graded masses: the rigid mode stays free.
        let masses = format!(
            "[{}]",
            (0..n)
                .map(|i| format!(
                    "[{}]",
                    (0..n)
                        .map(|j| if i == j {
                            format!("{}", 1.0 + 0.5 * (i % 3) as f64)
                        } else {
                            "0".into()
                        })
                        .collect::<Vec<_>>()
                        .join(",")
                ))
                .collect::<Vec<_>>()
                .join(",")
        );
        for graded in [false, true] {
            let eq = system(&free_free(n), |p| {
                if graded {
                    p.mass = Some(parse_matrix("--mass", &masses).unwrap())
                }
            });
            for name in A_STABLE {
                let m = method(name);
                let l = Analyzer::new(&m, &eq).stability(n <= 10).unwrap();
                let what = format!("free-free n = {n}, graded mass {graded}, {name}");
                assert_eq!(l.kind, LimitKind::Unconditional, "{what}: {l:?}");
                if let Some(two) = &l.two_ways {
                    assert_eq!(
                        two.full_map_kind,
                        Some(LimitKind::Unconditional),
                        "{what}: {l:?}"
                    );
                }
                if n <= 10 {
                    assert_eq!(
                        l.simulated_kind,
                        Some(LimitKind::Unconditional),
                        "{what}: {l:?}"
                    );
                }
                assert!(l.note.is_none(), "{what}: {:?}", l.note);
            }
        }
    }
}

#[test]
fn a_stable_methods_are_unconditional_on_coupled_free_free_chains() {
    // Non-proportional damping on a free-free chain: the Jacobian's eigenvalues decide a
    // Runge-Kutta method, and its rigid mode's Jordan block at 0 splits under rounding into
    // +6.5e-16 +- 1.9e-8 i (6 masses, a dashpot between masses 1 and 2), whose positive real
    // part made Backward Euler, the trapezoidal rule and implicit midpoint "never" stable
    // (flagged as a defect against the full map's unconditional). K and D are PSD, so every
    // eigenvalue has Re <= 0 and A-stable methods are unconditional, rigid mode undamped
    // (D 1 = 0) or damped (an extra dashpot to the ground at the last mass).
    for n in 3usize..=10 {
        for grounded in [false, true] {
            let mut d = vec![vec![0.0; n]; n];
            d[0][0] = 0.5;
            d[0][1] = -0.5;
            d[1][0] = -0.5;
            d[1][1] = 0.5;
            if grounded {
                d[n - 1][n - 1] = 0.3;
            }
            let d = format!("{d:?}");
            let eq = system(&free_free(n), |p| {
                p.damping = Some(parse_matrix("--damping", &d).unwrap())
            });
            for name in ["backward-euler", "trapezoidal", "implicit-midpoint"] {
                let m = method(name);
                let what = format!("free-free n = {n}, grounded {grounded}, {name}");
                let l = Analyzer::new(&m, &eq).stability(false).unwrap();
                assert_eq!(l.kind, LimitKind::Unconditional, "{what}: {l:?}");
                assert!(
                    !l.note.as_deref().unwrap_or("").contains("defect"),
                    "{what}: {:?}",
                    l.note
                );
            }
        }
    }
}

/// Newmark(beta, gamma) on `a = -x - d v`: Hughes' critical `h omega` with `xi = d / 2`,
/// written out here (not read from teq's theory).
fn hughes(beta: f64, gamma: f64, d: f64) -> f64 {
    let xi = d / 2.0;
    let c = gamma / 2.0 - beta;
    (xi * (gamma - 0.5) + (c + (xi * (gamma - 0.5)).powi(2)).sqrt()) / c
}

#[test]
fn heavily_damped_modes_are_scanned_to_their_slow_root() {
    // The slow root of mu^2 + d mu + 1 is -1/d; formed as -d/2 + sqrt(d^2/4 - 1) it was 0 from
    // d ~ 1e9, the scan of that mode ended at 1e-4, and Newmark(0.1, 0.5), stable to 2.582 at
    // every d, was called unconditionally stable at d = 1e10.
    // With gamma > 1/2 the limit itself grows as d (5e4 at d = 1e5). The unit basis's entries
    // there span 3e-10 to 8e8, its two eigenvalues 0.615 and -1 merged into a "double root"
    // -0.19 within its bound, and the limit read 2.6e-6 high at d = 1e5, 7.7e-5 at 1e11 and
    // unconditional from 1e12: the scaled bases now place it.
    let ds = [0.5, 3.0, 1e2, 1e3, 1e5, 1e7, 1e9, 1e10, 1e11, 1e12, 1e14];
    for (beta, gamma) in [(0.1, 0.5), (0.0, 0.5), (0.1, 0.6), (0.05, 0.55), (0.2, 0.7)] {
        let name = format!("newmark(beta={beta},gamma={gamma})");
        for d in ds {
            let p = Params {
                k: Some(1.0),
                d: Some(d),
                ..Params::default()
            };
            let eq = AnyEquation::from_name("oscillator", &p).unwrap();
            let l = Analyzer::new(&method(&name), &eq).stability(false).unwrap();
            let want = hughes(beta, gamma, d);
            let what = format!("{name} at d = {d}: {l:?}");
            assert_eq!(l.kind, LimitKind::Conditional, "{what}");
            let got = l.scaled.unwrap();
            assert!(
                (got / want - 1.0).abs() < 1e-8,
                "{what}: {got} against {want}"
            );
            let theory = l.theory_scaled.unwrap();
            assert!(
                (theory / want - 1.0).abs() < 1e-12,
                "{what}: theory {theory}"
            );
        }
    }
}

#[test]
fn the_limits_table_is_in_the_equations_scaled_step() {
    // Mode 1 governs Forward Euler on a 7-mass chain with D = 5 M: its limit 0.40247 in dt is
    // 0.157 in mode 1's own scaled step and 0.790 at the system's rate (1.962), the unit of the
    // table's header and of the simulated column.
    let k = tridiag(7, 2.0, -1.0, 2.0);
    let w = omegas(7);
    let rate = w[6];
    let want = fe_mode(w[0], 5.0) * rate;
    let text = crate::stdout_of(
        crate::teq()
            .args(["limits", "-m", "fe", "-e", "system", "--stiffness", &k])
            .args(["--rayleigh", "5,0", "-f", "csv"]),
    );
    let mut rows = csv::Reader::from_reader(text.as_slice());
    let head = rows.headers().unwrap().clone();
    let row = rows.records().next().unwrap().unwrap();
    let col = |name: &str| -> f64 {
        let i = head.iter().position(|h| h == name).unwrap();
        row[i].parse().unwrap()
    };
    for name in ["stability_scaled", "stability_theory_scaled"] {
        let got = col(name);
        assert!(
            (got / want - 1.0).abs() < 1e-8,
            "{name}: {got} against {want}"
        );
    }
    assert!((col("stability_dt") * rate / want - 1.0).abs() < 1e-8);
    // FE's SSP bound (C = 1) is its own monotone limit, in the same unit.
    let mono = col("monotonicity_scaled");
    assert!((col("ssp_bound_scaled") / mono - 1.0).abs() < 1e-12);
}

#[test]
fn a_nilpotent_block_of_size_three_is_the_exact_flows_own() {
    // y''' = 0 beside a decaying -1: exp(hJ) has a Jordan block of size three at 1 (growth t^2),
    // which every consistent method's map has too. The -1 decides: Forward Euler and Heun
    // 2, RK4 2.785293563405282, the A-stable methods unconditional.
    let j = "[[0,1,0,0],[0,0,1,0],[0,0,0,0],[0,0,0,-1]]";
    let p = Params {
        jacobian: Some(parse_matrix("--jacobian", j).unwrap()),
        ..Params::default()
    };
    let eq = AnyEquation::from_name("linear", &p).unwrap();
    for (name, want) in [
        ("forward-euler", Some(2.0)),
        ("heun", Some(2.0)),
        ("rk4", Some(2.785_293_563_405_282)),
        ("trapezoidal", None),
        ("backward-euler", None),
    ] {
        let l = Analyzer::new(&method(name), &eq).stability(false).unwrap();
        match want {
            Some(w) => {
                assert_eq!(l.kind, LimitKind::Conditional, "{name}: {l:?}");
                let dt = l.dt.unwrap();
                assert!((dt / w - 1.0).abs() < 1e-6, "{name}: {dt} against {w}");
            }
            None => assert_eq!(l.kind, LimitKind::Unconditional, "{name}: {l:?}"),
        }
    }
}

#[test]
fn backward_euler_is_monotone_on_heavily_damped_modes() {
    // Its map on a real negative eigenvalue is 1 / (1 - h lambda), in (0, 1) at every step.
    // At s = 4.5e8 on d = 1e8 the unit basis's bound (the cancellation of terms of size
    // (1 + s)(1 + s d) = 2e25) could not place the fast eigenvalue 2e-17 above 0, and it was
    // called monotone only to there; the scaled bases measure their rounding and place it.
    for d in [3.0, 1e3, 1e6, 1e8, 1e10, 1e14, 1e20] {
        let p = Params {
            k: Some(1.0),
            d: Some(d),
            ..Params::default()
        };
        let eq = AnyEquation::from_name("oscillator", &p).unwrap();
        let be = method("backward-euler");
        let l = Analyzer::new(&be, &eq)
            .monotonicity(false, None)
            .unwrap()
            .unwrap();
        assert_eq!(l.kind, LimitKind::Unconditional, "d = {d}: {l:?}");
    }
}

#[test]
fn a_limit_beyond_the_scan_is_said_to_be_so() {
    // Newmark(0.1, 0.6) on d = 1e16: Hughes' limit 5e15 is a step of s d = 5e31, past the
    // scan's end (s |lambda|_max = 1e30): the measured verdict cannot see it, and says so
    // beside the closed form.
    let p = Params {
        k: Some(1.0),
        d: Some(1e16),
        ..Params::default()
    };
    let eq = AnyEquation::from_name("oscillator", &p).unwrap();
    let nm = method("newmark(beta=0.1,gamma=0.6)");
    let l = Analyzer::new(&nm, &eq).stability(false).unwrap();
    let want = hughes(0.1, 0.6, 1e16);
    assert!(
        (l.theory_scaled.unwrap() / want - 1.0).abs() < 1e-12,
        "{l:?}"
    );
    if l.kind == LimitKind::Unconditional {
        let note = l.note.clone().unwrap_or_default();
        assert!(note.contains("theory is conditional"), "{l:?}");
    } else {
        assert!((l.scaled.unwrap() / want - 1.0).abs() < 1e-8, "{l:?}");
    }
}
