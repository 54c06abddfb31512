//! Implicit methods: one stage solver, and the implicit Runge-Kutta, Newmark and
//! implicit-compromise steppers built on it.
//!
//! # The stage equations (cs533d slides 18-19)
//! Every implicit scheme here solves for stage accelerations `W_i` (i = 1..s) with
//! `M W_i = F(t + c_i h, X_i, V_i)`, where the stage position and velocity are affine in W:
//! `X_i = px_i + h^2 sum_j Cx_ij W_j`, `V_i = pv_i + h sum_j Cv_ij W_j`, and the predictors px,
//! pv are known from the previous step. This is the notes' "eliminate position, solve for
//! velocity": for Backward Euler (s = 1, Cx = Cv = 1) Newton's step solves
//! `(M - h dF/dv - h^2 dF/dx) dW = M W - F(x0 + h v0 + h^2 W, v0 + h W)`, slide 18's matrix in
//! the symmetric form of slide 19 (an equation in acceleration form has M = I and F = a). For a
//! linear force one iteration is exact and the matrix is factored once per step size; for a
//! nonlinear force the Jacobian is re-evaluated at each iteration and the iteration runs to a
//! tolerance. A first-order equation is the case with no position, and then the matrix is the
//! familiar `I - h A (x) J` of implicit Runge-Kutta.

use std::marker::PhantomData;

use super::{Counts, StepError, Stepper, Tableau, axpy, start_with_acceleration};
use crate::dim::Dim;
use crate::equations::Equation;
use crate::linalg::StageFactor;
use crate::real::Real;

/// Relative tolerance of Newton's iteration on a nonlinear force (see `converged`); with
/// quadratic convergence the error left is of the order of its square.
pub const NEWTON_TOL: f64 = 1e-10;
/// Newton iterations allowed per step before the step reports non-convergence.
pub const NEWTON_MAX_ITER: u32 = 50;

/// Solves the stage equations described in the module documentation.
///
/// When the coefficients are lower triangular (diagonally implicit methods, and the
/// trapezoidal rule's Lobatto IIIA form with its explicit first stage) the stages are solved
/// one after another with n x n matrices `M - h Cv_ii Fv - h^2 Cx_ii Fx`, and a stage with zero
/// diagonal is explicit. This is cheaper, and it keeps partial pivoting away from the large
/// off-diagonal blocks that would otherwise cost digits at large steps. Other tableaux are
/// solved as one coupled system of size s n.
pub(crate) struct StageSolver<E: Equation, T: Real> {
    s: usize,
    pub(super) nx: usize,
    nv: usize,
    cx: Vec<f64>,
    cv: Vec<f64>,
    ct: Vec<f64>,
    /// `cx` and `cv` in the number type, where a method forms them there
    /// ([`StageSolver::with_coefficients`]).
    cx_t: Option<(Vec<T>, Vec<T>)>,
    /// `h^2 cx` and `h cv`, formed in the number type so that a double-double probe is the
    /// map of exactly this step (products rounded in f64 would perturb the method).
    hcx: Vec<T>,
    hcv: Vec<T>,
    h: f64,
    linear: bool,
    triangular: bool,
    /// Predictors, filled by the stepper before `solve`.
    pub px: Vec<T>,
    pub pv: Vec<T>,
    xs: Vec<T>,
    vs: Vec<T>,
    /// The stage accelerations: the solution after `solve`, the warm start before it.
    pub w: Vec<T>,
    r: Vec<T>,
    /// One factor for the coupled system, or one per implicit stage when triangular.
    factors: Vec<E::Factor<T>>,
    _e: PhantomData<fn() -> E>,
}

impl<E: Equation, T: Real> StageSolver<E, T> {
    /// `cx` and `cv` are s x s row-major; `ct` the stage time fractions.
    pub fn new(eq: &E, s: usize, cx: Vec<f64>, cv: Vec<f64>, ct: Vec<f64>) -> Self {
        let (nx, nv) = (eq.nx(), eq.nv());
        let triangular =
            (0..s).all(|i| (i + 1..s).all(|j| cx[i * s + j] == 0.0 && cv[i * s + j] == 0.0));
        let factors = if triangular {
            (0..s).map(|_| eq.new_factor(1)).collect()
        } else {
            vec![eq.new_factor(s)]
        };
        StageSolver {
            s,
            nx,
            nv,
            hcx: vec![T::zero(); s * s],
            hcv: vec![T::zero(); s * s],
            cx,
            cv,
            ct,
            cx_t: None,
            h: 0.0,
            linear: false,
            triangular,
            px: vec![T::zero(); s * nx],
            pv: vec![T::zero(); s * nv],
            xs: vec![T::zero(); s * nx],
            vs: vec![T::zero(); s * nv],
            w: vec![T::zero(); s * nv],
            r: vec![T::zero(); s * nv],
            factors,
            _e: PhantomData,
        }
    }

    /// Use `cx` and `cv` formed in the number type (the `f64` ones given to `new` are their
    /// roundings, and decide only which coefficients are zero): a coefficient that is a
    /// rational function of the method's parameters keeps its relations to the others.
    pub fn with_coefficients(mut self, cx: Vec<T>, cv: Vec<T>) -> Self {
        self.cx_t = Some((cx, cv));
        self
    }

    /// Whether stage i of a triangular system is explicit (zero diagonal coefficients).
    fn explicit_stage(&self, i: usize) -> bool {
        let ii = i * self.s + i;
        self.triangular && self.cx[ii] == 0.0 && self.cv[ii] == 0.0
    }

    /// The diagonal coefficients of stage i, as 1 x 1 arrays for a per-stage factor.
    fn stage_coefficients(&self, i: usize) -> ([T; 1], [T; 1]) {
        let ii = i * self.s + i;
        ([self.hcx[ii]], [self.hcv[ii]])
    }

    pub fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        self.h = h;
        let ht = T::from_f64(h);
        if let Some((cx, cv)) = &self.cx_t {
            for (hc, c) in self.hcx.iter_mut().zip(cx) {
                *hc = ht * ht * *c;
            }
            for (hc, c) in self.hcv.iter_mut().zip(cv) {
                *hc = ht * *c;
            }
        } else {
            for (hc, c) in self.hcx.iter_mut().zip(&self.cx) {
                *hc = ht * ht * T::from_f64(*c);
            }
            for (hc, c) in self.hcv.iter_mut().zip(&self.cv) {
                *hc = ht * T::from_f64(*c);
            }
        }
        self.linear = eq.is_linear();
        self.w.fill(T::zero());
        if self.linear {
            // The Jacobian of an affine force is the same everywhere: factor every matrix now.
            counts.jacobian_evals += 1;
            if self.triangular {
                for i in 0..self.s {
                    if !self.explicit_stage(i) {
                        let (cx, cv) = self.stage_coefficients(i);
                        eq.factor(&mut self.factors[i], &cx, &cv, None)?;
                        counts.factorizations += 1;
                    }
                }
            } else {
                eq.factor(&mut self.factors[0], &self.hcx, &self.hcv, None)?;
                counts.factorizations += 1;
            }
        }
        Ok(())
    }

    /// Stage arguments `X_i = px_i + h^2 sum_j Cx_ij W_j`, `V_i = pv_i + h sum_j Cv_ij W_j`,
    /// and the residual `r_i = M W_i - F(X_i, V_i)`.
    fn residual(&mut self, eq: &E, t: f64, i: usize, counts: &mut Counts) {
        let (s, nx, nv) = (self.s, self.nx, self.nv);
        let xs = &mut self.xs[i * nx..(i + 1) * nx];
        let vs = &mut self.vs[i * nv..(i + 1) * nv];
        xs.copy_from_slice(&self.px[i * nx..(i + 1) * nx]);
        vs.copy_from_slice(&self.pv[i * nv..(i + 1) * nv]);
        for j in 0..s {
            let wj = &self.w[j * nv..(j + 1) * nv];
            if nx > 0 && self.cx[i * s + j] != 0.0 {
                axpy(self.hcx[i * s + j], wj, xs);
            }
            if self.cv[i * s + j] != 0.0 {
                axpy(self.hcv[i * s + j], wj, vs);
            }
        }
        eq.residual(
            t + self.ct[i] * self.h,
            xs,
            vs,
            &self.w[i * nv..(i + 1) * nv],
            &mut self.r[i * nv..(i + 1) * nv],
        );
        counts.force_evals += 1;
    }

    /// Solve for `w` from the predictors at time `t`.
    pub fn solve(&mut self, eq: &E, t: f64, counts: &mut Counts) -> Result<(), StepError> {
        if self.triangular {
            for i in 0..self.s {
                self.solve_stage(eq, t, i, counts)?;
            }
            return Ok(());
        }
        for iter in 1..=NEWTON_MAX_ITER {
            for i in 0..self.s {
                self.residual(eq, t, i, counts);
            }
            counts.newton_iterations += 1;
            if !self.linear {
                eq.factor(
                    &mut self.factors[0],
                    &self.hcx,
                    &self.hcv,
                    Some((&self.xs, &self.vs)),
                )?;
                counts.jacobian_evals += self.s as u64;
                counts.factorizations += 1;
            }
            if !self.factors[0].solve(&mut self.r) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            for (w, r) in self.w.iter_mut().zip(&self.r) {
                *w -= *r;
            }
            if self.linear || self.converged(0, self.s * self.nv, iter)? {
                return Ok(());
            }
        }
        Err(StepError::NoConvergence {
            iterations: NEWTON_MAX_ITER,
        })
    }

    /// One stage of a triangular system: explicit, or Newton on its n x n block.
    fn solve_stage(
        &mut self,
        eq: &E,
        t: f64,
        i: usize,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (nx, nv) = (self.nx, self.nv);
        let range = i * nv..(i + 1) * nv;
        if self.explicit_stage(i) {
            // M W_i = F(X_i, V_i) with W_i absent from the arguments: with W_i = 0 the residual
            // is -F, and for M = I the stage is W_i = F (a system with a mass matrix solves
            // with its factor; see the system equations).
            self.w[range.clone()].fill(T::zero());
            self.residual(eq, t, i, counts);
            if !eq.explicit_stage_solve(&mut self.r[range.clone()]) {
                return Err(StepError::Singular);
            }
            for k in range {
                self.w[k] = -self.r[k];
            }
            return Ok(());
        }
        for iter in 1..=NEWTON_MAX_ITER {
            self.residual(eq, t, i, counts);
            counts.newton_iterations += 1;
            if !self.linear {
                let (cx, cv) = self.stage_coefficients(i);
                let at = (
                    &self.xs[i * nx..(i + 1) * nx],
                    &self.vs[i * nv..(i + 1) * nv],
                );
                eq.factor(&mut self.factors[i], &cx, &cv, Some(at))?;
                counts.jacobian_evals += 1;
                counts.factorizations += 1;
            }
            if !self.factors[i].solve(&mut self.r[range.clone()]) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            for k in range.clone() {
                let r = self.r[k];
                self.w[k] -= r;
            }
            if self.linear || self.converged(i * nv, nv, iter)? {
                return Ok(());
            }
        }
        Err(StepError::NoConvergence {
            iterations: NEWTON_MAX_ITER,
        })
    }

    /// Newton's stopping test on the update held in `r[start..start + len]`: the change it
    /// makes to the stage velocity, `h |dW|`, is below [`NEWTON_TOL`] times the size of the
    /// stage velocity (`|V|` or `h |W|`), so the test is relative at every scale of v.
    fn converged(&self, start: usize, len: usize, iter: u32) -> Result<bool, StepError> {
        let amax = |v: &[T]| v.iter().fold(0.0f64, |m, x| m.max(x.to_f64().abs()));
        let dw = self.h * amax(&self.r[start..start + len]);
        let w = self.h * amax(&self.w[start..start + len]);
        let v = amax(&self.vs[start..start + len]);
        if !(dw.is_finite() && w.is_finite()) {
            return Err(StepError::NoConvergence { iterations: iter });
        }
        Ok(dw <= NEWTON_TOL * v.max(w))
    }

    pub fn w(&self, j: usize) -> &[T] {
        &self.w[j * self.nv..(j + 1) * self.nv]
    }
}

/// Implicit Runge-Kutta from any Butcher tableau.
///
/// On the first-order form `y' = (v, a)` the stages are `Kx_i = v0 + h sum_j a_ij W_j` and
/// `W_i = a(X_i, V_i)` with `X_i = x0 + h c'_i v0 + h^2 sum_j (A^2)_ij W_j`,
/// `V_i = v0 + h sum_j a_ij W_j` (`c'` the row sums of A): the position stages are eliminated
/// and only the s velocity stages are solved for. The update is
/// `x1 = x0 + h (sum b) v0 + h^2 sum_j (b^T A)_j W_j`, `v1 = v0 + h sum_i b_i W_i`.
pub struct ImplicitRk<E: Equation, T: Real> {
    solver: StageSolver<E, T>,
    s: usize,
    rowsum: Vec<f64>,
    b: Vec<f64>,
    bsum: f64,
    ba: Vec<f64>,
    /// `h c'_i`, `h b_i`, `h sum b`, `h^2 (b^T A)_j`, formed in `T` by `prepare`.
    hrowsum: Vec<T>,
    hb: Vec<T>,
    hbsum: T,
    h2ba: Vec<T>,
}

impl<E: Equation, T: Real> ImplicitRk<E, T> {
    pub fn new(t: &Tableau, eq: &E) -> Self {
        let s = t.stages();
        let a2: Vec<f64> = (0..s * s)
            .map(|ij| (0..s).map(|k| t.a(ij / s, k) * t.a(k, ij % s)).sum())
            .collect();
        let ba = (0..s)
            .map(|j| (0..s).map(|i| t.b[i] * t.a(i, j)).sum())
            .collect();
        ImplicitRk {
            solver: StageSolver::new(eq, s, a2, t.a.clone(), t.c.clone()),
            s,
            rowsum: (0..s).map(|i| (0..s).map(|j| t.a(i, j)).sum()).collect(),
            bsum: t.b.iter().sum(),
            b: t.b.clone(),
            ba,
            hrowsum: vec![T::zero(); s],
            hb: vec![T::zero(); s],
            hbsum: T::zero(),
            h2ba: vec![T::zero(); s],
        }
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for ImplicitRk<E, T> {
    type State = <E::Dim as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().zeros()
    }

    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        let ht = T::from_f64(h);
        for i in 0..self.s {
            self.hrowsum[i] = ht * T::from_f64(self.rowsum[i]);
            self.hb[i] = ht * T::from_f64(self.b[i]);
            self.h2ba[i] = ht * ht * T::from_f64(self.ba[i]);
        }
        self.hbsum = ht * T::from_f64(self.bsum);
        self.solver.prepare(eq, h, counts)
    }

    #[inline]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (nx, nv) = (self.solver.nx, self.solver.nv);
        let (x, v) = z.as_mut().split_at_mut(nx);
        for i in 0..self.s {
            let px = &mut self.solver.px[i * nx..(i + 1) * nx];
            px.copy_from_slice(x);
            axpy(self.hrowsum[i], &v[..nx], px);
            self.solver.pv[i * nv..(i + 1) * nv].copy_from_slice(v);
        }
        self.solver.solve(eq, t, counts)?;
        if nx > 0 {
            axpy(self.hbsum, &v[..nx], x);
            for j in 0..self.s {
                axpy(self.h2ba[j], self.solver.w(j), x);
            }
        }
        for i in 0..self.s {
            axpy(self.hb[i], self.solver.w(i), v);
        }
        Ok(())
    }
}

/// Newmark's method (Newmark 1959; Hughes, *The Finite Element Method*, 9.1):
/// `x1 = x0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1)`, `v1 = v0 + h ((1 - gamma) a0 + gamma a1)`,
/// `a1 = a(x1, v1)`. The internal state is `[x; v; a]`, and after a step `a` is the
/// acceleration of the rest ([`Stepper::cached`]). beta = 1/4, gamma = 1/2 is the average
/// acceleration (trapezoidal) rule; beta = 0, gamma = 1/2 the central difference.
pub struct Newmark<E: Equation, T: Real> {
    solver: StageSolver<E, T>,
    beta: f64,
    gamma: f64,
    /// `h`, `h^2 (1/2 - beta)`, `h (1 - gamma)`, `h^2 beta`, `h gamma`, formed in `T`.
    c: [T; 5],
}

impl<E: Equation, T: Real> Newmark<E, T> {
    pub fn new(beta: f64, gamma: f64, eq: &E) -> Self {
        Newmark {
            solver: StageSolver::new(eq, 1, vec![beta], vec![gamma], vec![1.0]),
            beta,
            gamma,
            c: [T::zero(); 5],
        }
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for Newmark<E, T> {
    type State = <<E::Dim as Dim>::Ext as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().ext().zeros()
    }

    fn cached(&self, eq: &E) -> usize {
        eq.nx()
    }

    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        let (ht, b, g) = (
            T::from_f64(h),
            T::from_f64(self.beta),
            T::from_f64(self.gamma),
        );
        let (half, one) = (T::from_f64(0.5), T::one());
        self.c = [
            ht,
            ht * ht * (half - b),
            ht * (one - g),
            ht * ht * b,
            ht * g,
        ];
        self.solver.prepare(eq, h, counts)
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
        start_with_acceleration(eq, t0, x0, v0, z.as_mut(), counts);
    }

    #[inline]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let n = self.solver.nx;
        let [ht, h2b, hg, bb, gg] = self.c;
        let (x, rest) = z.as_mut().split_at_mut(n);
        let (v, a) = rest.split_at_mut(n);
        for i in 0..n {
            self.solver.px[i] = x[i] + ht * v[i] + h2b * a[i];
            self.solver.pv[i] = v[i] + hg * a[i];
        }
        self.solver.solve(eq, t, counts)?;
        let w = self.solver.w(0);
        for i in 0..n {
            x[i] = self.solver.px[i] + bb * w[i];
            v[i] = self.solver.pv[i] + gg * w[i];
            a[i] = w[i];
        }
        Ok(())
    }
}

/// The notes' implicit compromise (slide 27): Backward Euler for the velocity dependence,
/// trapezoidal rule for the rest: `x1 = x0 + h (v0 + v1)/2`,
/// `v1 = v0 + h a((x0 + x1)/2, v1, t + h/2)`. With `W = (v1 - v0)/h` the stage is
/// `W = a(x0 + h/2 v0 + h^2/4 W, v0 + h W)`.
pub struct ImplicitCompromise<E: Equation, T: Real> {
    solver: StageSolver<E, T>,
    /// `h/2`, `h`, `h^2/2`, formed in `T`.
    c: [T; 3],
}

impl<E: Equation, T: Real> ImplicitCompromise<E, T> {
    pub fn new(eq: &E) -> Self {
        ImplicitCompromise {
            solver: StageSolver::new(eq, 1, vec![0.25], vec![1.0], vec![0.5]),
            c: [T::zero(); 3],
        }
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for ImplicitCompromise<E, T> {
    type State = <E::Dim as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().zeros()
    }

    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        let (ht, half) = (T::from_f64(h), T::from_f64(0.5));
        self.c = [half * ht, ht, half * ht * ht];
        self.solver.prepare(eq, h, counts)
    }

    #[inline]
    fn step(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut Self::State,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let n = self.solver.nx;
        let [hh, ht, h2] = self.c;
        let (x, v) = z.as_mut().split_at_mut(n);
        for i in 0..n {
            self.solver.px[i] = x[i] + hh * v[i];
            self.solver.pv[i] = v[i];
        }
        self.solver.solve(eq, t, counts)?;
        let w = self.solver.w(0);
        for i in 0..n {
            x[i] += ht * v[i] + h2 * w[i];
            v[i] += ht * w[i];
        }
        Ok(())
    }
}
