//! Quadratic drag `a = -c v |v|`: the one nonlinear test equation.

use nalgebra::DMatrix;

use super::{Block, Equation};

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
    fn dim_x(&self) -> usize {
        1
    }
    fn dim_v(&self) -> usize {
        1
    }
    fn is_linear(&self) -> bool {
        false
    }
    #[inline(always)]
    fn accel(&self, _t: f64, _x: &[f64], v: &[f64], out: &mut [f64]) {
        out[0] = -self.c * v[0] * v[0].abs();
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        v: &[f64],
        jx: &mut DMatrix<f64>,
        jv: &mut DMatrix<f64>,
    ) {
        jx[(0, 0)] = 0.0;
        jv[(0, 0)] = -2.0 * self.c * v[0].abs();
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        let s = self.c * self.v0.abs() * t;
        v[0] = self.v0 / (1.0 + s);
        x[0] = self.x0 + self.v0.signum() * s.ln_1p() / self.c;
    }
    fn amplitude(&self, _x: &[f64], v: &[f64]) -> f64 {
        v[0].abs()
    }
    fn monotone_component(&self) -> Option<Block> {
        (self.v0 != 0.0).then_some(Block::V)
    }
    fn bounded(&self) -> bool {
        true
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
