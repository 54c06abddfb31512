//! Known answers for the measured limits, against closed forms from the literature
//! (Hairer and Wanner, *Solving ODEs II*, IV.2; the notes' slides 2, 22, 25), to 1e-8
//! relative, with the simulated limits within 1% of the spectral ones.

use teq::analysis::limits::{Analyzer, LimitKind, LimitOptions, limits};
use teq::analysis::sweep::{Status, row};
use teq::analysis::theory::{RK3_MONOTONE, RK3_REAL, RK4_REAL};
use teq::equations::{AnyEquation, Complex, Params};
use teq::methods::{Method, MethodOptions, all_names};
use teq::real::Real;

fn eq(name: &str, p: Params) -> AnyEquation {
    AnyEquation::from_name(name, &p).unwrap()
}
fn method(n: &str) -> Method {
    Method::from_name(n, &MethodOptions::default()).unwrap()
}
fn close(got: Option<f64>, want: f64, tol: f64, what: &str) {
    let g = got.unwrap_or_else(|| panic!("{what}: no value, want {want}"));
    assert!(
        (g - want).abs() <= tol * want,
        "{what}: {g} vs {want} (rel {:e})",
        (g - want).abs() / want
    );
}

/// Spectral to 1e-8 relative; simulated within 1%.
fn stability(m: &str, e: &AnyEquation, want: f64) {
    let l = Analyzer::new(&method(m), e).stability(true).unwrap();
    assert_eq!(l.kind, LimitKind::Conditional, "{m} on {}", e.name());
    close(
        l.scaled,
        want,
        1e-8,
        &format!("{m} stability on {}", e.describe()),
    );
    close(
        l.simulated_scaled,
        want,
        1e-2,
        &format!("{m} simulated stability on {}", e.describe()),
    );
}

fn monotonicity(m: &str, e: &AnyEquation, want: f64) {
    let l = Analyzer::new(&method(m), e)
        .monotonicity(true, None)
        .unwrap()
        .unwrap();
    assert_eq!(l.kind, LimitKind::Conditional, "{m} on {}", e.name());
    close(
        l.scaled,
        want,
        1e-8,
        &format!("{m} monotonicity on {}", e.describe()),
    );
    close(
        l.simulated_scaled,
        want,
        1e-2,
        &format!("{m} simulated monotonicity on {}", e.describe()),
    );
}

#[test]
fn forward_euler_on_damping_stable_to_2_monotone_to_1() {
    let d = eq(
        "damping",
        Params {
            d: Some(3.0),
            ..Params::default()
        },
    );
    stability("forward-euler", &d, 2.0);
    monotonicity("forward-euler", &d, 1.0);
    // The same on the real negative scalar, scaled by |lambda|.
    let s = eq(
        "scalar",
        Params {
            lambda: Some(Complex::new(-5.0, 0.0)),
            ..Params::default()
        },
    );
    stability("forward-euler", &s, 2.0);
    monotonicity("forward-euler", &s, 1.0);
}

#[test]
fn rk4_on_both_axes() {
    stability("rk4", &eq("damping", Params::default()), 2.785293563405282);
    stability("rk4", &eq("scalar", Params::default()), RK4_REAL);
    stability("rk4", &eq("spring", Params::default()), 2.0 * 2f64.sqrt());
    // Even order: monotone right up to the stability limit (slide 2).
    monotonicity("rk4", &eq("damping", Params::default()), RK4_REAL);
}

#[test]
fn third_order_methods_lose_monotonicity_before_stability() {
    for m in ["rk3", "tvd-rk3"] {
        stability(m, &eq("damping", Params::default()), RK3_REAL);
        monotonicity(m, &eq("damping", Params::default()), RK3_MONOTONE);
        stability(m, &eq("spring", Params::default()), 3f64.sqrt());
    }
}

#[test]
fn symplectic_euler_on_the_spring_and_on_damping() {
    // Slide 22: stable for dt < 2/sqrt(K); monotone dt < 1/D, stable dt < 2/D.
    for m in ["symplectic-euler", "symplectic-euler-xv", "staggered-euler"] {
        stability(
            m,
            &eq(
                "spring",
                Params {
                    k: Some(9.0),
                    ..Params::default()
                },
            ),
            2.0,
        );
        stability(m, &eq("damping", Params::default()), 2.0);
        monotonicity(m, &eq("damping", Params::default()), 1.0);
    }
}

#[test]
fn stiff_spring_keeps_the_scaled_limit() {
    let stiff = eq(
        "spring",
        Params {
            k: Some(1e8),
            ..Params::default()
        },
    );
    let l = Analyzer::new(&method("symplectic-euler"), &stiff)
        .stability(true)
        .unwrap();
    close(l.scaled, 2.0, 1e-8, "SE scaled on K = 1e8");
    close(l.dt, 2e-4, 1e-8, "SE dt on K = 1e8");
    close(l.simulated_scaled, 2.0, 1e-2, "SE simulated on K = 1e8");
    let l = Analyzer::new(&method("trapezoidal"), &stiff)
        .stability(true)
        .unwrap();
    assert_eq!(l.kind, LimitKind::Unconditional);
    stability("rk4", &stiff, 2.0 * 2f64.sqrt());
}

#[test]
fn trapezoidal_monotone_to_2_and_backward_euler_always() {
    let d = eq("damping", Params::default());
    monotonicity("trapezoidal", &d, 2.0);
    monotonicity("implicit-midpoint", &d, 2.0);
    let be = Analyzer::new(&method("backward-euler"), &d)
        .monotonicity(true, None)
        .unwrap()
        .unwrap();
    assert_eq!(
        (be.kind, be.simulated_kind),
        (LimitKind::Unconditional, Some(LimitKind::Unconditional))
    );
    let trap = Analyzer::new(&method("trapezoidal"), &d)
        .stability(true)
        .unwrap();
    assert_eq!(trap.kind, LimitKind::Unconditional);
    close(trap.rho_inf, 1.0, 1e-6, "trapezoidal rho_inf");
    // On the spring Backward Euler's map tends to zero.
    let be = Analyzer::new(&method("backward-euler"), &eq("spring", Params::default()))
        .stability(true)
        .unwrap();
    assert!(be.rho_inf.unwrap() < 1e-6, "{:?}", be.rho_inf);
    let be = Analyzer::new(&method("backward-euler"), &d)
        .stability(true)
        .unwrap();
    // On damping the position is neutral (eigenvalue exactly 1); rho_inf is of the decaying
    // velocity eigenvalue, 0 for Backward Euler as on the scalar (L-stability).
    assert!(be.rho_inf.unwrap() < 1e-12, "{:?}", be.rho_inf);
    assert!(be.rho_inf_mode.unwrap().contains("decaying"));
}

#[test]
fn methods_unstable_for_every_dt_on_the_spring() {
    // Slides 16 and 25: Forward Euler and the common explicit method; also the explicit
    // second-order Runge-Kutta methods.
    for m in ["forward-euler", "common-explicit", "midpoint", "heun"] {
        let l = Analyzer::new(&method(m), &eq("spring", Params::default()))
            .stability(true)
            .unwrap();
        assert_eq!(l.kind, LimitKind::Never, "{m}");
        assert_eq!(l.scaled, None, "{m}: a limit that does not exist is null");
    }
    // The trajectories see it too where the growth is fast enough (|mu| - 1 ~ s^2).
    for m in ["forward-euler", "common-explicit"] {
        let l = Analyzer::new(&method(m), &eq("spring", Params::default()))
            .stability(true)
            .unwrap();
        assert_eq!(l.simulated_kind, Some(LimitKind::Never), "{m}");
    }
}

#[test]
fn measured_limits_match_every_closed_form_the_catalogue_knows() {
    for e in [
        eq("spring", Params::default()),
        eq("damping", Params::default()),
    ] {
        let report = limits(
            &all_names().into_iter().map(method).collect::<Vec<_>>(),
            &e,
            &LimitOptions::default(),
        )
        .unwrap();
        for r in &report.results {
            for (what, l) in [
                ("stability", Some(&r.stability)),
                ("monotonicity", r.monotonicity.as_ref()),
            ] {
                let Some(l) = l else { continue };
                let Some(kind) = l.theory_kind else { continue };
                assert_eq!(l.kind, kind, "{} {what} on {}", r.method, e.name());
                if let Some(t) = l.theory_scaled {
                    close(
                        l.scaled,
                        t,
                        1e-8,
                        &format!("{} {what} on {}", r.method, e.name()),
                    );
                }
            }
        }
    }
}

#[test]
fn critical_damping_has_a_defective_map_at_the_limit() {
    // a = -x - 2v: the Jacobian is one Jordan block at -1, and Forward Euler's map
    // I + hJ is a Jordan block at 1 - h: at h = 2 a defective -1, linear growth.
    let crit = eq(
        "oscillator",
        Params {
            k: Some(1.0),
            d: Some(2.0),
            ..Params::default()
        },
    );
    stability("forward-euler", &crit, 2.0);
    monotonicity("forward-euler", &crit, 1.0);
    let r = row(&method("forward-euler"), &crit, 2.0, 50, false).unwrap();
    assert_eq!(r.status, Status::Unstable, "defective -1 at dt = 2");
    // On pure damping the -1 at dt D = 2 is simple: stable, but it flips sign every step
    // (slide 2: x0, -x0, x0, ...).
    let d = eq("damping", Params::default());
    let r = row(&method("forward-euler"), &d, 2.0, 50, false).unwrap();
    assert_eq!(r.status, Status::NonMonotone);
    assert_eq!(r.sign_changes, Some(50));
}

#[test]
fn exactly_at_the_limit() {
    let spring = eq("spring", Params::default());
    // Symplectic Euler at dt sqrt(K) = 2: double eigenvalue -1 in a Jordan block.
    assert_eq!(
        row(&method("symplectic-euler"), &spring, 2.0, 100, false)
            .unwrap()
            .status,
        Status::Unstable
    );
    assert_eq!(
        row(&method("symplectic-euler"), &spring, 1.999, 100, false)
            .unwrap()
            .status,
        Status::Ok
    );
    // RK4 at 2 sqrt 2: |R| = 1 there with simple eigenvalues. The f64 step nearest 2 sqrt 2
    // is 2.8284271247461903, just above it, where |R|^2 - 1 = 1e-15 in exact arithmetic:
    // unstable; the f64 just below is stable.
    let limit = 2.0 * 2f64.sqrt();
    let sq = teq::real::Dd::from_f64(limit) * teq::real::Dd::from_f64(limit);
    assert!(
        sq > teq::real::Dd::from_f64(8.0),
        "fl(2 sqrt 2)^2 exceeds 8"
    );
    assert_eq!(
        row(&method("rk4"), &spring, limit, 100, false)
            .unwrap()
            .status,
        Status::Unstable
    );
    assert_eq!(
        row(&method("rk4"), &spring, limit.next_down(), 100, false)
            .unwrap()
            .status,
        Status::Ok
    );
    assert_eq!(
        row(
            &method("rk4"),
            &spring,
            2.0 * 2f64.sqrt() * (1.0 + 1e-9),
            100,
            false
        )
        .unwrap()
        .status,
        Status::Unstable
    );
}

#[test]
fn damping_figures_match_closed_forms() {
    let spring = eq(
        "spring",
        Params {
            k: Some(4.0),
            ..Params::default()
        },
    );
    let s = 0.3;
    // Trapezoidal: |mu| = 1, arg mu = 2 atan(s/2).
    let d = Analyzer::new(&method("trapezoidal"), &spring)
        .damping(s, 0.01)
        .unwrap()
        .unwrap();
    assert!(d.damping_ratio.unwrap().abs() < 1e-12);
    close(
        d.period_error,
        s / (2.0 * (s / 2.0).atan()) - 1.0,
        1e-10,
        "trapezoidal period error",
    );
    // No amplitude loss at any step, until rounding at scaled steps near 1e6 turns the
    // eigenvalues (-1 + O(1/s)) real.
    assert!(
        d.limit_scaled.is_none_or(|s| s > 1e5),
        "{:?}",
        d.limit_scaled
    );
    // Backward Euler: mu = 1/(1 - i s): |mu| = (1 + s^2)^(-1/2), arg = atan s.
    let d = Analyzer::new(&method("backward-euler"), &spring)
        .damping(s, 0.01)
        .unwrap()
        .unwrap();
    close(
        d.damping_ratio,
        0.5 * (1.0 + s * s).ln() / s.atan(),
        1e-10,
        "BE damping ratio",
    );
    close(
        d.amplitude_per_period,
        (1.0 + s * s).powf(-0.5 * 2.0 * std::f64::consts::PI / s),
        1e-10,
        "BE amplitude",
    );
    close(
        Some(d.spectral_radius),
        (1.0 + s * s).powf(-0.5),
        1e-12,
        "BE radius",
    );
    // Symplectic Euler: no damping up to its stability limit, where the oscillation is lost.
    let d = Analyzer::new(&method("symplectic-euler"), &spring)
        .damping(s, 0.01)
        .unwrap()
        .unwrap();
    assert!(d.damping_ratio.unwrap().abs() < 1e-12);
    close(d.limit_scaled, 2.0, 1e-9, "SE amplitude limit");
    // Backward Euler's amplitude per period on the spring is (1 + s^2)^(-pi/s): its limit at
    // tolerance 0.01 is the root of (pi/s) ln(1 + s^2) = -ln 0.99, bisected here (it was
    // bisected to 1e-6 in teq, 4e-7 low).
    let f = |s: f64| std::f64::consts::PI / s * (s * s).ln_1p() + 0.99f64.ln();
    let (mut lo, mut hi) = (1e-6, 1.0);
    while hi - lo > 1e-14 * hi {
        let mid = 0.5 * (lo + hi);
        if f(mid) <= 0.0 { lo = mid } else { hi = mid }
    }
    let d = Analyzer::new(&method("backward-euler"), &spring)
        .damping(s, 0.01)
        .unwrap()
        .unwrap();
    close(d.limit_scaled, lo, 1e-9, "BE amplitude limit");
}

#[test]
fn custom_tableau_is_analysed_like_the_builtin() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("heun.toml");
    std::fs::write(
        &p,
        "name = \"my-heun\"\na = [[0, 0], [1, 0]]\nb = [0.5, 0.5]\nc = [0, 1]\n",
    )
    .unwrap();
    let custom = Method::from_name(
        &format!("tableau:{}", p.display()),
        &MethodOptions::default(),
    )
    .unwrap();
    let d = eq("damping", Params::default());
    let r = limits(&[custom, method("heun")], &d, &LimitOptions::default()).unwrap();
    assert_eq!(r.results[0].method, "my-heun");
    assert_eq!(r.results[0].stability.scaled, r.results[1].stability.scaled);
    close(r.results[0].stability.scaled, 2.0, 1e-8, "custom Heun");
    close(r.results[0].ssp_coefficient, 1.0, 1e-9, "custom Heun SSP");
    // Theory comes from the tableau's stability function, never from its name.
    close(
        r.results[0].stability.theory_scaled,
        2.0,
        1e-8,
        "theory of a user tableau",
    );
    std::fs::write(&p, "name = \"rk4\"\na = [[0]]\nb = [1]\nc = [0]\n").unwrap();
    let fake = Method::from_name(
        &format!("tableau:{}", p.display()),
        &MethodOptions::default(),
    )
    .unwrap();
    let r = limits(&[fake], &d, &LimitOptions::default()).unwrap();
    assert_eq!(r.results[0].method, "rk4");
    close(
        r.results[0].stability.theory_scaled,
        2.0,
        1e-8,
        "a tableau named rk4 that is Forward Euler gets Forward Euler's theory",
    );
}

#[test]
fn ssp_coefficient_bounds_the_nonlinear_monotone_step() {
    // Drag a = -c v|v|: Forward Euler is monotone up to dt c v0 = 1; a method with SSP
    // coefficient C is monotone at least up to C times that (slide 2's TVD-RK3 claim).
    let drag = eq(
        "drag",
        Params {
            c: Some(2.0),
            v0: Some(1.5),
            ..Params::default()
        },
    );
    let names = [
        "forward-euler",
        "heun",
        "tvd-rk3",
        "trapezoidal",
        "implicit-midpoint",
        "backward-euler",
    ];
    let r = limits(&names.map(method), &drag, &LimitOptions::default()).unwrap();
    let fe = r.results[0].monotonicity.as_ref().unwrap();
    close(fe.simulated_scaled, 1.0, 1e-5, "FE monotone on drag");
    for res in &r.results {
        let m = res.monotonicity.as_ref().unwrap();
        let c = res.ssp_coefficient.unwrap();
        assert!(c >= 1.0 - 1e-9, "{}: C = {c}", res.method);
        let bound = m.ssp_bound_scaled.unwrap();
        match m.simulated_scaled {
            Some(s) => assert!(
                s >= 0.999 * bound,
                "{}: monotone to {s}, SSP bound {bound}",
                res.method
            ),
            None => assert_eq!(
                m.simulated_kind,
                Some(LimitKind::Unconditional),
                "{}",
                res.method
            ),
        }
    }
    // TVD-RK3: C = 1, and Kutta's RK3 (C = 0) is not protected: it fails earlier on drag.
    let r = limits(
        &[method("rk3"), method("tvd-rk3")],
        &drag,
        &LimitOptions::default(),
    )
    .unwrap();
    let (rk3, tvd) = (
        r.results[0].monotonicity.as_ref().unwrap(),
        r.results[1].monotonicity.as_ref().unwrap(),
    );
    assert!(tvd.simulated_scaled.unwrap() > rk3.simulated_scaled.unwrap());
}
