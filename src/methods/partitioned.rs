//! The explicit partitioned second-order schemes of the notes (cs533d slides 21-25).

use super::{Counts, StepError, Stepper};
use crate::equations::Equation;

/// Which explicit partitioned scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartitionedKind {
    /// Symplectic Euler, velocity first (slide 21): `v1 = v0 + h a(x0, v0)`, `x1 = x0 + h v1`.
    SymplecticEuler,
    /// Symplectic Euler, position first ("some people flip the steps"):
    /// `x1 = x0 + h v0`, `v1 = v0 + h a(x1, v0)`.
    SymplecticEulerXv,
    /// Staggered symplectic Euler (slide 23): `v(1/2) = v0 + h/2 a(x0, v0)`, then
    /// `x(n+1) = x(n) + h v(n+1/2)`, `v(n+3/2) = v(n+1/2) + h a(x(n+1), v(n+1/2))`, and the
    /// finish `v(N) = v(N-1/2) + h/2 a(x(N), v(N-1/2))`. The internal state
    /// `[x(n); v(n+1/2); a(n)]` keeps the last acceleration, so the finish can be applied at any
    /// step without a force evaluation: `v(n) = v(n+1/2) - h/2 a(n)`.
    Staggered,
    /// The "common explicit method" (slide 25): `v1 = v0 + h a(x0, v0)`,
    /// `x1 = x0 + h (v0 + v1)/2 = x0 + h v0 + h^2/2 a0`.
    CommonExplicit,
}

/// An explicit partitioned scheme with its workspace.
pub struct ExplicitPartitioned {
    kind: PartitionedKind,
    n: usize,
    h: f64,
    a: Vec<f64>,
}

impl ExplicitPartitioned {
    pub fn new(kind: PartitionedKind, n: usize) -> Self {
        ExplicitPartitioned {
            kind,
            n,
            h: 0.0,
            a: vec![0.0; n],
        }
    }
}

impl Stepper for ExplicitPartitioned {
    fn state_len(&self) -> usize {
        match self.kind {
            PartitionedKind::Staggered => 3 * self.n,
            _ => 2 * self.n,
        }
    }

    fn prepare<E: Equation>(
        &mut self,
        _eq: &E,
        h: f64,
        _counts: &mut Counts,
    ) -> Result<(), StepError> {
        self.h = h;
        Ok(())
    }

    fn start<E: Equation>(
        &mut self,
        eq: &E,
        t0: f64,
        x0: &[f64],
        v0: &[f64],
        z: &mut [f64],
        counts: &mut Counts,
    ) {
        let n = self.n;
        super::write_xv(z, x0, v0);
        if self.kind == PartitionedKind::Staggered {
            let (head, a) = z.split_at_mut(2 * n);
            eq.accel(t0, x0, v0, a);
            counts.force_evals += 1;
            super::axpy(0.5 * self.h, a, &mut head[n..]);
        }
    }

    #[inline]
    fn step<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut [f64],
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (n, h) = (self.n, self.h);
        let (x, rest) = z.split_at_mut(n);
        let v = &mut rest[..n];
        match self.kind {
            PartitionedKind::SymplecticEuler => {
                eq.accel(t, x, v, &mut self.a);
                super::axpy(h, &self.a, v);
                super::axpy(h, v, x);
            }
            PartitionedKind::SymplecticEulerXv => {
                super::axpy(h, v, x);
                eq.accel(t + h, x, v, &mut self.a);
                super::axpy(h, &self.a, v);
            }
            PartitionedKind::CommonExplicit => {
                eq.accel(t, x, v, &mut self.a);
                for i in 0..n {
                    x[i] += h * v[i] + 0.5 * h * h * self.a[i];
                    v[i] += h * self.a[i];
                }
            }
            PartitionedKind::Staggered => {
                let (v, a) = rest.split_at_mut(n);
                super::axpy(h, v, x);
                eq.accel(t + h, x, v, a);
                super::axpy(h, a, v);
            }
        }
        counts.force_evals += 1;
        Ok(())
    }

    fn observe(&self, z: &[f64], x: &mut [f64], v: &mut [f64]) {
        super::read_xv(z, x, v);
        if self.kind == PartitionedKind::Staggered {
            super::axpy(-0.5 * self.h, &z[2 * self.n..], v);
        }
    }
}
