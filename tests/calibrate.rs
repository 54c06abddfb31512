//! Work estimates against counted work (its own test binary, so that the process-wide count
//! sees this test's runs only): `teq limits` and `teq sweep` on systems, where the estimate
//! must stay within 3x of the steps, evaluations, solves and factorizations actually done.

use teq::analysis::budget::{counted, run_work};
use teq::analysis::limits::limits_work;
use teq::analysis::limits::{LimitOptions, limits};
use teq::equations::{AnyEquation, Params};
use teq::methods::{Method, MethodOptions};

/// K = tridiag(-1, 2, -1) of a fixed chain of `n` unit masses, as an inline matrix.
fn chain(n: usize) -> String {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let r: Vec<String> = (0..n)
                .map(|j| match i.abs_diff(j) {
                    0 => "2",
                    1 => "-1",
                    _ => "0",
                })
                .map(String::from)
                .collect();
            format!("[{}]", r.join(","))
        })
        .collect();
    format!("[{}]", rows.join(","))
}

fn system(n: usize, rayleigh: Option<(f64, f64)>) -> AnyEquation {
    let k = teq::input::parse_matrix("--stiffness", &chain(n)).unwrap();
    AnyEquation::from_name(
        "system",
        &Params {
            stiffness: Some(k),
            rayleigh,
            ..Params::default()
        },
    )
    .unwrap()
}

/// The count is process-wide: the tests that read it take turns.
static COUNT: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn method(name: &str) -> Method {
    Method::from_name(name, &MethodOptions::default()).unwrap()
}

/// K of a fixed chain of `n` unit masses (tridiag(-1, 2, -1)) or of an `n x n` grid with its
/// edges pinned (the 5-point Laplacian, 4 on the diagonal), in sparse storage.
fn sparse_k(n: usize, grid: bool) -> teq::input::MatrixData {
    let mut t = Vec::new();
    if grid {
        for i in 0..n {
            for j in 0..n {
                let c = i * n + j;
                t.push((c, c, 4.0));
                for (di, dj) in [(0usize, 1usize), (1, 0)] {
                    if i + di < n && j + dj < n {
                        let o = (i + di) * n + j + dj;
                        t.push((c, o, -1.0));
                        t.push((o, c, -1.0));
                    }
                }
            }
        }
    } else {
        for i in 0..n {
            t.push((i, i, 2.0));
            if i + 1 < n {
                t.push((i, i + 1, -1.0));
                t.push((i + 1, i, -1.0));
            }
        }
    }
    let m = if grid { n * n } else { n };
    teq::input::MatrixData::Sparse(teq::linalg::csr::Csr::from_triplets(m, m, &t))
}

fn sparse_system(n: usize, grid: bool, rayleigh: Option<(f64, f64)>) -> AnyEquation {
    AnyEquation::from_name(
        "system",
        &Params {
            stiffness: Some(sparse_k(n, grid)),
            rayleigh,
            ..Params::default()
        },
    )
    .unwrap()
}

/// Every line of `report` ends in an estimate-to-count ratio within 3x (all printed first).
fn assert_within_3x(report: &[String]) {
    let text = report.join("\n");
    eprintln!("{text}");
    for line in report {
        let ratio: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
        assert!((1.0 / 3.0..=3.0).contains(&ratio), "{line}\n{text}");
    }
}

/// Every family's run estimate against its counted work, on dense and sparse systems: explicit
/// Runge-Kutta and partitioned, implicit Runge-Kutta (triangular and coupled tableaux, one
/// stage solve each or one coupled solve), Newmark and the alpha family, and the multistep
/// BDF2. The count weighs each force evaluation, solve and factorization by what the stage
/// matrix's factor holds, so an estimate that charged a factorization as dense `n^3` on a
/// sparse grid, a solve once instead of per stage, or left out a factorization, fails here.
#[test]
fn run_estimates_are_within_3x_of_counted_work_for_every_family() {
    let _turn = COUNT.lock().unwrap_or_else(|e| e.into_inner());
    let cases = [
        ("dense 50-mass chain", system(50, None)),
        (
            "dense 50-mass chain, Rayleigh 0.1, 0.01",
            system(50, Some((0.1, 0.01))),
        ),
        ("sparse 400-mass chain", sparse_system(400, false, None)),
        (
            "sparse 30 x 30 grid, Rayleigh 0.1, 0.01",
            sparse_system(30, true, Some((0.1, 0.01))),
        ),
        ("sparse 60 x 60 grid", sparse_system(60, true, None)),
    ];
    let methods = [
        "forward-euler",
        "rk4",
        "symplectic-euler",
        "staggered-euler",
        "backward-euler",
        "trapezoidal",
        "implicit-midpoint",
        "tableau:cases/tableaux/sdirk2.toml",
        "tableau:cases/tableaux/gauss2.toml",
        "implicit-compromise",
        "newmark",
        "central-difference",
        "generalized-alpha",
        "hht-alpha",
        "bdf2",
        "bathe",
    ];
    let mut report = Vec::new();
    for (what, eq) in &cases {
        for name in methods {
            let m = method(name);
            for steps in [10u64, 1000] {
                let before = counted();
                teq::analysis::run::run(&m, eq, &teq::analysis::run::RunPlan::new(1e-3, steps))
                    .unwrap();
                let done = counted() - before;
                let estimate = run_work(&m, eq, steps);
                report.push(format!(
                    "{steps} steps of {name} on {what}: estimate {estimate:.3e}, counted {done:.3e}, ratio {:.2}",
                    estimate / done
                ));
            }
        }
    }
    assert_within_3x(&report);
}

#[test]
fn estimates_are_within_3x_of_counted_work() {
    let _turn = COUNT.lock().unwrap_or_else(|e| e.into_inner());
    let cases = [
        (
            "5-mass chain, Rayleigh 0.1, 0.01",
            system(5, Some((0.1, 0.01))),
        ),
        ("5-mass chain, undamped", system(5, None)),
        (
            "20-mass chain, heavily damped",
            system(20, Some((5.0, 0.5))),
        ),
        (
            "50-mass chain, Rayleigh 0.1, 0.01",
            system(50, Some((0.1, 0.01))),
        ),
    ];
    let mut report = Vec::new();
    for (what, eq) in &cases {
        for name in ["forward-euler", "rk4", "symplectic-euler", "backward-euler"] {
            let m = method(name);
            let before = counted();
            let opts = LimitOptions {
                damping_dt: None,
                damping_tol: 0.01,
                simulate: true,
            };
            limits(std::slice::from_ref(&m), eq, &opts).unwrap();
            let done = counted() - before;
            let estimate = limits_work(&m, eq, true);
            report.push(format!(
                "limits {name} on {what}: estimate {estimate:.3e}, counted {done:.3e}, ratio {:.2}",
                estimate / done
            ));
            // A sweep row: one run of 1000 steps.
            let before = counted();
            teq::analysis::run::run(&m, eq, &teq::analysis::run::RunPlan::new(0.01, 1000)).unwrap();
            let done_run = counted() - before;
            let est_run = run_work(&m, eq, 1000);
            report.push(format!(
                "run {name} on {what}: estimate {est_run:.3e}, counted {done_run:.3e}, ratio {:.2}",
                est_run / done_run
            ));
        }
    }
    let text = report.join("\n");
    eprintln!("{text}");
    for line in &report {
        let ratio: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
        // Forward Euler on an undamped chain is never stable: its simulations stop at once,
        // which no estimate made before the analysis can know; it may only be overestimated.
        let never = line.contains("forward-euler on 5-mass chain, undamped");
        let range = if never {
            1.0 / 3.0..=200.0
        } else {
            1.0 / 3.0..=3.0
        };
        assert!(range.contains(&ratio), "{line}\n{text}");
    }
}

/// The default budget lets what runs in seconds run and refuses what would take hours
/// (docs/performance.md): RK4 `limits` of a 50-mass chain with a dense K (1.3e10 estimated,
/// 1.05e10 counted, 16 s) fits it; a sweep row of 1e8 RK4 steps on the same chain (about 1e12,
/// half an hour at 6e8 a second) does not.
#[test]
fn the_default_budget_runs_seconds_and_refuses_hours() {
    use teq::analysis::budget::DEFAULT_MAX_STEPS;
    let rk4 = method("rk4");
    let chain = system(50, None);
    let fits = limits_work(&rk4, &chain, true);
    assert!(fits > 5e9 && fits < DEFAULT_MAX_STEPS, "limits: {fits:e}");
    let refused = run_work(&rk4, &chain, 100_000_000);
    assert!(refused > 30.0 * DEFAULT_MAX_STEPS, "sweep row: {refused:e}");
}

/// A sparse scene's implicit run is charged by its factor, not by its size: 1000 steps of the
/// trapezoidal rule on a 100 x 100 grid (10 000 DOF) count 6.7e8 (a factor of 2.1e5 entries,
/// 6.0e6 multiply-adds), within the default budget and within 3x of the count; charged as a
/// dense `n^3 / 3` factorization (3.3e11), as it was, it was refused.
#[test]
fn a_sparse_grid_is_charged_by_its_factor() {
    use teq::analysis::budget::DEFAULT_MAX_STEPS;
    let _turn = COUNT.lock().unwrap_or_else(|e| e.into_inner());
    let grid = sparse_system(100, true, Some((0.1, 0.01)));
    let m = method("trapezoidal");
    let estimate = run_work(&m, &grid, 1000);
    assert!(estimate < DEFAULT_MAX_STEPS, "{estimate:e}");
    let before = counted();
    let plan = teq::analysis::run::RunPlan {
        samples: 1,
        ..teq::analysis::run::RunPlan::new(1e-3, 1000)
    };
    teq::analysis::run::run(&m, &grid, &plan).unwrap();
    let done = counted() - before;
    let ratio = estimate / done;
    eprintln!("trapezoidal, 1000 steps, 100 x 100 grid: estimate {estimate:e}, counted {done:e}");
    assert!(
        (1.0 / 3.0..=3.0).contains(&ratio),
        "estimate {estimate:e}, counted {done:e}"
    );
    // Charged at least the factor's own solve (its lower triangle, 3e4 entries, twice a step).
    assert!(estimate > 1000.0 * 2.0 * 3e4, "{estimate:e}");
}

/// A tableau file of `s` stages in a temporary folder: `kind` "dirk" (lower triangular, 1/2 on
/// the diagonal), "coupled" (a full `A`) or "explicit" (strictly lower); every stage weighted
/// alike.
fn big_tableau(dir: &std::path::Path, kind: &str, s: usize) -> Method {
    let a: Vec<String> = (0..s)
        .map(|i| {
            let row: Vec<String> = (0..s)
                .map(|j| {
                    let x = match kind {
                        "dirk" if j < i => 0.1 / s as f64,
                        "dirk" if j == i => 0.5,
                        "coupled" if j == i => 0.5,
                        "coupled" => 0.05 / s as f64 * ((i * 7 + j * 3) % 5) as f64,
                        "explicit" if j < i => 1.0 / s as f64,
                        _ => 0.0,
                    };
                    format!("{x:?}")
                })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let b = vec![format!("{:?}", 1.0 / s as f64); s].join(", ");
    let c = vec!["0.5"; s].join(", ");
    let path = dir.join(format!("{kind}{s}.toml"));
    let text = format!(
        "name = \"{kind}{s}\"\na = [{}]\nb = [{b}]\nc = [{c}]\n",
        a.join(",\n")
    );
    std::fs::write(&path, text).unwrap();
    method(&format!("tableau:{}", path.display()))
}

/// Tableaux of many stages, whose stage combinations (`s^2` of them a step) outweigh their
/// evaluations and solves: the run estimates, and `teq limits` on a spring, within 3x of the
/// counted work. Charged `s^2 / 2` a step where a lower-triangular implicit tableau forms a
/// term of each nonzero of `A` and of `A^2`, the 40-stage DIRK's estimate was 0.4x the work.
#[test]
fn tableaux_of_many_stages_are_estimated_within_3x() {
    let _turn = COUNT.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let methods = [
        big_tableau(dir.path(), "dirk", 40),
        big_tableau(dir.path(), "coupled", 12),
        big_tableau(dir.path(), "explicit", 40),
    ];
    let spring = AnyEquation::from_name("spring", &Params::default()).unwrap();
    let drag = AnyEquation::from_name("drag", &Params::default()).unwrap();
    let chain = system(5, Some((0.1, 0.01)));
    let mut report = Vec::new();
    for m in &methods {
        for (what, eq) in [
            ("spring", &spring),
            ("drag", &drag),
            ("5-mass chain", &chain),
        ] {
            let before = counted();
            teq::analysis::run::run(m, eq, &teq::analysis::run::RunPlan::new(1e-2, 200)).unwrap();
            let done = counted() - before;
            let estimate = run_work(m, eq, 200);
            report.push(format!(
                "200 steps of {} on {what}: estimate {estimate:.3e}, counted {done:.3e}, ratio {:.2}",
                m.name,
                estimate / done
            ));
        }
        let before = counted();
        let opts = LimitOptions {
            damping_dt: None,
            damping_tol: 0.01,
            simulate: true,
        };
        limits(std::slice::from_ref(m), &spring, &opts).unwrap();
        let done = counted() - before;
        let estimate = limits_work(m, &spring, true);
        report.push(format!(
            "limits {} on spring: estimate {estimate:.3e}, counted {done:.3e}, ratio {:.2}",
            m.name,
            estimate / done
        ));
    }
    assert_within_3x(&report);
}
