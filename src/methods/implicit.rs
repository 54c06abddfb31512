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

use std::ops::IndexMut;

use super::{Counts, StepError, Stepper, Tableau, axpy, combine, start_with_acceleration};
use crate::dim::Dim;
use crate::equations::Equation;
use crate::linalg::StageFactor;
use crate::real::Real;

/// Relative tolerance of Newton's iteration on a nonlinear force (see `converged`); with
/// quadratic convergence the error left is of the order of its square.
pub const NEWTON_TOL: f64 = 1e-10;
/// Newton iterations allowed per step before the step reports non-convergence.
pub const NEWTON_MAX_ITER: u32 = 50;

/// How many stages a [`StageSolver`] holds, and in what: a count known at compile time keeps
/// every per-stage quantity in an array (`[X; S]`), so that the stage loops unroll and, with the
/// fixed-size blocks of a small equation, a step runs without a run-time length; a count known
/// only at run time (a user's tableau) keeps them in vectors. The arithmetic is the same code.
pub(crate) trait Stages: Send + Sync + 'static {
    type Of<X: Clone + Send + Sync>: IndexMut<usize, Output = X>
        + AsMut<[X]>
        + AsRef<[X]>
        + Clone
        + Send
        + Sync;
    /// `s` values, the i-th `f(i)`.
    fn build<X: Clone + Send + Sync>(s: usize, f: impl FnMut(usize) -> X) -> Self::Of<X>;
    /// The number of stages, given the one at run time (`S` itself for a fixed count).
    fn count(s: usize) -> usize;
    /// Whether the count is known at compile time: the stage residual then loops over every
    /// `(i, j)` (the loop unrolls, and the zero coefficients are branches the compiler sees);
    /// otherwise over the nonzero coefficients of each row only.
    const FIXED: bool;
}

/// `S` stages, known at compile time.
pub(crate) struct Count<const S: usize>;

impl<const S: usize> Stages for Count<S> {
    type Of<X: Clone + Send + Sync> = [X; S];
    fn build<X: Clone + Send + Sync>(s: usize, f: impl FnMut(usize) -> X) -> [X; S] {
        assert_eq!(s, S, "a stage solver of {S} stages built for {s}");
        std::array::from_fn(f)
    }
    #[inline(always)]
    fn count(_: usize) -> usize {
        S
    }
    const FIXED: bool = true;
}

/// A number of stages known at run time.
pub(crate) struct AnyCount;

impl Stages for AnyCount {
    type Of<X: Clone + Send + Sync> = Vec<X>;
    fn build<X: Clone + Send + Sync>(s: usize, f: impl FnMut(usize) -> X) -> Vec<X> {
        (0..s).map(f).collect()
    }
    #[inline(always)]
    fn count(s: usize) -> usize {
        s
    }
    const FIXED: bool = false;
}

/// What stage i's arguments take from `W_j`: `(h^2 cx_ij, h cv_ij)`, each None where the
/// coefficient is zero.
type Term<T> = (Option<T>, Option<T>);

/// One stage's vector: an array of the equation's state length for a fixed-size equation (of
/// which the first `nx` or `nv` entries are used), a vector of exactly that length otherwise.
type Block<E, T> = <<E as Equation>::Dim as Dim>::Buf<T>;

/// Solves the stage equations described in the module documentation.
///
/// When the coefficients are lower triangular (diagonally implicit methods, and the
/// trapezoidal rule's Lobatto IIIA form with its explicit first stage) the stages are solved
/// one after another with n x n matrices `M - h Cv_ii Fv - h^2 Cx_ii Fx`, and a stage with zero
/// diagonal is explicit. This is cheaper, and it keeps partial pivoting away from the large
/// off-diagonal blocks that would otherwise cost digits at large steps. Other tableaux are
/// solved as one coupled system of size s n.
///
/// `C` says how many stages there are ([`Stages`]): the Newmark family has one
/// ([`OneStage`]), the built-in Runge-Kutta tableaux one to three, all known at compile time;
/// with the equation's fixed-size blocks and its fixed-size factor (`SmallFactor`), the stage
/// solve of a test equation has no run-time size in it.
pub(crate) struct StageSolver<E: Equation, T: Real, C: Stages = AnyCount> {
    s: usize,
    /// `cx` and `cv` as given, s x s row-major: which coefficients are zero, and (without
    /// [`StageSolver::with_coefficients`]) their values.
    cx: Vec<f64>,
    cv: Vec<f64>,
    ct: C::Of<f64>,
    /// `cx` and `cv` in the number type, where a method forms them there
    /// ([`StageSolver::with_coefficients`]).
    cx_t: Option<(Vec<T>, Vec<T>)>,
    /// `h^2 cx` and `h cv`, formed in the number type so that a double-double probe is the
    /// map of exactly this step (products rounded in f64 would perturb the method).
    hcx: Vec<T>,
    hcv: Vec<T>,
    /// Row i, column j: `(h^2 cx_ij, h cv_ij)`, each None where the coefficient is zero (the
    /// terms that stage i's arguments take from `W_j`); for a fixed count ([`Stages::FIXED`]).
    terms: C::Of<C::Of<Term<T>>>,
    /// Otherwise row i's nonzero terms only, `(j, h^2 cx_ij)` and `(j, h cv_ij)` in order of
    /// `j`: the same sums in the same order, without visiting the zeros (a 50-stage
    /// lower-triangular tableau has 1 225 of 2 500).
    xrows: Vec<Vec<(usize, T)>>,
    vrows: Vec<Vec<(usize, T)>>,
    /// Whether stage i of a triangular system is explicit (zero diagonal coefficients).
    explicit: C::Of<bool>,
    h: f64,
    linear: bool,
    triangular: bool,
    /// Predictors, filled by the stepper before `solve` ([`StageSolver::predictors_mut`]).
    px: C::Of<Block<E, T>>,
    pv: C::Of<Block<E, T>>,
    xs: C::Of<Block<E, T>>,
    vs: C::Of<Block<E, T>>,
    /// The stage accelerations: the solution after `solve`, the warm start before it.
    w: C::Of<Block<E, T>>,
    r: C::Of<Block<E, T>>,
    /// One factor for the coupled system, or one per implicit stage when triangular.
    factors: Vec<E::Factor<T>>,
    /// The coupled system's stage arguments and residual stacked by stage, as its factor takes
    /// them (empty when triangular).
    stack_x: Vec<T>,
    stack_v: Vec<T>,
    stack_r: Vec<T>,
}

/// The stage solver of the one-stage schemes (Newmark, generalized-alpha, BDF2, the implicit
/// compromise).
pub(crate) type OneStage<E, T> = StageSolver<E, T, Count<1>>;

/// The largest entry of `v` in absolute value (0 for none; NaN entries are passed over, as
/// `f64::max` does, in any order).
fn amax<T: Real>(v: &[T]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.to_f64().abs()))
}

impl<E: Equation, T: Real, C: Stages> StageSolver<E, T, C> {
    /// `cx` and `cv` are s x s row-major; `ct` the stage time fractions.
    pub fn new(eq: &E, s: usize, cx: Vec<f64>, cv: Vec<f64>, ct: Vec<f64>) -> Self {
        let (dim, nx, nv) = (eq.dim(), eq.nx(), eq.nv());
        let triangular =
            (0..s).all(|i| (i + 1..s).all(|j| cx[i * s + j] == 0.0 && cv[i * s + j] == 0.0));
        let factors = if triangular {
            (0..s).map(|_| eq.new_factor(1)).collect()
        } else {
            vec![eq.new_factor(s)]
        };
        let coupled = if triangular { 0 } else { s };
        let blocks = |n: usize| C::build(s, |_| dim.block::<T>(n));
        StageSolver {
            s,
            ct: C::build(s, |i| ct[i]),
            // A run-time count keeps its terms in `xrows` and `vrows`: rows of none here.
            terms: C::build(s, |_| {
                C::build(if C::FIXED { s } else { 0 }, |_| (None, None))
            }),
            xrows: Self::nonzero_rows(s, &cx),
            vrows: Self::nonzero_rows(s, &cv),
            explicit: C::build(s, |i| {
                triangular && cx[i * s + i] == 0.0 && cv[i * s + i] == 0.0
            }),
            hcx: vec![T::zero(); s * s],
            hcv: vec![T::zero(); s * s],
            cx,
            cv,
            cx_t: None,
            h: 0.0,
            linear: false,
            triangular,
            px: blocks(nx),
            pv: blocks(nv),
            xs: blocks(nx),
            vs: blocks(nv),
            w: blocks(nv),
            r: blocks(nv),
            factors,
            stack_x: vec![T::zero(); coupled * nx],
            stack_v: vec![T::zero(); coupled * nv],
            stack_r: vec![T::zero(); coupled * nv],
        }
    }

    /// The nonzero `(j, 0)` of each row of the `s x s` row-major `c` (none for a fixed count,
    /// [`Stages::FIXED`]); the values are set by `prepare`.
    fn nonzero_rows(s: usize, c: &[f64]) -> Vec<Vec<(usize, T)>> {
        if C::FIXED {
            return Vec::new();
        }
        (0..s)
            .map(|i| {
                (0..s)
                    .filter(|&j| c[i * s + j] != 0.0)
                    .map(|j| (j, T::zero()))
                    .collect()
            })
            .collect()
    }

    /// Use `cx` and `cv` formed in the number type (the `f64` ones given to `new` are their
    /// roundings, and decide only which coefficients are zero): a coefficient that is a
    /// rational function of the method's parameters keeps its relations to the others.
    pub fn with_coefficients(mut self, cx: Vec<T>, cv: Vec<T>) -> Self {
        self.cx_t = Some((cx, cv));
        self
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
        let s = self.s;
        if C::FIXED {
            for i in 0..s {
                for j in 0..s {
                    let ij = i * s + j;
                    self.terms[i][j] = (
                        (self.cx[ij] != 0.0).then_some(self.hcx[ij]),
                        (self.cv[ij] != 0.0).then_some(self.hcv[ij]),
                    );
                }
            }
        }
        for (rows, hc) in [(&mut self.xrows, &self.hcx), (&mut self.vrows, &self.hcv)] {
            for (i, row) in rows.iter_mut().enumerate() {
                for (j, c) in row.iter_mut() {
                    *c = hc[i * s + *j];
                }
            }
        }
        self.linear = eq.is_linear();
        for w in self.w.as_mut() {
            w.as_mut().fill(T::zero());
        }
        if self.linear {
            // The Jacobian of an affine force is the same everywhere: factor every matrix now.
            counts.jacobian_evals += 1;
            if self.triangular {
                for i in 0..self.s {
                    if !self.explicit[i] {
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
    #[inline(always)]
    fn residual(&mut self, eq: &E, t: f64, i: usize, counts: &mut Counts) {
        let (s, nx, nv) = (C::count(self.s), eq.nx(), eq.nv());
        let xs = &mut self.xs[i].as_mut()[..nx];
        let vs = &mut self.vs[i].as_mut()[..nv];
        xs.copy_from_slice(&self.px[i].as_ref()[..nx]);
        vs.copy_from_slice(&self.pv[i].as_ref()[..nv]);
        if C::FIXED {
            let terms = &self.terms[i];
            for j in 0..s {
                let wj = &self.w[j].as_ref()[..nv];
                let (cx, cv) = terms[j];
                if let Some(c) = cx.filter(|_| nx > 0) {
                    axpy(c, wj, xs);
                }
                if let Some(c) = cv {
                    axpy(c, wj, vs);
                }
            }
        } else {
            // The same sums in the same order as above, of the nonzero terms only.
            combine(xs, &self.xrows[i], self.w.as_ref());
            combine(vs, &self.vrows[i], self.w.as_ref());
        }
        eq.residual(
            t + self.ct[i] * self.h,
            xs,
            vs,
            &self.w[i].as_ref()[..nv],
            &mut self.r[i].as_mut()[..nv],
        );
        counts.force_evals += 1;
    }

    /// Solve for `w` from the predictors at time `t`.
    #[inline]
    pub fn solve(&mut self, eq: &E, t: f64, counts: &mut Counts) -> Result<(), StepError> {
        let (s, nx, nv) = (C::count(self.s), eq.nx(), eq.nv());
        if self.triangular {
            for i in 0..s {
                self.solve_stage(eq, t, i, counts)?;
            }
            return Ok(());
        }
        for iter in 1..=NEWTON_MAX_ITER {
            for i in 0..s {
                self.residual(eq, t, i, counts);
                self.stack_r[i * nv..(i + 1) * nv].copy_from_slice(&self.r[i].as_ref()[..nv]);
            }
            counts.newton_iterations += 1;
            if !self.linear {
                for i in 0..s {
                    self.stack_x[i * nx..(i + 1) * nx].copy_from_slice(&self.xs[i].as_ref()[..nx]);
                    self.stack_v[i * nv..(i + 1) * nv].copy_from_slice(&self.vs[i].as_ref()[..nv]);
                }
                eq.factor(
                    &mut self.factors[0],
                    &self.hcx,
                    &self.hcv,
                    Some((&self.stack_x, &self.stack_v)),
                )?;
                counts.jacobian_evals += self.s as u64;
                counts.factorizations += 1;
            }
            if !self.factors[0].solve(&mut self.stack_r) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            for i in 0..s {
                let dw = &self.stack_r[i * nv..(i + 1) * nv];
                for (w, r) in self.w[i].as_mut()[..nv].iter_mut().zip(dw) {
                    *w -= *r;
                }
            }
            if self.linear {
                return Ok(());
            }
            let stages = 0..s;
            let w = stages
                .clone()
                .fold(0.0f64, |m, i| m.max(amax(&self.w[i].as_ref()[..nv])));
            let v = stages.fold(0.0f64, |m, i| m.max(amax(&self.vs[i].as_ref()[..nv])));
            if self.converged(amax(&self.stack_r), w, v, iter)? {
                return Ok(());
            }
        }
        Err(StepError::NoConvergence {
            iterations: NEWTON_MAX_ITER,
        })
    }

    /// One stage of a triangular system: explicit, or Newton on its n x n block.
    #[inline(always)]
    fn solve_stage(
        &mut self,
        eq: &E,
        t: f64,
        i: usize,
        counts: &mut Counts,
    ) -> Result<(), StepError> {
        let (nx, nv) = (eq.nx(), eq.nv());
        if self.explicit[i] {
            // M W_i = F(X_i, V_i) with W_i absent from the arguments: with W_i = 0 the residual
            // is -F, and for M = I the stage is W_i = F (a system with a mass matrix solves
            // with its factor; see the system equations).
            self.w[i].as_mut()[..nv].fill(T::zero());
            self.residual(eq, t, i, counts);
            let r = &mut self.r[i].as_mut()[..nv];
            if !eq.explicit_stage_solve(r) {
                return Err(StepError::Singular);
            }
            for (w, r) in self.w[i].as_mut()[..nv].iter_mut().zip(r.iter()) {
                *w = -*r;
            }
            return Ok(());
        }
        for iter in 1..=NEWTON_MAX_ITER {
            self.residual(eq, t, i, counts);
            counts.newton_iterations += 1;
            if !self.linear {
                let (cx, cv) = self.stage_coefficients(i);
                let at = (&self.xs[i].as_ref()[..nx], &self.vs[i].as_ref()[..nv]);
                eq.factor(&mut self.factors[i], &cx, &cv, Some(at))?;
                counts.jacobian_evals += 1;
                counts.factorizations += 1;
            }
            let r = &mut self.r[i].as_mut()[..nv];
            if !self.factors[i].solve(r) {
                return Err(StepError::Singular);
            }
            counts.linear_solves += 1;
            for (w, r) in self.w[i].as_mut()[..nv].iter_mut().zip(r.iter()) {
                *w -= *r;
            }
            if self.linear {
                return Ok(());
            }
            let (dw, w) = (amax(r), amax(&self.w[i].as_ref()[..nv]));
            if self.converged(dw, w, amax(&self.vs[i].as_ref()[..nv]), iter)? {
                return Ok(());
            }
        }
        Err(StepError::NoConvergence {
            iterations: NEWTON_MAX_ITER,
        })
    }

    /// Newton's stopping test, given the largest entries of the update `dW`, of `W` and of the
    /// stage velocity `V`: the change the update makes to the stage velocity, `h |dW|`, is
    /// below [`NEWTON_TOL`] times the size of the stage velocity (`|V|` or `h |W|`), so the
    /// test is relative at every scale of v.
    fn converged(&self, dw: f64, w: f64, v: f64, iter: u32) -> Result<bool, StepError> {
        let (dw, w) = (self.h * dw, self.h * w);
        if !(dw.is_finite() && w.is_finite()) {
            return Err(StepError::NoConvergence { iterations: iter });
        }
        Ok(dw <= NEWTON_TOL * v.max(w))
    }

    /// Stage i's predictors `px_i` (nx entries) and `pv_i` (nv), which the stepper fills before
    /// [`StageSolver::solve`].
    #[inline(always)]
    pub fn predictors_mut(&mut self, i: usize, nx: usize, nv: usize) -> (&mut [T], &mut [T]) {
        (
            &mut self.px[i].as_mut()[..nx],
            &mut self.pv[i].as_mut()[..nv],
        )
    }

    /// Stage i's predictors and, after [`StageSolver::solve`], its acceleration `W_i`.
    #[inline(always)]
    pub fn stage(&self, i: usize, nx: usize, nv: usize) -> (&[T], &[T], &[T]) {
        (
            &self.px[i].as_ref()[..nx],
            &self.pv[i].as_ref()[..nv],
            &self.w[i].as_ref()[..nv],
        )
    }

    /// Stage j's acceleration, of `nv` entries.
    #[inline(always)]
    pub fn w(&self, j: usize, nv: usize) -> &[T] {
        &self.w[j].as_ref()[..nv]
    }
}

/// Implicit Runge-Kutta from any Butcher tableau.
///
/// On the first-order form `y' = (v, a)` the stages are `Kx_i = v0 + h sum_j a_ij W_j` and
/// `W_i = a(X_i, V_i)` with `X_i = x0 + h c'_i v0 + h^2 sum_j (A^2)_ij W_j`,
/// `V_i = v0 + h sum_j a_ij W_j` (`c'` the row sums of A): the position stages are eliminated
/// and only the s velocity stages are solved for. The update is
/// `x1 = x0 + h (sum b) v0 + h^2 sum_j (b^T A)_j W_j`, `v1 = v0 + h sum_i b_i W_i`.
///
/// Tableaux of one, two and three stages (Backward Euler and the implicit midpoint rule, the
/// trapezoidal rule, Bathe's) run with the stage count known at compile time; others with it
/// known at run time. Both are the same code ([`Stages`]).
pub struct ImplicitRk<E: Equation, T: Real>(RkStages<E, T>);

enum RkStages<E: Equation, T: Real> {
    One(Rk<E, T, Count<1>>),
    Two(Rk<E, T, Count<2>>),
    Three(Rk<E, T, Count<3>>),
    /// Boxed: a stepper of this many stages is rare, and its vectors make it large.
    Any(Box<Rk<E, T, AnyCount>>),
}

/// [`ImplicitRk`] with `C` stages.
struct Rk<E: Equation, T: Real, C: Stages> {
    solver: StageSolver<E, T, C>,
    s: usize,
    rowsum: Vec<f64>,
    b: Vec<f64>,
    bsum: f64,
    ba: Vec<f64>,
    /// `h c'_i`, `h b_i`, `h sum b`, `h^2 (b^T A)_j`, formed in `T` by `prepare`.
    hrowsum: C::Of<T>,
    hb: C::Of<T>,
    hbsum: T,
    h2ba: C::Of<T>,
}

impl<E: Equation, T: Real> ImplicitRk<E, T> {
    pub fn new(t: &Tableau, eq: &E) -> Self {
        ImplicitRk(match t.stages() {
            1 => RkStages::One(Rk::new(t, eq)),
            2 => RkStages::Two(Rk::new(t, eq)),
            3 => RkStages::Three(Rk::new(t, eq)),
            _ => RkStages::Any(Box::new(Rk::new(t, eq))),
        })
    }
}

impl<E: Equation, T: Real, C: Stages> Rk<E, T, C> {
    fn new(t: &Tableau, eq: &E) -> Self {
        let s = t.stages();
        let ba = (0..s)
            .map(|j| (0..s).map(|i| t.b[i] * t.a(i, j)).sum())
            .collect();
        Rk {
            solver: StageSolver::new(eq, s, t.a_squared().to_vec(), t.a.clone(), t.c.clone()),
            s,
            rowsum: (0..s).map(|i| (0..s).map(|j| t.a(i, j)).sum()).collect(),
            bsum: t.b.iter().sum(),
            b: t.b.clone(),
            ba,
            hrowsum: C::build(s, |_| T::zero()),
            hb: C::build(s, |_| T::zero()),
            hbsum: T::zero(),
            h2ba: C::build(s, |_| T::zero()),
        }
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

    #[inline(always)]
    fn step(&mut self, eq: &E, t: f64, z: &mut [T], counts: &mut Counts) -> Result<(), StepError> {
        let (s, nx, nv) = (C::count(self.s), eq.nx(), eq.nv());
        let (x, v) = z.split_at_mut(nx);
        for i in 0..s {
            let (px, pv) = self.solver.predictors_mut(i, nx, nv);
            px.copy_from_slice(x);
            axpy(self.hrowsum[i], &v[..nx], px);
            pv.copy_from_slice(v);
        }
        self.solver.solve(eq, t, counts)?;
        if nx > 0 {
            axpy(self.hbsum, &v[..nx], x);
            for j in 0..s {
                axpy(self.h2ba[j], self.solver.w(j, nv), x);
            }
        }
        for i in 0..s {
            axpy(self.hb[i], self.solver.w(i, nv), v);
        }
        Ok(())
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for ImplicitRk<E, T> {
    type State = <E::Dim as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().zeros()
    }

    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        match &mut self.0 {
            RkStages::One(rk) => rk.prepare(eq, h, counts),
            RkStages::Two(rk) => rk.prepare(eq, h, counts),
            RkStages::Three(rk) => rk.prepare(eq, h, counts),
            RkStages::Any(rk) => rk.prepare(eq, h, counts),
        }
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
        match &mut self.0 {
            RkStages::One(rk) => rk.step(eq, t, z, counts),
            RkStages::Two(rk) => rk.step(eq, t, z, counts),
            RkStages::Three(rk) => rk.step(eq, t, z, counts),
            RkStages::Any(rk) => rk.step(eq, t, z, counts),
        }
    }
}

/// Newmark's method (Newmark 1959; Hughes, *The Finite Element Method*, 9.1):
/// `x1 = x0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1)`, `v1 = v0 + h ((1 - gamma) a0 + gamma a1)`,
/// `a1 = a(x1, v1)`. The internal state is `[x; v; a]`, and after a step `a` is the
/// acceleration of the rest ([`Stepper::cached`]). beta = 1/4, gamma = 1/2 is the average
/// acceleration (trapezoidal) rule; beta = 0, gamma = 1/2 the central difference.
pub struct Newmark<E: Equation, T: Real> {
    solver: OneStage<E, T>,
    beta: f64,
    gamma: f64,
    /// `h`, `h^2 (1/2 - beta)`, `h (1 - gamma)`, `h^2 beta`, `h gamma`, formed in `T`.
    c: [T; 5],
}

impl<E: Equation, T: Real> Newmark<E, T> {
    pub fn new(beta: f64, gamma: f64, eq: &E) -> Self {
        Newmark {
            solver: OneStage::new(eq, 1, vec![beta], vec![gamma], vec![1.0]),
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
        let n = eq.nx();
        let [ht, h2b, hg, bb, gg] = self.c;
        let (x, rest) = z.as_mut().split_at_mut(n);
        let (v, a) = rest.split_at_mut(n);
        let (px, pv) = self.solver.predictors_mut(0, n, n);
        for i in 0..n {
            px[i] = x[i] + ht * v[i] + h2b * a[i];
            pv[i] = v[i] + hg * a[i];
        }
        self.solver.solve(eq, t, counts)?;
        let (px, pv, w) = self.solver.stage(0, n, n);
        for i in 0..n {
            x[i] = px[i] + bb * w[i];
            v[i] = pv[i] + gg * w[i];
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
    solver: OneStage<E, T>,
    /// `h/2`, `h`, `h^2/2`, formed in `T`.
    c: [T; 3],
}

impl<E: Equation, T: Real> ImplicitCompromise<E, T> {
    pub fn new(eq: &E) -> Self {
        ImplicitCompromise {
            solver: OneStage::new(eq, 1, vec![0.25], vec![1.0], vec![0.5]),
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
        let n = eq.nx();
        let [hh, ht, h2] = self.c;
        let (x, v) = z.as_mut().split_at_mut(n);
        let (px, pv) = self.solver.predictors_mut(0, n, n);
        for i in 0..n {
            px[i] = x[i] + hh * v[i];
            pv[i] = v[i];
        }
        self.solver.solve(eq, t, counts)?;
        let w = self.solver.w(0, n);
        for i in 0..n {
            x[i] += ht * v[i] + h2 * w[i];
            v[i] += ht * w[i];
        }
        Ok(())
    }
}
