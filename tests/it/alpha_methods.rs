//! The generalized-alpha family (issue 17): generalized-alpha, hht-alpha, wbz-alpha and the
//! central difference, measured by teq (the one-step map probed through each method's own
//! stepper) against amplification matrices written here from the defining formulas (Chung &
//! Hulbert 1993) and evaluated in a double-double arithmetic of this file's own, so that
//! neither the matrix nor its eigenvalues come from the code under test.

use serde_json::Value;

use super::teq;

/// A double-double number `hi + lo` (Dekker; Knuth's two-sum, the fused two-product).
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub(super) struct D(pub(super) f64, pub(super) f64);

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

impl D {
    pub(super) fn n(v: f64) -> D {
        D(v, 0.0)
    }
    fn norm(hi: f64, lo: f64) -> D {
        let s = hi + lo;
        D(s, lo - (s - hi))
    }
    pub(super) fn f(self) -> f64 {
        self.0 + self.1
    }
    pub(super) fn add(self, b: D) -> D {
        let (s, e) = two_sum(self.0, b.0);
        let (t, f) = two_sum(self.1, b.1);
        let (s, e) = {
            let e = e + t;
            let r = D::norm(s, e);
            (r.0, r.1 + f)
        };
        D::norm(s, e)
    }
    pub(super) fn neg(self) -> D {
        D(-self.0, -self.1)
    }
    pub(super) fn sub(self, b: D) -> D {
        self.add(b.neg())
    }
    pub(super) fn mul(self, b: D) -> D {
        let p = self.0 * b.0;
        let e = self.0.mul_add(b.0, -p);
        D::norm(p, e + (self.0 * b.1 + self.1 * b.0))
    }
    pub(super) fn div(self, b: D) -> D {
        let q1 = self.0 / b.0;
        let r = self.sub(b.mul(D::n(q1)));
        let q2 = r.0 / b.0;
        let r = r.sub(b.mul(D::n(q2)));
        let q3 = r.0 / b.0;
        D::norm(q1, q2).add(D::n(q3))
    }
    pub(super) fn sqrt(self) -> D {
        if self.0 <= 0.0 {
            return D::n(0.0);
        }
        let x = D::n(self.0.sqrt());
        // One Newton step from the f64 root: x + (a - x^2) / (2x).
        x.add(self.sub(x.mul(x)).div(x.add(x)))
    }
    pub(super) fn abs(self) -> D {
        if self.0 < 0.0 { self.neg() } else { self }
    }
}

/// The four coefficients `[alpha_m, alpha_f, beta, gamma]` of a member, in double-double.
#[derive(Clone, Copy, Debug)]
enum Member {
    Gen(f64),
    Hht(f64),
    HhtAlpha(f64),
    Wbz(f64),
    Four([f64; 4]),
    Central,
}

impl Member {
    fn name(self) -> String {
        match self {
            Member::Gen(r) => format!("generalized-alpha(rho_inf={r})"),
            Member::Hht(r) => format!("hht-alpha(rho_inf={r})"),
            Member::HhtAlpha(a) => format!("hht-alpha(alpha={a})"),
            Member::Wbz(r) => format!("wbz-alpha(rho_inf={r})"),
            Member::Four([a, b, c, d]) => {
                format!("generalized-alpha(alpha_m={a},alpha_f={b},beta={c},gamma={d})")
            }
            Member::Central => "central-difference".into(),
        }
    }
    fn coefficients(self) -> [D; 4] {
        let (one, half, q) = (D::n(1.0), D::n(0.5), D::n(0.25));
        let hht = |af: D| {
            let s = one.add(af);
            [D::n(0.0), af, q.mul(s).mul(s), half.add(af)]
        };
        match self {
            Member::Gen(r) => {
                let r = D::n(r);
                let am = r.add(r).sub(one).div(r.add(one));
                let af = r.div(r.add(one));
                let s = one.sub(am).add(af);
                [am, af, q.mul(s).mul(s), half.sub(am).add(af)]
            }
            Member::Hht(r) => {
                let r = D::n(r);
                hht(one.sub(r).div(one.add(r)))
            }
            Member::HhtAlpha(a) => hht(D::n(-a)),
            Member::Wbz(r) => {
                let r = D::n(r);
                let am = r.sub(one).div(r.add(one));
                let s = one.sub(am);
                [am, D::n(0.0), q.mul(s).mul(s), half.sub(am)]
            }
            Member::Four(c) => c.map(D::n),
            Member::Central => [D::n(0.0), D::n(0.0), D::n(0.0), half],
        }
    }
}

/// The amplification matrix on `(x, h v, h^2 a)` for `a = -x - 2 zeta v` (unit frequency) at
/// scaled step `w`, row-major: `A y_n = B y_{n+1}` solved for the three unknowns. The balance
/// `(1 - am) a1 + am a0 + 2 zeta ((1 - af) v1 + af v0) + (1 - af) x1 + af x0 = 0` in these
/// variables is `(1 - am) w1 + am w0 + 2 zeta W ((1 - af) u1 + af u0) + W^2 ((1 - af) x1 + af x0)
/// = 0`, with `u = h v`, `w = h^2 a` and Newmark's `x1 = x0 + u0 + (1/2 - b) w0 + b w1`,
/// `u1 = u0 + (1 - g) w0 + g w1`.
fn amplification(m: Member, w: f64, zeta: f64) -> [[D; 3]; 3] {
    let [am, af, b, g] = m.coefficients();
    let (one, half) = (D::n(1.0), D::n(0.5));
    let (w, z2) = (D::n(w), D::n(2.0 * zeta));
    let w2 = w.mul(w);
    let f = one.sub(af);
    let cd = z2.mul(w);
    // Substituting x1 and u1: the w1 coefficient and the right-hand side on (x0, u0, w0).
    let den = one.sub(am).add(w2.mul(f).mul(b)).add(cd.mul(f).mul(g));
    let rhs = [
        w2.mul(f).add(w2.mul(af)),
        w2.mul(f).add(cd.mul(f)).add(cd.mul(af)),
        am.add(w2.mul(f).mul(half.sub(b)))
            .add(cd.mul(f).mul(one.sub(g))),
    ];
    let ra = rhs.map(|r| r.neg().div(den));
    let rx = [
        one.add(b.mul(ra[0])),
        one.add(b.mul(ra[1])),
        half.sub(b).add(b.mul(ra[2])),
    ];
    let ru = [
        g.mul(ra[0]),
        one.add(g.mul(ra[1])),
        one.sub(g).add(g.mul(ra[2])),
    ];
    [rx, ru, ra]
}

/// Eigenvalues of a 3 x 3 matrix: the real root of the characteristic polynomial by Newton's
/// iteration in double-double from bisection, and the deflated quadratic's pair. Returns
/// `(real root, pair as (re, im) or two reals, |pair|^2 - 1 when complex)`.
struct Eig {
    real: D,
    pair: Result<(D, D), (D, D)>,
}

fn eig3(a: [[D; 3]; 3]) -> Eig {
    let c1 = a[0][0].add(a[1][1]).add(a[2][2]);
    let minor = |i: usize, j: usize| a[i][i].mul(a[j][j]).sub(a[i][j].mul(a[j][i]));
    let c2 = minor(0, 1).add(minor(0, 2)).add(minor(1, 2));
    let det = a[0][0]
        .mul(a[1][1].mul(a[2][2]).sub(a[1][2].mul(a[2][1])))
        .sub(a[0][1].mul(a[1][0].mul(a[2][2]).sub(a[1][2].mul(a[2][0]))))
        .add(a[0][2].mul(a[1][0].mul(a[2][1]).sub(a[1][1].mul(a[2][0]))));
    let p = |x: D| x.sub(c1).mul(x).add(c2).mul(x).sub(det);
    // Bisection on a bracket of a real root, then Newton.
    let bound = 1.0 + c1.f().abs() + c2.f().abs() + det.f().abs();
    let (mut lo, mut hi) = (D::n(-bound), D::n(bound));
    for _ in 0..200 {
        let mid = lo.add(hi).mul(D::n(0.5));
        if p(mid).f() < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let r = lo.add(hi).mul(D::n(0.5));
    let q1 = c1.sub(r);
    let q2 = c2.sub(r.mul(q1));
    let disc = q1.mul(q1).sub(D::n(4.0).mul(q2));
    let half = D::n(0.5);
    let pair = if disc.f() < 0.0 {
        Ok((q1.mul(half), disc.neg().sqrt().mul(half)))
    } else {
        let s = disc.sqrt();
        Err((q1.add(s).mul(half), q1.sub(s).mul(half)))
    };
    Eig { real: r, pair }
}

impl Eig {
    fn radius(&self) -> f64 {
        let pair = match self.pair {
            Ok((re, im)) => re.mul(re).add(im.mul(im)).sqrt().f(),
            Err((a, b)) => a.abs().f().max(b.abs().f()),
        };
        pair.max(self.real.abs().f())
    }
    /// `-ln|mu| / arg mu` and `w_d / arg mu - 1` of the oscillating eigenvalue, for the damped
    /// frequency `w_d = w sqrt(1 - zeta^2)`.
    fn damping(&self, w: f64, zeta: f64) -> Option<(f64, f64)> {
        let (re, im) = self.pair.ok()?;
        let m2m1 = re.mul(re).add(im.mul(im)).sub(D::n(1.0)).f();
        let arg = im.f().atan2(re.f());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        Some((-0.5 * m2m1.ln_1p() / arg, wd / arg - 1.0))
    }
}

fn run(args: &[&str]) -> Value {
    let out = teq().args(args).assert().success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

const MEMBERS: [Member; 12] = [
    Member::Gen(0.0),
    Member::Gen(0.3),
    Member::Gen(0.5),
    Member::Gen(0.8),
    Member::Gen(0.95),
    Member::Gen(1.0),
    Member::Hht(0.5),
    Member::Hht(0.7),
    Member::HhtAlpha(-0.05),
    Member::Wbz(0.0),
    Member::Wbz(0.6),
    Member::Central,
];

#[test]
fn spectral_radius_damping_ratio_and_period_error_match_the_amplification_matrix() {
    for zeta in [0.0, 0.1] {
        for m in MEMBERS {
            let name = m.name();
            for w in [0.05, 0.3, 1.0, 1.7, 3.0, 10.0, 100.0] {
                if matches!(m, Member::Central) && w >= 2.0 {
                    continue;
                }
                let (eq, k, d) = ("oscillator", 1.0f64, 2.0 * zeta);
                let dt = format!("{w}");
                let v = run(&[
                    "limits",
                    "-e",
                    eq,
                    "--k",
                    &k.to_string(),
                    "--d",
                    &d.to_string(),
                    "-m",
                    &name,
                    "--dt",
                    &dt,
                    "-f",
                    "json",
                ]);
                let r = &v["results"][0];
                let e = eig3(amplification(m, w, zeta));
                let damp = &r["damping"];
                let rho = damp["spectral_radius"].as_f64().unwrap();
                assert!(
                    rel(rho, e.radius()) < 1e-12,
                    "{name} zeta {zeta} at {w}: radius {rho} vs {}",
                    e.radius()
                );
                match e.damping(w, zeta) {
                    Some((xi, pe)) => {
                        let xi_t = damp["damping_ratio"].as_f64().unwrap();
                        let pe_t = damp["period_error"].as_f64().unwrap();
                        assert!(
                            (xi_t - xi).abs() < 1e-12 * (1.0 + xi.abs()),
                            "{name} zeta {zeta} at {w}: xi {xi_t} vs {xi}"
                        );
                        assert!(
                            (pe_t - pe).abs() < 1e-10 * (1.0 + pe.abs()),
                            "{name} zeta {zeta} at {w}: period error {pe_t} vs {pe}"
                        );
                    }
                    None => assert!(damp["damping_ratio"].is_null(), "{name} at {w}: {damp}"),
                }
            }
        }
    }
}

#[test]
fn rho_inf_is_the_limit_of_the_spectral_radius() {
    // The closed form of the limit: the spectral radius of the amplification matrix at a step
    // so large that it is within 1e-12 of its limit (it approaches as s^(-2/3): s = 1e20).
    for m in MEMBERS {
        if matches!(m, Member::Central) {
            continue;
        }
        let name = m.name();
        let v = run(&["limits", "-e", "spring", "-m", &name, "-f", "json"]);
        let s = &v["results"][0]["stability"];
        assert_eq!(s["kind"], "unconditional", "{name}: {s}");
        let measured = s["rho_inf"].as_f64().unwrap();
        let limit = eig3(amplification(m, 1e20, 0.0)).radius();
        assert!(
            (measured - limit).abs() < 1e-7,
            "{name}: rho_inf {measured} vs the limit {limit}"
        );
        let theory = s["theory_rho_inf"].as_f64().unwrap();
        assert!((theory - limit).abs() < 1e-9, "{name}: theory {theory}");
        // rho_inf is the family's parameter where it is given.
        if let Member::Gen(r) | Member::Hht(r) | Member::Wbz(r) = m {
            assert!((measured - r).abs() < 1e-7, "{name}: {measured}");
        }
    }
}

#[test]
fn the_central_difference_is_stable_to_omega_2() {
    let v = run(&[
        "limits",
        "-e",
        "spring",
        "-m",
        "central-difference",
        "-f",
        "json",
    ]);
    let s = &v["results"][0]["stability"];
    assert_eq!(s["kind"], "conditional", "{s}");
    assert!((s["scaled"].as_f64().unwrap() - 2.0).abs() < 1e-8, "{s}");
}

#[test]
fn explicit_parameters_outside_the_theory_are_accepted_and_said_so() {
    // alpha_m > alpha_f: not unconditionally stable; gamma off 1/2 - alpha_m + alpha_f: first
    // order. Both are accepted, with a warning and the theory's verdict in the note.
    let name = "generalized-alpha(alpha_m=0.3,alpha_f=0.1,beta=0.25,gamma=0.6)";
    let out = teq()
        .args(["limits", "-e", "spring", "-m", name, "-f", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not unconditionally stable"), "{err}");
    assert!(err.contains("first order"), "{err}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["results"][0]["stability"];
    assert_eq!(v["results"][0]["method"], name);
    assert_ne!(s["kind"], "unconditional", "{s}");
    assert!(
        s["note"]
            .as_str()
            .unwrap()
            .contains("not unconditionally stable"),
        "{s}"
    );
    // The measured limit is where the amplification matrix's radius passes 1.
    let lim = s["scaled"].as_f64().unwrap();
    let m = Member::Four([0.3, 0.1, 0.25, 0.6]);
    assert!(eig3(amplification(m, lim * 0.999, 0.0)).radius() <= 1.0 + 1e-12);
    assert!(eig3(amplification(m, lim * 1.001, 0.0)).radius() > 1.0);
}

#[test]
fn every_member_is_second_order_on_the_spring_damping_and_oscillator() {
    let methods =
        "generalized-alpha,generalized-alpha(rho_inf=0.5),hht-alpha,wbz-alpha,central-difference";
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

#[test]
fn names_read_back_and_aliases_resolve() {
    let v = run(&[
        "limits",
        "-e",
        "spring",
        "-m",
        "chung-hulbert(rho_inf=0.5),gen-alpha,hht(alpha=-0.1),bossak(rho_inf=0.9),wbz,hht-alpha(rho_inf=0.8)",
        "-f",
        "json",
    ]);
    let names: Vec<&str> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "generalized-alpha(rho_inf=0.5)",
            "generalized-alpha",
            "hht-alpha(alpha=-0.1)",
            "wbz-alpha(rho_inf=0.9)",
            "wbz-alpha",
            "hht-alpha"
        ]
    );
    for (i, n) in names.iter().enumerate() {
        let again = run(&["limits", "-e", "spring", "-m", n, "-f", "json"]);
        assert_eq!(again["results"][0], v["results"][i], "{n}");
    }
}

#[test]
fn a_parameter_out_of_range_names_the_method_the_parameter_and_the_range() {
    for (m, has) in [
        (
            "generalized-alpha(rho_inf=1.5)",
            &["generalized-alpha", "rho_inf", "[0, 1]"][..],
        ),
        ("generalized-alpha(rho_inf=-0.1)", &["rho_inf", "[0, 1]"]),
        (
            "hht-alpha(rho_inf=0.3)",
            &["hht-alpha", "rho_inf", "[1/2, 1]"],
        ),
        ("hht-alpha(alpha=0.1)", &["hht-alpha", "alpha", "[-1/3, 0]"]),
        (
            "hht-alpha(alpha=-0.1,rho_inf=0.9)",
            &["hht-alpha", "not both"],
        ),
        ("wbz-alpha(rho_inf=2)", &["wbz-alpha", "rho_inf", "[0, 1]"]),
        ("wbz-alpha(alpha_m=0.1)", &["wbz-alpha", "'alpha_m'"]),
        ("generalized-alpha(alpha_m=0.1)", &["all four"]),
        (
            "generalized-alpha(rho_inf=0.5,alpha_m=0.1,alpha_f=0.2,beta=0.3,gamma=0.6)",
            &["all four"],
        ),
        (
            "generalized-alpha(alpha_m=1,alpha_f=0.2,beta=0.3,gamma=0.6)",
            &["alpha_m", "[-1, 1)"],
        ),
        (
            "generalized-alpha(alpha_m=0,alpha_f=-0.1,beta=0.3,gamma=0.6)",
            &["alpha_f", "[0, 1]"],
        ),
        (
            "generalized-alpha(alpha_m=0,alpha_f=0.1,beta=-1,gamma=0.6)",
            &["beta"],
        ),
        ("generalized-alpha(rho_inf=nan)", &["rho_inf"]),
        (
            "central-difference(beta=0)",
            &["central-difference", "no parameters"],
        ),
    ] {
        crate::method_refused(m, has);
    }
}

#[test]
fn overshoot_matches_powers_of_the_amplification_matrix() {
    // x_n and v_n are the first two entries of A^n (1, 0, -Omega^2) on (x, h v, h^2 a): the
    // start from x0 = 1, v0 = 0 with the equation's acceleration a0 = -1.
    let mut cases: Vec<(String, Member)> = MEMBERS.iter().map(|m| (m.name(), *m)).collect();
    cases.push(("newmark".into(), Member::Four([0.0, 0.0, 0.25, 0.5])));
    cases.push((
        "generalized-alpha(alpha_m=0.1,alpha_f=0.3,beta=0.4,gamma=0.7)".into(),
        Member::Four([0.1, 0.3, 0.4, 0.7]),
    ));
    for (name, m) in cases {
        let v = run(&[
            "limits", "-e", "spring", "--k", "4", "-m", &name, "-f", "json",
        ]);
        let o = v["results"][0]["overshoot"].as_array().unwrap();
        assert_eq!(o.len(), 3, "{name}: {o:?}");
        for (i, w) in [10.0f64, 100.0, 1000.0].into_iter().enumerate() {
            let a = amplification(m, w, 0.0);
            let mut y = [D::n(1.0), D::n(0.0), D::n(-w * w)];
            let (mut xm, mut vm) = (0.0f64, 0.0f64);
            for _ in 0..10 {
                let mut next = [D::n(0.0); 3];
                for (r, nr) in next.iter_mut().enumerate() {
                    for (c, yc) in y.iter().enumerate() {
                        *nr = nr.add(a[r][c].mul(*yc));
                    }
                }
                y = next;
                xm = xm.max(y[0].abs().f());
                vm = vm.max(y[1].abs().f() / w);
            }
            assert_eq!(o[i]["scaled_dt"].as_f64(), Some(w), "{name}");
            let (x, vv) = (o[i]["x"].as_f64().unwrap(), o[i]["v"].as_f64().unwrap());
            assert!(rel(x, xm) < 1e-10, "{name} at {w}: x {x} vs {xm}");
            assert!(rel(vv, vm) < 1e-10, "{name} at {w}: v {vv} vs {vm}");
        }
    }
    // A first-order method has no overshoot figure.
    let v = run(&[
        "limits",
        "-e",
        "spring",
        "-m",
        "symplectic-euler",
        "-f",
        "json",
    ]);
    assert!(v["results"][0].get("overshoot").is_none(), "{v}");
}

#[test]
fn rho_inf_on_a_damper_is_the_limit_of_its_velocity_and_acceleration() {
    // a = -v: as h -> infinity the balance forces (1 - af) v1 + af v0 = 0 and Newmark's
    // velocity update g (h a1) = v1 - v0 - (1 - g) (h a0): eigenvalues -af/(1 - af) and
    // -(1 - g)/g beside the position's 1; they are distinct, so the radius approaches as 1/s.
    for m in [
        Member::Gen(0.5),
        Member::Gen(0.8),
        Member::Hht(0.6),
        Member::Wbz(0.3),
        Member::Wbz(0.0),
    ] {
        let [_, af, _, g] = m.coefficients();
        let one = D::n(1.0);
        let expect = af
            .div(one.sub(af))
            .abs()
            .f()
            .max(one.sub(g).div(g).abs().f());
        let name = m.name();
        let v = run(&["limits", "-e", "damping", "-m", &name, "-f", "json"]);
        let s = &v["results"][0]["stability"];
        let measured = s["rho_inf"].as_f64().unwrap();
        assert!(
            (measured - expect).abs() < 1e-7,
            "{name}: rho_inf {measured} vs {expect}"
        );
        let theory = s["theory_rho_inf"].as_f64().unwrap();
        assert!((theory - expect).abs() < 1e-12, "{name}: theory {theory}");
    }
}
