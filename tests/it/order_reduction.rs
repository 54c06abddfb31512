//! Order reduction measured (`teq order --vary`, `teq plot order-reduction`) on the
//! Prothero-Robinson equation `y' = lambda (y - sin t) + cos t`, against the theory of its
//! error recursion (Prothero & Robinson 1974; Hairer & Wanner II, section IV.15): the global
//! error obeys `e(n+1) = R(z) e(n) + delta(t_n)` with `z = h lambda`, and as `z -> -inf` the
//! defect of a stiffly accurate method with `R(-inf) = 0` is `delta = -(1/z) b^T A^-2 D0`,
//! where the stage defects `D0` are `O(h^(q+1))` (q the stage order): the error falls as
//! `h^q / |lambda|`. Radau IIA with 3 stages (order 5, q = 3) and Alexander's SDIRK (order 2,
//! q = 1) measure their classical orders at `lambda = -1` and their stage orders at
//! `lambda = -1e8`, and the error at a fixed step falls as `1/|lambda|` there.

use serde_json::Value;

const RADAU: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/examples/radau-iia3.toml");
const SDIRK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/examples/sdirk2.toml");

fn path(p: &str) -> &str {
    p
}

fn order_json(args: &[&str]) -> Value {
    let out = super::teq()
        .arg("order")
        .args(args)
        .args(["-f", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Rows of (method, value, measured order of x).
fn rows(j: &Value) -> Vec<(String, f64, Option<f64>)> {
    j["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["method"].as_str().unwrap().to_string(),
                r["parameter"]["value"].as_f64().unwrap(),
                r["x"]["order"].as_f64(),
            )
        })
        .collect()
}

#[test]
fn stiffly_accurate_tableaux_fall_to_their_stage_order_as_lambda_grows() {
    let methods = format!("tableau:{},tableau:{}", path(RADAU), path(SDIRK));
    let j = order_json(&[
        "-m",
        &methods,
        "-e",
        "prothero-robinson",
        "--vary",
        "lambda=-1:-1e8",
    ]);
    let rows = rows(&j);
    assert_eq!(rows.len(), 18, "2 methods x 9 values");
    for (name, classical, stage) in [("radau-iia3", 5.0, 3.0), ("sdirk2", 2.0, 1.0)] {
        let of: Vec<_> = rows.iter().filter(|r| r.0 == name).collect();
        assert_eq!(of.len(), 9);
        let first = of[0].2.expect("an order at lambda = -1");
        let last = of[8].2.expect("an order at lambda = -1e8");
        assert!(
            (first - classical).abs() <= 0.15,
            "{name} at lambda = -1: {first}, classical {classical}"
        );
        assert!(
            (last - stage).abs() <= 0.15,
            "{name} at lambda = -1e8: {last}, stage order {stage}"
        );
    }
}

#[test]
fn vary_rows_carry_log_spaced_values_and_share_their_steps() {
    let j = order_json(&[
        "-m",
        "backward-euler,trapezoidal",
        "-e",
        "prothero-robinson",
        "--vary",
        "lambda=-10:-1e5:5",
        "--points",
        "6",
    ]);
    assert_eq!(j["vary"]["name"], "lambda");
    let values: Vec<f64> = j["vary"]["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(values.len(), 5);
    assert_eq!(values[0], -10.0);
    assert_eq!(values[4], -1e5);
    for w in values.windows(2) {
        let ratio = w[1] / w[0];
        assert!((ratio - 10.0).abs() < 1e-9, "{values:?}");
    }
    let results = j["results"].as_array().unwrap();
    assert_eq!(results.len(), 10);
    // Methods in order, each over the values in order.
    for (i, r) in results.iter().enumerate() {
        assert_eq!(
            r["method"],
            if i < 5 {
                "backward-euler"
            } else {
                "trapezoidal"
            }
        );
        assert_eq!(r["parameter"]["name"], "lambda");
        assert_eq!(r["parameter"]["value"].as_f64().unwrap(), values[i % 5]);
    }
    // The steps do not shrink with lambda: the stiffness |lambda| h grows along the rows.
    let dts = |r: &Value| -> Vec<f64> {
        r["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["dt"].as_f64().unwrap())
            .collect()
    };
    for r in results {
        assert_eq!(dts(r), dts(&results[0]));
    }
}

#[test]
fn the_stiff_error_of_a_stiffly_accurate_method_falls_as_one_over_lambda() {
    // At a fixed step the theory's error is (1/|lambda|) |b^T A^-2 D0| summed by the
    // recursion: a hundredfold lambda makes it a hundred times smaller.
    let err = |lambda: &str| -> Vec<f64> {
        let j = order_json(&[
            "-m",
            &format!("tableau:{}", path(SDIRK)),
            "-e",
            "prothero-robinson",
            "--lambda",
            lambda,
            "--dt",
            "0.01:0.1",
            "--points",
            "4",
        ]);
        j["results"][0]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["error_x"].as_f64().unwrap())
            .collect()
    };
    let (a, b) = (err("-1e6"), err("-1e8"));
    for (ea, eb) in a.iter().zip(&b) {
        let ratio = ea / eb;
        assert!(
            (ratio / 100.0 - 1.0).abs() < 0.05,
            "errors {ea:e} and {eb:e}: ratio {ratio}, theory 100"
        );
    }
}

#[test]
fn table_and_csv_name_the_varied_parameter() {
    let run = |format: &str| {
        let out = super::teq()
            .args([
                "order",
                "-m",
                "backward-euler",
                "-e",
                "prothero-robinson",
                "--vary",
                "lambda=-1:-100:3",
                "-f",
                format,
            ])
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let csv = run("csv");
    assert!(csv.starts_with("method,parameter,value,claimed,"), "{csv}");
    assert_eq!(csv.lines().count(), 4);
    assert!(
        csv.lines()
            .nth(1)
            .unwrap()
            .starts_with("backward-euler,lambda,-1.0,")
    );
    let table = run("table");
    assert!(table.contains("lambda varied over 3 values"), "{table}");
    // Without --vary, neither the columns nor the fields appear.
    let out = super::teq()
        .args(["order", "-m", "backward-euler", "-f", "csv"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("method,claimed,"));
}

#[test]
fn bad_vary_is_refused_naming_the_flag() {
    for (args, says) in [
        (
            vec!["-e", "prothero-robinson", "--vary", "k=1:2"],
            "a numeric parameter of equation 'prothero-robinson': lambda",
        ),
        (
            vec!["-e", "prothero-robinson", "--vary", "lambda=-1:1"],
            "does not cross or touch zero",
        ),
        (
            vec!["-e", "spring", "--vary", "k=0:10"],
            "does not cross or touch zero",
        ),
        (
            vec!["-e", "prothero-robinson", "--vary", "lambda=-1:-10:1"],
            "from 2 to 100 values",
        ),
        (
            vec!["-e", "prothero-robinson", "--vary", "lambda-1:-10"],
            "NAME=A:B[:N]",
        ),
        (
            vec![
                "-e",
                "prothero-robinson",
                "--lambda",
                "-5",
                "--vary",
                "lambda=-1:-10",
            ],
            "not also given as --lambda",
        ),
        (vec!["-e", "spring", "--vary", "k=1:nan"], "finite A and B"),
        (
            vec!["-e", "spring", "--vary", "x0=1:2"],
            "a numeric parameter of equation 'spring'",
        ),
    ] {
        let out = super::teq()
            .arg("order")
            .args(["-m", "backward-euler"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--vary") && err.contains(says),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn plot_order_reduction_draws_and_needs_vary() {
    let dir = tempfile::tempdir().unwrap();
    let out = super::teq()
        .args([
            "plot",
            "order-reduction",
            "-m",
            "backward-euler,trapezoidal",
            "-e",
            "prothero-robinson",
            "--vary",
            "lambda=-1:-1e4:4",
            "--points",
            "6",
            "-o",
            "or.svg",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(dir.path().join("or.svg")).unwrap();
    assert!(svg.contains("measured order of x") && svg.contains("lambda"));
    for args in [
        vec![
            "plot",
            "order-reduction",
            "-e",
            "prothero-robinson",
            "-o",
            "a.svg",
        ],
        vec![
            "plot",
            "convergence",
            "-e",
            "prothero-robinson",
            "--vary",
            "lambda=-1:-10",
            "-o",
            "b.svg",
        ],
    ] {
        let out = super::teq()
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--vary"), "{err}");
    }
    assert!(!dir.path().join("a.svg").exists() && !dir.path().join("b.svg").exists());
}
