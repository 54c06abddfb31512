//! Method parameters written in the name (issue 16): `-m "newmark(beta=B,gamma=G),..."`
//! compares Newmark variants in one run, the list splitter respects parentheses, teq reads back
//! the name it prints, and a bad parameter is an error naming the method, the parameter and
//! what is allowed. `--beta`/`--gamma` stay a shorthand for a plain `newmark`.

use serde_json::Value;

use super::teq;

fn limits(args: &[&str]) -> Value {
    let out = teq()
        .args(["limits", "-e", "spring", "-f", "json"])
        .args(args)
        .assert()
        .success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

#[test]
fn two_newmark_variants_in_one_run_match_their_closed_forms_and_the_flags() {
    // gamma = 1/2 + a, beta = (1 + a)^2 / 4 (Hilber, Hughes): unconditionally stable with
    // rho_inf = (1 - a) / (1 + a); a = 0.1 gives 0.9 / 1.1. The average-acceleration rule
    // (1/4, 1/2) keeps rho_inf = 1.
    let v = limits(&[
        "-m",
        "newmark(beta=0.3025,gamma=0.6),newmark(beta=0.25,gamma=0.5),rk4",
    ]);
    let r = v["results"].as_array().unwrap();
    assert_eq!(r.len(), 3, "{v}");
    assert_eq!(r[0]["method"], "newmark(beta=0.3025,gamma=0.6)");
    assert_eq!(r[1]["method"], "newmark");
    assert_eq!(r[2]["method"], "rk4");
    let rho = |e: &Value| e["stability"]["rho_inf"].as_f64().unwrap();
    assert!((rho(&r[0]) - 0.9 / 1.1).abs() < 1e-6, "{}", rho(&r[0]));
    assert!((rho(&r[1]) - 1.0).abs() < 1e-6, "{}", rho(&r[1]));
    for e in &r[..2] {
        assert_eq!(e["stability"]["kind"], "unconditional", "{e}");
    }
    // The same variant through the flags, and through the name teq printed: the same figures.
    let flags = limits(&["-m", "newmark", "--beta", "0.3025", "--gamma", "0.6"]);
    let printed = r[0]["method"].as_str().unwrap().to_string();
    let again = limits(&["-m", &printed]);
    for other in [&flags, &again] {
        assert_eq!(other["results"][0], r[0], "{other}");
    }
}

#[test]
fn a_bad_method_parameter_names_the_method_the_parameter_and_what_is_allowed() {
    for (m, has) in [
        ("newmark(beta=-1)", &["newmark", "beta", ">= 0"][..]),
        ("newmark(gamma=inf)", &["newmark", "gamma", ">= 0"]),
        ("newmark(delta=1)", &["newmark", "'delta'", "beta", "gamma"]),
        ("rk4(beta=1)", &["rk4", "no parameters"]),
        ("newmark(beta=0.3,gamma=0.6", &["parentheses"]),
        ("rk4),newmark(", &["parentheses"]),
        ("newmark(beta=x)", &["beta", "'x'"]),
        ("newmark(beta=0.3,beta=0.4)", &["beta", "twice"]),
        ("newmark(beta)", &["KEY=VALUE"]),
    ] {
        let err = crate::method_refused(m, has);
        assert!(err.contains("--methods"), "{m}: {err}");
    }
    // The flags shape a plain newmark only.
    let out = teq()
        .args([
            "limits",
            "-e",
            "spring",
            "-m",
            "newmark(beta=0.3)",
            "--beta",
            "0.3",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--beta") && err.contains("plain newmark"),
        "{err}"
    );
}

/// A scene file's `methods` is split as `-m` is: a parameterised Newmark is one entry, and
/// the scene's advice for it is the same as for the command line's.
#[test]
fn a_scene_lists_parameterised_methods_as_the_command_line_does() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        "fps = 60\nstiffest_k = 1e6\nmethods = \"newmark(beta=0.3025,gamma=0.6),rk4\"\n",
    )
    .unwrap();
    let advise = |args: &[&str]| -> Value {
        let out = teq()
            .arg("advise")
            .args(args)
            // The two method lists are compared whole: no times in them.
            .args(["--no-timings", "-f", "json"])
            .assert()
            .success();
        serde_json::from_slice(&out.get_output().stdout).unwrap()
    };
    let from_scene = advise(&["--scene", scene.to_str().unwrap()]);
    let names: Vec<&str> = from_scene["methods"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["newmark(beta=0.3025,gamma=0.6)", "rk4"],
        "{from_scene}"
    );
    let from_flags = advise(&["--k", "1e6", "-m", "newmark(beta=0.3025,gamma=0.6),rk4"]);
    assert_eq!(from_scene["methods"], from_flags["methods"]);
}

/// "Does this method apply" is asked once, where a command's plan is resolved; the analyses
/// trust the plan. A library caller that skips the plan still gets the typed error, from the
/// stepper every analysis builds, never a result or a panic.
#[test]
fn analyses_refuse_a_method_that_does_not_apply_through_the_stepper() {
    use teq::analysis::limits::{LimitOptions, limits};
    use teq::analysis::order::order;
    use teq::analysis::sweep::sweep;
    use teq::equations::{AnyEquation, Params};
    use teq::methods::{Method, MethodOptions};
    let se = Method::from_name("symplectic-euler", &MethodOptions::default()).unwrap();
    let scalar = AnyEquation::from_name("scalar", &Params::default()).unwrap();
    assert!(se.applies_to(&scalar).is_err());
    let not_applicable = |e: teq::Error| {
        assert!(
            matches!(e, teq::Error::NotApplicable { .. }),
            "expected NotApplicable, got {e}"
        )
    };
    let methods = [se];
    not_applicable(limits(&methods, &scalar, &LimitOptions::default()).unwrap_err());
    not_applicable(order(&methods, &scalar, 1.0, &[10, 20]).unwrap_err());
    not_applicable(sweep(&methods, &scalar, &[0.1], 1.0, false, |_| Ok(())).unwrap_err());
    // The plan refuses it by name, with the family that applies (exit 2).
    let out = super::teq()
        .args(["order", "-m", "symplectic-euler", "-e", "scalar"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Runge-Kutta family"));
}
