//! Implicit methods: one stage solver, and the implicit Runge-Kutta, Newmark and
//! implicit-compromise steppers built on it.
//!
//! # The stage equations (cs533d slide 18)
//! Every implicit scheme here solves for stage accelerations `W_i` (i = 1..s) with
//! `W_i = a(t + c_i h, X_i, V_i)`, where the stage position and velocity are affine in W:
//! `X_i = px_i + h^2 sum_j Cx_ij W_j`, `V_i = pv_i + h sum_j Cv_ij W_j`, and the predictors px,
//! pv are known from the previous step. This is the notes' "eliminate position, solve for
//! velocity": for Backward Euler (s = 1, Cx = Cv = 1) it is
//! `(I - h da/dv - h^2 da/dx) dW = -(W - a(x0 + h v0 + h^2 W, v0 + h W))`, the slide's
//! `(M - h dF/dv - h^2 dF/dx) dv = ...` divided by the mass. Newton linearizes the force at the
//! current guess: the matrix is `I - h Cv (x) Jv - h^2 Cx (x) Jx`. For a linear force one
//! iteration is exact and the matrix is factored once per run (Cholesky when it is symmetric
//! positive definite, LU otherwise); for a nonlinear force the Jacobian is re-evaluated at each
//! stage and the iteration runs to a tolerance.
//!
//! A first-order equation is the case with no position (nx = 0), and then the matrix is the
//! familiar `I - h A (x) J` of implicit Runge-Kutta.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, LU};

use super::{Counts, StepError, Stepper, Tableau};
use crate::equations::Equation;

/// Relative tolerance of Newton's iteration on a nonlinear force: stop when the update is
/// below `NEWTON_TOL (1 + |W|)` in the max norm (the error is then of its square).
pub const NEWTON_TOL: f64 = 1e-10;
/// Newton iterations allowed per step before the step reports non-convergence.
pub const NEWTON_MAX_ITER: u32 = 50;

enum Factor {
    Cholesky(Cholesky<f64, Dyn>),
    Lu(LU<f64, Dyn, Dyn>),
}

impl Factor {
    /// Cholesky when the matrix is symmetric positive definite, LU otherwise.
    fn new(m: &DMatrix<f64>) -> Result<Self, StepError> {
        if m == &m.transpose()
            && let Some(c) = Cholesky::new(m.clone())
        {
            return Ok(Factor::Cholesky(c));
        }
        let lu = LU::new(m.clone());
        if lu.is_invertible() && lu.determinant().is_finite() && lu.determinant() != 0.0 {
            Ok(Factor::Lu(lu))
        } else {
            Err(StepError::Singular)
        }
    }

    fn solve_mut(&self, b: &mut DVector<f64>) -> bool {
        match self {
            Factor::Cholesky(c) => {
                c.solve_mut(b);
                true
            }
            Factor::Lu(lu) => lu.solve_mut(b),
        }
    }
}

/// Solves the stage equations described in the module documentation.
pub(crate) struct StageSolver {
    s: usize,
    nx: usize,
    nv: usize,
    cx: Vec<f64>,
    cv: Vec<f64>,
    ct: Vec<f64>,
    hcx: Vec<f64>,
    hcv: Vec<f64>,
    h: f64,
    linear: bool,
    /// Predictors, filled by the stepper before `solve`.
    pub px: Vec<f64>,
    pub pv: Vec<f64>,
    xs: Vec<f64>,
    vs: Vec<f64>,
    /// The stage accelerations: the solution after `solve`, the warm start before it.
    pub w: DVector<f64>,
    r: DVector<f64>,
    jx: DMatrix<f64>,
    jv: DMatrix<f64>,
    mat: DMatrix<f64>,
    factor: Option<Factor>,
}

impl StageSolver {
    /// `cx` and `cv` are s x s row-major; `ct` the stage time fractions.
    pub fn new(s: usize, nx: usize, nv: usize, cx: Vec<f64>, cv: Vec<f64>, ct: Vec<f64>) -> Self {
        let m = s * nv;
        StageSolver {
            s,
            nx,
            nv,
            hcx: cx.clone(),
            hcv: cv.clone(),
            cx,
            cv,
            ct,
            h: 0.0,
            linear: false,
            px: vec![0.0; s * nx],
            pv: vec![0.0; s * nv],
            xs: vec![0.0; s * nx],
            vs: vec![0.0; s * nv],
            w: DVector::zeros(m),
            r: DVector::zeros(m),
            jx: DMatrix::zeros(nv, nx),
            jv: DMatrix::zeros(nv, nv),
            mat: DMatrix::zeros(m, m),
            factor: None,
        }
    }

    pub fn prepare<E: Equation>(
        &mut self,
        eq: &E,
        h: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        self.h = h;
        for (hc, c) in self.hcx.iter_mut().zip(&self.cx) {
            *hc = h * h * c;
        }
        for (hc, c) in self.hcv.iter_mut().zip(&self.cv) {
            *hc = h * c;
        }
        self.linear = eq.is_linear();
        self.w.fill(0.0);
        self.factor = None;
        if self.linear {
            // The Jacobian of an affine force is the same everywhere: evaluate it once.
            self.xs.fill(0.0);
            self.vs.fill(0.0);
            self.assemble(eq, 0.0, counts, true);
            self.factor = Some(Factor::new(&self.mat)?);
            counts.factorizations += 1;
        }
        Ok(())
    }

    /// Newton matrix `I - h Cv (x) Jv_i - h^2 Cx (x) Jx_i`, Jacobians at the stage arguments
    /// (one evaluation for all stages when `same` is set).
    fn assemble<E: Equation>(&mut self, eq: &E, t: f64, counts: &mut Counts, same: bool) {
        let (s, nx, nv) = (self.s, self.nx, self.nv);
        self.mat.fill(0.0);
        for i in 0..s {
            if i == 0 || !same {
                eq.jacobian(
                    t + self.ct[i] * self.h,
                    &self.xs[i * nx..(i + 1) * nx],
                    &self.vs[i * nv..(i + 1) * nv],
                    &mut self.jx,
                    &mut self.jv,
                );
                counts.jacobian_evals += 1;
            }
            for j in 0..s {
                let (hcv, hcx) = (self.hcv[i * s + j], self.hcx[i * s + j]);
                for r in 0..nv {
                    for c in 0..nv {
                        let mut m = -hcv * self.jv[(r, c)];
                        if nx > 0 {
                            m -= hcx * self.jx[(r, c)];
                        }
                        if i == j && r == c {
                            m += 1.0;
                        }
                        self.mat[(i * nv + r, j * nv + c)] = m;
                    }
                }
            }
        }
    }

    /// Solve for `w` from the predictors at time `t`.
    pub fn solve<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (s, nx, nv) = (self.s, self.nx, self.nv);
        for iter in 1..=NEWTON_MAX_ITER {
            // Stage arguments and residual r_i = W_i - a(X_i, V_i).
            self.xs.copy_from_slice(&self.px);
            self.vs.copy_from_slice(&self.pv);
            for i in 0..s {
                for j in 0..s {
                    let (hcx, hcv) = (self.hcx[i * s + j], self.hcv[i * s + j]);
                    let wj = &self.w.as_slice()[j * nv..(j + 1) * nv];
                    if nx > 0 && hcx != 0.0 {
                        super::axpy(hcx, wj, &mut self.xs[i * nx..(i + 1) * nx]);
                    }
                    if hcv != 0.0 {
                        super::axpy(hcv, wj, &mut self.vs[i * nv..(i + 1) * nv]);
                    }
                }
                let ri = &mut self.r.as_mut_slice()[i * nv..(i + 1) * nv];
                eq.accel(
                    t + self.ct[i] * self.h,
                    &self.xs[i * nx..(i + 1) * nx],
                    &self.vs[i * nv..(i + 1) * nv],
                    ri,
                );
                for (rk, wk) in ri.iter_mut().zip(&self.w.as_slice()[i * nv..(i + 1) * nv]) {
                    *rk = wk - *rk;
                }
            }
            counts.force_evals += s as u64;
            counts.newton_iterations += 1;
            if !self.linear {
                self.assemble(eq, t, counts, false);
                self.factor = Some(Factor::new(&self.mat)?);
                counts.factorizations += 1;
            }
            let factor = self.factor.as_ref().expect("factored in prepare or above");
            if !factor.solve_mut(&mut self.r) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            self.w -= &self.r;
            if self.linear {
                return Ok(());
            }
            let (dw, w) = (self.r.amax(), self.w.amax());
            if !(dw.is_finite() && w.is_finite()) {
                return Err(StepError::NoConvergence { iterations: iter });
            }
            if dw <= NEWTON_TOL * (1.0 + w) {
                return Ok(());
            }
        }
        Err(StepError::NoConvergence {
            iterations: NEWTON_MAX_ITER,
        })
    }

    pub fn w(&self, j: usize) -> &[f64] {
        &self.w.as_slice()[j * self.nv..(j + 1) * self.nv]
    }
}

/// Implicit Runge-Kutta from any Butcher tableau.
///
/// On the first-order form `y' = (v, a)` the stages are `Kx_i = v0 + h sum_j a_ij W_j` and
/// `W_i = a(X_i, V_i)` with `X_i = x0 + h c'_i v0 + h^2 sum_j (A^2)_ij W_j`,
/// `V_i = v0 + h sum_j a_ij W_j` (`c'` the row sums of A): the position stages are eliminated
/// and only the s velocity stages are solved for. The update is
/// `x1 = x0 + h (sum b) v0 + h^2 sum_j (b^T A)_j W_j`, `v1 = v0 + h sum_i b_i W_i`.
pub struct ImplicitRk {
    solver: StageSolver,
    s: usize,
    nx: usize,
    rowsum: Vec<f64>,
    b: Vec<f64>,
    bsum: f64,
    ba: Vec<f64>,
    h: f64,
}

impl ImplicitRk {
    pub fn new(t: &Tableau, nx: usize, nv: usize) -> Self {
        assert!(
            nx == 0 || nx == nv,
            "second-order state needs as many positions as velocities"
        );
        let s = t.stages();
        let a2: Vec<f64> = (0..s * s)
            .map(|ij| (0..s).map(|k| t.a(ij / s, k) * t.a(k, ij % s)).sum())
            .collect();
        let ba = (0..s)
            .map(|j| (0..s).map(|i| t.b[i] * t.a(i, j)).sum())
            .collect();
        ImplicitRk {
            solver: StageSolver::new(s, nx, nv, a2, t.a.clone(), t.c.clone()),
            s,
            nx,
            rowsum: (0..s).map(|i| (0..s).map(|j| t.a(i, j)).sum()).collect(),
            bsum: t.b.iter().sum(),
            b: t.b.clone(),
            ba,
            h: 0.0,
        }
    }
}

impl Stepper for ImplicitRk {
    fn state_len(&self) -> usize {
        self.nx + self.solver.nv
    }

    fn prepare<E: Equation>(
        &mut self,
        eq: &E,
        h: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        self.h = h;
        self.solver.prepare(eq, h, counts)
    }

    fn start<E: Equation>(
        &mut self,
        _eq: &E,
        _t0: f64,
        x0: &[f64],
        v0: &[f64],
        z: &mut [f64],
        _c: &mut Counts,
    ) {
        z[..self.nx].copy_from_slice(x0);
        z[self.nx..].copy_from_slice(v0);
    }

    #[inline]
    fn step<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        z: &mut [f64],
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (nx, nv, h) = (self.nx, self.solver.nv, self.h);
        let (x, v) = z.split_at_mut(nx);
        for i in 0..self.s {
            let px = &mut self.solver.px[i * nx..(i + 1) * nx];
            px.copy_from_slice(x);
            super::axpy(h * self.rowsum[i], &v[..nx], px);
            self.solver.pv[i * nv..(i + 1) * nv].copy_from_slice(v);
        }
        self.solver.solve(eq, t, counts)?;
        if nx > 0 {
            let v0 = &v[..nx];
            super::axpy(h * self.bsum, v0, x);
            for j in 0..self.s {
                super::axpy(h * h * self.ba[j], self.solver.w(j), x);
            }
        }
        for i in 0..self.s {
            super::axpy(h * self.b[i], self.solver.w(i), v);
        }
        Ok(())
    }

    fn observe(&self, z: &[f64], x: &mut [f64], v: &mut [f64]) {
        x.copy_from_slice(&z[..self.nx]);
        v.copy_from_slice(&z[self.nx..]);
    }
}

/// Newmark's method (Newmark 1959; Hughes, *The Finite Element Method*, 9.1):
/// `x1 = x0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1)`, `v1 = v0 + h ((1 - gamma) a0 + gamma a1)`,
/// `a1 = a(x1, v1)`. The internal state is `[x; v; a]`. beta = 1/4, gamma = 1/2 is the average
/// acceleration (trapezoidal) rule; beta = 0, gamma = 1/2 the central difference.
pub struct Newmark {
    solver: StageSolver,
    beta: f64,
    gamma: f64,
    n: usize,
    h: f64,
}

impl Newmark {
    pub fn new(beta: f64, gamma: f64, n: usize) -> Self {
        Newmark {
            solver: StageSolver::new(1, n, n, vec![beta], vec![gamma], vec![1.0]),
            beta,
            gamma,
            n,
            h: 0.0,
        }
    }
}

impl Stepper for Newmark {
    fn state_len(&self) -> usize {
        3 * self.n
    }

    fn prepare<E: Equation>(
        &mut self,
        eq: &E,
        h: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        self.h = h;
        self.solver.prepare(eq, h, counts)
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
        z[..n].copy_from_slice(x0);
        z[n..2 * n].copy_from_slice(v0);
        eq.accel(t0, x0, v0, &mut z[2 * n..]);
        counts.force_evals += 1;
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
        let (v, a) = rest.split_at_mut(n);
        for i in 0..n {
            self.solver.px[i] = x[i] + h * v[i] + h * h * (0.5 - self.beta) * a[i];
            self.solver.pv[i] = v[i] + h * (1.0 - self.gamma) * a[i];
        }
        self.solver.solve(eq, t, counts)?;
        let w = self.solver.w(0);
        for i in 0..n {
            x[i] = self.solver.px[i] + h * h * self.beta * w[i];
            v[i] = self.solver.pv[i] + h * self.gamma * w[i];
            a[i] = w[i];
        }
        Ok(())
    }

    fn observe(&self, z: &[f64], x: &mut [f64], v: &mut [f64]) {
        x.copy_from_slice(&z[..self.n]);
        v.copy_from_slice(&z[self.n..2 * self.n]);
    }
}

/// The notes' implicit compromise (slide 27): Backward Euler for the velocity dependence,
/// trapezoidal rule for the rest: `x1 = x0 + h (v0 + v1)/2`,
/// `v1 = v0 + h a((x0 + x1)/2, v1, t + h/2)`. With `W = (v1 - v0)/h` the stage is
/// `W = a(x0 + h/2 v0 + h^2/4 W, v0 + h W)`.
pub struct ImplicitCompromise {
    solver: StageSolver,
    n: usize,
    h: f64,
}

impl ImplicitCompromise {
    pub fn new(n: usize) -> Self {
        ImplicitCompromise {
            solver: StageSolver::new(1, n, n, vec![0.25], vec![1.0], vec![0.5]),
            n,
            h: 0.0,
        }
    }
}

impl Stepper for ImplicitCompromise {
    fn state_len(&self) -> usize {
        2 * self.n
    }

    fn prepare<E: Equation>(
        &mut self,
        eq: &E,
        h: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        self.h = h;
        self.solver.prepare(eq, h, counts)
    }

    fn start<E: Equation>(
        &mut self,
        _eq: &E,
        _t0: f64,
        x0: &[f64],
        v0: &[f64],
        z: &mut [f64],
        _c: &mut Counts,
    ) {
        z[..self.n].copy_from_slice(x0);
        z[self.n..].copy_from_slice(v0);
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
        let (x, v) = z.split_at_mut(n);
        for i in 0..n {
            self.solver.px[i] = x[i] + 0.5 * h * v[i];
            self.solver.pv[i] = v[i];
        }
        self.solver.solve(eq, t, counts)?;
        let w = self.solver.w(0);
        for i in 0..n {
            x[i] += h * v[i] + 0.5 * h * h * w[i];
            v[i] += h * w[i];
        }
        Ok(())
    }

    fn observe(&self, z: &[f64], x: &mut [f64], v: &mut [f64]) {
        x.copy_from_slice(&z[..self.n]);
        v.copy_from_slice(&z[self.n..]);
    }
}
