//! Explicit Runge-Kutta steppers: one for the built-in tableaux, known at compile time, and one
//! for any tableau given at run time (user files).

use std::marker::PhantomData;

use super::tableau::ConstTableau;
use super::{Counts, StepError, Stepper, Tableau, axpy, combine};
use crate::dim::Dim;
use crate::equations::Equation;
use crate::real::Real;

/// `out = f(t, y)` for the first-order form: `(v, a(x, v))` for a second-order equation with
/// `nx` positions, `f(y)` when there is no x.
#[inline(always)]
pub(crate) fn derivative<E: Equation, T: Real>(eq: &E, t: f64, y: &[T], out: &mut [T]) {
    let nx = eq.nx();
    let (x, v) = y.split_at(nx);
    let (dx, dv) = out.split_at_mut(nx);
    dx.copy_from_slice(&v[..nx]);
    eq.accel(t, x, v, dv);
}

/// Explicit Runge-Kutta with a compile-time tableau `R` of `S` stages, on the first-order form
/// of the equation (for a second-order equation `y = (x, v)` and `y' = (v, a(x, v))`).
///
/// Stage `i`: `Y_i = y0 + h sum_{j<i} a_ij K_j`, `K_i = f(t + c_i h, Y_i)`; update
/// `y1 = y0 + h sum_i b_i K_i`. The stage vectors live in local arrays for the fixed-size
/// states of the test equations, and the zero coefficients are skipped at compile time.
pub struct FixedRk<R, const S: usize, E: Equation, T: Real> {
    h: f64,
    ha: [[T; S]; S],
    hb: [T; S],
    hc: [f64; S],
    work_k: <E::Dim as Dim>::Work<T>,
    work_y: <E::Dim as Dim>::Work<T>,
    _m: PhantomData<fn() -> (R, E)>,
}

impl<R: ConstTableau<S>, const S: usize, E: Equation, T: Real> FixedRk<R, S, E, T> {
    pub fn new() -> Self {
        FixedRk {
            h: 0.0,
            ha: [[T::zero(); S]; S],
            hb: [T::zero(); S],
            hc: [0.0; S],
            work_k: Default::default(),
            work_y: Default::default(),
            _m: PhantomData,
        }
    }
}

impl<R: ConstTableau<S>, const S: usize, E: Equation, T: Real> Default for FixedRk<R, S, E, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: ConstTableau<S>, const S: usize, E: Equation, T: Real> Stepper<E, T>
    for FixedRk<R, S, E, T>
{
    type State = <E::Dim as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().zeros()
    }

    fn prepare(&mut self, _eq: &E, h: f64, _counts: &mut Counts) -> Result<(), StepError> {
        self.h = h;
        let ht = T::from_f64(h);
        for i in 0..S {
            for j in 0..S {
                self.ha[i][j] = ht * T::from_f64(R::A[i][j]);
            }
            self.hb[i] = ht * T::from_f64(R::B[i]);
            self.hc[i] = h * R::C[i];
        }
        Ok(())
    }

    #[inline(always)]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let dim = eq.dim();
        let (ha, hb, hc) = (&self.ha, &self.hb, &self.hc);
        let work_y = &mut self.work_y;
        // Every stage vector is written (by `derivative`, from `y`, a copy of `z`) before it is
        // read.
        dim.with_overwritten_scratch::<T, _, S>(&mut self.work_k, |k| {
            dim.with_overwritten_scratch::<T, _, 1>(work_y, |y| {
                let y = y[0].as_mut();
                for i in 0..S {
                    y.copy_from_slice(z.as_ref());
                    for j in 0..i {
                        if R::A[i][j] != 0.0 {
                            axpy(ha[i][j], k[j].as_ref(), y);
                        }
                    }
                    derivative(eq, t + hc[i], y, k[i].as_mut());
                }
            });
            for i in 0..S {
                if R::B[i] != 0.0 {
                    axpy(hb[i], k[i].as_ref(), z.as_mut());
                }
            }
        });
        counts.force_evals += S as u64;
        Ok(())
    }
}

/// Explicit Runge-Kutta from a tableau given at run time (a user's file): the same formulas
/// as [`FixedRk`] with the stage count and coefficients as data.
pub struct ExplicitRk<E: Equation, T: Real> {
    s: usize,
    /// Nonzero `(j, a_ij)` of each stage row; `h a_ij` after `prepare`.
    rows: Vec<Vec<(usize, f64)>>,
    hrows: Vec<Vec<(usize, T)>>,
    b: Vec<f64>,
    hb: Vec<T>,
    c: Vec<f64>,
    h: f64,
    k: Vec<Vec<T>>,
    y: Vec<T>,
    _e: PhantomData<fn() -> E>,
}

impl<E: Equation, T: Real> ExplicitRk<E, T> {
    pub fn new(t: &Tableau, eq: &E) -> Self {
        let s = t.stages();
        let n = eq.dim().len();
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
            hrows: rows
                .iter()
                .map(|r| r.iter().map(|&(j, _)| (j, T::zero())).collect())
                .collect(),
            rows,
            b: t.b.clone(),
            hb: vec![T::zero(); s],
            c: t.c.clone(),
            h: 0.0,
            k: vec![vec![T::zero(); n]; s],
            y: vec![T::zero(); n],
            _e: PhantomData,
        }
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for ExplicitRk<E, T> {
    type State = <E::Dim as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().zeros()
    }

    fn prepare(&mut self, _eq: &E, h: f64, _counts: &mut Counts) -> Result<(), StepError> {
        self.h = h;
        let ht = T::from_f64(h);
        for (hr, r) in self.hrows.iter_mut().zip(&self.rows) {
            for (hc, c) in hr.iter_mut().zip(r) {
                *hc = (c.0, ht * T::from_f64(c.1));
            }
        }
        for (hb, b) in self.hb.iter_mut().zip(&self.b) {
            *hb = ht * T::from_f64(*b);
        }
        Ok(())
    }

    #[inline]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let z = z.as_mut();
        for i in 0..self.s {
            self.y.copy_from_slice(z);
            let (done, rest) = self.k.split_at_mut(i);
            combine(&mut self.y, &self.hrows[i], done);
            derivative(eq, t + self.c[i] * self.h, &self.y, &mut rest[0]);
        }
        counts.force_evals += self.s as u64;
        for i in 0..self.s {
            if self.b[i] != 0.0 {
                axpy(self.hb[i], &self.k[i], z);
            }
        }
        Ok(())
    }
}
