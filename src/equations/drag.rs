//! Quadratic drag `a = -c v |v|`: the one nonlinear test equation.

use crate::num::Num;
use serde_json::json;

use super::catalogue::{V0, X0, representable};
use super::{
    AnyEquation, Block, Check, Default, Description, Equation, EquationSummary, Flag, Kind,
    Monitor, Param, Spectral, Values, params,
};
use crate::dim::Fixed;
use crate::error::Result;
use crate::error::StepError;
use crate::linalg::SmallFactor;
use crate::real::Real;

/// `--c`: the drag coefficient.
pub static C: Flag = Flag {
    name: "c",
    kind: Kind::Real,
    help: "Quadratic drag coefficient c",
    note: None,
    value_name: "C",
};

static PARAMS: [Param; 3] = [
    Param {
        flag: &C,
        default: Default::Number(1.0),
        meaning: "drag coefficient",
        check: Check::Positive,
    },
    Param {
        flag: &X0,
        default: Default::Number(1.0),
        meaning: "initial position",
        check: Check::Finite,
    },
    Param {
        flag: &V0,
        default: Default::Number(1.0),
        meaning: "initial velocity",
        check: Check::Finite,
    },
];

/// `-e drag`.
pub static DRAG: Description = Description {
    name: "drag",
    aliases: &[],
    formula: "a = -c v |v| (nonlinear quadratic drag)",
    order: 2,
    params: &PARAMS,
    rate: "c |v0|",
    scaled_label: "dt·c·v0",
    plane: None,
    one_dof: true,
    build,
};

fn build(v: &Values) -> Result<AnyEquation> {
    let [pc, px0, pv0] = &PARAMS;
    let x0 = v.real(px0)?;
    let c = v.real(pc)?;
    let v0 = v.real(pv0)?;
    representable(&pc.flag.long(), c, c, "c")?;
    representable(&pv0.flag.long(), v0, c * v0.abs(), "c |v0|")?;
    Ok(AnyEquation::Drag(Drag { c, x0, v0 }))
}

/// `a = -c v |v|` with exact solution `v(t) = v0 / (1 + c |v0| t)` and
/// `x(t) = x0 + sign(v0) ln(1 + c |v0| t) / c`.
///
/// Its Jacobian `da/dv = -2 c |v|` changes along the solution, so implicit methods iterate
/// Newton to a tolerance; the velocity decays without changing sign, so it also measures
/// nonlinear monotonicity (the notes' remark that TVD-RK3 is fine whenever Forward Euler is).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drag {
    pub c: f64,
    pub x0: f64,
    pub v0: f64,
}

impl Equation for Drag {
    type Dim = Fixed<2>;
    type Factor<T: Real> = SmallFactor<T, 1>;

    fn dim(&self) -> Fixed<2> {
        Fixed
    }
    fn nx(&self) -> usize {
        1
    }
    fn is_linear(&self) -> bool {
        false
    }
    #[inline(always)]
    fn accel<T: Real>(&self, _t: f64, _x: &[T], v: &[T], out: &mut [T]) {
        out[0] = -T::from_f64(self.c) * v[0] * v[0].abs();
    }
    fn new_factor<T: Real>(&self, stages: usize) -> SmallFactor<T, 1> {
        SmallFactor::new(stages)
    }
    fn factor<T: Real>(
        &self,
        f: &mut SmallFactor<T, 1>,
        _hcx: &[T],
        hcv: &[T],
        at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError> {
        let s = f.n();
        // Row i of the stage matrix: delta_ij - h Cv_ij dF/dv(V_i), with dF/dv = -2 c |V_i|
        // (what `stage_matrix` builds, written out so that a Newton iteration allocates nothing).
        let two_c = T::from_f64(2.0 * self.c);
        f.factor_with(|m| {
            for i in 0..s {
                let fv = -two_c * at.map_or(T::zero(), |(_, v)| v[i]).abs();
                for j in 0..s {
                    let identity = if i == j { T::one() } else { T::zero() };
                    m[i * s + j] = identity - hcv[i * s + j] * fv;
                }
            }
        })
        .map_err(|_| StepError::Singular)
    }
    fn initial(&self, x: &mut [f64], v: &mut [f64]) {
        x[0] = self.x0;
        v[0] = self.v0;
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        let s = self.c * self.v0.abs() * t;
        v[0] = self.v0 / (1.0 + s);
        x[0] = self.x0 + self.v0.signum() * s.ln_1p() / self.c;
    }
    fn amplitude(&self, _x: &[f64], v: &[f64]) -> f64 {
        v[0].abs()
    }
    fn monitor(&self) -> Option<Monitor> {
        (self.v0 != 0.0).then_some(Monitor {
            block: Block::V,
            index: 0,
        })
    }
    fn monitor_scale(&self, h: f64, _x: &[f64], v: &[f64]) -> f64 {
        v[0].abs() * (1.0 + h * self.c * v[0].abs())
    }
    fn bounded(&self) -> bool {
        true
    }
    fn damped(&self) -> bool {
        true
    }
    fn spectral(&self) -> Spectral {
        Spectral::Nonlinear
    }
    fn summary(&self) -> EquationSummary {
        let rate = self.c * self.v0.abs();
        EquationSummary {
            name: "drag",
            description: format!(
                "drag a = -c v|v|, c = {}, x0 = {}, v0 = {}",
                Num(self.c),
                Num(self.x0),
                Num(self.v0)
            ),
            parameters: params(&[
                ("c", json!(self.c)),
                ("x0", json!(self.x0)),
                ("v0", json!(self.v0)),
            ]),
            dof: 1,
            first_order: false,
            rate: (rate > 0.0 && rate.is_finite()).then_some(rate),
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
            &Drag {
                c: 0.5,
                x0: 1.0,
                v0: 2.0,
            },
            &[0.0, 0.3, 5.0],
        );
        assert_satisfies(
            &Drag {
                c: 2.0,
                x0: 0.0,
                v0: -1.5,
            },
            &[0.0, 0.3, 5.0],
        );
    }
}
