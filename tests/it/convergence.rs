//! Known answers on convergence: every method at its claimed order, and the methods the notes
//! call exact on constant acceleration exact to round-off.

use teq::analysis::order::{order_one, step_counts};
use teq::equations::{AnyEquation, Complex, Params};
use teq::methods::{Family, Method, MethodOptions, all_names};

fn eq(name: &str, p: Params) -> AnyEquation {
    AnyEquation::from_name(name, &p).unwrap()
}

fn methods() -> Vec<Method> {
    all_names()
        .into_iter()
        .map(|n| Method::from_name(n, &MethodOptions::default()).unwrap())
        .collect()
}

fn check(m: &Method, e: &AnyEquation, claimed: u32) {
    let t = 5.0;
    let counts = step_counts(t, 1e-3, 0.2, 12).unwrap();
    let r = order_one(m, e, t, &counts).unwrap();
    for (what, fit) in [("x", Some(&r.x)), ("v", r.v.as_ref())] {
        let Some(fit) = fit else { continue };
        let p = fit.order.unwrap_or_else(|| {
            panic!(
                "{} on {}: no {what} order fitted: {fit:?}",
                m.name,
                e.name()
            )
        });
        assert!(
            (p - claimed as f64).abs() <= 0.2,
            "{} on {}: {what} order {p}, claimed {claimed}; {fit:?}",
            m.name,
            e.describe()
        );
    }
}

#[test]
fn every_method_converges_at_its_claimed_order_on_the_spring() {
    let spring = eq(
        "spring",
        Params {
            k: Some(4.0),
            v0: Some(0.5),
            ..Params::default()
        },
    );
    for m in methods() {
        check(&m, &spring, m.order.unwrap());
    }
}

#[test]
fn every_method_converges_at_its_damped_order_on_the_oscillator() {
    let osc = eq(
        "oscillator",
        Params {
            k: Some(1.0),
            d: Some(0.5),
            v0: Some(0.3),
            ..Params::default()
        },
    );
    for m in methods() {
        check(&m, &osc, m.order_damped.unwrap());
    }
}

#[test]
fn runge_kutta_methods_converge_at_their_order_on_the_complex_scalar() {
    let scalar = eq(
        "scalar",
        Params {
            lambda: Some(Complex::new(-0.5, 2.0)),
            ..Params::default()
        },
    );
    for m in methods()
        .into_iter()
        .filter(|m| m.family() == Family::RungeKutta)
    {
        check(&m, &scalar, m.order.unwrap());
    }
}

#[test]
fn newmark_is_first_order_off_gamma_one_half() {
    let m = Method::from_name("newmark", &MethodOptions::newmark(0.3, 0.6)).unwrap();
    assert_eq!(m.order, Some(1));
    check(&m, &eq("spring", Params::default()), 1);
}

#[test]
fn exact_on_constant_acceleration_where_the_notes_say_so() {
    // Slides 16, 17, 22, 24, 25, 27: RK3/RK4, trapezoidal, staggered, common explicit and the
    // implicit compromise get the parabola right; Forward and Backward Euler and symplectic
    // Euler are first order in x. Every method gets v = v0 + g t exactly.
    let constant = eq(
        "constant",
        Params {
            g: Some(-9.81),
            v0: Some(3.0),
            ..Params::default()
        },
    );
    let exact = [
        "midpoint",
        "heun",
        "rk3",
        "tvd-rk3",
        "rk4",
        "trapezoidal",
        "implicit-midpoint",
        "staggered-euler",
        "common-explicit",
        "implicit-compromise",
        "newmark",
        "generalized-alpha",
        "hht-alpha",
        "wbz-alpha",
        "central-difference",
        "bdf2",
        "bathe",
    ];
    let first = [
        "forward-euler",
        "backward-euler",
        "symplectic-euler",
        "symplectic-euler-xv",
    ];
    let counts = step_counts(10.0, 1e-3, 0.5, 8).unwrap();
    for m in methods() {
        let r = order_one(&m, &constant, 10.0, &counts).unwrap();
        assert!(
            r.v.as_ref().unwrap().exact,
            "{}: v not exact: {:?}",
            m.name,
            r.points
        );
        if exact.contains(&m.name.as_str()) {
            assert!(r.x.exact, "{}: x not exact: {:?}", m.name, r.points);
        } else {
            assert!(
                first.contains(&m.name.as_str()),
                "{} not classified",
                m.name
            );
            assert!(
                !r.x.exact && (r.x.order.unwrap() - 1.0).abs() < 0.1,
                "{}: {:?}",
                m.name,
                r.x
            );
        }
    }
}
