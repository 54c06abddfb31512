//! The explicit partitioned second-order schemes of the notes (cs533d slides 21-25).

use std::marker::PhantomData;

use super::{Counts, StepError, Stepper, axpy, read_xv, write_xv};
use crate::dim::Dim;
use crate::equations::Equation;
use crate::real::Real;

/// Which explicit partitioned scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartitionedKind {
    /// Symplectic Euler, velocity first (slide 21): `v1 = v0 + h a(x0, v0)`, `x1 = x0 + h v1`.
    SymplecticEuler,
    /// Symplectic Euler, position first ("some people flip the steps"):
    /// `x1 = x0 + h v0`, `v1 = v0 + h a(x1, v0)`.
    SymplecticEulerXv,
    /// Staggered symplectic Euler (slide 23), see [`Staggered`].
    Staggered,
    /// The "common explicit method" (slide 25): `v1 = v0 + h a(x0, v0)`,
    /// `x1 = x0 + h (v0 + v1)/2 = x0 + h v0 + h^2/2 a0`.
    CommonExplicit,
}

/// Symplectic Euler (both orders) and the common explicit method, on the state `[x; v]`. The
/// scheme is a compile-time parameter (`K` is a [`PartitionedKind`] as a number), so that each
/// one's step loop is its own monomorphized code.
pub struct Partitioned<const K: u8, E: Equation, T: Real> {
    h: T,
    half_h2: T,
    work: <E::Dim as Dim>::Work<T>,
    _e: PhantomData<fn() -> E>,
}

/// The compile-time codes of the schemes of [`Partitioned`].
pub const SYMPLECTIC_EULER: u8 = 0;
pub const SYMPLECTIC_EULER_XV: u8 = 1;
pub const COMMON_EXPLICIT: u8 = 2;

impl<const K: u8, E: Equation, T: Real> Partitioned<K, E, T> {
    pub fn new(_eq: &E) -> Self {
        Partitioned {
            h: T::zero(),
            half_h2: T::zero(),
            work: Default::default(),
            _e: PhantomData,
        }
    }
}

impl<const K: u8, E: Equation, T: Real> Stepper<E, T> for Partitioned<K, E, T> {
    type State = <E::Dim as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().zeros()
    }

    fn prepare(&mut self, _eq: &E, h: f64, _counts: &mut Counts) -> Result<(), StepError> {
        self.h = T::from_f64(h);
        self.half_h2 = T::from_f64(0.5) * self.h * self.h;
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
        let (h, half_h2) = (self.h, self.half_h2);
        let n = eq.nx();
        // `accel` writes every entry of `a`.
        eq.dim()
            .with_overwritten_scratch::<T, _, 1>(&mut self.work, |buf| {
                let a = &mut buf[0].as_mut()[..n];
                let (x, v) = z.as_mut().split_at_mut(n);
                match K {
                    SYMPLECTIC_EULER_XV => {
                        axpy(h, v, x);
                        eq.accel(t + h.to_f64(), x, v, a);
                        axpy(h, a, v);
                    }
                    COMMON_EXPLICIT => {
                        eq.accel(t, x, v, a);
                        for i in 0..n {
                            x[i] += h * v[i] + half_h2 * a[i];
                            v[i] += h * a[i];
                        }
                    }
                    _ => {
                        eq.accel(t, x, v, a);
                        // v += h a, then x += h v, component by component in one pass.
                        for ((xi, vi), ai) in x.iter_mut().zip(v.iter_mut()).zip(a.iter()) {
                            *vi += h * *ai;
                            *xi += h * *vi;
                        }
                    }
                }
            });
        counts.force_evals += 1;
        Ok(())
    }
}

/// Staggered symplectic Euler (slide 23): `v(1/2) = v0 + h/2 a(x0, v0)`, then
/// `x(n+1) = x(n) + h v(n+1/2)`, `v(n+3/2) = v(n+1/2) + h a(x(n+1), v(n+1/2))`, and the finish
/// `v(N) = v(N-1/2) + h/2 a(x(N), v(N-1/2))`. The internal state `[x(n); v(n+1/2); a(n)]` keeps
/// the last acceleration, so the finish can be applied at any step without a force evaluation:
/// `v(n) = v(n+1/2) - h/2 a(n)`. After a step `a(n)` is a function of the rest of the state,
/// so the map has an exact zero eigenvalue for it ([`Stepper::cached`]).
pub struct Staggered<E: Equation, T: Real> {
    h: T,
    half_h: T,
    _e: PhantomData<fn() -> (E, T)>,
}

impl<E: Equation, T: Real> Staggered<E, T> {
    pub fn new(_eq: &E) -> Self {
        Staggered {
            h: T::zero(),
            half_h: T::zero(),
            _e: PhantomData,
        }
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for Staggered<E, T> {
    type State = <<E::Dim as Dim>::Ext as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().ext().zeros()
    }

    fn cached(&self, eq: &E) -> usize {
        eq.nx()
    }

    fn prepare(&mut self, _eq: &E, h: f64, _counts: &mut Counts) -> Result<(), StepError> {
        self.h = T::from_f64(h);
        self.half_h = T::from_f64(0.5 * h);
        Ok(())
    }

    fn start(
        &mut self,
        eq: &E,
        t0: f64,
        x0: &[T],
        v0: &[T],
        z: &mut Self::State,
        counts: &mut Counts,
    ) {
        let n = eq.nx();
        let z = z.as_mut();
        write_xv(z, x0, v0);
        let (head, a) = z.split_at_mut(2 * n);
        eq.accel(t0, x0, v0, a);
        counts.force_evals += 1;
        axpy(self.half_h, a, &mut head[n..]);
    }

    #[inline(always)]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let n = eq.nx();
        let h = self.h;
        let (x, rest) = z.as_mut().split_at_mut(n);
        let (v, a) = rest.split_at_mut(n);
        axpy(h, v, x);
        eq.accel(t + h.to_f64(), x, v, a);
        axpy(h, a, v);
        counts.force_evals += 1;
        Ok(())
    }

    fn observe(&self, z: &Self::State, x: &mut [T], v: &mut [T]) {
        let z = z.as_ref();
        read_xv(z, x, v);
        axpy(-self.half_h, &z[2 * x.len()..], v);
    }
}
