//! No silent answer at the extremes (issue 15, section 3): verdicts at huge scaled steps,
//! inputs the analysis cannot represent, exact solutions at extreme stiffness ratios and
//! off-diagonals, and files read relative to the file that names them.

use nalgebra::Complex;
use teq::analysis::spectral::mode_map;
use teq::equations::ModeKind;
use teq::methods::{Method, MethodOptions};

use super::teq;

fn method(n: &str) -> Method {
    Method::from_name(n, &MethodOptions::default()).unwrap()
}

/// Scaled steps from 0.1 to 1e15, four a decade.
fn scaled_steps() -> impl Iterator<Item = f64> {
    (-4..=60).map(|k| 10f64.powf(k as f64 / 4.0))
}

/// The stability polynomials of the explicit Runge-Kutta methods, written by hand: the
/// truncated exponential of order p (every p-stage method of order p <= 4 has it).
fn rk_polynomial(name: &str) -> usize {
    match name {
        "forward-euler" => 1,
        "midpoint" | "heun" => 2,
        "rk3" | "tvd-rk3" => 3,
        "rk4" => 4,
        _ => unreachable!(),
    }
}

fn truncated_exp(z: Complex<f64>, p: usize) -> Complex<f64> {
    let (mut term, mut sum) = (Complex::new(1.0, 0.0), Complex::new(1.0, 0.0));
    for j in 1..=p {
        term = term * z / j as f64;
        sum += term;
    }
    sum
}

/// The largest root modulus of `mu^2 - tr mu + det`.
fn quadratic_radius(tr: f64, det: f64) -> f64 {
    let disc = Complex::new(tr * tr - 4.0 * det, 0.0).sqrt();
    let (a, b) = ((tr + disc) / 2.0, (tr - disc) / 2.0);
    a.norm().max(b.norm())
}

#[test]
fn growth_beyond_rounding_is_unstable_at_every_scaled_step() {
    // Modes at unit rate: y' = lambda y for |lambda| = 1, and a = -x - d v, whose Jacobian
    // eigenvalues are -d/2 +- i sqrt(1 - d^2/4). Each explicit method's map has the
    // eigenvalues R(s lambda); a verdict of "stable" where max |R| > 1 is the defect (RK4 on
    // the spring at s = 1e5, growth 4.2e18 a step, was stable).
    let modes: [(ModeKind, Vec<Complex<f64>>); 4] = [
        (
            ModeKind::First { re: 0.0, im: 1.0 },
            vec![Complex::new(0.0, 1.0)],
        ),
        (
            ModeKind::First { re: -1.0, im: 0.0 },
            vec![Complex::new(-1.0, 0.0)],
        ),
        (
            ModeKind::First { re: -0.6, im: 0.8 },
            vec![Complex::new(-0.6, 0.8)],
        ),
        (
            ModeKind::Second { k: 1.0, d: 0.5 },
            vec![Complex::new(-0.25, (1.0f64 - 0.0625).sqrt())],
        ),
    ];
    for name in ["forward-euler", "midpoint", "heun", "rk3", "tvd-rk3", "rk4"] {
        let m = method(name);
        let p = rk_polynomial(name);
        for (mode, lambdas) in &modes {
            for s in scaled_steps() {
                let r = lambdas
                    .iter()
                    .map(|l| truncated_exp(l * s, p).norm())
                    .fold(0.0, f64::max);
                if (r - 1.0).abs() < 1e-6 {
                    continue;
                }
                let map = mode_map(&m, mode, s).unwrap().unwrap();
                assert_eq!(
                    map.is_stable(),
                    r < 1.0,
                    "{name} on {mode:?} at scaled {s:e}: |R| = {r:e}, {map:?}"
                );
            }
        }
    }
    // The explicit partitioned schemes on the spring a = -x: symplectic Euler (either order)
    // and the staggered scheme have trace 2 - s^2 and determinant 1; the common explicit
    // scheme x1 = x0 + h v0 + h^2/2 a0, v1 = v0 + h a0 has trace 2 - s^2/2, determinant
    // 1 + s^2/2.
    let spring = ModeKind::Second { k: 1.0, d: 0.0 };
    for (name, trace, det) in [
        ("symplectic-euler", 1.0, 0.0),
        ("symplectic-euler-xv", 1.0, 0.0),
        ("staggered-euler", 1.0, 0.0),
        ("common-explicit", 0.5, 0.5),
    ] {
        let m = method(name);
        for s in scaled_steps() {
            let r = quadratic_radius(2.0 - trace * s * s, 1.0 + det * s * s);
            if (r - 1.0).abs() < 1e-6 {
                continue;
            }
            let map = mode_map(&m, &spring, s).unwrap().unwrap();
            assert_eq!(
                map.is_stable(),
                r < 1.0,
                "{name} at scaled {s:e}: radius {r:e}, {map:?}"
            );
        }
    }
}

#[test]
fn a_stable_maps_are_stable_at_every_scaled_step() {
    // |R| <= 1 on the closed left half-plane, with distinct eigenvalues on the unit circle:
    // the trapezoidal rule's pair e^{+-i(pi - 2/s)} near -1 at large s is not a Jordan block
    // (it was called one, unstable, at s = 1e7 to 3e8; Newmark's too).
    let newmark =
        |b: f64, g: f64| Method::from_name("newmark", &MethodOptions::newmark(b, g)).unwrap();
    let second = [
        ModeKind::Second { k: 1.0, d: 0.0 },
        ModeKind::Second { k: 1.0, d: 0.5 },
        ModeKind::Second { k: 1.0, d: 2.0 },
        ModeKind::Second { k: 1.0, d: 30.0 },
        ModeKind::Second { k: 0.0, d: 1.0 },
    ];
    let first = [
        ModeKind::First { re: 0.0, im: 1.0 },
        ModeKind::First { re: -1.0, im: 0.0 },
        ModeKind::First { re: -0.6, im: 0.8 },
    ];
    let mut cases: Vec<(Method, Vec<ModeKind>)> = Vec::new();
    for name in ["trapezoidal", "implicit-midpoint", "backward-euler"] {
        cases.push((method(name), second.iter().chain(&first).copied().collect()));
    }
    for (b, g) in [(0.25, 0.5), (0.3025, 0.6), (0.36, 0.7)] {
        cases.push((newmark(b, g), second.to_vec()));
    }
    for (m, modes) in &cases {
        for mode in modes {
            for s in scaled_steps() {
                let map = mode_map(m, mode, s).unwrap().unwrap();
                assert!(
                    map.is_stable(),
                    "{} on {mode:?} at scaled {s:e}: {map:?}",
                    m.name
                );
            }
        }
    }
}

fn sweep_status(args: &[&str]) -> Vec<String> {
    let out = teq()
        .args(["sweep", "--points", "1", "-f", "json"])
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["status"]["kind"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn sweep_calls_huge_growth_unstable_and_a_stable_methods_ok() {
    for dt in ["7e4", "1e5", "1e9", "1e11"] {
        let t = format!("{}", 3.0 * dt.parse::<f64>().unwrap());
        let st = sweep_status(&["-m", "fe,heun,rk3,rk4,se", "--dt", dt, "--t-end", &t]);
        for s in &st {
            assert!(s == "unstable" || s == "overflow", "dt {dt}: {st:?}");
        }
        let st = sweep_status(&["-m", "trapezoidal,be,newmark", "--dt", dt, "--t-end", &t]);
        assert!(st.iter().all(|s| s == "ok"), "dt {dt}: {st:?}");
    }
    // The same steps on a stiff scalar and as a system.
    let st = sweep_status(&[
        "-m",
        "rk4,heun",
        "-e",
        "scalar",
        "--lambda=-1e6",
        "--dt",
        "0.1",
        "--t-end",
        "0.3",
    ]);
    assert!(st.iter().all(|s| s == "unstable"), "{st:?}");
    let st = sweep_status(&[
        "-m",
        "rk4,se",
        "-e",
        "system",
        "--stiffness",
        "[[1e14,0],[0,1]]",
        "--x0",
        "[1,1]",
        "--dt",
        "0.01",
        "--t-end",
        "0.03",
    ]);
    assert!(st.iter().all(|s| s == "unstable"), "{st:?}");
}

/// Substeps a frame of 1/60 s needs for a limit `omega dt <= limit`, written out.
fn substeps(k: f64, limit: f64) -> u64 {
    ((1.0 / 60.0) * k.sqrt() / limit).ceil() as u64
}

fn advise_json(args: &[&str], dir: Option<&std::path::Path>) -> serde_json::Value {
    let mut cmd = teq();
    if let Some(d) = dir {
        cmd.current_dir(d);
    }
    let out = cmd
        // Substeps and K_max, not times: deterministic.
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
fn advise_never_calls_a_stiff_spring_stable_at_the_frame() {
    // RK4 is stable for omega dt <= 2 sqrt 2 on the imaginary axis, symplectic Euler for
    // omega dt <= 2 (trace 2 - (omega dt)^2, determinant 1).
    let rk4 = 2.0 * 2f64.sqrt();
    let dir = tempfile::tempdir().unwrap();
    for k in [1e8, 1e12, 1e14, 1e16, 1e20] {
        let ks = format!("{k:e}");
        let sys = format!("[[{k:e},0],[0,1]]");
        let scene = dir.path().join(format!("scene{k:e}.toml"));
        std::fs::write(&scene, format!("fps = 60\nstiffest_k = {k:e}\n")).unwrap();
        let scene = scene.to_str().unwrap().to_string();
        for args in [
            vec!["-m", "rk4,se", "-e", "spring", "--k", &ks],
            vec!["-m", "rk4,se", "-e", "system", "--stiffness", &sys],
            vec!["-m", "rk4,se", "--scene", &scene],
        ] {
            let v = advise_json(&args, None);
            let by = |n: &str| {
                v["methods"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|m| m["method"] == n)
                    .unwrap()
                    .clone()
            };
            let (r, se) = (by("rk4"), by("symplectic-euler"));
            assert_eq!(r["stable_at_frame"], false, "{args:?}: {r}");
            assert_eq!(se["stable_at_frame"], false, "{args:?}: {se}");
            if k <= 1e16 {
                assert_eq!(r["substeps_per_frame"], substeps(k, rk4), "{args:?}: {r}");
                assert_eq!(se["substeps_per_frame"], substeps(k, 2.0), "{args:?}: {se}");
            } else {
                // More substeps than advise searches: none, never "1 substep".
                assert!(r["substeps_per_frame"].is_null(), "{args:?}: {r}");
            }
        }
    }
}

/// `exp(tJ) y0` of an upper triangular 2 x 2 `[[a, b], [0, c]]`, written out: the coupling is
/// `b (e^{at} - e^{ct}) / (a - c)` (the divided difference), `b t e^{at}` when `a = c`.
fn triangular_exact(a: f64, b: f64, c: f64, y0: [f64; 2], t: f64) -> [f64; 2] {
    let dd = if a == c {
        t * (a * t).exp()
    } else {
        ((a * t).exp() - (c * t).exp()) / (a - c)
    };
    [
        (a * t).exp() * y0[0] + b * dd * y0[1],
        (c * t).exp() * y0[1],
    ]
}

#[test]
fn exact_solution_is_accurate_for_huge_off_diagonals() {
    use nalgebra::DMatrix;
    use teq::linalg::expm::LinearExact;
    // Jordan blocks and distinct triangular pairs with couplings from 1e4 to 1e300: x(t)
    // involves t e^{-t} b (at t = 1, b = 1e20: 1e20 / e = 3.68e19; it came out as 2e21).
    for (a, c) in [
        (-1.0, -1.0),
        (-1.0, -2.0),
        (-2.0, -1.0),
        (-0.5, -0.5),
        (0.0, -3.0),
    ] {
        for b in [1e4, 1e12, 1e16, 1e20, 1e40, 1e100, 1e300] {
            let y0 = [0.3, -0.7];
            let j = DMatrix::from_row_slice(2, 2, &[a, b, 0.0, c]);
            let e = LinearExact::new(&j, &y0).unwrap();
            for t in [0.01, 0.5, 1.0, 3.0, 10.0] {
                let want = triangular_exact(a, b, c, y0, t);
                let mut got = [0.0; 2];
                e.eval(t, &mut got);
                for i in 0..2 {
                    let err = (got[i] - want[i]).abs() / want[i].abs();
                    assert!(
                        err < 1e-12,
                        "J = [[{a}, {b:e}], [0, {c}]] at t = {t}: y{i} {:e} against {:e}",
                        got[i],
                        want[i]
                    );
                }
            }
        }
    }
    // A 3 x 3 Jordan block with coupling b: e^{at} [[1, bt, (bt)^2 / 2], [0, 1, bt], [0, 0, 1]].
    for b in [1e6, 1e10, 1e20, 1e100] {
        let a = -1.0;
        let y0 = [0.2, -0.4, 0.9];
        let j = DMatrix::from_row_slice(3, 3, &[a, b, 0.0, 0.0, a, b, 0.0, 0.0, a]);
        let e = LinearExact::new(&j, &y0).unwrap();
        for t in [0.1, 1.0, 4.0] {
            let g = (a * t).exp();
            let bt = b * t;
            let want = [
                g * (y0[0] + bt * y0[1] + 0.5 * bt * bt * y0[2]),
                g * (y0[1] + bt * y0[2]),
                g * y0[2],
            ];
            let mut got = [0.0; 3];
            e.eval(t, &mut got);
            for i in 0..3 {
                let err = (got[i] - want[i]).abs() / want[i].abs();
                assert!(
                    err < 1e-12,
                    "3 x 3 Jordan b = {b:e}, t = {t}: y{i} {:e} against {:e}",
                    got[i],
                    want[i]
                );
            }
        }
    }
}

fn dense(n: usize, data: &[f64]) -> teq::input::MatrixData {
    teq::input::MatrixData::Dense {
        rows: n,
        cols: n,
        data: data.to_vec(),
    }
}

fn system(
    k: teq::input::MatrixData,
    m: Option<teq::input::MatrixData>,
    d: Option<teq::input::MatrixData>,
    x0: Vec<f64>,
) -> teq::equations::system::SecondOrder {
    teq::equations::system::SecondOrder::new(teq::equations::system::SystemSpec {
        mass: m,
        stiffness: k,
        damping: d,
        rayleigh: None,
        v0: Some(vec![0.0; x0.len()]),
        x0: Some(x0),
    })
    .unwrap()
}

fn omega2s(s: &teq::equations::system::SecondOrder) -> Vec<f64> {
    let mut w: Vec<f64> = s
        .modes()
        .iter()
        .map(|m| match m.kind {
            ModeKind::Second { k, .. } => k,
            ModeKind::First { .. } => unreachable!(),
        })
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want.abs()
}

#[test]
fn soft_modes_survive_a_stiffness_ratio_of_1e16_and_beyond() {
    use teq::equations::Equation;
    for r in [1e8, 1e12, 1e16, 1e20, 1e24] {
        // Diagonal K: omega^2 = r, 1, 4 exactly, and x(t) = x0_i cos(omega_i t).
        let s = system(
            dense(3, &[r, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 4.0]),
            None,
            None,
            vec![0.5, 1.0, -0.3],
        );
        let w = omega2s(&s);
        for (g, e) in w.iter().zip([1.0, 4.0, r]) {
            assert!(close(*g, e, 1e-12), "K = diag({r:e}, 1, 4): {w:?}");
        }
        for t in [0.3, 1.0, 3.0] {
            let (mut x, mut v) = ([0.0; 3], [0.0; 3]);
            s.exact(t, &mut x, &mut v);
            let want = [0.5 * (r.sqrt() * t).cos(), t.cos(), -0.3 * (2.0 * t).cos()];
            for i in 1..3 {
                assert!(
                    (x[i] - want[i]).abs() < 1e-12,
                    "r = {r:e}, t = {t}: {x:?} against {want:?}"
                );
            }
            // The stiff component's phase sqrt(r) t is itself known to eps sqrt(r) t.
            assert!(
                (x[0] - want[0]).abs() < 1e-15 * r.sqrt() * t + 1e-12,
                "r = {r:e}: {x:?}"
            );
        }
        // Coupled, graded: [[r, 1], [1, 1]] has omega^2 = l_big and det / l_big = (r - 1) / l_big.
        let s = system(dense(2, &[r, 1.0, 1.0, 1.0]), None, None, vec![0.0, 1.0]);
        let big = 0.5 * (r + 1.0) + (0.25 * (r - 1.0) * (r - 1.0) + 1.0).sqrt();
        let small = (r - 1.0) / big;
        let w = omega2s(&s);
        assert!(
            close(w[0], small, 1e-12) && close(w[1], big, 1e-12),
            "r = {r:e}: {w:?} against {small}, {big}"
        );
        // A graded mass: K = I, M = diag(1 / r, 1): omega^2 = r and 1.
        let s = system(
            dense(2, &[1.0, 0.0, 0.0, 1.0]),
            Some(dense(2, &[1.0 / r, 0.0, 0.0, 1.0])),
            None,
            vec![0.0, 1.0],
        );
        let w = omega2s(&s);
        assert!(
            close(w[0], 1.0, 1e-12) && close(w[1], r, 1e-12),
            "M = diag(1/{r:e}, 1): {w:?}"
        );
    }
    // The issue's run: the trapezoidal rule's soft mode has the phase 2 atan(h / 2) a step, so
    // its error at step n is |cos(n 2 atan(h/2)) - cos(n h)| (it was reported as 2.0).
    for r in ["1e12", "1e16", "1e18"] {
        let out = teq()
            .args([
                "sweep",
                "-m",
                "trapezoidal",
                "-e",
                "system",
                "-f",
                "json",
                "--points",
                "1",
            ])
            .args(["--stiffness", &format!("[[{r},0],[0,1]]"), "--x0", "[0,1]"])
            .args(["--dt", "0.01", "--t-end", "3.14159"])
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        let row = &v["rows"][0];
        let (n, h) = (row["steps"].as_f64().unwrap(), row["dt"].as_f64().unwrap());
        let want = ((n * 2.0 * (h / 2.0).atan()).cos() - (n * h).cos()).abs();
        let got = row["error_x"].as_f64().unwrap();
        assert!(
            (got - want).abs() < 1e-3 * want + 1e-12,
            "K = diag({r}, 1): error_x {got:e} against {want:e}"
        );
    }
}

/// `x(t)` of `x'' = -k x - d v` from `x0`, `v0 = 0`, written out from the roots of
/// `r^2 + d r + k`.
fn oscillator_x(k: f64, d: f64, x0: f64, t: f64) -> f64 {
    let disc = d * d - 4.0 * k;
    if disc < 0.0 {
        let (s, w) = (-0.5 * d, 0.5 * (-disc).sqrt());
        x0 * (s * t).exp() * ((w * t).cos() - s / w * (w * t).sin())
    } else {
        let (r1, r2) = (0.5 * (-d + disc.sqrt()), 0.5 * (-d - disc.sqrt()));
        let a = -r2 * x0 / (r1 - r2);
        a * (r1 * t).exp() + (x0 - a) * (r2 * t).exp()
    }
}

#[test]
fn negative_damping_is_kept_in_the_modes_the_exact_solution_and_the_verdicts() {
    use teq::equations::Equation;
    for c in [0.05, 0.5, 1.0, 3.0] {
        // D = -c I on the 2-mass chain (omega^2 = 1, 3): each mode has d = -c and grows.
        let s = system(
            dense(2, &[2.0, -1.0, -1.0, 2.0]),
            None,
            Some(dense(2, &[-c, 0.0, 0.0, -c])),
            vec![0.7, 0.1],
        );
        for m in s.modes() {
            let ModeKind::Second { d, .. } = m.kind else {
                unreachable!()
            };
            assert!(close(d, -c, 1e-12), "D = -{c} I: {m:?}");
        }
        // Modal coordinates of x0 = [0.7, 0.1] on phi = [1, 1]/sqrt2 (omega^2 = 1) and
        // [1, -1]/sqrt2 (omega^2 = 3): x = (q1 phi1 + q3 phi3).
        for t in [0.5, 2.0, 6.0] {
            let (q1, q3) = (
                0.4 * oscillator_x(1.0, -c, 1.0, t),
                0.3 * oscillator_x(3.0, -c, 1.0, t),
            );
            let want = [q1 + q3, q1 - q3];
            let (mut x, mut v) = ([0.0; 2], [0.0; 2]);
            s.exact(t, &mut x, &mut v);
            for i in 0..2 {
                assert!(
                    (x[i] - want[i]).abs() < 1e-10 * want[i].abs().max(1.0),
                    "c = {c}, t = {t}: {x:?} against {want:?}"
                );
            }
        }
        // A growing mode is stable at no step, for every method (it was clamped to d = 0:
        // symplectic Euler <= 2.000, RK4 <= 2.828).
        let out = teq()
            .args([
                "limits",
                "-f",
                "json",
                "-m",
                "se,rk4,trapezoidal,midpoint",
                "-e",
                "system",
            ])
            .args([
                "--stiffness",
                "[[2,-1],[-1,2]]",
                "--damping",
                &format!("[[-{c},0],[0,-{c}]]"),
            ])
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        let results = v["results"].as_array().unwrap();
        assert_eq!(results.len(), 4);
        for m in results {
            assert_eq!(m["stability"]["kind"], "never", "D = -{c} I: {m}");
        }
    }
    // A free mode with negative damping (k = 0): x = x0 + v0 (e^{c t} - 1) / c.
    let s = teq::equations::system::SecondOrder::new(teq::equations::system::SystemSpec {
        mass: None,
        stiffness: dense(1, &[0.0]),
        damping: Some(dense(1, &[-0.5])),
        rayleigh: None,
        x0: Some(vec![1.0]),
        v0: Some(vec![1.0]),
    })
    .unwrap();
    for t in [0.5, 3.0] {
        let (mut x, mut v) = ([0.0], [0.0]);
        s.exact(t, &mut x, &mut v);
        let want = 1.0 + ((0.5 * t).exp() - 1.0) / 0.5;
        assert!(
            close(x[0], want, 1e-12) && close(v[0], (0.5 * t).exp(), 1e-12),
            "t = {t}: {x:?} {v:?}"
        );
    }
}

fn refused(args: &[&str], needles: &[&str]) {
    let out = teq().args(args).assert().code(2).get_output().clone();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn what_the_analysis_cannot_represent_is_refused_naming_it() {
    for cmd in ["limits", "sweep", "advise"] {
        let m = if cmd == "advise" { "rk4,se" } else { "fe" };
        for (k, mass) in [
            ("[[1e300]]", Some("[[1e-300]]")),
            ("[[1,0],[0,1]]", Some("[[1,0],[0,1e-320]]")),
            ("[[1e308,-1e308],[-1e308,1e308]]", None),
            ("[[1e308,0],[0,1]]", None),
        ] {
            let mut a = vec![cmd, "-m", m, "-e", "system", "--stiffness", k];
            if let Some(mass) = mass {
                a.extend(["--mass", mass]);
            }
            refused(&a, &["--stiffness"]);
        }
        // Indefinite with 1e308 entries: an input error (it panicked).
        refused(
            &[
                cmd,
                "-m",
                m,
                "-e",
                "system",
                "--stiffness",
                "[[1,1e308],[1e308,1]]",
            ],
            &["--stiffness", "positive semi-definite"],
        );
        refused(
            &[
                cmd,
                "-m",
                m,
                "-e",
                "system",
                "--stiffness",
                "[[2,-1],[-1,2]]",
                "--damping",
                "[[1e308,0],[0,1e308]]",
            ],
            &["--damping", "1e150"],
        );
    }
    refused(
        &["limits", "-e", "linear", "--jacobian", "[[-1e308]]"],
        &["--jacobian", "1e150"],
    );
    refused(
        &["limits", "-e", "linear", "--jacobian", "[[0,1],[-1e308,0]]"],
        &["--jacobian", "1e150"],
    );
}

#[test]
fn huge_triangular_couplings_finish_promptly() {
    // They ran for over 10 minutes; each is a 2 x 2 analysis.
    for (m, j) in [
        ("be", "[[-1,1e300],[0,-1]]"),
        ("trapezoidal", "[[-2,1e300],[0,-1]]"),
        ("rk4", "[[-1,1e20],[0,-2]]"),
    ] {
        teq()
            .args(["limits", "-m", m, "-e", "linear", "--jacobian", j])
            .timeout(std::time::Duration::from_secs(120))
            .assert()
            .success();
    }
}

#[test]
fn a_baseline_without_figures_and_an_indefinite_case_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let b = dir.path().join("b.json");
    std::fs::write(&b, r#"{"command": ["limits", "-m", "fe"]}"#).unwrap();
    let out = teq()
        .args(["check", "--baseline"])
        .arg(&b)
        .assert()
        .code(2)
        .get_output()
        .clone();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--baseline") && err.contains("no figures"),
        "{err}"
    );
    let c = dir.path().join("c.toml");
    std::fs::write(
        &c,
        "[[case]]\nname = \"indefinite\"\nmethod = \"symplectic-euler\"\nequation = \"system\"\nstiffness = \"[[1,1e308],[1e308,1]]\"\ncheck = \"stability-dt\"\nexpect = 1.0\n",
    )
    .unwrap();
    let out = teq()
        .arg("check")
        .arg(&c)
        .assert()
        .code(2)
        .get_output()
        .clone();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("stiffness") && err.contains("positive semi-definite"),
        "{err}"
    );
}

/// Scaled steps from 1e15 to 1e150 (the largest rate times step the inputs allow), two a
/// decade.
fn huge_scaled_steps() -> impl Iterator<Item = f64> {
    (30..=300).map(|k| 10f64.powf(k as f64 / 2.0))
}

#[test]
fn explicit_growth_is_unstable_at_every_representable_scaled_step() {
    // Issue 15 F1: an explicit map's rounding bound grew like (1 + s)^2 while Forward Euler's
    // growth grows like s, so from s = 1e27 its verdict flipped back to stable. Closed forms:
    // the explicit Runge-Kutta map on y' = lambda y is the truncated exponential R(s lambda);
    // on a = -x - d v it has R(s mu) for the Jacobian eigenvalues mu; Forward Euler on the
    // damper a = -v has the eigenvalues 1 and 1 - s.
    let modes: [(ModeKind, Vec<Complex<f64>>); 5] = [
        (
            ModeKind::First { re: 0.0, im: 1.0 },
            vec![Complex::new(0.0, 1.0)],
        ),
        (
            ModeKind::First { re: -1.0, im: 0.0 },
            vec![Complex::new(-1.0, 0.0)],
        ),
        (
            ModeKind::First {
                re: -(0.5f64.sqrt()),
                im: 0.5f64.sqrt(),
            },
            vec![Complex::new(-(0.5f64.sqrt()), 0.5f64.sqrt())],
        ),
        (
            ModeKind::Second { k: 1.0, d: 0.0 },
            vec![Complex::new(0.0, 1.0)],
        ),
        (
            ModeKind::Second { k: 1.0, d: 0.5 },
            vec![Complex::new(-0.25, (1.0f64 - 0.0625).sqrt())],
        ),
    ];
    for name in ["forward-euler", "midpoint", "heun", "rk3", "rk4"] {
        let m = method(name);
        let p = rk_polynomial(name);
        for (mode, lambdas) in &modes {
            for s in huge_scaled_steps() {
                // |R| >= |s lambda|^p / p! - (lower terms) > 1 here; its log, to avoid
                // overflow: ln|R| ~ p ln s - ln p!.
                let ln_r = p as f64 * s.ln() - (1..=p).map(|j| (j as f64).ln()).sum::<f64>();
                assert!(ln_r > 10.0, "{name} at {s:e}");
                let map = mode_map(&m, mode, s).unwrap();
                let stable = map.as_ref().is_some_and(|m| m.is_stable());
                assert!(
                    !stable,
                    "{name} on {mode:?} at scaled {s:e}: ln|R| = {ln_r}, {map:?}"
                );
                if let Some(map) = map.filter(|m| m.radius.is_finite()) {
                    // The radius measured is the closed form's, to a few digits.
                    let want = lambdas
                        .iter()
                        .map(|l| truncated_exp(l * s, p).norm())
                        .fold(0.0, f64::max);
                    // (Where the determinant, |R|^2, overflows the radius is not checked.)
                    if want.powi(2).is_finite() {
                        assert!(
                            (map.radius / want - 1.0).abs() < 1e-6,
                            "{name} on {mode:?} at {s:e}: radius {} against {want:e}",
                            map.radius
                        );
                    }
                }
            }
        }
    }
    // The partitioned schemes on the spring (trace 2 - s^2, determinant 1: radius about
    // s^2) and Forward Euler on the damper (radius s - 1).
    let spring = ModeKind::Second { k: 1.0, d: 0.0 };
    let damper = ModeKind::Second { k: 0.0, d: 1.0 };
    for s in huge_scaled_steps() {
        for name in ["symplectic-euler", "symplectic-euler-xv", "staggered-euler"] {
            let map = mode_map(&method(name), &spring, s).unwrap();
            assert!(
                !map.as_ref().is_some_and(|m| m.is_stable()),
                "{name} at {s:e}: radius {:e}, {map:?}",
                quadratic_radius(2.0 - s * s, 1.0)
            );
        }
        let map = mode_map(&method("forward-euler"), &damper, s)
            .unwrap()
            .unwrap();
        assert!(!map.is_stable(), "fe on the damper at {s:e}: {map:?}");
        assert!(
            (map.radius / (s - 1.0) - 1.0).abs() < 1e-9,
            "{s:e}: {map:?}"
        );
    }
    // End to end: sweep's status at the steps the review tried.
    for dt in ["1e27", "1e28", "1e30", "1e40"] {
        let t = format!("{}", 3.0 * dt.parse::<f64>().unwrap());
        for eq in [
            &["-e", "spring"][..],
            &["-e", "scalar", "--lambda=-1"],
            &["-e", "damping"],
        ] {
            let mut args = vec!["-m", "fe,rk4", "--dt", dt, "--t-end", &t];
            args.extend_from_slice(eq);
            let st = sweep_status(&args);
            assert!(
                st.iter().all(|s| s == "unstable" || s == "overflow"),
                "dt {dt} {eq:?}: {st:?}"
            );
        }
    }
}

#[test]
fn rates_at_the_bound_are_accepted_as_typed() {
    // Issue 15 F11: the modal d of `--damping [[1e150]]` came out 1.0000000000000002e150 and
    // was refused as "> 1e150". What the user typed at the bound is accepted; beyond it, refused.
    for (k, d) in [
        ("[[1]]", "[[1e150]]"),
        ("[[1,0],[0,2]]", "[[1e150,0],[0,1e150]]"),
        ("[[1e300]]", "[[0]]"),
        ("[[1e300,0],[0,1e300]]", "[[1,0],[0,1]]"),
    ] {
        teq()
            .args([
                "limits",
                "-m",
                "be",
                "-e",
                "system",
                "--stiffness",
                k,
                "--damping",
                d,
            ])
            .assert()
            .success();
    }
    for (k, d, arg) in [
        ("[[1]]", "[[1.01e150]]", "--damping"),
        ("[[1.03e300]]", "[[0]]", "--stiffness"),
    ] {
        let out = teq()
            .args([
                "limits",
                "-m",
                "be",
                "-e",
                "system",
                "--stiffness",
                k,
                "--damping",
                d,
            ])
            .assert()
            .code(2)
            .get_output()
            .stderr
            .clone();
        let err = String::from_utf8_lossy(&out);
        assert!(err.contains(arg) && err.contains("1e150"), "{err}");
    }
}
