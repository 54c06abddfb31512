//! Constant acceleration `a = g` (cs533d slide 10): gravity dominating the force.

use crate::num::Num;
use serde_json::json;

use super::catalogue::{V0, X0};
use super::{
    AnyEquation, Check, Default, Description, Equation, EquationSummary, Flag, Kind, Monitor,
    Param, Spectral, Values, params,
};
use crate::dim::Fixed;
use crate::error::Result;
use crate::error::StepError;
use crate::linalg::{SmallFactor, stage_matrix};
use crate::real::Real;

/// `--g`: the acceleration.
pub static G: Flag = Flag {
    name: "g",
    kind: Kind::Real,
    help: "Constant acceleration g",
    note: None,
    value_name: "G",
};

static PARAMS: [Param; 3] = [
    Param {
        flag: &G,
        default: Default::Number(-9.81),
        meaning: "acceleration",
        check: Check::Finite,
    },
    Param {
        flag: &X0,
        default: Default::Number(1.0),
        meaning: "initial position",
        check: Check::Finite,
    },
    Param {
        flag: &V0,
        default: Default::Number(0.0),
        meaning: "initial velocity",
        check: Check::Finite,
    },
];

/// `-e constant`.
pub static CONSTANT: Description = Description {
    name: "constant",
    aliases: &[],
    formula: "a = g",
    order: 2,
    params: &PARAMS,
    rate: "none (scaled dt = dt)",
    scaled_label: "dt·rate",
    plane: None,
    one_dof: true,
    build,
};

fn build(v: &Values) -> Result<AnyEquation> {
    let [g, x0, v0] = &PARAMS;
    let x0 = v.real(x0)?;
    Ok(AnyEquation::Constant(Constant {
        g: v.real(g)?,
        x0,
        v0: v.real(v0)?,
    }))
}

/// `a = g` with exact solution `v = v0 + g t`, `x = x0 + v0 t + g t^2 / 2` (slide 10). A method
/// needs second-order accuracy in x to get the parabola right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant {
    pub g: f64,
    pub x0: f64,
    pub v0: f64,
}

impl Equation for Constant {
    type Dim = Fixed<2>;
    type Factor<T: Real> = SmallFactor<T, 1>;

    fn dim(&self) -> Fixed<2> {
        Fixed
    }
    fn nx(&self) -> usize {
        1
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel<T: Real>(&self, _t: f64, _x: &[T], _v: &[T], out: &mut [T]) {
        out[0] = T::from_f64(self.g);
    }
    fn new_factor<T: Real>(&self, stages: usize) -> SmallFactor<T, 1> {
        SmallFactor::new(stages)
    }
    fn factor<T: Real>(
        &self,
        f: &mut SmallFactor<T, 1>,
        hcx: &[T],
        hcv: &[T],
        _at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError> {
        let s = f.n();
        let zero = [T::zero()];
        let mut m = vec![T::zero(); s * s];
        stage_matrix(s, 1, None, &zero, &zero, false, hcx, hcv, &mut m);
        f.factor_from(&m).map_err(|_| StepError::Singular)
    }
    fn initial(&self, x: &mut [f64], v: &mut [f64]) {
        x[0] = self.x0;
        v[0] = self.v0;
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        x[0] = self.x0 + t * (self.v0 + 0.5 * self.g * t);
        v[0] = self.v0 + self.g * t;
    }
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64 {
        x[0].hypot(v[0])
    }
    fn monitor(&self) -> Option<Monitor> {
        None
    }
    fn monitor_scale(&self, _h: f64, _x: &[f64], _v: &[f64]) -> f64 {
        0.0
    }
    fn bounded(&self) -> bool {
        false
    }
    fn damped(&self) -> bool {
        false
    }
    fn spectral(&self) -> Spectral {
        Spectral::NotApplicable {
            reason: "the force does not depend on the state, so every method's one-step map is a shift with all eigenvalues 1 and no step is unstable; what matters is accuracy (teq order)".into(),
        }
    }
    fn summary(&self) -> EquationSummary {
        EquationSummary {
            name: "constant",
            description: format!(
                "constant a = g, g = {}, x0 = {}, v0 = {}",
                Num(self.g),
                Num(self.x0),
                Num(self.v0)
            ),
            parameters: params(&[
                ("g", json!(self.g)),
                ("x0", json!(self.x0)),
                ("v0", json!(self.v0)),
            ]),
            dof: 1,
            first_order: false,
            rate: None,
            period: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::tests::assert_satisfies;

    #[test]
    fn exact_solution_satisfies_equation() {
        assert_satisfies(
            &Constant {
                g: -9.81,
                x0: 1.0,
                v0: 2.0,
            },
            &[0.0, 0.7, 4.0],
        );
    }
}
