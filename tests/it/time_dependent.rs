//! The time-dependent test equations, `forced` and `prothero-robinson`: measured orders against
//! the classical ones (the force enters at the stage times `t_n + c_i h`, so a tableau with a
//! wrong `c` shows its defect), and every command and figure on them end to end.

use teq::analysis::order::{order_one, step_counts};
use teq::equations::{AnyEquation, Complex, Params, Value};
use teq::methods::{Method, MethodOptions};

fn method(name: &str) -> Method {
    Method::from_name(name, &MethodOptions::default()).unwrap()
}

fn forced() -> AnyEquation {
    let mut p = Params {
        k: Some(4.0),
        d: Some(0.3),
        x0: Some(0.5),
        v0: Some(-1.0),
        ..Params::default()
    };
    p.set("f", Value::Real(2.0));
    p.set("omega", Value::Real(1.3));
    AnyEquation::from_name("forced", &p).unwrap()
}

fn prothero_robinson(lambda: f64) -> AnyEquation {
    AnyEquation::from_name(
        "prothero-robinson",
        &Params {
            lambda: Some(Complex::new(lambda, 0.0)),
            x0: Some(0.5),
            ..Params::default()
        },
    )
    .unwrap()
}

/// The measured order of x (and of v for a second-order equation): every fit must exist.
fn orders(m: &Method, e: &AnyEquation, dt: (f64, f64)) -> Vec<f64> {
    let t = 5.0;
    let counts = step_counts(t, dt.0, dt.1, 10).unwrap();
    let r = order_one(m, e, t, &counts).unwrap();
    [Some(&r.x), r.v.as_ref()]
        .into_iter()
        .flatten()
        .map(|f| {
            f.order
                .unwrap_or_else(|| panic!("{} on {}: {f:?}", m.name, e.name()))
        })
        .collect()
}

#[test]
fn measured_orders_on_the_time_dependent_equations_are_the_classical_ones() {
    for e in [forced(), prothero_robinson(-1.0)] {
        for (name, order, dt) in [
            ("backward-euler", 1.0, (1e-3, 0.05)),
            ("trapezoidal", 2.0, (1e-3, 0.1)),
            ("implicit-midpoint", 2.0, (1e-3, 0.1)),
            ("rk4", 4.0, (5e-3, 0.1)),
        ] {
            for p in orders(&method(name), &e, dt) {
                assert!(
                    (p - order).abs() <= 0.15,
                    "{name} on {}: measured {p}, classical {order}",
                    e.describe()
                );
            }
        }
    }
}

/// RK4's coefficients with `c = [0, 0.3, 0.9, 0.2]` (the rows of A sum to 0, 0.5, 0.5, 1):
/// on an autonomous equation it is RK4; on `forced` the force is sampled at the wrong times.
const RK4_WRONG_C: &str = "a = [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]]
b = [0.16666666666666666, 0.3333333333333333, 0.3333333333333333, 0.16666666666666666]
c = [0, 0.3, 0.9, 0.2]
";
const RK4_RIGHT_C: &str = "a = [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]]
b = [0.16666666666666666, 0.3333333333333333, 0.3333333333333333, 0.16666666666666666]
c = [0, 0.5, 0.5, 1]
";

#[test]
fn a_tableau_with_a_wrong_c_shows_its_defect_on_forced_and_not_on_the_spring() {
    let dir = tempfile::tempdir().unwrap();
    let load = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        method(&format!("tableau:{}", p.display()))
    };
    let (wrong, right) = (
        load("wrong.toml", RK4_WRONG_C),
        load("right.toml", RK4_RIGHT_C),
    );
    let dt = (5e-3, 0.1);
    for p in orders(&right, &forced(), dt) {
        assert!((p - 4.0).abs() <= 0.15, "RK4 tableau on forced: {p}");
    }
    for p in orders(&wrong, &forced(), dt) {
        assert!(p < 3.0, "wrong-c RK4 on forced measured {p}, not below 3");
    }
    // The spring is autonomous: c never enters, and the wrong c measures RK4's order.
    let spring = AnyEquation::from_name("spring", &Params::default()).unwrap();
    for p in orders(&wrong, &spring, dt) {
        assert!((p - 4.0).abs() <= 0.15, "wrong-c RK4 on the spring: {p}");
    }
}

#[test]
fn every_command_runs_on_the_time_dependent_equations() {
    let dir = tempfile::tempdir().unwrap();
    let eqs: [&[&str]; 3] = [
        &["-e", "forced"],
        &["-e", "forced", "--d", "0", "--omega", "1"],
        &["-e", "prothero-robinson", "--lambda", "-1e3"],
    ];
    for eq in eqs {
        for cmd in [
            vec!["sweep", "-m", "rk4,be", "--no-timings", "--points", "4"],
            vec!["order", "-m", "rk4,trapezoidal"],
            vec!["work", "-m", "rk4", "--no-timings", "--points", "4"],
            vec!["limits", "-m", "rk4,be"],
        ] {
            let out = super::teq()
                .args(&cmd)
                .args(eq)
                .current_dir(dir.path())
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{cmd:?} {eq:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        for kind in [
            "trajectory",
            "convergence",
            "amplification",
            "work",
            "region",
        ] {
            let mut args = vec!["plot", kind, "-m", "rk4", "-o", "f.svg"];
            if kind == "work" {
                args.push("--no-timings");
            }
            let eq_args: Vec<&str> = if kind == "region" {
                eq[..2].to_vec()
            } else {
                eq.to_vec()
            };
            let out = super::teq()
                .args(&args)
                .args(&eq_args)
                .current_dir(dir.path())
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "plot {kind} {eq:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
    // Limits are those of the free part: forced's equal the oscillator's.
    let limits = |e: &[&str]| {
        let out = super::teq()
            .args(["limits", "-m", "rk4", "-f", "json"])
            .args(e)
            .output()
            .unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let s = &v["results"][0]["stability"];
        (
            s["kind"].clone(),
            s["dt"].clone(),
            s["theory_scaled"].clone(),
        )
    };
    assert_eq!(
        limits(&["-e", "forced", "--k", "4", "--d", "0.5"]),
        limits(&["-e", "oscillator", "--k", "4", "--d", "0.5"])
    );
}

#[test]
fn the_time_scale_of_prothero_robinson_is_phis() {
    // T = 10 and the same steps whatever lambda: the sweep's rows do not move with lambda.
    let steps = |lambda: &str| {
        let out = super::teq()
            .args([
                "sweep",
                "-m",
                "be",
                "-e",
                "prothero-robinson",
                "--no-timings",
                "-f",
                "json",
            ])
            .args(["--lambda", lambda])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let t_end = v["t_end"].clone();
        let dts: Vec<serde_json::Value> = v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["dt"].clone())
            .collect();
        (t_end, dts)
    };
    let (t1, d1) = steps("-1");
    let (t2, d2) = steps("-1e6");
    assert_eq!(t1, serde_json::json!(10.0));
    assert_eq!((t1, d1), (t2, d2));
}
