//! Overshoot (Hilber & Hughes 1978; Krenk 2006): how far the first steps of a method exceed
//! the exact solution's amplitude at large steps. On the undamped unit spring from `x0 = 1,
//! v0 = 0`, ten steps at scaled steps `Omega = dt sqrt(K)` of 10, 100 and 1000, measured by
//! running the method's own stepper (from its own start: the equation's acceleration for the
//! schemes that carry it) in double-double: `x = max over n = 1..10 of |x_n|`,
//! `v = max over n = 1..10 of |v_n| / sqrt(K)`; the exact solution keeps both <= 1. The spring
//! of stiffness K at `dt = Omega / sqrt(K)` gives the same figures (the scaled problem is the
//! unit spring), so they are those of a system's stiffest mode too.

use serde::Serialize;

use crate::equations::{Equation, ModeKind};
use crate::error::Result;
use crate::methods::{Counts, Method, Stepper};
use crate::num::field as num;
use crate::real::{Dd, Real};
use crate::{with_equation, with_stepper};

/// The scaled steps of the overshoot figure.
pub const OVERSHOOT_SCALED: [f64; 3] = [10.0, 100.0, 1000.0];
/// Steps of each overshoot run.
pub const OVERSHOOT_STEPS: usize = 10;

/// The overshoot at one scaled step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Overshoot {
    #[serde(serialize_with = "num::f64")]
    pub scaled_dt: f64,
    /// `max |x_n|`, n = 1..10, from `x0 = 1`.
    #[serde(serialize_with = "num::f64")]
    pub x: f64,
    /// `max |v_n| / sqrt(K)`.
    #[serde(serialize_with = "num::f64")]
    pub v: f64,
}

/// The overshoot figure of a second-order method (claimed order 2); None for the others.
/// A step that cannot be taken gives NaN.
pub fn overshoot(method: &Method) -> Result<Option<Vec<Overshoot>>> {
    if method.order != Some(2) {
        return Ok(None);
    }
    let eq = ModeKind::Second { k: 1.0, d: 0.0 }.equation();
    let mut out = Vec::with_capacity(OVERSHOOT_SCALED.len());
    for s in OVERSHOOT_SCALED {
        let o = with_equation!(&eq, e => {
            let st = method.stepper::<_, Dd>(e)?;
            with_stepper!(st, st => run(e, &mut st, s))
        });
        out.push(o);
    }
    Ok(Some(out))
}

/// Ten steps of `h` from `x0 = 1, v0 = 0` on the unit spring.
fn run<E: Equation, S: Stepper<E, Dd>>(eq: &E, st: &mut S, h: f64) -> Overshoot {
    let failed = Overshoot {
        scaled_dt: h,
        x: f64::NAN,
        v: f64::NAN,
    };
    let mut counts = Counts::default();
    if eq.nx() != 1 || st.prepare(eq, h, &mut counts).is_err() {
        return failed;
    }
    let mut z = st.new_state(eq);
    let (mut x, mut v) = ([Dd::one()], [Dd::zero()]);
    st.start(eq, 0.0, &x, &v, &mut z, &mut counts);
    let (mut xm, mut vm) = (0.0f64, 0.0f64);
    for n in 0..OVERSHOOT_STEPS {
        if st.step(eq, n as f64 * h, &mut z, &mut counts).is_err() {
            return failed;
        }
        st.observe(&z, &mut x, &mut v);
        xm = xm.max(x[0].to_f64().abs());
        vm = vm.max(v[0].to_f64().abs());
    }
    Overshoot {
        scaled_dt: h,
        x: xm,
        v: vm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::MethodOptions;

    fn m(name: &str) -> Method {
        Method::from_name(name, &MethodOptions::default()).unwrap()
    }

    #[test]
    fn the_trapezoidal_rule_keeps_the_amplitude() {
        // Newmark(1/4, 1/2) is norm-preserving on (x, v/sqrt(K)) for the spring: no overshoot,
        // with x^2 + v^2 = 1 at every step.
        let o = overshoot(&m("newmark")).unwrap().unwrap();
        for p in &o {
            assert!(p.x <= 1.0 + 1e-12 && p.v <= 1.0 + 1e-12, "{p:?}");
            assert!(p.x.max(p.v) >= 0.7, "{p:?}");
        }
        assert!(overshoot(&m("rk4")).unwrap().is_none());
    }
}
