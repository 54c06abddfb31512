//! BDF2, the two-step backward differentiation formula (Curtiss & Hirschfelder 1952; the
//! cloth and soft-body integrator of Choi & Ko 2002): `(3 y(n+1) - 4 y(n) + y(n-1)) / (2h) =
//! f(y(n+1))` on the first-order form `y = (x, v)` of `M a + D v + K x = 0`.
//!
//! # The step
//! With `px = (4 x(n) - x(n-1))/3`, `pv = (4 v(n) - v(n-1))/3` the formula is
//! `v1 = pv + (2h/3) a1`, `x1 = px + (2h/3) v1`, `a1 = a(t + h, x1, v1)`: one stage of the
//! implicit stage solver for `W = a1` with `X = px + (2h/3) pv + (4h^2/9) W` and
//! `V = pv + (2h/3) W` (one Newton solve per step, so the nonlinear drag is stepped like the
//! other implicit methods; on a linear equation the matrix `M - (2h/3) D - (4h^2/9) K` is
//! factored once per step size).
//!
//! # Two steps, one map
//! The internal state is `[x(n); v(n); x(n-1); v(n-1)]`, so the one-step map acts on
//! `(y(n), y(n-1))`: a mode's map is the 4 x 4 companion of `(3 - 2 h lambda) mu^2 - 4 mu + 1`
//! at both Jacobian eigenvalues (two roots each: the principal one, which approximates
//! `exp(h lambda)`, and the spurious one, which tends to 1/3 as `h lambda -> 0`), and a
//! system's is `4n x 4n`. Nothing of the state is carried: every entry is free.
//!
//! # The first step
//! There is no `y(-1)`: the first step is the trapezoidal rule (second order, one step), `x1 =
//! x0 + h/2 (v0 + v1)`, `v1 = v0 + h/2 (a0 + a1)`, with `a0 = a(t0, x0, v0)` (one force
//! evaluation) and one Newton solve with its own matrix `M - (h/2) D - (h^2/4) K` (factored
//! once per step size, beside BDF2's). `start` marks the history as absent (not finite), and a
//! step from such a state is the starting step: a state probed for its map (from basis
//! vectors, never started) is always stepped by BDF2 itself.

use super::implicit::OneStage;
use super::{Counts, StepError, Stepper, write_xv};
use crate::dim::Dim;
use crate::equations::Equation;
use crate::real::Real;

/// The BDF2 stepper (see the module documentation).
pub struct Bdf2<E: Equation, T: Real> {
    /// BDF2's stage: `X = px + h^2 (4/9) W`, `V = pv + h (2/3) W`.
    bdf: OneStage<E, T>,
    /// The trapezoidal starting step's stage: `X = px + h^2/4 W`, `V = pv + h/2 W`.
    trap: Box<OneStage<E, T>>,
    /// `a0` of the starting step.
    a0: Vec<T>,
    /// Formed in `T` by `prepare`: `2h/3`, `4h^2/9`, `1/3`, `h`, `h/2`, `h^2/4`.
    c: [T; 6],
}

impl<E: Equation, T: Real> Bdf2<E, T> {
    pub fn new(eq: &E) -> Self {
        let (two, three, four) = (T::from_f64(2.0), T::from_f64(3.0), T::from_f64(4.0));
        let (cx, cv) = (four / (three * three), two / three);
        let bdf = OneStage::new(eq, 1, vec![4.0 / 9.0], vec![2.0 / 3.0], vec![1.0])
            .with_coefficients(vec![cx], vec![cv]);
        let trap = Box::new(OneStage::new(eq, 1, vec![0.25], vec![0.5], vec![1.0]));
        Bdf2 {
            bdf,
            trap,
            a0: vec![T::zero(); eq.nv()],
            c: [T::zero(); 6],
        }
    }

    /// The trapezoidal starting step from `y = (x, v)` at time `t`, into `y` (the history is
    /// left to the caller).
    fn first_step(
        &mut self,
        eq: &E,
        t: f64,
        y: &mut [T],
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let nx = eq.nx();
        let [_, _, _, h, hh, h2q] = self.c;
        let (x, v) = y.split_at_mut(nx);
        eq.accel(t, x, v, &mut self.a0);
        counts.force_evals += 1;
        let trap = &mut *self.trap;
        let nv = eq.nv();
        let (px, pv) = trap.predictors_mut(0, nx, nv);
        for i in 0..nx {
            px[i] = x[i] + h * v[i] + h2q * self.a0[i];
        }
        for ((p, vi), ai) in pv.iter_mut().zip(v.iter()).zip(&self.a0) {
            *p = *vi + hh * *ai;
        }
        trap.solve(eq, t, counts)?;
        let (px, pv, w) = trap.stage(0, nx, nv);
        for i in 0..nx {
            x[i] = px[i] + h2q * w[i];
        }
        for ((vi, p), wi) in v.iter_mut().zip(pv).zip(w) {
            *vi = *p + hh * *wi;
        }
        Ok(())
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for Bdf2<E, T> {
    type State = Vec<T>;

    fn new_state(&self, eq: &E) -> Vec<T> {
        vec![T::zero(); 2 * eq.dim().len()]
    }

    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        let (ht, two, three, four) = (
            T::from_f64(h),
            T::from_f64(2.0),
            T::from_f64(3.0),
            T::from_f64(4.0),
        );
        let quarter = T::from_f64(0.25);
        self.c = [
            two * ht / three,
            four * ht * ht / (three * three),
            T::one() / three,
            ht,
            T::from_f64(0.5) * ht,
            quarter * ht * ht,
        ];
        self.bdf.prepare(eq, h, counts)?;
        self.trap.prepare(eq, h, counts)
    }

    fn start(
        &mut self,
        _eq: &E,
        _t0: f64,
        x0: &[T],
        v0: &[T],
        z: &mut Vec<T>,
        _counts: &mut Counts,
    ) {
        let n = x0.len() + v0.len();
        write_xv(z, x0, v0);
        // No history yet: the next step is the starting step.
        z[n..].fill(T::from_f64(f64::NAN));
    }

    #[inline]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Vec<T>,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (nx, nv) = (eq.nx(), eq.nv());
        let n = nx + nv;
        let (y, old) = z.split_at_mut(n);
        if !old[0].is_finite() {
            old.copy_from_slice(y);
            return self.first_step(eq, t, y, counts);
        }
        let [h23, h249, third, _, _, _] = self.c;
        let four = T::from_f64(4.0);
        let (px, pv) = self.bdf.predictors_mut(0, nx, nv);
        for i in 0..nv {
            pv[i] = (four * y[nx + i] - old[nx + i]) * third;
        }
        for i in 0..nx {
            px[i] = (four * y[i] - old[i]) * third + h23 * pv[i];
        }
        self.bdf.solve(eq, t, counts)?;
        old.copy_from_slice(y);
        let (px, pv, w) = self.bdf.stage(0, nx, nv);
        for i in 0..nx {
            y[i] = px[i] + h249 * w[i];
        }
        for i in 0..nv {
            y[nx + i] = pv[i] + h23 * w[i];
        }
        Ok(())
    }
}
