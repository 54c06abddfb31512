//! Linear systems (issue 8): chains with their known frequencies, limits equal to the stiffest
//! mode's, Rayleigh and non-proportional damping, the non-normal Jacobian, exact solutions, and
//! the inputs that must be refused.

use teq::analysis::advise::{Constraints, advise};
use teq::analysis::limits::{Analyzer, LimitKind};
use teq::analysis::run::{RunPlan, run};
use teq::equations::{AnyEquation, Equation, ModeKind, Params, Spectral};
use teq::input::parse_matrix;
use teq::methods::{Method, MethodOptions, all_names};

use super::teq;

pub(crate) fn method(n: &str) -> Method {
    Method::from_name(n, &MethodOptions::default()).unwrap()
}

/// K of a chain of n unit masses and unit springs fixed at both ends.
fn chain(n: usize) -> String {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let r: Vec<String> = (0..n)
                .map(|j| {
                    if i == j {
                        "2".into()
                    } else if i.abs_diff(j) == 1 {
                        "-1".into()
                    } else {
                        "0".into()
                    }
                })
                .collect();
            format!("[{}]", r.join(","))
        })
        .collect();
    format!("[{}]", rows.join(","))
}

pub(crate) fn system(k: &str, extra: impl FnOnce(&mut Params)) -> AnyEquation {
    let mut p = Params {
        stiffness: Some(parse_matrix("--stiffness", k).unwrap()),
        ..Params::default()
    };
    extra(&mut p);
    AnyEquation::from_name("system", &p).unwrap()
}

/// The fixed chain's omega_k = 2 sin(k pi / (2 (n + 1))).
pub(crate) fn omegas(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|k| 2.0 * (k as f64 * std::f64::consts::PI / (2.0 * (n as f64 + 1.0))).sin())
        .collect()
}

fn modes(eq: &AnyEquation) -> Vec<ModeKind> {
    match eq.spectral() {
        Spectral::Modes(m) => m.into_iter().map(|m| m.kind).collect(),
        other => panic!("expected decoupled modes, got {other:?}"),
    }
}

#[test]
fn chains_have_their_known_frequencies() {
    for n in [2, 10] {
        let eq = system(&chain(n), |_| {});
        let got: Vec<f64> = modes(&eq)
            .iter()
            .map(|m| match m {
                ModeKind::Second { k, .. } => k.sqrt(),
                _ => unreachable!(),
            })
            .collect();
        for (g, w) in got.iter().zip(omegas(n)) {
            assert!((g - w).abs() < 1e-12, "n = {n}: {g} vs {w}");
        }
    }
}

#[test]
fn a_system_is_as_stable_as_its_stiffest_mode() {
    // Every method: the chain's limit in dt is the spring's scaled limit over omega_max.
    let n = 10;
    let eq = system(&chain(n), |_| {});
    let w_max = omegas(n)[n - 1];
    let spring = AnyEquation::from_name("spring", &Params::default()).unwrap();
    for name in all_names() {
        let m = method(name);
        let sys = Analyzer::new(&m, &eq).stability(false).unwrap();
        let one = Analyzer::new(&m, &spring).stability(false).unwrap();
        assert_eq!(sys.kind, one.kind, "{name}");
        if let (Some(dt), Some(s)) = (sys.dt, one.scaled) {
            assert!(
                (dt * w_max / s - 1.0).abs() < 1e-8,
                "{name}: {dt} vs {}",
                s / w_max
            );
            assert!(sys.mode.unwrap().starts_with("mode 10 of 10"), "{name}");
        }
        // The full map agrees with the modes.
        let two = sys.two_ways.unwrap();
        assert!(two.modal_exact);
        assert_eq!(two.full_map_kind, Some(two.modal_kind), "{name}");
        if let Some(a) = two.agreement {
            assert!(a < 1e-6, "{name}: full map and modes differ by {a}");
        }
    }
    // Closed forms: symplectic Euler 2/omega_max = 1.010283226538036, RK4 2 sqrt 2 / omega_max.
    let se = Analyzer::new(&method("symplectic-euler"), &eq)
        .stability(false)
        .unwrap();
    assert!((se.dt.unwrap() - 1.010_283_226_538_036).abs() < 1e-9);
    let rk4 = Analyzer::new(&method("rk4"), &eq).stability(false).unwrap();
    assert!((rk4.dt.unwrap() - 1.428_756_240_808_141).abs() < 1e-9);
}

#[test]
fn rayleigh_damping_gives_each_mode_its_damping() {
    // D = alpha M + beta K: mode i has d_i = alpha + beta omega_i^2; symplectic Euler's limit on
    // a damped mode is 2 (sqrt(1 + xi^2) - xi) / omega with xi = d / (2 omega).
    let (alpha, beta) = (0.05, 0.02);
    let eq = system(&chain(10), |p| p.rayleigh = Some((alpha, beta)));
    for (m, w) in modes(&eq).iter().zip(omegas(10)) {
        let ModeKind::Second { k, d } = *m else {
            unreachable!()
        };
        assert!((k.sqrt() - w).abs() < 1e-12);
        assert!((d - (alpha + beta * w * w)).abs() < 1e-12, "{d}");
    }
    let w = omegas(10)[9];
    let xi = (alpha + beta * w * w) / (2.0 * w);
    let want = 2.0 * ((1.0 + xi * xi).sqrt() - xi) / w;
    let l = Analyzer::new(&method("symplectic-euler"), &eq)
        .stability(false)
        .unwrap();
    assert!(
        (l.dt.unwrap() / want - 1.0).abs() < 1e-9,
        "{:?} vs {want}",
        l.dt
    );
}

#[test]
fn non_proportional_damping_is_said_and_measured_on_the_full_map() {
    // A damper on the first mass only does not commute with K: the modes couple.
    let eq = system(&chain(3), |p| {
        p.damping = Some(parse_matrix("--damping", "[[3,0,0],[0,0,0],[0,0,0]]").unwrap())
    });
    assert!(matches!(eq.spectral(), Spectral::Coupled { .. }));
    let m = method("symplectic-euler");
    let l = Analyzer::new(&m, &eq).stability(false).unwrap();
    let two = l.two_ways.as_ref().unwrap();
    assert!(!two.modal_exact);
    assert!(l.note.as_ref().unwrap().contains("not proportional"));
    assert!(l.mode.as_ref().unwrap().contains("full one-step map"));
    assert_eq!(l.dt, two.full_map_dt);
    // The estimate from the undamped modes with modal damping differs from the full map.
    let (modal, full) = (two.modal_dt.unwrap(), two.full_map_dt.unwrap());
    assert!((modal - full).abs() / full > 1e-3, "{modal} vs {full}");
    // A Runge-Kutta method is decided exactly by the Jacobian's eigenvalues.
    let rk4 = Analyzer::new(&method("rk4"), &eq).stability(false).unwrap();
    let two = rk4.two_ways.unwrap();
    assert!(two.modal_exact);
    assert!(two.agreement.unwrap() < 1e-6, "{two:?}");
}

#[test]
fn a_non_normal_jacobian_grows_before_it_decays() {
    // J = [[-1, 100], [0, -1]]: stable wherever h (-1) is, yet max_t ||exp(tJ)|| = 36.79 and
    // Forward Euler's max_n ||M^n|| = 38.7459 at h = 0.1 (n = 9), Backward Euler's 29.6363 at
    // h = 0.5 (n = 2).
    let eq = AnyEquation::from_name(
        "linear",
        &Params {
            jacobian: Some(parse_matrix("--jacobian", "[[-1,100],[0,-1]]").unwrap()),
            ..Params::default()
        },
    )
    .unwrap();
    let fe = method("forward-euler");
    let a = Analyzer::new(&fe, &eq);
    let l = a.stability(false).unwrap();
    assert!((l.scaled.unwrap() - 2.0).abs() < 1e-8);
    let g = a.transient_growth(0.1).unwrap().unwrap();
    assert!(
        (g.map - 38.745_922_717_546_98).abs() < 1e-9 && g.at_step == 9,
        "{g:?}"
    );
    assert!(
        (g.exact.unwrap() - 36.791_623_279_484_45).abs() < 1e-6,
        "{g:?}"
    );
    let be = method("backward-euler");
    let g = Analyzer::new(&be, &eq)
        .transient_growth(0.5)
        .unwrap()
        .unwrap();
    assert!(
        (g.map - 29.636_294_796_970_92).abs() < 1e-9 && g.at_step == 2,
        "{g:?}"
    );
    // The trajectory shows it: its amplitude peaks far above its start.
    let r = run(&fe, &eq, &RunPlan::new(0.1, 200)).unwrap();
    assert!(r.peak_growth > 10.0, "{}", r.peak_growth);
}

/// The exact solution satisfies the ODE: central differences match (v, a).
fn satisfies(eq: &AnyEquation, times: &[f64], tol: f64) {
    let (x0, v0) = eq.initial();
    let first = eq.is_first_order();
    for &t in times {
        let h = 1e-5 * (1.0 + t);
        let ((xp, vp), (xm, vm), (x, v)) = (eq.exact(t + h), eq.exact(t - h), eq.exact(t));
        let mut a = vec![0.0; v.len()];
        teq::with_equation!(eq, e => e.accel(t, &x, &v, &mut a));
        let scale = 1.0 + x0.iter().chain(&v0).fold(0.0f64, |m, c| m.max(c.abs()));
        for i in 0..v.len() {
            let dv = (vp[i] - vm[i]) / (2.0 * h);
            assert!((dv - a[i]).abs() < tol * scale, "t = {t}: {dv} vs {}", a[i]);
        }
        if !first {
            for i in 0..x.len() {
                let dx = (xp[i] - xm[i]) / (2.0 * h);
                assert!((dx - v[i]).abs() < tol * scale, "t = {t}");
            }
        }
    }
}

#[test]
fn exact_solutions_satisfy_the_ode_modal_coupled_and_defective() {
    let modal = system(&chain(10), |p| p.rayleigh = Some((0.01, 0.01)));
    satisfies(&modal, &[0.3, 2.0, 17.0], 1e-6);
    let coupled = system(&chain(3), |p| {
        p.damping = Some(parse_matrix("--damping", "[[3,0,0],[0,0,0],[0,0,0]]").unwrap())
    });
    satisfies(&coupled, &[0.3, 2.0, 17.0], 1e-6);
    let defective = AnyEquation::from_name(
        "linear",
        &Params {
            jacobian: Some(parse_matrix("--jacobian", "[[-1,100],[0,-1]]").unwrap()),
            x0_vec: Some(vec![0.0, 1.0]),
            ..Params::default()
        },
    )
    .unwrap();
    satisfies(&defective, &[0.5, 1.0, 4.0], 1e-5);
    // The closed form e^{-t} (100 t, 1) from (0, 1).
    for t in [0.5f64, 1.0, 3.0] {
        let (_, y) = defective.exact(t);
        assert!((y[0] - 100.0 * t * (-t).exp()).abs() < 1e-11 * 100.0);
        assert!((y[1] - (-t).exp()).abs() < 1e-13);
    }
}

#[test]
fn exact_solutions_hold_over_ten_thousand_periods() {
    // An undamped 10-mass chain from one mode shape stays in that mode: after 1e4 periods of
    // the slowest mode the exact solution is still cos(omega t) phi.
    let n = 10;
    let w = omegas(n);
    let k = 1;
    let shape: Vec<f64> = (1..=n)
        .map(|j| (j as f64 * k as f64 * std::f64::consts::PI / (n as f64 + 1.0)).sin())
        .collect();
    let eq = system(&chain(n), |p| p.x0_vec = Some(shape.clone()));
    let t = 1e4 * 2.0 * std::f64::consts::PI / w[0];
    let (x, _) = eq.exact(t);
    let c = (w[k - 1] * t).cos();
    for (xi, si) in x.iter().zip(&shape) {
        assert!((xi - c * si).abs() < 1e-9, "{xi} vs {}", c * si);
    }
}

#[test]
fn large_sparse_systems_are_analysed_through_their_extreme_modes() {
    // A 60 x 60 grid (n = 3600 > 2000): extreme modes only; the stiffest is
    // 8 sin^2(60 pi / 122) ... from the grid's closed form 4 sin^2(i pi/(2(m+1))) + 4 sin^2(j ..).
    let m = 60usize;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("grid.mtx");
    let mut text = String::from("%%MatrixMarket matrix coordinate real symmetric\n");
    let mut entries = Vec::new();
    for i in 0..m {
        for j in 0..m {
            let k = i * m + j + 1;
            entries.push(format!("{k} {k} 4"));
            if i + 1 < m {
                entries.push(format!("{} {k} -1", k + m));
            }
            if j + 1 < m {
                entries.push(format!("{} {k} -1", k + 1));
            }
        }
    }
    text.push_str(&format!(
        "{} {} {}\n{}\n",
        m * m,
        m * m,
        entries.len(),
        entries.join("\n")
    ));
    std::fs::write(&p, text).unwrap();
    let eq = system(p.to_str().unwrap(), |_| {});
    // Its exact solution is the action of exp(tJ) (only products with the sparse J).
    assert!(eq.has_exact());
    let s = |i: usize| {
        (i as f64 * std::f64::consts::PI / (2.0 * (m as f64 + 1.0)))
            .sin()
            .powi(2)
    };
    let w_max = (8.0 * s(m)).sqrt();
    let l = Analyzer::new(&method("symplectic-euler"), &eq)
        .stability(false)
        .unwrap();
    assert!((l.dt.unwrap() * w_max - 2.0).abs() < 1e-8, "{:?}", l.dt);
    assert_eq!(l.kind, LimitKind::Conditional);
    // A sweep needs the exact solution, which the action of exp(tJ) gives at this size.
    teq()
        .args([
            "sweep",
            "-m",
            "se",
            "-e",
            "system",
            "--no-timings",
            "--stiffness",
        ])
        .arg(&p)
        .assert()
        .success();
}

#[test]
fn advise_finds_the_substeps_a_frame_needs() {
    // A stiff spring K = 1e6 at 60 fps: symplectic Euler needs dt <= 2e-3, so 9 substeps
    // (1/60/9 = 1.85e-3); RK4 dt <= 2.83e-3: 6 substeps; the trapezoidal rule is stable at the
    // frame step; K_max of symplectic Euler at the frame step is (2 * 60)^2 = 14400.
    let spring = AnyEquation::from_name(
        "spring",
        &Params {
            k: Some(1e6),
            ..Params::default()
        },
    )
    .unwrap();
    let ms: Vec<Method> = ["symplectic-euler", "rk4", "trapezoidal"]
        .into_iter()
        .map(method)
        .collect();
    let c = Constraints {
        fps: 60.0,
        amplitude_loss_per_second: None,
        period_error: None,
        no_overshoot: false,
        gravity: None,
    };
    let r = advise(&ms, &spring, c, None).unwrap();
    let by = |n: &str| r.methods.iter().find(|m| m.method == n).unwrap();
    assert_eq!(by("symplectic-euler").substeps_per_frame, Some(9));
    assert_eq!(by("rk4").substeps_per_frame, Some(6));
    assert_eq!(by("trapezoidal").substeps_per_frame, Some(1));
    assert!((by("symplectic-euler").k_max.unwrap() / 14_400.0 - 1.0).abs() < 1e-8);
    // With no accuracy asked, one trapezoidal step a frame (2 force evaluations, 1 solve) is
    // cheaper than 9 symplectic Euler steps or 6 RK4 steps.
    assert_eq!(r.cheapest.as_deref(), Some("trapezoidal"));
    // The JSON names substeps_per_frame and cheapest (by the counts: --cost evals, timed).
    let out = teq()
        .args([
            "advise", "-m", "se,rk4", "-e", "spring", "--k", "1e6", "--cost", "evals", "-f", "json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(
        v["cheapest"], "symplectic-euler",
        "9 evaluations against RK4's 24"
    );
    assert_eq!(v["methods"][0]["substeps_per_frame"], 9);
}

/// `teq advise` with the given arguments on a stiff spring: standard output.
fn advise_out(args: &[&str]) -> Vec<u8> {
    teq()
        .args(["advise", "-e", "spring", "--k", "1e6"])
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone()
}

#[test]
fn advise_without_timings_is_byte_identical_and_names_no_time() {
    let m = ["-m", "fe,se,rk4,trapezoidal"];
    for f in ["table", "json", "csv"] {
        let args = [&m[..], &["--no-timings", "-f", f]].concat();
        let first = advise_out(&args);
        assert_eq!(first, advise_out(&args), "-f {f}: two runs differ");
        // --no-timings chooses by the counts: --cost evals says the same, byte for byte.
        let evals = [&args[..], &["--cost", "evals"]].concat();
        assert_eq!(first, advise_out(&evals), "-f {f}: with --cost evals");
        let text = String::from_utf8(first).unwrap();
        for word in ["time_per_frame", "timed_steps", "time/frame", "\"cost\""] {
            assert!(!text.contains(word), "-f {f} names {word}:\n{text}");
        }
    }
}

#[test]
fn advise_cost_evals_picks_the_fewest_evaluations() {
    // K = 1e6 at 60 fps, undamped: omega = 1000. One force evaluation a step for symplectic
    // Euler (stable for omega dt < 2), four for RK4 (< 2 sqrt 2), three for RK3 (< sqrt 3);
    // forward Euler is unstable at every step. Closed forms: ceil(omega / 60 / limit) steps.
    let omega: f64 = 1000.0;
    let steps = |limit: f64| (omega / 60.0 / limit).ceil() as u64;
    let expect = [
        ("symplectic-euler", steps(2.0), 1),
        ("rk4", steps(8f64.sqrt()), 4),
        ("rk3", steps(3f64.sqrt()), 3),
    ];
    let fewest = expect.iter().min_by_key(|(_, n, s)| n * s).unwrap().0;
    assert_eq!(fewest, "symplectic-euler", "9 against 24 and 30");
    let out = advise_out(&["-m", "fe,se,rk4,rk3", "--cost", "evals", "-f", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["cost"], "evals");
    assert_eq!(v["cheapest"], fewest);
    for (name, n, stages) in expect {
        let row = v["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["method"] == name)
            .unwrap();
        assert_eq!(row["substeps_per_frame"], n, "{name}");
        assert_eq!(row["force_evals_per_frame"], n * stages, "{name}");
        // Timed all the same (the times are reported, only not chosen by).
        assert!(
            row["time_per_frame"].as_f64().is_some_and(|t| t > 0.0),
            "{row}"
        );
    }
    assert_eq!(v["methods"][0]["meets"], false, "forward Euler");
}

#[test]
fn advise_with_timings_names_the_fastest_timed_row() {
    // Only the output's consistency with itself: every method meeting the constraints has a
    // positive finite time, the others none, and cheapest is the least time.
    let out = advise_out(&["-m", "fe,se,rk4,trapezoidal,be", "-f", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["cost"], "time");
    let mut best: Option<(f64, String)> = None;
    for row in v["methods"].as_array().unwrap() {
        let name = row["method"].as_str().unwrap().to_string();
        if row["substeps_per_frame"].is_null() {
            assert!(row["time_per_frame"].is_null(), "{row}");
            assert!(row["timed_steps"].is_null(), "{row}");
            continue;
        }
        let t = row["time_per_frame"].as_f64().unwrap();
        assert!(t.is_finite() && t > 0.0, "{row}");
        assert!(row["timed_steps"].as_u64().unwrap() >= 2, "{row}");
        if best.as_ref().is_none_or(|(b, _)| t < *b) {
            best = Some((t, name));
        }
    }
    assert_eq!(v["methods"][0]["time_per_frame"], serde_json::Value::Null);
    assert_eq!(v["cheapest"], best.unwrap().1.as_str());
    // CSV and the table carry the same column.
    let csv = String::from_utf8(advise_out(&["-m", "fe,se", "-f", "csv"])).unwrap();
    let head = csv.lines().next().unwrap();
    assert!(head.ends_with(",time_per_frame,timed_steps"), "{head}");
    assert!(
        csv.lines().nth(1).unwrap().ends_with(",,"),
        "forward Euler: {csv}"
    );
    let table = String::from_utf8(advise_out(&["-m", "fe,se", "-f", "table"])).unwrap();
    assert!(table.contains("time/frame"), "{table}");
    assert!(
        table.contains(", by time/frame: symplectic-euler"),
        "{table}"
    );
}

fn refused(args: &[&str], needles: &[&str]) {
    let a = teq().args(args).assert().code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}:\n{err}");
    }
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
}

#[test]
fn bad_systems_are_refused_with_the_reason() {
    let limits = |extra: &[&str]| {
        let mut v = vec!["limits", "-m", "se", "-e", "system"];
        v.extend_from_slice(extra);
        v.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |extra: &[&str], needles: &[&str]| {
        let a = limits(extra);
        refused(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), needles);
    };
    run(
        &["--stiffness", "[[1,2,3],[4,5,6]]"],
        &["--stiffness", "2 x 3", "square"],
    );
    run(
        &["--stiffness", "[[2,-1],[-0.5,2]]"],
        &["--stiffness", "symmetric"],
    );
    run(
        &["--stiffness", "[[1,0],[0,-1]]"],
        &["--stiffness", "semi-definite"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--mass", "[[1,0],[0,-1]]"],
        &["--mass", "positive definite"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--mass", "[[1,2],[2,1]]"],
        &["--mass", "positive definite"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--mass", "[[1,0],[0,0]]"],
        &["--mass", "> 0"],
    );
    run(
        &["--stiffness", "[[nan,0],[0,2]]"],
        &["--stiffness", "finite"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--damping", "[[1]]"],
        &["--damping", "2 x 2"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--x0", "[1,2,3]"],
        &["--x0", "3 entries", "2 entries"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--rayleigh", "1"],
        &["--rayleigh", "ALPHA,BETA"],
    );
    run(
        &["--stiffness", "[[2,0],[0,2]]", "--rayleigh", "-1,0"],
        &["--rayleigh"],
    );
    run(&[], &["--stiffness", "needs"]);
    refused(
        &["limits", "-e", "spring", "--stiffness", "[[1]]"],
        &["--stiffness", "spring"],
    );
    refused(
        &[
            "limits",
            "-m",
            "rk4",
            "-e",
            "linear",
            "--jacobian",
            "[[1,2],[3,4]]",
            "--v0",
            "1",
        ],
        &["--v0"],
    );
    refused(
        &[
            "limits",
            "-m",
            "symplectic-euler",
            "-e",
            "linear",
            "--jacobian",
            "[[-1,100],[0,-1]]",
        ],
        &["symplectic-euler", "Runge-Kutta"],
    );
    // Malformed Matrix Market files: the file, the line and the reason.
    let dir = tempfile::tempdir().unwrap();
    for (text, needles) in [
        (
            "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1\n3 1 1\n",
            vec!["line 4", "outside"],
        ),
        (
            "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n1 2 1\n",
            vec!["line 4", "above the diagonal"],
        ),
        (
            "%%MatrixMarket matrix coordinate complex general\n1 1 1\n1 1 1 0\n",
            vec!["line 1", "complex"],
        ),
        (
            "%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 1\n2 2 1\n",
            vec!["entries"],
        ),
        (
            "%%MatrixMarket matrix array real general\n2 2\n1\n2\nx\n4\n",
            vec!["line 5", "not a number"],
        ),
        ("not a banner\n", vec!["line 1"]),
    ] {
        let p = dir.path().join("k.mtx");
        std::fs::write(&p, text).unwrap();
        let mut n = vec!["k.mtx"];
        n.extend(needles);
        refused(
            &[
                "limits",
                "-m",
                "se",
                "-e",
                "system",
                "--stiffness",
                p.to_str().unwrap(),
            ],
            &n,
        );
    }
}

#[test]
fn a_20000_mass_chain_sweeps_against_its_modes_in_closed_form() {
    // K = tridiag(-1, 2, -1) of 20 000 masses (too large for every mode: its exact solution is
    // the action of exp(tJ)), x0 = phi_1 + 0.5 phi_b with the chain's orthonormal modes
    // phi_j(i) = sqrt(2 / (n + 1)) sin(i j pi / (n + 1)), v0 = 0. Symplectic Euler acts on each
    // mode alone (v1 = v0 - h w^2 x0, x1 = x0 + h v1), so the error at T is that of two
    // oscillators, written out here: |x_N - x(T)|^2 = sum over the modes of (q_N - q(T))^2.
    let (n, b) = (20_000usize, 15_000usize);
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("chain.mtx");
    let mut text = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {}\n",
        2 * n - 1
    );
    for i in 1..=n {
        text.push_str(&format!("{i} {i} 2\n"));
        if i < n {
            text.push_str(&format!("{} {i} -1\n", i + 1));
        }
    }
    std::fs::write(&k, text).unwrap();
    let pi = std::f64::consts::PI;
    let phi = |j: usize, i: usize| {
        (2.0 / (n as f64 + 1.0)).sqrt() * (i as f64 * j as f64 * pi / (n as f64 + 1.0)).sin()
    };
    let x0: Vec<String> = (1..=n)
        .map(|i| format!("{:e}", phi(1, i) + 0.5 * phi(b, i)))
        .collect();
    let x0_path = dir.path().join("x0.csv");
    std::fs::write(&x0_path, x0.join("\n") + "\n").unwrap();
    let (dt, t_end): (f64, f64) = (0.05, 20.0);
    let out = teq()
        .args([
            "sweep",
            "-m",
            "symplectic-euler",
            "-e",
            "system",
            "-f",
            "json",
        ])
        .arg("--stiffness")
        .arg(&k)
        .arg("--x0")
        .arg(&x0_path)
        .args(["--dt", "0.05", "--t-end", "20", "--no-timings"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let row = &v["rows"][0];
    let steps = (t_end / dt).round() as u64;
    assert_eq!(row["steps"].as_u64(), Some(steps));
    // Each mode's amplitude from the file as written (rounded to 17 digits: exact enough).
    let modes = [(1usize, 1.0), (b, 0.5)];
    let (mut worst, mut last) = (0.0f64, (0.0, 0.0));
    let mut state: Vec<(f64, f64)> = modes.iter().map(|&(_, a)| (a, 0.0)).collect();
    for s in 1..=steps {
        let t = s as f64 * dt;
        let (mut ex, mut ev) = (0.0, 0.0);
        for ((j, a), q) in modes.iter().zip(state.iter_mut()) {
            let w = 2.0 * (*j as f64 * pi / (2.0 * (n as f64 + 1.0))).sin();
            q.1 -= dt * w * w * q.0;
            q.0 += dt * q.1;
            ex += (q.0 - a * (w * t).cos()).powi(2);
            ev += (q.1 + a * w * (w * t).sin()).powi(2);
        }
        worst = worst.max(ex.sqrt());
        last = (ex.sqrt(), ev.sqrt());
    }
    let (got_x, got_v) = (
        row["error_x"].as_f64().unwrap(),
        row["error_v"].as_f64().unwrap(),
    );
    assert!(
        (got_x - last.0).abs() < 1e-9 * last.0,
        "error_x {got_x:e} against {:e}",
        last.0
    );
    assert!(
        (got_v - last.1).abs() < 1e-9 * last.1,
        "error_v {got_v:e} against {:e}",
        last.1
    );
    // The largest error over the samples is at least the final one, at most the largest over
    // every step.
    let max_x = row["max_error_x"].as_f64().unwrap();
    assert!(
        max_x >= got_x && max_x <= worst * (1.0 + 1e-9),
        "{max_x:e} against {worst:e}"
    );
}
