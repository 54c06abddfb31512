//! Constant acceleration `a = g` (cs533d slide 10): gravity dominating the force.

use nalgebra::DMatrix;

use super::{Block, Equation};

/// `a = g` with exact solution `v = v0 + g t`, `x = x0 + v0 t + g t^2 / 2` (slide 10). A method
/// needs second-order accuracy in x to get the parabola right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant {
    pub g: f64,
    pub x0: f64,
    pub v0: f64,
}

impl Equation for Constant {
    fn dim_x(&self) -> usize {
        1
    }
    fn dim_v(&self) -> usize {
        1
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel(&self, _t: f64, _x: &[f64], _v: &[f64], out: &mut [f64]) {
        out[0] = self.g;
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _v: &[f64],
        jx: &mut DMatrix<f64>,
        jv: &mut DMatrix<f64>,
    ) {
        jx.fill(0.0);
        jv.fill(0.0);
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        x[0] = self.x0 + t * (self.v0 + 0.5 * self.g * t);
        v[0] = self.v0 + self.g * t;
    }
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64 {
        x[0].hypot(v[0])
    }
    fn monotone_component(&self) -> Option<Block> {
        None
    }
    fn bounded(&self) -> bool {
        false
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
