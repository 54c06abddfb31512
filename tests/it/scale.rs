//! The worked example at scale (docs/systems.md, "Work against precision at scale"), small:
//! the grid written by docs/examples/grid.sh, run through `teq work` as the 99 856-DOF example
//! is, and every run's final error checked against one computed here from the grid's closed-form
//! modes and each method's own one-step map on every mode (an independent reference: no teq
//! code is used for it).

use std::f64::consts::PI;

use crate::teq;

/// `bash docs/examples/grid.sh N K` into `dir/grid.mtx`.
fn grid_file(dir: &std::path::Path, n: usize, k: f64) -> std::path::PathBuf {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples/grid.sh");
    let out = std::process::Command::new("bash")
        .arg(&script)
        .arg(n.to_string())
        .arg(k.to_string())
        .output()
        .expect("bash runs docs/examples/grid.sh");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = dir.join("grid.mtx");
    std::fs::write(&path, &out.stdout).unwrap();
    path
}

/// The documented default initial position (docs/systems.md): `x0_i = 2 frac(0.5 + (i + 1)
/// phi) - 1`.
fn default_x0(len: usize) -> Vec<f64> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    (0..len)
        .map(|i| {
            let t = 0.5 + (i + 1) as f64 * phi;
            2.0 * (t - t.floor()) - 1.0
        })
        .collect()
}

/// One step of a method on the mode `q'' = -w2 q`, state `(q, v, a)` (`a` only for the alpha
/// method, which carries the acceleration).
fn step(method: &str, w2: f64, h: f64, s: [f64; 3]) -> [f64; 3] {
    let [q, v, a] = s;
    match method {
        "symplectic-euler" => {
            let v1 = v - h * w2 * q;
            [q + h * v1, v1, 0.0]
        }
        "rk4" => {
            // y' = A y, A = [[0, 1], [-w2, 0]]: the classic stages.
            let f = |q: f64, v: f64| (v, -w2 * q);
            let k1 = f(q, v);
            let k2 = f(q + h / 2.0 * k1.0, v + h / 2.0 * k1.1);
            let k3 = f(q + h / 2.0 * k2.0, v + h / 2.0 * k2.1);
            let k4 = f(q + h * k3.0, v + h * k3.1);
            [
                q + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
                v + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
                0.0,
            ]
        }
        "trapezoidal" => {
            // (I - hA/2) y1 = (I + hA/2) y0.
            let (r0, r1) = (q + h / 2.0 * v, v - h / 2.0 * w2 * q);
            let det = 1.0 + h * h / 4.0 * w2;
            [
                (r0 + h / 2.0 * r1) / det,
                (r1 - h / 2.0 * w2 * r0) / det,
                0.0,
            ]
        }
        "backward-euler" => {
            // (I - hA) y1 = y0.
            let det = 1.0 + h * h * w2;
            [(q + h * v) / det, (v - h * w2 * q) / det, 0.0]
        }
        "generalized-alpha" => {
            // Chung & Hulbert 1993 at rho_inf = 0.8: (1 - am) a1 + am a0 + w2 ((1 - af) q1 + af
            // q0) = 0 with Newmark's q1 = q0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1),
            // v1 = v0 + h ((1 - gamma) a0 + gamma a1).
            let rho: f64 = 0.8;
            let (am, af) = ((2.0 * rho - 1.0) / (rho + 1.0), rho / (rho + 1.0));
            let gamma = 0.5 - am + af;
            let beta: f64 = (1.0 - am + af).powi(2) / 4.0;
            let pred = q + h * v + h * h * (0.5 - beta) * a;
            let a1 = -(am * a + w2 * ((1.0 - af) * pred + af * q))
                / ((1.0 - am) + w2 * (1.0 - af) * h * h * beta);
            [
                pred + h * h * beta * a1,
                v + h * ((1.0 - gamma) * a + gamma * a1),
                a1,
            ]
        }
        _ => unreachable!("{method}"),
    }
}

#[test]
fn work_on_a_grid_matches_each_methods_modal_map() {
    let dir = tempfile::tempdir().unwrap();
    let (n, k) = (20usize, 2.5);
    let path = grid_file(dir.path(), n, k);
    let methods = "symplectic-euler,rk4,trapezoidal,backward-euler,generalized-alpha";
    let out = crate::stdout_of(
        teq()
            .args(["work", "-m", methods, "-e", "system", "--stiffness"])
            .arg(&path)
            .args(["--t-end", "3", "--dt", "0.01:0.2", "--points", "4"])
            .args(["--no-timings", "-f", "json"]),
    );
    let json: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 5 * 4);

    // The grid's modes: phi_pq(i, j) = 2/(n+1) sin(p i pi/(n+1)) sin(q j pi/(n+1)) (orthonormal),
    // omega_pq^2 = k (4 - 2 cos(p pi/(n+1)) - 2 cos(q pi/(n+1))); masses numbered row by row.
    let x0 = default_x0(n * n);
    let s = |p: usize, i: usize| (p as f64 * i as f64 * PI / (n + 1) as f64).sin();
    let mut modes = Vec::new(); // (omega^2, q0)
    for p in 1..=n {
        for q in 1..=n {
            let mut q0 = 0.0;
            for i in 1..=n {
                for j in 1..=n {
                    q0 += 2.0 / (n + 1) as f64 * s(p, i) * s(q, j) * x0[(i - 1) * n + j - 1];
                }
            }
            let c = |p: usize| (p as f64 * PI / (n + 1) as f64).cos();
            modes.push((k * (4.0 - 2.0 * c(p) - 2.0 * c(q)), q0));
        }
    }
    for row in rows {
        let method = row["method"].as_str().unwrap();
        let (h, steps) = (row["dt"].as_f64().unwrap(), row["steps"].as_u64().unwrap());
        let t = h * steps as f64;
        // The error of x at T in the 2-norm: the modes are orthonormal, so it is the 2-norm
        // of the modal errors.
        let mut sq = 0.0;
        for &(w2, q0) in &modes {
            let mut st = [q0, 0.0, -w2 * q0];
            for _ in 0..steps {
                st = step(method, w2, h, st);
            }
            let exact = q0 * (w2.sqrt() * t).cos();
            sq += (st[0] - exact).powi(2);
        }
        let mine = sq.sqrt();
        let teqs = row["error_x"].as_f64().unwrap();
        assert!(
            (teqs - mine).abs() <= 1e-6 * mine,
            "{method} at dt = {h} ({steps} steps): teq's error {teqs:e}, the modal reference {mine:e}"
        );
    }
}
