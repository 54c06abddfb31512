//! One stepper for every explicit Runge-Kutta tableau.

use super::{Counts, StepError, Stepper, Tableau, axpy};
use crate::equations::Equation;

/// Explicit Runge-Kutta on the first-order form of the equation: for a second-order equation
/// the state is `y = (x, v)` with `y' = (v, a(x, v))`.
///
/// Stage `i`: `Y_i = y0 + h sum_{j<i} a_ij K_j`, `K_i = f(t + c_i h, Y_i)`;
/// update `y1 = y0 + h sum_i b_i K_i`. Zero coefficients are skipped once, at construction.
pub struct ExplicitRk {
    s: usize,
    nx: usize,
    /// Nonzero `(j, a_ij)` of each stage row, and `h a_ij` after `prepare`.
    rows: Vec<Vec<(usize, f64)>>,
    hrows: Vec<Vec<(usize, f64)>>,
    b: Vec<f64>,
    hb: Vec<f64>,
    c: Vec<f64>,
    h: f64,
    k: Vec<f64>,
    y: Vec<f64>,
}

impl ExplicitRk {
    pub fn new(t: &Tableau, nx: usize, nv: usize) -> Self {
        assert!(
            nx == 0 || nx == nv,
            "second-order state needs as many positions as velocities"
        );
        let s = t.stages();
        let rows: Vec<Vec<(usize, f64)>> = (0..s)
            .map(|i| {
                (0..i)
                    .filter(|&j| t.a(i, j) != 0.0)
                    .map(|j| (j, t.a(i, j)))
                    .collect()
            })
            .collect();
        ExplicitRk {
            s,
            nx,
            hrows: rows.clone(),
            rows,
            b: t.b.clone(),
            hb: t.b.clone(),
            c: t.c.clone(),
            h: 0.0,
            k: vec![0.0; s * (nx + nv)],
            y: vec![0.0; nx + nv],
        }
    }
}

/// `out = f(t, y)` for the first-order form: `(v, a(x, v))`, or `f(y)` when there is no x.
#[inline(always)]
pub(crate) fn derivative<E: Equation>(eq: &E, nx: usize, t: f64, y: &[f64], out: &mut [f64]) {
    let (x, v) = y.split_at(nx);
    let (dx, dv) = out.split_at_mut(nx);
    dx.copy_from_slice(&v[..nx]);
    eq.accel(t, x, v, dv);
}

impl Stepper for ExplicitRk {
    fn state_len(&self) -> usize {
        self.y.len()
    }

    fn prepare<E: Equation>(
        &mut self,
        _eq: &E,
        h: f64,
        _counts: &mut Counts,
    ) -> Result<(), StepError> {
        self.h = h;
        for (hr, r) in self.hrows.iter_mut().zip(&self.rows) {
            for (hc, c) in hr.iter_mut().zip(r) {
                *hc = (c.0, h * c.1);
            }
        }
        for (hb, b) in self.hb.iter_mut().zip(&self.b) {
            *hb = h * b;
        }
        Ok(())
    }

    #[inline]
    fn step<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut [f64],
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let n = z.len();
        for i in 0..self.s {
            self.y.copy_from_slice(z);
            let (done, rest) = self.k.split_at_mut(i * n);
            for &(j, ha) in &self.hrows[i] {
                axpy(ha, &done[j * n..(j + 1) * n], &mut self.y);
            }
            derivative(eq, self.nx, t + self.c[i] * self.h, &self.y, &mut rest[..n]);
        }
        counts.force_evals += self.s as u64;
        for i in 0..self.s {
            if self.hb[i] != 0.0 {
                axpy(self.hb[i], &self.k[i * n..(i + 1) * n], z);
            }
        }
        Ok(())
    }
}
