//! BDF2 and the Bathe method (issue 17), measured by teq (the one-step map probed through each
//! method's own stepper) against closed forms written here from the defining formulas and
//! evaluated in this suite's own double-double arithmetic: BDF2's roots
//! `mu = (2 +- sqrt(1 + 2z)) / (3 - 2z)` of `(3 - 2z) mu^2 - 4 mu + 1 = 0` at the Jacobian
//! eigenvalues `z = h lambda`, and Bathe's factor from its two sub-steps (trapezoidal to
//! `t + gamma h`, three-point backward Euler to `t + h`, Bathe & Baig 2005, eq. 6).

use serde_json::Value;

use super::alpha_methods::D;
use super::teq;

/// A complex double-double number.
#[derive(Clone, Copy, Debug)]
struct C(D, D);

impl C {
    fn r(v: f64) -> C {
        C(D::n(v), D::n(0.0))
    }
    fn add(self, b: C) -> C {
        C(self.0.add(b.0), self.1.add(b.1))
    }
    fn sub(self, b: C) -> C {
        C(self.0.sub(b.0), self.1.sub(b.1))
    }
    fn mul(self, b: C) -> C {
        C(
            self.0.mul(b.0).sub(self.1.mul(b.1)),
            self.0.mul(b.1).add(self.1.mul(b.0)),
        )
    }
    fn div(self, b: C) -> C {
        let den = b.0.mul(b.0).add(b.1.mul(b.1));
        C(
            self.0.mul(b.0).add(self.1.mul(b.1)).div(den),
            self.1.mul(b.0).sub(self.0.mul(b.1)).div(den),
        )
    }
    fn m2(self) -> D {
        self.0.mul(self.0).add(self.1.mul(self.1))
    }
    /// The principal square root (non-negative real part).
    fn sqrt(self) -> C {
        let m = self.m2().sqrt();
        let half = D::n(0.5);
        if self.0.f() >= 0.0 {
            let re = m.add(self.0).mul(half).sqrt();
            C(re, self.1.div(re.add(re)))
        } else {
            let mut im = m.sub(self.0).mul(half).sqrt();
            if self.1.f() < 0.0 {
                im = im.neg();
            }
            C(self.1.div(im.add(im)), im)
        }
    }
    fn conj_up(self) -> C {
        if self.1.f() < 0.0 {
            C(self.0, self.1.neg())
        } else {
            self
        }
    }
}

/// The Jacobian eigenvalue with positive imaginary part of `a = -x - 2 zeta v`, times `w`.
fn z_plus(w: f64, zeta: f64) -> C {
    let wd = (1.0 - zeta * zeta).sqrt();
    C(D::n(-zeta).mul(D::n(w)), D::n(wd).mul(D::n(w)))
}

/// BDF2's two roots at `z`: the principal one first.
fn bdf2_roots(z: C) -> [C; 2] {
    let w = C::r(1.0).add(C::r(2.0).mul(z)).sqrt();
    let den = C::r(3.0).sub(C::r(2.0).mul(z));
    [C::r(2.0).add(w).div(den), C::r(2.0).sub(w).div(den)]
}

/// Bathe's `h c1, h c2, h c3` (Bathe & Baig 2005, eq. 6).
fn bathe_c(g: f64) -> [D; 3] {
    let (g, one) = (D::n(g), D::n(1.0));
    let ig = one.sub(g);
    [
        ig.div(g),
        one.div(ig.mul(g)).neg(),
        D::n(2.0).sub(g).div(ig),
    ]
}

/// Bathe's factor on `y' = lambda y`, `z = h lambda`: `Y = y0 (1 + g z/2) / (1 - g z/2)`, then
/// `c1 y0 + c2 Y + c3 y1 = lambda y1`.
fn bathe_factor(g: f64, z: C) -> C {
    let [c1, c2, c3] = bathe_c(g).map(|c| C(c, D::n(0.0)));
    let gz = C::r(0.5 * g).mul(z);
    let rt = C::r(1.0).add(gz).div(C::r(1.0).sub(gz));
    c1.add(c2.mul(rt)).div(c3.sub(z)).mul(C::r(-1.0))
}

/// Spectral radius, and the damping ratio and period error of the oscillating eigenvalue `mu`
/// (`-ln|mu| / arg mu`, `w_d / arg mu - 1`), as teq defines them.
fn figures(radius: f64, mu: C, w: f64, zeta: f64) -> (f64, f64, f64) {
    let mu = mu.conj_up();
    let arg = mu.1.f().atan2(mu.0.f());
    let m2m1 = mu.m2().sub(D::n(1.0)).f();
    let wd = w * (1.0 - zeta * zeta).sqrt();
    (radius, -0.5 * m2m1.ln_1p() / arg, wd / arg - 1.0)
}

fn closed_form(method: &str, w: f64, zeta: f64) -> (f64, f64, f64) {
    let z = z_plus(w, zeta);
    if method == "bdf2" {
        let [p, s] = bdf2_roots(z);
        let radius = p.m2().sqrt().f().max(s.m2().sqrt().f());
        return figures(radius, p, w, zeta);
    }
    let g = method
        .strip_prefix("bathe(gamma=")
        .map_or(0.5, |r| r.trim_end_matches(')').parse().unwrap());
    let r = bathe_factor(g, z);
    figures(r.m2().sqrt().f(), r, w, zeta)
}

fn run(args: &[&str]) -> Value {
    let out = teq().args(args).assert().success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

const METHODS: [&str; 4] = ["bdf2", "bathe", "bathe(gamma=0.3)", "bathe(gamma=0.8)"];

#[test]
fn spectral_radius_damping_ratio_and_period_error_match_the_closed_forms() {
    for zeta in [0.0, 0.1] {
        for m in METHODS {
            for w in [0.05, 0.3, 1.0, 1.7, 3.0, 10.0, 100.0] {
                let (k, d) = ("1", format!("{}", 2.0 * zeta));
                let dt = format!("{w}");
                let v = run(&[
                    "limits",
                    "-e",
                    "oscillator",
                    "--k",
                    k,
                    "--d",
                    &d,
                    "-m",
                    m,
                    "--dt",
                    &dt,
                    "-f",
                    "json",
                ]);
                let damp = &v["results"][0]["damping"];
                let (rho, xi, pe) = closed_form(m, w, zeta);
                let rho_t = damp["spectral_radius"].as_f64().unwrap();
                let xi_t = damp["damping_ratio"].as_f64().unwrap();
                let pe_t = damp["period_error"].as_f64().unwrap();
                let at = format!("{m} zeta {zeta} at {w}");
                assert!(
                    (rho_t - rho).abs() < 1e-12 * rho,
                    "{at}: radius {rho_t} vs {rho}"
                );
                assert!(
                    (xi_t - xi).abs() < 1e-12 * (1.0 + xi.abs()),
                    "{at}: xi {xi_t} vs {xi}"
                );
                assert!(
                    (pe_t - pe).abs() < 1e-10 * (1.0 + pe.abs()),
                    "{at}: period error {pe_t} vs {pe}"
                );
            }
        }
    }
}

#[test]
fn small_steps_follow_the_leading_terms() {
    // BDF2's principal root on the spring: arg mu = w - w^3/3 + ..., |mu| = 1 - w^4/4 + ...
    // (the local error (2/9) h^3 y''' of the formula): xi = w^3/4 + O(w^5) to leading order,
    // a check of the closed form itself.
    for w in [1e-3, 1e-2] {
        let (_, xi, pe) = closed_form("bdf2", w, 0.0);
        assert!(
            (xi / (w * w * w / 4.0) - 1.0).abs() < 20.0 * w * w,
            "{w}: {xi}"
        );
        assert!((pe / (w * w / 3.0) - 1.0).abs() < 20.0 * w, "{w}: {pe}");
    }
}

#[test]
fn rho_inf_is_zero_on_oscillating_modes() {
    for m in METHODS {
        for (eq, d) in [
            ("oscillator", "0"),
            ("oscillator", "0.2"),
            ("oscillator", "3"),
        ] {
            let v = run(&["limits", "-e", eq, "--d", d, "-m", m, "-f", "json"]);
            let s = &v["results"][0]["stability"];
            assert_eq!(s["kind"], "unconditional", "{m} on {eq} d = {d}: {s}");
            let r = s["rho_inf"].as_f64().unwrap();
            assert!(r.abs() < 1e-6, "{m} on {eq} d = {d}: rho_inf {r}");
            // BDF2's from its two-step closed form, Bathe's |R(inf)| from its tableau.
            assert_eq!(s["theory_rho_inf"].as_f64(), Some(0.0), "{m}: {s}");
        }
    }
}

#[test]
fn bdf2_keeps_its_spurious_root_one_third_on_a_damper() {
    // On a = -D v the position's Jacobian eigenvalue is 0: its roots are 1 (the position)
    // and 1/3 (the spurious root of 3 mu^2 - 4 mu + 1), at every step; the velocity's go to 0.
    let v = run(&["limits", "-e", "damping", "-m", "bdf2,bathe", "-f", "json"]);
    let r = |i: usize| v["results"][i]["stability"]["rho_inf"].as_f64().unwrap();
    assert!((r(0) - 1.0 / 3.0).abs() < 1e-9, "bdf2: {}", r(0));
    let theory = v["results"][0]["stability"]["theory_rho_inf"]
        .as_f64()
        .unwrap();
    assert!((theory - 1.0 / 3.0).abs() < 1e-15, "bdf2 theory: {theory}");
    assert!(r(1).abs() < 1e-6, "bathe: {}", r(1));
}

#[test]
fn a_tableaus_theory_rho_inf_is_its_stability_functions_limit() {
    // |R(inf)| = |1 - b^T A^-1 e| where A is invertible, written out here: the trapezoidal
    // rule and implicit midpoint 1, Backward Euler 0, Bathe 0 at every gamma (L-stable).
    let v = run(&[
        "limits",
        "-e",
        "oscillator",
        "-m",
        "trapezoidal,implicit-midpoint,backward-euler,bathe(gamma=0.3),bathe(gamma=0.8)",
        "-f",
        "json",
    ]);
    for (i, want) in [1.0, 1.0, 0.0, 0.0, 0.0].into_iter().enumerate() {
        let s = &v["results"][i]["stability"];
        let theory = s["theory_rho_inf"].as_f64().unwrap();
        let measured = s["rho_inf"].as_f64().unwrap();
        assert!((theory - want).abs() < 1e-12, "{s}");
        assert!((measured - theory).abs() < 1e-6, "{s}");
    }
}

#[test]
fn both_are_second_order_on_the_spring_damping_and_oscillator() {
    let methods = "bdf2,bathe,bathe(gamma=0.3)";
    for eq in ["spring", "damping", "oscillator"] {
        let v = run(&["order", "-e", eq, "-m", methods, "-f", "json"]);
        for r in v["results"].as_array().unwrap() {
            assert_eq!(r["claimed"], 2, "{r}");
            for q in ["x", "v"] {
                let p = r[q]["order"].as_f64().unwrap_or(f64::NAN);
                assert!(
                    (p - 2.0).abs() < 0.1,
                    "{} on {eq}: order of {q} {p}",
                    r["method"]
                );
            }
        }
    }
}

/// `(x, v / w)` after each of ten steps on the unit spring from `x0 = 1, v0 = 0`, in the
/// scaled variables `(x, u = h v)` where `h J = [[0, 1], [-w^2, 0]]` becomes `[[0, 1], [-w^2, 0]]`
/// on `(x, u)`: written with 2 x 2 solves of the defining formulas.
fn solve2(a: [[D; 2]; 2], b: [D; 2]) -> [D; 2] {
    let det = a[0][0].mul(a[1][1]).sub(a[0][1].mul(a[1][0]));
    [
        b[0].mul(a[1][1]).sub(a[0][1].mul(b[1])).div(det),
        a[0][0].mul(b[1]).sub(b[0].mul(a[1][0])).div(det),
    ]
}

/// `(I - c hJ) y1 = r` on `(x, u)` for the unit spring at step `w`: `hJ (x, u) = (u, -w^2 x)`.
fn implicit(c: D, w: f64, r: [D; 2]) -> [D; 2] {
    let w2 = D::n(w).mul(D::n(w));
    let one = D::n(1.0);
    solve2([[one, c.neg()], [c.mul(w2), one]], r)
}

fn explicit(c: D, w: f64, y: [D; 2]) -> [D; 2] {
    let w2 = D::n(w).mul(D::n(w));
    [y[0].add(c.mul(y[1])), y[1].sub(c.mul(w2).mul(y[0]))]
}

fn overshoot_closed_form(method: &str, w: f64) -> (f64, f64) {
    let mut y = [D::n(1.0), D::n(0.0)];
    let mut old: Option<[D; 2]> = None;
    let (mut xm, mut vm) = (0.0f64, 0.0f64);
    let half = D::n(0.5);
    for _ in 0..10 {
        let next = if method == "bdf2" {
            match old {
                // The trapezoidal starting step.
                None => implicit(half, w, explicit(half, w, y)),
                // 3 y1 - 4 y0 + y(-1) = 2 hJ y1.
                Some(o) => {
                    let third = D::n(1.0).div(D::n(3.0));
                    let r = [
                        D::n(4.0).mul(y[0]).sub(o[0]).mul(third),
                        D::n(4.0).mul(y[1]).sub(o[1]).mul(third),
                    ];
                    implicit(D::n(2.0).div(D::n(3.0)), w, r)
                }
            }
        } else {
            // Trapezoidal to gamma h, then c1 y0 + c2 Y + c3 y1 = f(y1) (h c_i as bathe_c).
            let g = 0.5;
            let gh = D::n(0.5 * g);
            let ym = implicit(gh, w, explicit(gh, w, y));
            let [c1, c2, c3] = bathe_c(g);
            let r = [
                c1.mul(y[0]).add(c2.mul(ym[0])).neg().div(c3),
                c1.mul(y[1]).add(c2.mul(ym[1])).neg().div(c3),
            ];
            implicit(D::n(1.0).div(c3), w, r)
        };
        old = Some(y);
        y = next;
        xm = xm.max(y[0].abs().f());
        vm = vm.max(y[1].abs().f() / w);
    }
    (xm, vm)
}

#[test]
fn overshoot_matches_the_first_ten_steps_of_the_closed_forms() {
    for m in ["bdf2", "bathe"] {
        let v = run(&["limits", "-e", "spring", "--k", "9", "-m", m, "-f", "json"]);
        let o = v["results"][0]["overshoot"].as_array().unwrap();
        assert_eq!(o.len(), 3, "{m}: {o:?}");
        for (i, w) in [10.0f64, 100.0, 1000.0].into_iter().enumerate() {
            let (xm, vm) = overshoot_closed_form(m, w);
            assert_eq!(o[i]["scaled_dt"].as_f64(), Some(w), "{m}");
            let (x, vv) = (o[i]["x"].as_f64().unwrap(), o[i]["v"].as_f64().unwrap());
            assert!((x - xm).abs() < 1e-10 * xm, "{m} at {w}: x {x} vs {xm}");
            assert!((vv - vm).abs() < 1e-10 * vm, "{m} at {w}: v {vv} vs {vm}");
        }
    }
    // BDF2's first step is the trapezoidal rule's: x1 = (1 - w^2/4) / (1 + w^2/4), whose
    // modulus is the largest of the ten at w = 10.
    let (xm, _) = overshoot_closed_form("bdf2", 10.0);
    assert!((xm - 24.0 / 26.0).abs() < 1e-15, "{xm}");
}

#[test]
fn a_gamma_outside_its_range_is_refused() {
    for (m, has) in [
        ("bathe(gamma=0)", &["bathe", "gamma", "(0, 1)"][..]),
        ("bathe(gamma=1)", &["gamma", "(0, 1)"]),
        ("bathe-2005(gamma=1.5)", &["gamma", "(0, 1)"]),
        ("bathe(gamma=-0.2)", &["gamma", "(0, 1)"]),
        ("bathe(gamma=nan)", &["gamma"]),
        ("bathe(beta=0.3)", &["bathe", "'beta'"]),
        ("bdf2(gamma=0.5)", &["bdf2", "no parameters"]),
    ] {
        crate::method_refused(m, has);
    }
}

#[test]
fn names_read_back_and_the_alias_resolves() {
    let v = run(&[
        "limits",
        "-e",
        "spring",
        "-m",
        "bathe-2005,bathe(gamma=0.4),bdf2",
        "-f",
        "json",
    ]);
    let names: Vec<&str> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["method"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["bathe", "bathe(gamma=0.4)", "bdf2"]);
}

#[test]
fn limits_shows_the_overshoot_in_its_table_and_csv() {
    let json = run(&["limits", "-e", "spring", "-m", "bdf2,rk4", "-f", "json"]);
    let o = json["results"][0]["overshoot"].as_array().unwrap().clone();
    let out = teq()
        .args(["limits", "-e", "spring", "-m", "bdf2,rk4", "-f", "csv"])
        .assert()
        .success();
    let csv = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let bdf2: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rk4: Vec<&str> = lines.next().unwrap().split(',').collect();
    for (i, s) in ["10", "100", "1000"].into_iter().enumerate() {
        for q in ["x", "v"] {
            let col = head
                .iter()
                .position(|h| *h == format!("overshoot_{q}_{s}"))
                .unwrap_or_else(|| panic!("no overshoot_{q}_{s} in {head:?}"));
            let got: f64 = bdf2[col].parse().unwrap();
            assert_eq!(Some(got), o[i][q].as_f64(), "overshoot_{q}_{s}");
            assert_eq!(rk4[col], "", "rk4 has no overshoot");
        }
    }
    // The table (piped: every column) shows the largest over the three steps.
    let out = teq()
        .args(["limits", "-e", "spring", "-m", "bdf2"])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    assert!(
        text.contains("overshoot x") && text.contains("overshoot v"),
        "{text}"
    );
    let xmax = o
        .iter()
        .map(|p| p["x"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!((xmax - 0.9999920000319998).abs() < 1e-12, "{xmax}");
    assert!(text.contains("1.000"), "{text}");
}

#[test]
fn bdf2_stays_unconditional_on_heavily_damped_modes() {
    // BDF2 is A-stable: unconditional at every damping, rho_inf 0 (its theory's). Its 4 x 4
    // map's pair near 0 (the fast mode's roots, 2e-23 on d = 1e20 at s = 500) carries a
    // tolerance above 1 there, and was read as a Jordan block on the unit circle: "stable to
    // 449.9" on d = 1e20, 4.5e7 on d = 1e10, 6.6e8 on d = 1e8.
    for d in ["3", "1e4", "1e8", "1e10", "1e20", "1e40"] {
        let v = run(&[
            "limits",
            "-e",
            "oscillator",
            "--d",
            d,
            "-m",
            "bdf2",
            "-f",
            "json",
        ]);
        let s = &v["results"][0]["stability"];
        assert_eq!(s["kind"], "unconditional", "d = {d}: {s}");
        assert_eq!(s["theory_rho_inf"].as_f64(), Some(0.0), "d = {d}: {s}");
        let r = s["rho_inf"].as_f64().unwrap();
        assert!(r.abs() < 1e-5, "d = {d}: rho_inf {r}");
    }
}
