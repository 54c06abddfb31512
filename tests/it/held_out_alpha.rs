//! Held-out checks of the generalized-alpha family's conditional stability, at explicit
//! parameters no other test uses, against closed forms of the one-step map.
//!
//! Where the first instability is an eigenvalue leaving through -1, the limit solves
//! `x1 = -x0, v1 = -v0, a1 = -a0` in Chung & Hulbert's balance with Newmark's updates:
//! - undamped spring `a = -K x`: `(2 alpha_m - 1) a0 + K (2 alpha_f - 1) x0 = 0`,
//!   `v0 = -h a0 (1 - 2 gamma)/2`, `x0 = -h^2 a0 (gamma - 2 beta)/2`, so
//!   `Omega^2 = 2 (1 - 2 alpha_m) / ((1 - 2 alpha_f) (gamma - 2 beta))`;
//! - damper `a = -D v` (the position's eigenvalue 1 aside): `(2 alpha_m - 1) a0 +
//!   D (2 alpha_f - 1) v0 = 0` with the same `v0`, so
//!   `h D = 2 (1 - 2 alpha_m) / ((1 - 2 alpha_f) (1 - 2 gamma))`.
//!
//! Each case below was confirmed to be a -1 crossing (and the first instability) by a
//! 60-digit bisection of the spectral radius of the 3 x 3 map, outside teq.

use serde_json::Value;

use super::teq;

fn stability(eq: &str, extra: &[&str], name: &str) -> Value {
    let mut args = vec!["limits", "-e", eq, "-m", name, "-f", "json"];
    args.extend_from_slice(extra);
    let out = teq().args(&args).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{name} on {eq}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    v["results"][0]["stability"].clone()
}

fn name([am, af, b, g]: [f64; 4]) -> String {
    format!("generalized-alpha(alpha_m={am},alpha_f={af},beta={b},gamma={g})")
}

fn assert_limit(s: &Value, exact: f64, what: &str) {
    assert_eq!(s["kind"], "conditional", "{what}: {s}");
    let got = s["scaled"].as_f64().unwrap();
    let rel = (got - exact).abs() / exact;
    assert!(
        rel < 1e-9,
        "{what}: teq {got}, closed form {exact}, rel {rel:e}"
    );
}

#[test]
fn explicit_parameters_are_stable_to_the_closed_form_limit_on_the_spring() {
    // (alpha_m, alpha_f, beta, gamma): Omega^2 = 20, 75, 500/9, 4.
    for p in [
        [0.3, 0.3, 0.2, 0.5],
        [0.2, 0.4, 0.36, 0.8],
        [0.0, 0.6, 0.64, 1.1],
        [-0.5, 0.0, 0.0, 1.0],
    ] {
        let [am, af, b, g] = p;
        let omega2 = 2.0 * (1.0 - 2.0 * am) / ((1.0 - 2.0 * af) * (g - 2.0 * b));
        let s = stability("spring", &[], &name(p));
        assert_limit(&s, omega2.sqrt(), &name(p));
    }
}

#[test]
fn explicit_parameters_are_stable_to_the_closed_form_limit_on_a_damper() {
    // h D = 5/3 and 25/3, whatever D (the limit scales with it).
    for p in [[0.4, 0.2, 0.3, 0.3], [0.0, 0.6, 0.64, 1.1]] {
        let [am, af, _, g] = p;
        let exact = 2.0 * (1.0 - 2.0 * am) / ((1.0 - 2.0 * af) * (1.0 - 2.0 * g));
        for d in ["1", "7"] {
            let s = stability("damping", &["--d", d], &name(p));
            assert_limit(&s, exact, &format!("{} with D = {d}", name(p)));
        }
    }
}

#[test]
fn amplifying_explicit_parameters_are_stable_at_no_step_of_the_spring() {
    // beta below 1/4 + (alpha_f - alpha_m)/2, or alpha_m > alpha_f: the oscillating pair
    // leaves the unit circle as h^4 from h = 0 (60-digit radius above 1 at Omega = 1e-6).
    for p in [[0.1, 0.3, 0.25, 0.7], [0.4, 0.2, 0.3, 0.3]] {
        let s = stability("spring", &[], &name(p));
        assert_eq!(s["kind"], "never", "{}: {s}", name(p));
    }
}
