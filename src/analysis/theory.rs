//! Closed-form limits from the literature, shown beside the measured ones and labelled as
//! theory. Nothing here is used to produce a measured value; tests compare the two.
//!
//! On the negative real axis (damping `a = -D v`, scaled by D; real `lambda < 0`, scaled by
//! |lambda|) a Runge-Kutta method with stability polynomial R is stable while |R(-s)| <= 1 and
//! monotone while 0 <= R(-s) <= 1; on the imaginary axis (spring `a = -K x`, scaled by
//! sqrt(K)) it is stable while |R(i s)| <= 1 (Hairer and Wanner, *Solving ODEs II*, IV.2).
//! The partitioned schemes' values are the notes' (slides 22, 24, 25).

use crate::equations::AnyEquation;

/// Which axis of the scaled-step plane an equation tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    NegativeReal,
    Imaginary,
}

pub fn axis(eq: &AnyEquation) -> Option<Axis> {
    match eq {
        AnyEquation::Scalar(s) if s.lambda.im == 0.0 && s.lambda.re < 0.0 => {
            Some(Axis::NegativeReal)
        }
        AnyEquation::Scalar(s) if s.lambda.re == 0.0 && s.lambda.im != 0.0 => Some(Axis::Imaginary),
        AnyEquation::Oscillator(o) if o.k == 0.0 => Some(Axis::NegativeReal),
        AnyEquation::Oscillator(o) if o.d == 0.0 => Some(Axis::Imaginary),
        _ => None,
    }
}

/// A limit as theory states it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Theory {
    Unconditional,
    Never,
    Scaled(f64),
}

/// Real root of `1 + z + z^2/2 + z^3/6 = 0` (Kutta's RK3 and TVD-RK3 turn negative).
pub const RK3_MONOTONE: f64 = 1.596_071_637_983_321_5;
/// `R(-s) = -1` for the third-order methods.
pub const RK3_REAL: f64 = 2.512_745_326_618_328_6;
/// `R(-s) = 1` ... the classic RK4's negative-real-axis limit.
pub const RK4_REAL: f64 = 2.785_293_563_405_282;

/// The theory value of a method's stability limit on an equation, if known.
pub fn stability(method: &str, eq: &AnyEquation) -> Option<Theory> {
    use Theory::*;
    let sqrt3 = 3f64.sqrt();
    let rk4_imag = 2.0 * 2f64.sqrt();
    Some(match (axis(eq)?, method) {
        (Axis::NegativeReal, "forward-euler" | "midpoint" | "heun") => Scaled(2.0),
        (Axis::NegativeReal, "rk3" | "tvd-rk3") => Scaled(RK3_REAL),
        (Axis::NegativeReal, "rk4") => Scaled(RK4_REAL),
        (
            Axis::NegativeReal,
            "symplectic-euler" | "symplectic-euler-xv" | "staggered-euler" | "common-explicit",
        ) => Scaled(2.0),
        (Axis::Imaginary, "forward-euler" | "midpoint" | "heun" | "common-explicit") => Never,
        (Axis::Imaginary, "rk3" | "tvd-rk3") => Scaled(sqrt3),
        (Axis::Imaginary, "rk4") => Scaled(rk4_imag),
        (Axis::Imaginary, "symplectic-euler" | "symplectic-euler-xv" | "staggered-euler") => {
            Scaled(2.0)
        }
        (
            _,
            "backward-euler"
            | "trapezoidal"
            | "implicit-midpoint"
            | "implicit-compromise"
            | "newmark",
        ) => Unconditional,
        _ => return None,
    })
}

/// The theory value of a method's monotonicity limit on the negative real axis, if known.
pub fn monotonicity(method: &str, eq: &AnyEquation) -> Option<Theory> {
    use Theory::*;
    if axis(eq)? != Axis::NegativeReal {
        return None;
    }
    Some(match method {
        "forward-euler"
        | "symplectic-euler"
        | "symplectic-euler-xv"
        | "staggered-euler"
        | "common-explicit" => Scaled(1.0),
        // 1 - s + s^2/2 > 0 for all s: monotone up to the stability limit.
        "midpoint" | "heun" => Scaled(2.0),
        "rk3" | "tvd-rk3" => Scaled(RK3_MONOTONE),
        // Even-degree truncated exponential: positive, so monotone up to stability.
        "rk4" => Scaled(RK4_REAL),
        "trapezoidal" | "implicit-midpoint" => Scaled(2.0),
        "backward-euler" | "implicit-compromise" => Unconditional,
        _ => return None,
    })
}
