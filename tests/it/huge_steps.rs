//! Verdicts of solving steps at huge scaled steps and on heavily damped modes (issue 15,
//! section 3, held-out review): the rounding allowance of an implicit probe grows like the
//! square of the step and must not swallow the growth of a conditionally stable method, nor
//! hide that the trapezoidal rule's fast eigenvalue tends to -1. Truths are closed forms:
//! Newmark's characteristic polynomial on the undamped oscillator, the trapezoidal rule's
//! `R(z) = (1 + z/2) / (1 - z/2)` and Backward Euler's `1 / (1 - z)`.

use teq::analysis::spectral::mode_map;
use teq::equations::ModeKind;
use teq::methods::{Method, MethodOptions};

use super::teq;

fn newmark(beta: f64, gamma: f64) -> Method {
    Method::from_name("newmark", &MethodOptions::newmark(beta, gamma)).unwrap()
}

fn method(n: &str) -> Method {
    Method::from_name(n, &MethodOptions::default()).unwrap()
}

/// Scaled steps from 1e3 to 1e150, four a decade.
fn huge() -> impl Iterator<Item = f64> {
    (12..=600).map(|k| 10f64.powf(k as f64 / 4.0))
}

/// Spectral radius of Newmark(beta, gamma) on the undamped oscillator at `Omega = dt sqrt(K)`,
/// from its characteristic polynomial `mu^2 - 2 A1 mu + A2` (Hughes, The Finite Element
/// Method, 9.3): `2 A1 = 2 - (gamma + 1/2) q`, `A2 = 1 - (gamma - 1/2) q`,
/// `q = Omega^2 / (1 + beta Omega^2)`, formed as `1 / (1/Omega^2 + beta)` so that it neither
/// overflows nor cancels.
fn newmark_radius(beta: f64, gamma: f64, omega: f64) -> f64 {
    let q = if beta == 0.0 {
        omega * omega
    } else {
        1.0 / (1.0 / (omega * omega) + beta)
    };
    let tr = 2.0 - (gamma + 0.5) * q;
    let det = 1.0 - (gamma - 0.5) * q;
    let disc = tr * tr - 4.0 * det;
    if disc < 0.0 {
        det.sqrt()
    } else {
        // The larger root without cancellation, the smaller from the product.
        let big = 0.5 * (tr.abs() + disc.sqrt());
        big.max((det / big).abs())
    }
}

/// Conditionally stable pairs (gamma >= 1/2, 2 beta < gamma), with their undamped limit
/// `Omega_crit = 1 / sqrt(gamma / 2 - beta)` (2 for the central difference).
const CONDITIONAL: [(f64, f64); 7] = [
    (0.0, 0.5),
    (0.1, 0.6),
    (0.05, 0.5),
    (0.2, 0.7),
    (0.0, 0.6),
    (1.0 / 6.0, 0.5),
    (0.25, 0.6),
];

#[test]
fn conditionally_stable_newmark_is_unstable_at_every_huge_scaled_step() {
    let spring = ModeKind::Second { k: 1.0, d: 0.0 };
    for (beta, gamma) in CONDITIONAL {
        let m = newmark(beta, gamma);
        let crit = 1.0 / (gamma / 2.0 - beta).sqrt();
        // The boundary itself, to 0.1%.
        for (om, stable) in [(0.999 * crit, true), (1.001 * crit, false)] {
            let map = mode_map(&m, &spring, om).unwrap().unwrap();
            assert_eq!(
                map.is_stable(),
                stable,
                "({beta}, {gamma}) at {om}: {map:?}"
            );
        }
        for s in huge() {
            let want = newmark_radius(beta, gamma, s);
            assert!(want > 1.0 + 1e-3, "({beta}, {gamma}) at {s:e}: {want}");
            let map = mode_map(&m, &spring, s).unwrap();
            assert!(
                !map.as_ref().is_some_and(|m| m.is_stable()),
                "newmark({beta}, {gamma}) at scaled {s:e}: radius {want:e} in theory, {map:?}"
            );
            // Where it is representable, the radius measured is the closed form's.
            if let Some(map) = map.filter(|m| m.radius.is_finite() && m.radius > 0.0)
                && want.powi(2).is_finite()
            {
                assert!(
                    (map.radius / want - 1.0).abs() < 1e-6,
                    "newmark({beta}, {gamma}) at {s:e}: radius {} against {want:e}",
                    map.radius
                );
            }
        }
    }
}

#[test]
fn unconditionally_stable_methods_stay_stable_at_every_scale() {
    // 2 beta >= gamma >= 1/2 for Newmark; the A-stable Runge-Kutta methods.
    let methods = [
        ("newmark(1/4, 1/2)", newmark(0.25, 0.5)),
        ("newmark(0.3, 0.6)", newmark(0.3, 0.6)),
        ("newmark(0.5, 0.5)", newmark(0.5, 0.5)),
        ("trapezoidal", method("trapezoidal")),
        ("implicit-midpoint", method("implicit-midpoint")),
        ("backward-euler", method("backward-euler")),
    ];
    for (name, m) in &methods {
        for d in [0.0, 0.01, 0.5, 2.0, 10.0, 1e3, 1e10, 1e40] {
            let mode = ModeKind::Second { k: 1.0, d };
            for s in (-12..=600).map(|k| 10f64.powf(k as f64 / 4.0)) {
                // Within the inputs' bound on the largest |lambda| dt.
                if s * d.max(1.0) > 1e150 {
                    continue;
                }
                let map = mode_map(m, &mode, s).unwrap();
                assert!(
                    map.as_ref().is_some_and(|m| m.is_stable()),
                    "{name} on d = {d:e} at scaled {s:e}: {map:?}"
                );
            }
        }
    }
}

#[test]
fn a_heavily_damped_mode_is_judged_at_its_fast_scaled_step() {
    // a = -x - d v at d >> 1 has lambda_fast ~ -d: at the step s its scaled step is s d. The
    // trapezoidal rule's R(-z) = (1 - z/2) / (1 + z/2) is in (-1, 0) for z > 2: stable, never
    // monotone. Backward Euler's 1 / (1 + z) is in (0, 1): stable and monotone.
    let trap = method("trapezoidal");
    let be = method("backward-euler");
    for d in [1e3, 1e10, 1e20, 1e30, 1e40, 1e50, 1e60, 1e100] {
        let mode = ModeKind::Second { k: 1.0, d };
        for s in [1.0 / 60.0, 1.0, 100.0] {
            let z = s * d;
            assert!(z > 2.0);
            let map = mode_map(&trap, &mode, s).unwrap().unwrap();
            assert!(map.is_stable(), "trapezoidal d = {d:e} at {s}: {map:?}");
            assert!(
                !map.is_monotone(),
                "trapezoidal d = {d:e} at {s}: R(-{z:e}) = {} < 0, {map:?}",
                (1.0 - z / 2.0) / (1.0 + z / 2.0)
            );
            let map = mode_map(&be, &mode, s).unwrap().unwrap();
            assert!(map.is_stable(), "backward-euler d = {d:e} at {s}: {map:?}");
            if z <= 1e12 {
                // Where its entries are resolved, Backward Euler's map is monotone.
                assert!(
                    map.is_monotone(),
                    "backward-euler d = {d:e} at {s}: {map:?}"
                );
            }
        }
    }
}

fn advise(args: &[&str]) -> serde_json::Value {
    let out = teq()
        // Substeps, not times: deterministic.
        .args(["advise", "--no-timings", "-f", "json"])
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    serde_json::from_slice(&out).unwrap()
}

#[test]
fn advise_at_huge_stiffness_and_damping() {
    // Central difference and Newmark(0.1, 0.6) at K = 1e20..1e200: the frame's Omega =
    // sqrt(K) / 60 is far beyond Omega_crit (2, and 1 / sqrt(0.2)).
    for (beta, gamma) in [("0", "0.5"), ("0.1", "0.6"), ("0.2", "0.7")] {
        for k in ["1e20", "1e58", "1e60", "1e100", "1e200"] {
            let v = advise(&["-m", "newmark", "--beta", beta, "--gamma", gamma, "--k", k]);
            let r = &v["methods"][0];
            assert_eq!(
                r["stable_at_frame"], false,
                "({beta}, {gamma}) K = {k}: {r}"
            );
            assert_ne!(r["substeps_per_frame"], 1, "({beta}, {gamma}) K = {k}: {r}");
        }
    }
    // The trapezoidal rule on K = 1, D = 1e30..1e60: stable at the frame, one substep, not
    // monotone (R -> -1).
    for d in ["1e30", "1e40", "1e50", "1e60"] {
        let v = advise(&[
            "-m",
            "trapezoidal",
            "-e",
            "oscillator",
            "--k",
            "1",
            "--d",
            d,
        ]);
        let r = &v["methods"][0];
        assert_eq!(r["stable_at_frame"], true, "D = {d}: {r}");
        assert_eq!(r["monotone_at_frame"], false, "D = {d}: {r}");
        assert_eq!(r["substeps_per_frame"], 1, "D = {d}: {r}");
    }
}

#[test]
fn omega_squared_out_of_range_is_named_for_what_it_is() {
    for (m, k, word) in [
        ("[[1e308]]", "[[1]]", "underflows"),
        ("[[1e200]]", "[[1e-200]]", "underflows"),
        ("[[1,0],[0,1e300]]", "[[1,0],[0,1e-100]]", "underflows"),
        ("[[1e-300]]", "[[1e300]]", "overflows"),
    ] {
        let out = teq()
            .args(["limits", "-e", "system", "--mass", m, "--stiffness", k])
            .assert()
            .code(2)
            .get_output()
            .stderr
            .clone();
        let err = String::from_utf8_lossy(&out);
        let other = if word == "underflows" {
            "overflows"
        } else {
            "underflows"
        };
        assert!(
            err.contains(word) && !err.contains(other),
            "M = {m}, K = {k}: {err}"
        );
    }
}

/// One sweep row of `name` on `eq` at `dt` for `steps` steps.
fn row(
    name: &str,
    eq: &teq::equations::AnyEquation,
    dt: f64,
    steps: u64,
) -> teq::analysis::sweep::SweepRow {
    teq::analysis::sweep::row(&method(name), eq, dt, steps, false).unwrap()
}

fn status(name: &str, eq: &teq::equations::AnyEquation, dt: f64, steps: u64) -> String {
    row(name, eq, dt, steps).status.kind().to_string()
}

#[test]
fn a_stable_map_whose_run_rounds_to_garbage_grew() {
    // R(z) of the trapezoidal rule and Newmark(1/4, 1/2) has modulus 1 at every step on the
    // unit spring, but their f64 stage (W = a(x0 + h/2 v0 + h^2/4 W)) leaves an error of up to
    // u s^2 per step: 8.9e130 and 4.5e43 after 3 steps at dt = 1e30, which was "ok". The exact
    // solution stays within 1, so such a run is "grew" exactly when its error passes 1e6, at
    // whichever huge steps the rounding falls that way; implicit midpoint and Backward Euler,
    // whose stages do not cancel so, stay ok; at moderate steps every one is ok.
    use teq::equations::{AnyEquation, Params};
    let spring = AnyEquation::from_name("spring", &Params::default()).unwrap();
    for name in ["trapezoidal", "newmark"] {
        let mut grew = 0;
        for k in 40..=200 {
            let dt = 10f64.powf(k as f64 / 4.0);
            let r = row(name, &spring, dt, 3);
            let garbage = r.max_error_x > 1e6 || r.max_error_v.unwrap() > 1e6;
            assert_eq!(
                r.status.kind() == "grew",
                garbage,
                "{name} at dt {dt:e}: {:?}, errors {} {:?}",
                r.status,
                r.max_error_x,
                r.max_error_v
            );
            grew += garbage as usize;
        }
        assert!(grew > 0, "{name}: no huge step rounds to garbage");
        assert_eq!(status(name, &spring, 1e30, 3), "grew", "{name} at dt 1e30");
    }
    for name in ["implicit-midpoint", "backward-euler"] {
        for k in 40..=200 {
            let dt = 10f64.powf(k as f64 / 4.0);
            assert_eq!(status(name, &spring, dt, 3), "ok", "{name} at dt {dt:e}");
        }
    }
    for name in [
        "trapezoidal",
        "newmark",
        "implicit-midpoint",
        "backward-euler",
        "rk4",
    ] {
        for dt in [1e-3, 0.1, 1.0] {
            assert_eq!(status(name, &spring, dt, 1000), "ok", "{name} at dt {dt}");
        }
    }
    // Growth the exact solution has is not "grew": the non-normal J = [[-1, 1e12], [0, -1]]
    // rises to 1e12/e (Backward Euler follows it), and constant acceleration grows as t^2.
    let p = Params {
        jacobian: Some(teq::input::parse_matrix("--jacobian", "[[-1,1e12],[0,-1]]").unwrap()),
        x0_vec: Some(vec![0.0, 1.0]),
        ..Params::default()
    };
    let nonnormal = AnyEquation::from_name("linear", &p).unwrap();
    assert_eq!(status("backward-euler", &nonnormal, 0.01, 1000), "ok");
    let constant = AnyEquation::from_name("constant", &Params::default()).unwrap();
    assert_eq!(status("forward-euler", &constant, 0.1, 100_000), "ok");
}

#[test]
fn rho_inf_of_an_overdamped_mode_is_its_limit_at_infinity() {
    // rho_inf is the spectral radius as h -> inf, where both eigenvalues of an overdamped mode
    // have h |mu| -> inf: R(-inf) = -1 for the trapezoidal rule and implicit midpoint, 0 for
    // Backward Euler, and for the Newmark/generalized-alpha family the limit where h^2 K
    // dominates, the family's own rho_inf (Chung & Hulbert 1993: 1 for Newmark(1/4, 1/2)).
    // Probed at scaled steps 1e8 and 1e9 of sqrt(K), the slow eigenvalue -K/d was still at
    // h mu = -0.01 on K = 1, d = 1e10: trapezoidal 0 and Backward Euler 0.395, and at d = 1e40
    // the trapezoidal rule's 1.97e16.
    use teq::analysis::limits::Analyzer;
    use teq::equations::{AnyEquation, Params};
    let want = [
        ("trapezoidal", 1.0),
        ("implicit-midpoint", 1.0),
        ("backward-euler", 0.0),
        ("newmark", 1.0),
        ("generalized-alpha(rho_inf=0.5)", 0.5),
        ("generalized-alpha(rho_inf=0.3)", 0.3),
        ("hht-alpha", 0.8),
        ("wbz-alpha(rho_inf=0.9)", 0.9),
    ];
    for k in [1e-6, 1.0, 1e6] {
        for ratio in [3.0, 10.0, 1e4, 1e10, 1e20, 1e40, 1e100] {
            let d = ratio * f64::sqrt(k);
            let p = Params {
                k: Some(k),
                d: Some(d),
                ..Params::default()
            };
            let eq = AnyEquation::from_name("oscillator", &p).unwrap();
            for (name, rho) in want {
                let m = method(name);
                let l = Analyzer::new(&m, &eq).stability(false).unwrap();
                let got = l.rho_inf.unwrap();
                assert!(
                    (got - rho).abs() < 1e-6,
                    "{name} on k = {k:e}, d = {d:e}: rho_inf {got} against {rho}"
                );
            }
        }
    }
}
