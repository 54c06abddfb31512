//! The algebra of a tableau (`teq methods -m`, issue 18 §3) against known answers from the
//! literature, none produced by teq: orders and stage orders (Hairer, Norsett & Wanner I,
//! II.1-2; Hairer & Wanner II, IV.5 tables 5.1-5.7), stability (Hairer & Wanner II, IV.3-6),
//! nodepy's principal error norm worked by hand, and the exact and float arithmetic agreeing.

use teq::methods::algebra::{Algebra, Arithmetic, Kind, analyze};
use teq::methods::tableau::{LoadedTableau, load};
use teq::methods::{Method, MethodOptions, Tableau};

use super::teq;

fn file(name: &str) -> LoadedTableau {
    let path = format!("{}/cases/tableaux/{name}", env!("CARGO_MANIFEST_DIR"));
    load(std::path::Path::new(&path)).unwrap()
}

fn builtin(name: &str) -> Algebra {
    let m = Method::from_name(name, &MethodOptions::default()).unwrap();
    analyze(m.tableau().unwrap())
}

/// The whole algebra (loading a file computes its orders only).
fn full(l: &LoadedTableau) -> Algebra {
    analyze(&l.tableau)
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> LoadedTableau {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    load(&p).unwrap()
}

/// (order, stage order, A-stable, L-stable, |R(inf)|, stiffly accurate, kind) from the
/// literature.
type Known = (u32, u32, bool, bool, f64, bool, Kind);

fn expect(name: &str, a: &Algebra, k: Known) {
    let (p, q, astab, lstab, rho, sa, kind) = k;
    assert_eq!(a.order, p, "{name}: order; {a:?}");
    assert_eq!(a.stage_order, q, "{name}: stage order; {a:?}");
    assert_eq!(a.a_stable, Some(astab), "{name}: A-stable; {a:?}");
    assert_eq!(a.l_stable, Some(lstab), "{name}: L-stable; {a:?}");
    let rho_inf = a.rho_inf.unwrap();
    if rho.is_infinite() {
        assert!(rho_inf.is_infinite(), "{name}: rho_inf {rho_inf}");
    } else {
        assert!((rho_inf - rho).abs() <= 1e-12, "{name}: rho_inf {rho_inf}");
    }
    assert_eq!(a.stiffly_accurate, sa, "{name}: stiffly accurate");
    assert_eq!(a.kind, kind, "{name}: kind");
    assert!(a.c_consistent && a.order_autonomous.is_none(), "{name}");
}

#[test]
fn orders_stage_orders_and_stability_from_the_literature() {
    use Kind::*;
    let inf = f64::INFINITY;
    let builtins: [(&str, Known); 9] = [
        ("forward-euler", (1, 1, false, false, inf, false, Explicit)),
        ("midpoint", (2, 1, false, false, inf, false, Explicit)),
        ("heun", (2, 1, false, false, inf, false, Explicit)),
        ("rk3", (3, 1, false, false, inf, false, Explicit)),
        ("tvd-rk3", (3, 1, false, false, inf, false, Explicit)),
        ("rk4", (4, 1, false, false, inf, false, Explicit)),
        // R = 1/(1 - z): L-stable.
        (
            "backward-euler",
            (1, 1, true, true, 0.0, true, SinglyDiagonallyImplicit),
        ),
        // R = (1 + z/2)/(1 - z/2): A-stable, |R(inf)| = 1; Lobatto IIIA 2, stage order 2.
        (
            "trapezoidal",
            (2, 2, true, false, 1.0, true, SinglyDiagonallyImplicit),
        ),
        (
            "implicit-midpoint",
            (2, 1, true, false, 1.0, false, SinglyDiagonallyImplicit),
        ),
    ];
    for (name, k) in builtins {
        let a = builtin(name);
        assert_eq!(a.arithmetic, Arithmetic::Exact, "{name}");
        expect(name, &a, k);
    }
    let files: [(&str, Known, Arithmetic); 9] = [
        (
            "gauss2.toml",
            (4, 2, true, false, 1.0, false, FullyImplicit),
            Arithmetic::Float,
        ),
        (
            "gauss3.toml",
            (6, 3, true, false, 1.0, false, FullyImplicit),
            Arithmetic::Float,
        ),
        (
            "radau2a3.toml",
            (5, 3, true, true, 0.0, true, FullyImplicit),
            Arithmetic::Float,
        ),
        (
            "radau2a2-exact.toml",
            (3, 2, true, true, 0.0, true, FullyImplicit),
            Arithmetic::Exact,
        ),
        (
            "lobatto3a3-exact.toml",
            (4, 3, true, false, 1.0, true, FullyImplicit),
            Arithmetic::Exact,
        ),
        (
            "sdirk2.toml",
            (2, 1, true, true, 0.0, true, SinglyDiagonallyImplicit),
            Arithmetic::Float,
        ),
        (
            "heun3-exact.toml",
            (3, 1, false, false, inf, false, Explicit),
            Arithmetic::Exact,
        ),
        (
            "dopri5.toml",
            (5, 1, false, false, inf, true, Explicit),
            Arithmetic::Float,
        ),
        (
            "rk4-exact.toml",
            (4, 1, false, false, inf, false, Explicit),
            Arithmetic::Exact,
        ),
    ];
    for (name, k, arith) in files {
        let l = file(name);
        assert_eq!(l.algebra.arithmetic, arith, "{name}");
        expect(name, &full(&l), k);
        // The file states the order the literature gives: no warning.
        assert!(l.warnings.is_empty(), "{name}: {:?}", l.warnings);
    }
}

#[test]
fn principal_error_norms_worked_by_hand() {
    // nodepy: tau(t) = (Phi(t) - 1/gamma(t))/sigma(t) over the trees of order p+1.
    // RK4, the 9 trees of order 5 (Hairer-Norsett-Wanner Table II.2.2), with c = (0, 1/2,
    // 1/2, 1), Ac = (0, 0, 1/4, 1/2), A^2 c = (0, 0, 0, 1/4), A^3 c = 0:
    let b = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
    let c: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
    let ac = [0.0, 0.0, 0.25, 0.5];
    let dot = |f: &dyn Fn(usize) -> f64| (0..4).map(|i| b[i] * f(i)).sum::<f64>();
    let a = |v: [f64; 4]| [0.0, 0.5 * v[0], 0.5 * v[1], v[2]];
    let c2 = c.map(|x| x * x);
    let terms = [
        (dot(&|i| c[i].powi(4)), 5.0, 24.0),
        (dot(&|i| c2[i] * ac[i]), 10.0, 2.0),
        (dot(&|i| c[i] * a(c2)[i]), 15.0, 2.0),
        (dot(&|i| c[i] * a(ac)[i]), 30.0, 1.0),
        (dot(&|i| ac[i] * ac[i]), 20.0, 2.0),
        (dot(&|i| a(c.map(|x| x.powi(3)))[i]), 20.0, 6.0),
        (dot(&|i| a([0.0, 0.0, 0.125, 0.5])[i]), 40.0, 1.0),
        (dot(&|i| a(a(c2))[i]), 60.0, 2.0),
        (dot(&|i| a(a(ac))[i]), 120.0, 1.0),
    ];
    let by_hand = terms
        .iter()
        .map(|(phi, g, s)| ((phi - 1.0 / g) / s).powi(2))
        .sum::<f64>()
        .sqrt();
    // The same sum in fractions is 349/1658880: sqrt(1745)/2880.
    assert!(
        (by_hand - 1745f64.sqrt() / 2880.0).abs() < 1e-15,
        "{by_hand}"
    );
    let rk4 = builtin("rk4").principal_error_norm.unwrap();
    assert!((rk4 - by_hand).abs() <= 1e-15, "{rk4} vs {by_hand}");
    // Midpoint: ((1/4 - 1/3)/2, 0 - 1/6); Heun: ((1/2 - 1/3)/2, 0 - 1/6).
    let mid = builtin("midpoint").principal_error_norm.unwrap();
    assert!((mid - 17f64.sqrt() / 24.0).abs() <= 1e-15, "{mid}");
    let heun = builtin("heun").principal_error_norm.unwrap();
    assert!((heun - 5f64.sqrt() / 12.0).abs() <= 1e-15, "{heun}");
    // Forward Euler: the tree of order 2, b c - 1/2 = -1/2.
    assert_eq!(builtin("forward-euler").principal_error_norm, Some(0.5));
}

#[test]
fn a_perturbed_weight_is_not_of_its_textbook_order() {
    let dir = tempfile::tempdir().unwrap();
    let rk4 = |b: [&str; 4]| {
        format!(
            "a = [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]]\nb = [{}]\nc = [0, 0.5, 0.5, 1]\n",
            b.join(", ")
        )
    };
    let plain = write(
        &dir,
        "plain.toml",
        &rk4([
            "0.16666666666666667",
            "0.33333333333333333",
            "0.33333333333333333",
            "0.16666666666666667",
        ]),
    );
    assert_eq!(plain.algebra.arithmetic, Arithmetic::Float);
    assert_eq!(plain.algebra.order, 4);
    // b1 + 1e-9 and b4 - 1e-9: sum b = 1 still, sum b c = 1/2 - 1e-9: order 1.
    let shifted = write(
        &dir,
        "shifted.toml",
        &rk4([
            "0.16666666766666667",
            "0.33333333333333333",
            "0.33333333333333333",
            "0.16666666566666667",
        ]),
    );
    assert_eq!(shifted.algebra.order, 1, "{:?}", shifted.algebra);
    // b1 alone + 1e-9: not even consistent.
    let l = file("rk4-perturbed.toml");
    assert_eq!(l.algebra.order, 0);
    assert!(
        l.warnings.iter().any(|w| w.contains("states order 4")),
        "{:?}",
        l.warnings
    );
    // The same perturbation in exact fractions is decided exactly.
    let exact = write(
        &dir,
        "exact.toml",
        "a = [[0, 0, 0, 0], [\"1/2\", 0, 0, 0], [0, \"1/2\", 0, 0], [0, 0, 1, 0]]\n\
         b = [\"1000000006/6000000000\", \"1/3\", \"1/3\", \"999999994/6000000000\"]\nc = [0, \"1/2\", \"1/2\", 1]\n",
    );
    assert_eq!(exact.algebra.arithmetic, Arithmetic::Exact);
    assert_eq!(exact.algebra.order, 1);
}

#[test]
fn rational_and_float_files_agree() {
    let dir = tempfile::tempdir().unwrap();
    // Lobatto IIIA 3 and Radau IIA 2 as fractions and as 17-digit decimals.
    let pairs = [
        (
            "a = [[0, 0, 0], [\"5/24\", \"1/3\", \"-1/24\"], [\"1/6\", \"2/3\", \"1/6\"]]\nb = [\"1/6\", \"2/3\", \"1/6\"]\nc = [0, \"1/2\", 1]\n",
            "a = [[0, 0, 0], [0.20833333333333333, 0.33333333333333333, -0.041666666666666667], [0.16666666666666667, 0.66666666666666667, 0.16666666666666667]]\nb = [0.16666666666666667, 0.66666666666666667, 0.16666666666666667]\nc = [0, 0.5, 1]\n",
        ),
        (
            "a = [[\"5/12\", \"-1/12\"], [\"3/4\", \"1/4\"]]\nb = [\"3/4\", \"1/4\"]\nc = [\"1/3\", 1]\n",
            "a = [[0.41666666666666667, -0.083333333333333333], [0.75, 0.25]]\nb = [0.75, 0.25]\nc = [0.33333333333333333, 1]\n",
        ),
        (
            "a = [[0, 0, 0, 0], [\"1/2\", 0, 0, 0], [0, \"1/2\", 0, 0], [0, 0, 1, 0]]\nb = [\"1/6\", \"1/3\", \"1/3\", \"1/6\"]\nc = [0, \"1/2\", \"1/2\", 1]\n",
            "a = [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]]\nb = [0.16666666666666667, 0.33333333333333333, 0.33333333333333333, 0.16666666666666667]\nc = [0, 0.5, 0.5, 1]\n",
        ),
    ];
    for (i, (exact, float)) in pairs.iter().enumerate() {
        let e = full(&write(&dir, &format!("e{i}.toml"), exact));
        let f = full(&write(&dir, &format!("f{i}.toml"), float));
        assert_eq!(e.arithmetic, Arithmetic::Exact);
        assert_eq!(f.arithmetic, Arithmetic::Float);
        assert_eq!(
            (
                e.order,
                e.stage_order,
                e.a_stable,
                e.l_stable,
                e.stiffly_accurate,
                e.kind
            ),
            (
                f.order,
                f.stage_order,
                f.a_stable,
                f.l_stable,
                f.stiffly_accurate,
                f.kind
            ),
            "{exact}"
        );
        let close = |x: f64, y: f64| x == y || (x - y).abs() <= 1e-12 * x.abs().max(1e-300);
        let (re, rf) = (e.rho_inf.unwrap(), f.rho_inf.unwrap());
        assert!(close(re, rf), "{re} vs {rf}");
        let (pe, pf) = (
            e.principal_error_norm.unwrap(),
            f.principal_error_norm.unwrap(),
        );
        assert!(close(pe, pf), "{pe} vs {pf}");
    }
}

#[test]
fn exact_stability_functions() {
    // Radau IIA 2: R(z) = (1 + z/3)/(1 - 2z/3 + z^2/6) (Hairer & Wanner II, IV.5).
    let a = full(&file("radau2a2-exact.toml"));
    assert_eq!(a.stability_numerator, ["1", "1/3"]);
    assert_eq!(a.stability_denominator, ["1", "-2/3", "1/6"]);
    // Lobatto IIIA 3: the (2,2) Pade approximant (1 + z/2 + z^2/12)/(1 - z/2 + z^2/12).
    let a = full(&file("lobatto3a3-exact.toml"));
    assert_eq!(a.stability_numerator, ["1", "1/2", "1/12"]);
    assert_eq!(a.stability_denominator, ["1", "-1/2", "1/12"]);
    // RK4: the Taylor polynomial of e^z to degree 4.
    assert_eq!(
        builtin("rk4").stability_numerator,
        ["1", "1", "1/2", "1/6", "1/24"]
    );
}

#[test]
fn a_stability_is_decided_on_the_boundary_cases() {
    use teq::num::rational::Rational;
    let dir = tempfile::tempdir().unwrap();
    let frac = |t: &str| Rational::parse(t).unwrap().unwrap();
    // The theta-method y1 = y0 + h ((1 - theta) f0 + theta f1), R = (1 + (1 - theta) z) /
    // (1 - theta z): A-stable exactly for theta >= 1/2 (Hairer & Wanner II, IV.3); theta =
    // 1/2, the trapezoidal rule, is on the boundary (|R(iy)| = 1); L-stable only for theta = 1.
    for (theta, stable) in [("1/2", true), ("3/5", true), ("2/5", false), ("1", true)] {
        let (t, u) = (frac(theta), Rational::ONE.checked_sub(frac(theta)).unwrap());
        let text =
            format!("a = [[0, 0], [\"{u}\", \"{t}\"]]\nb = [\"{u}\", \"{t}\"]\nc = [0, 1]\n");
        let a = full(&write(&dir, "theta.toml", &text));
        assert_eq!(a.arithmetic, Arithmetic::Exact);
        assert_eq!(a.a_stable, Some(stable), "theta = {theta}: {a:?}");
        assert_eq!(a.l_stable, Some(theta == "1"), "theta = {theta}");
    }
    // The stiffly accurate 2-stage SDIRK a = [[g, 0], [1 - g, g]], b = [1 - g, g] has
    // R = (1 + (1 - 2g) z)/(1 - g z)^2 and, by hand, |Q(iy)|^2 - |P(iy)|^2 =
    // (2g^2 - (1 - 2g)^2) y^2 + g^4 y^4: A-stable exactly for 1 - 1/sqrt(2) <= g <=
    // 1 + 1/sqrt(2), 0.2929 <= g <= 1.7071 (the order-2 member is the lower end).
    for (g, stable) in [
        ("1/4", false),
        ("3/10", true),
        ("1/3", true),
        ("3/2", true),
        ("7/4", false),
        ("1/5", false),
    ] {
        let (gr, om) = (frac(g), Rational::ONE.checked_sub(frac(g)).unwrap());
        let text = format!(
            "a = [[\"{gr}\", 0], [\"{om}\", \"{gr}\"]]\nb = [\"{om}\", \"{gr}\"]\nc = [\"{gr}\", 1]\n"
        );
        let a = full(&write(&dir, "sdirk.toml", &text));
        assert_eq!(a.arithmetic, Arithmetic::Exact);
        assert_eq!(a.a_stable, Some(stable), "gamma = {g}: {a:?}");
        assert_eq!(a.l_stable, Some(stable), "gamma = {g}: R(inf) = 0");
    }
}

#[test]
fn overflowing_fractions_fall_back_to_floats() {
    let dir = tempfile::tempdir().unwrap();
    // Forward Euler written with 35-digit denominators: products of such entries leave i128.
    let big = "100000000000000000000000000000000000";
    let l = write(
        &dir,
        "big.toml",
        &format!(
            "a = [[0, 0], [\"{big}/{big}\", 0]]\nb = [\"1/2\", \"1/2\"]\nc = [0, \"{big}/{big}\"]\n"
        ),
    );
    // {big}/{big} reduces to 1: exact still (Heun).
    assert_eq!(l.algebra.arithmetic, Arithmetic::Exact);
    assert_eq!(l.algebra.order, 2);
    let odd = "100000000000000000000000000000000001";
    let l = write(
        &dir,
        "odd.toml",
        &format!(
            "a = [[0, 0], [\"{odd}/{big}\", 0]]\nb = [\"{big}/{odd}\", \"1/2\"]\nc = [0, \"{odd}/{big}\"]\n"
        ),
    );
    assert_eq!(
        l.algebra.arithmetic,
        Arithmetic::FloatAfterOverflow,
        "{:?}",
        l.algebra
    );
    // sum b = 1.5 - 1e-35: within rounding of 3/2, not 1: order 0, decided in floats.
    assert_eq!(l.algebra.order, 0);
}

#[test]
fn a_wrong_c_is_reported_and_run_as_written() {
    let l = file("rk4-wrong-c.toml");
    assert!(!l.algebra.c_consistent);
    assert_eq!(l.algebra.c_inconsistent_rows, [1, 2, 3]);
    // sum b c = 13/30 != 1/2 (a t-leaf); with c = A 1 the coefficients are RK4's.
    assert_eq!(l.algebra.order, 1);
    assert_eq!(l.algebra.order_autonomous, Some(4));
    assert_eq!(l.algebra.stage_order, 0);
    assert_eq!(l.tableau.c, [0.0, 0.3, 0.9, 0.2]);
    let path = format!(
        "tableau:{}/cases/tableaux/rk4-wrong-c.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = teq()
        .args(["methods", "-m", &path, "-f", "json"])
        .assert()
        .success();
    let o = out.get_output();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("rows 1, 2, 3") && stderr.contains("c[1] = 0.3"),
        "{stderr}"
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &j["methods"][0];
    assert_eq!(m["c_consistent"], false, "{m}");
    assert_eq!(m["c_inconsistent_rows"], serde_json::json!([1, 2, 3]));
    assert_eq!(m["order"], 1);
    assert_eq!(m["order_autonomous"], 4);
    // Its claimed order in every table is the algebra's, and the measured order on the
    // time-dependent `forced` agrees with it (below 3).
    let out = teq()
        .args(["order", "-e", "forced", "-m", &path, "-f", "json"])
        .assert()
        .success();
    let j: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let r = &j["results"][0];
    assert_eq!(r["claimed"], 1, "{r}");
    let p = r["x"]["order"].as_f64().unwrap();
    assert!((p - 1.0).abs() <= 0.15, "{p}");
}

#[test]
fn a_mixed_tree_decides_the_order_when_c_is_not_a_1() {
    // Heun's third-order A, b with c = (1, 1/3, 1/3): by hand, b c = 1/2, b c^2 = 1/3,
    // b A c = 1/6 (every condition to order 3 written with c alone holds, and the autonomous
    // ones do: A, b are Heun's), but the bushy tree with one time leaf and one state leaf
    // gives b (A 1 .* c) = 1/6, not 1/3: order 2 for y' = f(t, y), 3 with c = A 1.
    let l = file("heun3-shifted-c.toml");
    assert_eq!(l.algebra.arithmetic, Arithmetic::Exact);
    assert_eq!(l.algebra.c_inconsistent_rows, [0, 2]);
    assert_eq!((l.algebra.order, l.algebra.order_autonomous), (2, Some(3)));
    // Its error coefficients over the two-kind trees of order 3: only the mixed bushy tree
    // (sigma 1) fails, by 1/6 - 1/3: the norm is 1/6.
    let e = full(&l).principal_error_norm.unwrap();
    assert!((e - 1.0 / 6.0).abs() < 1e-15, "{e}");
    // On `forced` (a = -K x - D v + F cos(omega t)) the mixed elementary differential
    // f_ty(f, 1) vanishes (the time enters additively), so the measured order there is 3:
    // above the general order 2, at the autonomous 3.
    let path = format!(
        "tableau:{}/cases/tableaux/heun3-shifted-c.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = teq()
        .args(["order", "-e", "forced", "-m", &path, "-f", "json"])
        .assert()
        .success();
    let j: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let p = j["results"][0]["x"]["order"].as_f64().unwrap();
    assert!((p - 3.0).abs() <= 0.15, "{p}");
}

#[test]
fn measured_orders_on_time_dependent_equations_agree_with_the_algebra() {
    let names = [
        "gauss2.toml",
        "gauss3.toml",
        "radau2a3.toml",
        "lobatto3a3-exact.toml",
        "sdirk2.toml",
        "heun3-exact.toml",
        "rk4-wrong-c.toml",
    ];
    let list = names
        .iter()
        .map(|n| format!("tableau:{}/cases/tableaux/{n}", env!("CARGO_MANIFEST_DIR")))
        .collect::<Vec<_>>()
        .join(",");
    for eq in [
        vec!["-e", "forced"],
        vec!["-e", "prothero-robinson", "--lambda", "-1"],
    ] {
        let out = teq()
            .arg("order")
            .args(&eq)
            .args(["-m", &list, "-f", "json"])
            .assert()
            .success();
        let j: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
        for (r, n) in j["results"].as_array().unwrap().iter().zip(names) {
            let claimed = r["claimed"].as_f64().unwrap();
            let p = r["x"]["order"].as_f64().unwrap();
            assert!(
                (p - claimed).abs() <= 0.15,
                "{n} on {eq:?}: {p} vs {claimed}"
            );
        }
    }
}

#[test]
fn bad_coefficients_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    for (text, field) in [
        (
            "a = [[0, 0], [\"sqrt(2)\", 0]]\nb = [0.5, 0.5]\nc = [0, 1]\n",
            "a[1][0]",
        ),
        (
            "a = [[0, 0], [1, 0]]\nb = [\"1/0\", 0.5]\nc = [0, 1]\n",
            "b[0]",
        ),
        (
            "a = [[0, 0], [1, 0]]\nb = [0.5, 0.5]\nc = [0, \"x\"]\n",
            "c[1]",
        ),
    ] {
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, text).unwrap();
        let e = load(&p).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("bad.toml"), "{text}: {e}");
        let out = teq()
            .args(["methods", "-m", &format!("tableau:{}", p.display())])
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
        assert!(stderr.contains(field), "{stderr}");
    }
}

#[test]
fn the_table_shows_every_field() {
    let out = teq()
        .args(["methods", "-m", "rk4,backward-euler,symplectic-euler"])
        .assert()
        .success();
    let s = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    for h in [
        "order",
        "stage order",
        "A-stable",
        "L-stable",
        "|R(inf)|",
        "error norm",
    ] {
        assert!(s.contains(h), "{h}: {s}");
    }
    assert!(s.contains("0.01450"), "{s}");
    // Built-in tableaux are kept as fractions.
    let t = Tableau::rk4();
    assert!(t.exact.is_some());
}
