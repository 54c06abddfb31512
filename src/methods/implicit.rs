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

/// Relative tolerance of Newton's iteration on a nonlinear force (see `converged`); with
/// quadratic convergence the error left is of the order of its square.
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

    fn solve_mut(&self, b: &mut nalgebra::DVectorViewMut<f64>) -> bool {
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
///
/// When the coefficients are lower triangular (diagonally implicit methods, and the
/// trapezoidal rule's Lobatto IIIA form with its explicit first stage) the stages are solved
/// one after another with n x n matrices `I - h Cv_ii Jv - h^2 Cx_ii Jx`, and a stage with
/// zero diagonal is explicit. This is cheaper, and it keeps partial pivoting away from the
/// large off-diagonal blocks that would otherwise cost digits at large steps. Other tableaux
/// are solved as one coupled system of size s n.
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
    triangular: bool,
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
    /// The coupled matrix (s n x s n), or one diagonal block (n x n) when triangular.
    mat: DMatrix<f64>,
    /// One factor for the coupled system, or one per implicit stage when triangular.
    factors: Vec<Option<Factor>>,
}

impl StageSolver {
    /// `cx` and `cv` are s x s row-major; `ct` the stage time fractions.
    pub fn new(s: usize, nx: usize, nv: usize, cx: Vec<f64>, cv: Vec<f64>, ct: Vec<f64>) -> Self {
        let triangular =
            (0..s).all(|i| (i + 1..s).all(|j| cx[i * s + j] == 0.0 && cv[i * s + j] == 0.0));
        let m = if triangular { nv } else { s * nv };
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
            triangular,
            px: vec![0.0; s * nx],
            pv: vec![0.0; s * nv],
            xs: vec![0.0; s * nx],
            vs: vec![0.0; s * nv],
            w: DVector::zeros(s * nv),
            r: DVector::zeros(s * nv),
            jx: DMatrix::zeros(nv, nx),
            jv: DMatrix::zeros(nv, nv),
            mat: DMatrix::zeros(m, m),
            factors: (0..if triangular { s } else { 1 }).map(|_| None).collect(),
        }
    }

    /// Whether stage i of a triangular system is explicit (zero diagonal coefficients).
    fn explicit_stage(&self, i: usize) -> bool {
        let ii = i * self.s + i;
        self.triangular && self.cx[ii] == 0.0 && self.cv[ii] == 0.0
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
        self.factors.iter_mut().for_each(|f| *f = None);
        if self.linear {
            // The Jacobian of an affine force is the same everywhere: evaluate it once and
            // factor every matrix now.
            self.xs.fill(0.0);
            self.vs.fill(0.0);
            self.jacobian(eq, 0.0, 0, counts);
            if self.triangular {
                for i in 0..self.s {
                    if !self.explicit_stage(i) {
                        self.assemble_block(i);
                        self.factors[i] = Some(Factor::new(&self.mat)?);
                        counts.factorizations += 1;
                    }
                }
            } else {
                self.assemble_coupled(eq, 0.0, counts, true);
                self.factors[0] = Some(Factor::new(&self.mat)?);
                counts.factorizations += 1;
            }
        }
        Ok(())
    }

    fn jacobian<E: Equation>(&mut self, eq: &E, t: f64, i: usize, counts: &mut Counts) {
        let (nx, nv) = (self.nx, self.nv);
        eq.jacobian(
            t + self.ct[i] * self.h,
            &self.xs[i * nx..(i + 1) * nx],
            &self.vs[i * nv..(i + 1) * nv],
            &mut self.jx,
            &mut self.jv,
        );
        counts.jacobian_evals += 1;
    }

    /// Write block (i, j) of `I - h Cv (x) Jv - h^2 Cx (x) Jx` at offset (ro, co) of `mat`.
    fn write_block(&mut self, i: usize, j: usize, ro: usize, co: usize) {
        let (s, nx, nv) = (self.s, self.nx, self.nv);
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
                self.mat[(ro + r, co + c)] = m;
            }
        }
    }

    /// The diagonal block of stage i, with the Jacobian in `jx`, `jv`.
    fn assemble_block(&mut self, i: usize) {
        self.write_block(i, i, 0, 0);
    }

    /// The coupled matrix, Jacobians at each stage argument (one evaluation for all stages
    /// when `same` is set, as for a linear force).
    fn assemble_coupled<E: Equation>(&mut self, eq: &E, t: f64, counts: &mut Counts, same: bool) {
        let (s, nv) = (self.s, self.nv);
        for i in 0..s {
            if !same {
                self.jacobian(eq, t, i, counts);
            }
            for j in 0..s {
                self.write_block(i, j, i * nv, j * nv);
            }
        }
    }

    /// Stage arguments `X_i = px_i + h^2 sum_j Cx_ij W_j`, `V_i = pv_i + h sum_j Cv_ij W_j`,
    /// and the residual `r_i = W_i - a(X_i, V_i)`.
    fn residual<E: Equation>(&mut self, eq: &E, t: f64, i: usize, counts: &mut Counts) {
        let (s, nx, nv) = (self.s, self.nx, self.nv);
        let xs = &mut self.xs[i * nx..(i + 1) * nx];
        let vs = &mut self.vs[i * nv..(i + 1) * nv];
        xs.copy_from_slice(&self.px[i * nx..(i + 1) * nx]);
        vs.copy_from_slice(&self.pv[i * nv..(i + 1) * nv]);
        for j in 0..s {
            let (hcx, hcv) = (self.hcx[i * s + j], self.hcv[i * s + j]);
            let wj = &self.w.as_slice()[j * nv..(j + 1) * nv];
            if nx > 0 && hcx != 0.0 {
                super::axpy(hcx, wj, xs);
            }
            if hcv != 0.0 {
                super::axpy(hcv, wj, vs);
            }
        }
        let ri = &mut self.r.as_mut_slice()[i * nv..(i + 1) * nv];
        eq.accel(t + self.ct[i] * self.h, xs, vs, ri);
        for (rk, wk) in ri.iter_mut().zip(&self.w.as_slice()[i * nv..(i + 1) * nv]) {
            *rk = wk - *rk;
        }
        counts.force_evals += 1;
    }

    /// Solve for `w` from the predictors at time `t`.
    pub fn solve<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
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
                self.assemble_coupled(eq, t, counts, false);
                self.factors[0] = Some(Factor::new(&self.mat)?);
                counts.factorizations += 1;
            }
            let factor = self.factors[0]
                .as_ref()
                .expect("factored in prepare or above");
            if !factor.solve_mut(&mut self.r.rows_mut(0, self.s * self.nv)) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            self.w -= &self.r;
            if self.linear || self.converged(0, self.s * self.nv, iter)? {
                return Ok(());
            }
        }
        Err(StepError::NoConvergence {
            iterations: NEWTON_MAX_ITER,
        })
    }

    /// One stage of a triangular system: explicit, or Newton on its n x n block.
    fn solve_stage<E: Equation>(
        &mut self,
        eq: &E,
        t: f64,
        i: usize,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (nv, range) = (self.nv, i * self.nv..(i + 1) * self.nv);
        if self.explicit_stage(i) {
            self.residual(eq, t, i, counts);
            for k in range {
                self.w[k] -= self.r[k];
            }
            return Ok(());
        }
        for iter in 1..=NEWTON_MAX_ITER {
            self.residual(eq, t, i, counts);
            counts.newton_iterations += 1;
            if !self.linear {
                self.jacobian(eq, t, i, counts);
                self.assemble_block(i);
                self.factors[i] = Some(Factor::new(&self.mat)?);
                counts.factorizations += 1;
            }
            let factor = self.factors[i]
                .as_ref()
                .expect("factored in prepare or above");
            if !factor.solve_mut(&mut self.r.rows_mut(i * nv, nv)) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            for k in range.clone() {
                self.w[k] -= self.r[k];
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
        let dw = self.h * self.r.rows(start, len).amax();
        let w = self.h * self.w.rows(start, len).amax();
        let v = self.vs[start..start + len]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if !(dw.is_finite() && w.is_finite()) {
            return Err(StepError::NoConvergence { iterations: iter });
        }
        Ok(dw <= NEWTON_TOL * v.max(w))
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
        super::write_xv(z, x0, v0);
        eq.accel(t0, x0, v0, &mut z[2 * self.n..]);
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
}
