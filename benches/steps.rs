//! `cargo bench`: steps per second of every method on the spring, on a 100-DOF system and on the
//! 99 856-DOF grid (symplectic Euler), the hand-written loops the generic steppers are measured
//! against, and the analyses.

use std::hint::black_box;

use teq::analysis::limits::{LimitOptions, limits};
use teq::analysis::order::{order, step_counts};
use teq::analysis::run::{RunPlan, integrate};
use teq::analysis::table::summary;
use teq::equations::{AnyEquation, Params};
use teq::input::parse_matrix;
use teq::methods::{Method, MethodOptions, all_names};
use teq::{with_equation, with_stepper};

const STEPS: u64 = 1_000_000;
const H: f64 = 1e-3;

fn main() {
    divan::main();
}

fn method(n: &str) -> Method {
    Method::from_name(n, &MethodOptions::default()).unwrap()
}

fn spring() -> AnyEquation {
    AnyEquation::from_name("spring", &Params::default()).unwrap()
}

/// The generic step loop (`integrate`: samples, overflow checks and all) on the spring.
#[divan::bench(args = all_names())]
fn spring_generic(bencher: divan::Bencher, name: &str) {
    let eq = spring();
    let m = method(name);
    let plan = RunPlan::new(H, STEPS);
    bencher
        .counter(divan::counter::ItemsCount::new(STEPS))
        .bench(|| {
            with_equation!(&eq, e => {
                let s = m.stepper::<_, f64>(e).unwrap();
                with_stepper!(s, s => black_box(integrate(e, &mut s, &plan).error_x))
            })
        });
}

/// Classic RK4 on `x'' = -K x`, written out by hand.
#[divan::bench]
fn spring_hand_rk4(bencher: divan::Bencher) {
    bencher
        .counter(divan::counter::ItemsCount::new(STEPS))
        .bench(|| {
            let (k, h) = (black_box(1.0f64), black_box(H));
            let (mut x, mut v) = (1.0f64, 0.0f64);
            for _ in 0..STEPS {
                let (k1x, k1v) = (v, -k * x);
                let (k2x, k2v) = (v + 0.5 * h * k1v, -k * (x + 0.5 * h * k1x));
                let (k3x, k3v) = (v + 0.5 * h * k2v, -k * (x + 0.5 * h * k2x));
                let (k4x, k4v) = (v + h * k3v, -k * (x + h * k3x));
                x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
            black_box((x, v))
        });
}

/// Symplectic Euler on `x'' = -K x`, written out by hand.
#[divan::bench]
fn spring_hand_symplectic_euler(bencher: divan::Bencher) {
    bencher
        .counter(divan::counter::ItemsCount::new(STEPS))
        .bench(|| {
            let (k, h) = (black_box(1.0f64), black_box(H));
            let (mut x, mut v) = (1.0f64, 0.0f64);
            for _ in 0..STEPS {
                v += h * (-k * x);
                x += h * v;
            }
            black_box((x, v))
        });
}

/// The trapezoidal rule on `x'' = -K x` by its closed form, written out by hand:
/// `x1 = x0 + h/2 (v0 + v1)`, `v1 = v0 - h K/2 (x0 + x1)`, solved once for
/// `x1 = ((1 - c) x0 + h v0) / (1 + c)` with `c = h^2 K / 4`. teq's implicit stepper
/// (`spring_generic/trapezoidal`) solves the stage equations as it does on any equation
/// (residual, factored 1 x 1 Newton matrix, update), with the sizes known at compile time.
#[divan::bench]
fn spring_hand_trapezoidal(bencher: divan::Bencher) {
    bencher
        .counter(divan::counter::ItemsCount::new(STEPS))
        .bench(|| {
            let (k, h) = (black_box(1.0f64), black_box(H));
            let c = h * h * k / 4.0;
            let (p, q, r, s) = ((1.0 - c) / (1.0 + c), h / (1.0 + c), 0.5 * h * k, 1.0);
            let (mut x, mut v) = (1.0f64, 0.0f64);
            for _ in 0..STEPS {
                let x1 = p * x + q * v;
                v = s * v - r * (x + x1);
                x = x1;
            }
            black_box((x, v))
        });
}

/// Backward Euler on `x'' = -K x` by its closed form, written out by hand:
/// `v1 = v0 - h K x1`, `x1 = x0 + h v1`, solved once for `v1 = (v0 - h K x0) / (1 + h^2 K)`.
/// Beside `spring_generic/backward-euler`.
#[divan::bench]
fn spring_hand_backward_euler(bencher: divan::Bencher) {
    bencher
        .counter(divan::counter::ItemsCount::new(STEPS))
        .bench(|| {
            let (k, h) = (black_box(1.0f64), black_box(H));
            let (p, q) = (1.0 / (1.0 + h * h * k), h * k);
            let (mut x, mut v) = (1.0f64, 0.0f64);
            for _ in 0..STEPS {
                v = p * (v - q * x);
                x += h * v;
            }
            black_box((x, v))
        });
}

fn chain(n: usize) -> AnyEquation {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let r: Vec<&str> = (0..n)
                .map(|j| match i.abs_diff(j) {
                    0 => "2",
                    1 => "-1",
                    _ => "0",
                })
                .collect();
            format!("[{}]", r.join(","))
        })
        .collect();
    let k = format!("[{}]", rows.join(","));
    AnyEquation::from_name(
        "system",
        &Params {
            stiffness: Some(parse_matrix("--stiffness", &k).unwrap()),
            rayleigh: Some((0.0, 0.01)),
            ..Params::default()
        },
    )
    .unwrap()
}

mod systems {
    use super::*;

    const SYSTEM_STEPS: u64 = 2_000;

    /// Steps of every method on a 100-mass chain (dense K, Rayleigh damping).
    #[divan::bench(args = all_names())]
    fn chain_100(bencher: divan::Bencher, name: &str) {
        let eq = chain(100);
        let m = method(name);
        let plan = RunPlan::new(0.01, SYSTEM_STEPS);
        bencher
            .counter(divan::counter::ItemsCount::new(SYSTEM_STEPS))
            .bench(|| {
                with_equation!(&eq, e => {
                    let s = m.stepper::<_, f64>(e).unwrap();
                    with_stepper!(s, s => black_box(integrate(e, &mut s, &plan).error_x))
                })
            });
    }

    /// `teq limits` of four methods on a 300-mass chain (every mode).
    #[divan::bench(sample_count = 5)]
    fn limits_chain_300(bencher: divan::Bencher) {
        let eq = chain(300);
        let ms: Vec<Method> = ["symplectic-euler", "rk4", "backward-euler", "trapezoidal"]
            .into_iter()
            .map(method)
            .collect();
        bencher.bench(|| black_box(limits(&ms, &eq, &LimitOptions::default()).unwrap()));
    }
}

mod analyses {
    use super::*;

    /// `teq table`: the notes' methods on the three test equations.
    #[divan::bench]
    fn table(bencher: divan::Bencher) {
        let ms = Method::parse_list("notes", &MethodOptions::default()).unwrap();
        bencher.bench(|| black_box(summary(&ms).unwrap()));
    }

    /// `teq limits -m all` on each built-in test equation.
    #[divan::bench(args = ["scalar", "spring", "damping", "oscillator", "drag"], sample_count = 10)]
    fn limits_all(bencher: divan::Bencher, eq: &str) {
        let e = AnyEquation::from_name(eq, &Params::default()).unwrap();
        let ms: Vec<Method> = all_names()
            .into_iter()
            .map(method)
            .filter(|m| m.applies_to(&e).is_ok())
            .collect();
        bencher.bench(|| black_box(limits(&ms, &e, &LimitOptions::default()).unwrap()));
    }

    /// `teq order -m notes` on the spring.
    #[divan::bench(sample_count = 10)]
    fn order_notes(bencher: divan::Bencher) {
        let e = spring();
        let ms = Method::parse_list("notes", &MethodOptions::default()).unwrap();
        let counts = step_counts(10.0, 1e-3, 0.3, 14).unwrap();
        bencher.bench(|| black_box(order(&ms, &e, 10.0, &counts).unwrap()));
    }
}

/// The work estimates' unit in time: runs on the spring counted in estimated units
/// (`run_work`), so that the throughput divan reports is units a second. RK4 and tableaux of
/// many stages (a 40-stage DIRK, a coupled 12-stage, an explicit 40-stage), whose per-step
/// combinations the estimate charges by their nonzero coefficients.
mod units {
    use super::*;
    use teq::analysis::budget::run_work;

    const UNIT_STEPS: u64 = 20_000;

    /// A tableau file of `s` stages, as in tests/calibrate.rs.
    fn tableau(kind: &str, s: usize) -> Method {
        let entry = |i: usize, j: usize| match kind {
            "dirk" if j < i => 0.1 / s as f64,
            "dirk" | "coupled" if j == i => 0.5,
            "coupled" => 0.05 / s as f64 * ((i * 7 + j * 3) % 5) as f64,
            "explicit" if j < i => 1.0 / s as f64,
            _ => 0.0,
        };
        let rows: Vec<String> = (0..s)
            .map(|i| {
                let r: Vec<String> = (0..s).map(|j| format!("{:?}", entry(i, j))).collect();
                format!("[{}]", r.join(", "))
            })
            .collect();
        let b = vec![format!("{:?}", 1.0 / s as f64); s].join(", ");
        let c = vec!["0.5"; s].join(", ");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(format!("{kind}{s}.toml"));
        let text = format!(
            "name = \"{kind}{s}\"\na = [{}]\nb = [{b}]\nc = [{c}]\n",
            rows.join(",\n")
        );
        std::fs::write(&path, text).unwrap();
        method(&format!("tableau:{}", path.display()))
    }

    #[divan::bench(args = ["rk4", "dirk40", "coupled12", "explicit40"], sample_count = 10)]
    fn spring_units(bencher: divan::Bencher, name: &str) {
        let eq = spring();
        let m = match name {
            "dirk40" => tableau("dirk", 40),
            "coupled12" => tableau("coupled", 12),
            "explicit40" => tableau("explicit", 40),
            other => method(other),
        };
        let plan = RunPlan::new(H, UNIT_STEPS);
        let units = run_work(&m, &eq, UNIT_STEPS) as u64;
        bencher
            .counter(divan::counter::ItemsCount::new(units))
            .bench(|| {
                with_equation!(&eq, e => {
                    let s = m.stepper::<_, f64>(e).unwrap();
                    with_stepper!(s, s => black_box(integrate(e, &mut s, &plan).error_x))
                })
            });
    }
}

mod sparse {
    use super::*;
    use teq::input::MatrixData;
    use teq::linalg::Csr;

    /// The 99 856-DOF grid of docs/performance.md: the 5-point Laplacian of 316 x 316 with
    /// Rayleigh damping `D = 0 M + 0.001 K`.
    const M: usize = 316;
    const RAYLEIGH: (f64, f64) = (0.0, 0.001);
    const GRID_STEPS: u64 = 20;
    const GRID_DT: f64 = 0.01;

    fn grid_k() -> Csr {
        let n = M * M;
        let mut t = Vec::with_capacity(5 * n);
        for p in 0..n {
            let (i, j) = (p / M, p % M);
            t.push((p, p, 4.0));
            if i + 1 < M {
                t.extend([(p, p + M, -1.0), (p + M, p, -1.0)]);
            }
            if j + 1 < M {
                t.extend([(p, p + 1, -1.0), (p + 1, p, -1.0)]);
            }
        }
        Csr::from_triplets(n, n, &t)
    }

    /// teq's step loop (`integrate`) of symplectic Euler on the grid. The plan stops on decay
    /// (which 20 steps never reach), so that the run evaluates no exact solution: the steps
    /// alone, as `teq work` times them.
    #[divan::bench(sample_count = 10)]
    fn grid_316_symplectic_euler(bencher: divan::Bencher) {
        let eq = AnyEquation::from_name(
            "system",
            &Params {
                stiffness: Some(MatrixData::Sparse(grid_k())),
                rayleigh: Some(RAYLEIGH),
                ..Params::default()
            },
        )
        .unwrap();
        let m = method("symplectic-euler");
        let plan = RunPlan {
            samples: 1,
            stop_on_decay: true,
            ..RunPlan::new(GRID_DT, GRID_STEPS)
        };
        bencher
            .counter(divan::counter::ItemsCount::new(GRID_STEPS))
            .bench(|| {
                with_equation!(&eq, e => {
                    let s = m.stepper::<_, f64>(e).unwrap();
                    with_stepper!(s, s => black_box(integrate(e, &mut s, &plan).steps_taken))
                })
            });
    }

    /// The same steps written out by hand over the CSR arrays, on one thread:
    /// `a_i = -((K x)_i + (D v)_i)`, then `v += h a`, `x += h v`.
    #[divan::bench(sample_count = 10)]
    fn grid_316_hand_symplectic_euler(bencher: divan::Bencher) {
        let k = grid_k();
        let d = Csr::identity(k.rows).add_scaled(RAYLEIGH.0, &k, RAYLEIGH.1);
        let n = k.rows;
        let x0 = teq::equations::system::default_state(n);
        bencher
            .counter(divan::counter::ItemsCount::new(GRID_STEPS))
            .bench(|| {
                let h = black_box(GRID_DT);
                let mut x = x0.clone();
                let mut v = vec![0.0; n];
                let mut a = vec![0.0; n];
                for _ in 0..GRID_STEPS {
                    for (i, ai) in a.iter_mut().enumerate() {
                        let (mut sk, mut sd) = (0.0, 0.0);
                        for p in k.indptr[i]..k.indptr[i + 1] {
                            sk += k.values[p] * x[k.indices[p]];
                        }
                        for p in d.indptr[i]..d.indptr[i + 1] {
                            sd += d.values[p] * v[d.indices[p]];
                        }
                        *ai = -(sk + sd);
                    }
                    for ((xi, vi), ai) in x.iter_mut().zip(&mut v).zip(&a) {
                        *vi += h * ai;
                        *xi += h * *vi;
                    }
                }
                black_box((x, v))
            });
    }
}
