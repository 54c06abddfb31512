//! The algebra of a Butcher tableau, from its coefficients alone: classical order from the
//! order conditions on rooted trees, stage order, the consistency of `c`, the structure of `A`,
//! and the stability function's A- and L-stability and `|R(inf)|`.
//!
//! # Order conditions
//! A method has order p when `Phi(t) = 1/gamma(t)` for every rooted tree t with at most p
//! vertices, `Phi(t) = b^T phi(t)` its elementary weight and `gamma(t)` its density (Butcher;
//! Hairer, Norsett and Wanner, *Solving ODEs I*, II.2). The stage vector of a tree is the
//! entrywise product over its root's children of `A phi(child)`. For an autonomous problem
//! `c` never enters (a leaf child gives `A 1`). For a time-dependent problem `y' = f(t, y)`
//! teq evaluates `f` at `t_n + c_i h`, which is the partitioned method `(A, b)` for y and
//! `(any A' with A' 1 = c, b)` for t, whose order conditions are those of the trees whose
//! leaves are of two kinds (Hairer, Norsett and Wanner II.15, P-series with `t' = 1`): a
//! y-leaf gives `A 1` and a t-leaf gives `c`; `t' = 1` has no derivatives, so a t-vertex is
//! always a leaf. When `c = A 1` both give the same conditions, the classical ones.
//!
//! `order` is the order for time-dependent problems (the two-kind trees), `order_autonomous`
//! the order with `c = A 1` (one kind of leaf). Trees are checked up to [`MAX_ORDER`]; a
//! tableau that satisfies every condition up to it has order at least [`MAX_ORDER`].
//!
//! # Exact and float arithmetic
//! Where every coefficient is an exact rational ([`Rational`], from `"1/6"` strings, integers
//! and dyadic floats such as 0.5), every condition is decided exactly. Otherwise (or where a
//! 128-bit numerator or denominator would overflow, and the analysis falls back to floats)
//! a condition `x = y` holds when `|x - y| <= FLOAT_TOL * m`, `m` being the same sum computed
//! with the absolute values of the coefficients (the size of its terms): a bound on rounding
//! with room for 64 operations. A weight off by 1e-9 therefore fails.

use serde::Serialize;

use super::Tableau;
use crate::num::rational::Rational;

/// Trees are checked up to this many vertices.
pub const MAX_ORDER: u32 = 10;
/// Relative tolerance of a float condition (see the module documentation).
pub const FLOAT_TOL: f64 = 64.0 * f64::EPSILON;
/// A float coefficient of the stability polynomials is zero when below this times the bound
/// `C(s, k) r^k` on it (`r` the largest absolute row sum of the matrix).
pub const POLY_TOL: f64 = 1e-12;
/// Float A-stability: `|R(iy)| <= 1 + STABILITY_TOL` on the sampled axis, poles with
/// `Re > STABILITY_TOL |pole|`; L-stability: `|R(inf)| <= STABILITY_TOL`.
pub const STABILITY_TOL: f64 = 1e-9;
/// Samples of the imaginary axis in float A-stability, log-spaced in `[1e-4, 1e4]`.
pub const AXIS_SAMPLES: usize = 4001;
/// The stability function is computed for tableaux of at most this many stages (its
/// polynomials cost `s^4`); beyond, the stability fields are absent.
pub const MAX_STABILITY_STAGES: usize = 64;

/// What `A`'s structure is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Strictly lower triangular.
    Explicit,
    /// Lower triangular, with different nonzero diagonal entries.
    DiagonallyImplicit,
    /// Lower triangular, every nonzero diagonal entry the same (an explicit first stage, as
    /// in ESDIRK methods and the trapezoidal rule, is allowed).
    SinglyDiagonallyImplicit,
    FullyImplicit,
}

impl Kind {
    pub fn text(self) -> &'static str {
        match self {
            Kind::Explicit => "explicit",
            Kind::DiagonallyImplicit => "diagonally implicit",
            Kind::SinglyDiagonallyImplicit => "singly diagonally implicit",
            Kind::FullyImplicit => "fully implicit",
        }
    }
}

/// How the conditions were decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Arithmetic {
    /// Every coefficient rational, every decision exact.
    Exact,
    /// Float coefficients, decisions within the stated tolerances.
    Float,
    /// Rational coefficients whose exact arithmetic overflowed 128 bits: floats, with the
    /// stated tolerances.
    FloatAfterOverflow,
}

/// What the coefficients say.
#[derive(Clone, Debug, Serialize)]
pub struct Algebra {
    pub stages: usize,
    pub kind: Kind,
    pub arithmetic: Arithmetic,
    /// Classical order for time-dependent problems, with the tableau's own `c`.
    pub order: u32,
    /// The conditions hold through [`MAX_ORDER`]: the order is at least `order`.
    pub order_is_lower_bound: bool,
    /// The order on autonomous problems (the conditions with `c = A 1`), where `c` is not
    /// consistent; None where it is (it equals `order`).
    pub order_autonomous: Option<u32>,
    /// The largest residual `|Phi(t) - 1/gamma(t)|` of the trees of each order from 1, to the
    /// first order that fails (of the time-dependent conditions).
    #[serde(serialize_with = "residuals")]
    pub max_residual: Vec<f64>,
    pub stage_order: u32,
    /// Every `c_i` equals the sum of row i of A.
    pub c_consistent: bool,
    /// The rows (from 0) whose `c_i` differs from the row sum.
    pub c_inconsistent_rows: Vec<usize>,
    pub stiffly_accurate: bool,
    /// None where the stability function was not computed (more than
    /// [`MAX_STABILITY_STAGES`] stages, or [`orders`] only).
    pub a_stable: Option<bool>,
    pub l_stable: Option<bool>,
    /// `|R(inf)|`, infinite for an explicit method.
    #[serde(serialize_with = "crate::num::field::opt")]
    pub rho_inf: Option<f64>,
    /// nodepy's `principal_error_norm`: the 2-norm of `(Phi(t) - 1/gamma(t)) / sigma(t)` over
    /// the trees of order `order + 1` (leaves weighted by `c`); where `c` is not `A 1`, over
    /// the two-kind trees that define `order`. None when the order is only a lower bound.
    #[serde(serialize_with = "crate::num::field::opt")]
    pub principal_error_norm: Option<f64>,
    /// The stability function `R(z) = P(z)/Q(z)`, coefficients from `z^0` (exact as `p/q`
    /// where the arithmetic is exact), common factors cancelled in exact arithmetic.
    pub stability_numerator: Vec<String>,
    pub stability_denominator: Vec<String>,
}

fn residuals<S: serde::Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for x in v {
        seq.serialize_element(&crate::num::field::Num(*x))?;
    }
    seq.end()
}

/// Exact coefficients of a tableau, row-major like [`Tableau::a`].
#[derive(Clone, Debug, PartialEq)]
pub struct Exact {
    pub a: Vec<Rational>,
    pub b: Vec<Rational>,
    pub c: Vec<Rational>,
}

/// A number the algebra computes with: every operation may fail (an exact overflow).
trait Scalar: Copy + PartialEq + std::fmt::Debug {
    const EXACT: bool;
    fn int(n: i64) -> Self;
    fn add(self, o: Self) -> Option<Self>;
    fn mul(self, o: Self) -> Option<Self>;
    fn div(self, o: Self) -> Option<Self>;
    fn neg(self) -> Self;
    fn f(self) -> f64;
    fn is_zero(self) -> bool;
    fn text(self) -> String;
    /// The stability function `P/Q` (common factors cancelled where that is exact) and its
    /// A-stability.
    fn stability(t: &Tableau, p: Vec<Self>, q: Vec<Self>) -> Option<(Vec<Self>, Vec<Self>, bool)>;
    fn sub(self, o: Self) -> Option<Self> {
        self.add(o.neg())
    }
}

impl Scalar for f64 {
    const EXACT: bool = false;
    fn int(n: i64) -> f64 {
        n as f64
    }
    fn add(self, o: f64) -> Option<f64> {
        Some(self + o)
    }
    fn mul(self, o: f64) -> Option<f64> {
        Some(self * o)
    }
    fn div(self, o: f64) -> Option<f64> {
        Some(self / o)
    }
    fn neg(self) -> f64 {
        -self
    }
    fn f(self) -> f64 {
        self
    }
    fn is_zero(self) -> bool {
        self == 0.0
    }
    fn text(self) -> String {
        crate::num::Num(self).to_string()
    }
    fn stability(t: &Tableau, p: Vec<f64>, q: Vec<f64>) -> Option<(Vec<f64>, Vec<f64>, bool)> {
        let a = float_a_stable(t, &p, &q);
        Some((p, q, a))
    }
}

impl Scalar for Rational {
    const EXACT: bool = true;
    fn int(n: i64) -> Rational {
        Rational::int(n)
    }
    fn add(self, o: Rational) -> Option<Rational> {
        self.checked_add(o)
    }
    fn mul(self, o: Rational) -> Option<Rational> {
        self.checked_mul(o)
    }
    fn div(self, o: Rational) -> Option<Rational> {
        self.checked_div(o)
    }
    fn neg(self) -> Rational {
        -self
    }
    fn f(self) -> f64 {
        self.to_f64()
    }
    fn is_zero(self) -> bool {
        Rational::is_zero(self)
    }
    fn text(self) -> String {
        self.to_string()
    }
    fn stability(
        _: &Tableau,
        p: Vec<Rational>,
        q: Vec<Rational>,
    ) -> Option<(Vec<Rational>, Vec<Rational>, bool)> {
        exact::stability(&p, &q)
    }
}

/// `x = 0` within rounding: exactly for rationals, `|x| <= FLOAT_TOL * scale` for floats.
fn negligible<S: Scalar>(x: S, scale: f64) -> bool {
    if S::EXACT {
        x.is_zero()
    } else {
        x.f().abs() <= FLOAT_TOL * scale
    }
}

/// A tableau's coefficients in one arithmetic.
struct Coefs<S> {
    s: usize,
    a: Vec<S>,
    b: Vec<S>,
    c: Vec<S>,
}

impl<S: Scalar> Coefs<S> {
    fn a(&self, i: usize, j: usize) -> S {
        self.a[i * self.s + j]
    }

    /// `A v`.
    fn apply(&self, v: &[S]) -> Option<Vec<S>> {
        (0..self.s)
            .map(|i| {
                (0..self.s).try_fold(S::int(0), |acc, j| {
                    let t = self.a(i, j).mul(v[j])?;
                    acc.add(t)
                })
            })
            .collect()
    }

    fn dot_b(&self, v: &[S]) -> Option<S> {
        (0..self.s).try_fold(S::int(0), |acc, i| acc.add(self.b[i].mul(v[i])?))
    }

    fn row_sums(&self) -> Option<Vec<S>> {
        self.apply(&vec![S::int(1); self.s])
    }
}

fn abs_coefs(t: &Tableau) -> Coefs<f64> {
    Coefs {
        s: t.stages(),
        a: t.a.iter().map(|x| x.abs()).collect(),
        b: t.b.iter().map(|x| x.abs()).collect(),
        c: t.c.iter().map(|x| x.abs()).collect(),
    }
}

/// A child of a tree's root: a t-leaf, or a tree of the forest (by its index).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Atom {
    T,
    Y(usize),
}

#[derive(Clone, Debug)]
struct Tree {
    order: u32,
    /// The root's children with multiplicities.
    children: Vec<(Atom, u32)>,
    gamma: u64,
    sigma: u64,
}

/// The rooted trees by order, generated as they are needed: with `bicolored`, the trees whose
/// leaves may also be t-leaves (the root is always a y-vertex).
struct Forest {
    bicolored: bool,
    trees: Vec<Tree>,
    by_order: Vec<Vec<usize>>,
}

impl Forest {
    fn new(bicolored: bool) -> Forest {
        Forest {
            bicolored,
            trees: vec![Tree {
                order: 1,
                children: Vec::new(),
                gamma: 1,
                sigma: 1,
            }],
            by_order: vec![vec![0]],
        }
    }

    fn ids(&mut self, order: u32) -> &[usize] {
        self.grow_to(order);
        &self.by_order[order as usize - 1]
    }

    fn grow_to(&mut self, order: u32) {
        while (self.by_order.len() as u32) < order {
            let n = self.by_order.len() as u32 + 1;
            let mut atoms: Vec<(Atom, u32)> = Vec::new();
            if self.bicolored {
                atoms.push((Atom::T, 1));
            }
            atoms.extend(
                self.trees
                    .iter()
                    .enumerate()
                    .map(|(i, t)| (Atom::Y(i), t.order)),
            );
            let mut chosen = Vec::new();
            let mut made = Vec::new();
            multisets(&atoms, n - 1, 0, &mut chosen, &mut made);
            let mut ids = Vec::with_capacity(made.len());
            for pick in made {
                let mut children: Vec<(Atom, u32)> = Vec::new();
                for k in pick {
                    match children.last_mut() {
                        Some((a, m)) if *a == atoms[k].0 => *m += 1,
                        _ => children.push((atoms[k].0, 1)),
                    }
                }
                let (mut gamma, mut sigma) = (u64::from(n), 1u64);
                for &(a, m) in &children {
                    let (g, s) = match a {
                        Atom::T => (1, 1),
                        Atom::Y(i) => (self.trees[i].gamma, self.trees[i].sigma),
                    };
                    gamma *= g.pow(m);
                    sigma *= s.pow(m) * (1..=u64::from(m)).product::<u64>();
                }
                ids.push(self.trees.len());
                self.trees.push(Tree {
                    order: n,
                    children,
                    gamma,
                    sigma,
                });
            }
            self.by_order.push(ids);
        }
    }
}

/// Every multiset of atoms (non-decreasing indices from `start`) whose orders sum to `rest`.
fn multisets(
    atoms: &[(Atom, u32)],
    rest: u32,
    start: usize,
    chosen: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    if rest == 0 {
        out.push(chosen.clone());
        return;
    }
    for k in start..atoms.len() {
        if atoms[k].1 <= rest {
            chosen.push(k);
            multisets(atoms, rest - atoms[k].1, k, chosen, out);
            chosen.pop();
        }
    }
}

/// The stage vectors `phi(t)` and `A phi(t)` of a forest's trees, computed as they are needed.
struct Weights<S> {
    /// A leaf child weighs `c` (nodepy's elementary weights) rather than `A 1`.
    leaf_is_c: bool,
    phi: Vec<Vec<S>>,
    aphi: Vec<Vec<S>>,
}

impl<S: Scalar> Weights<S> {
    fn new(leaf_is_c: bool) -> Self {
        Weights {
            leaf_is_c,
            phi: Vec::new(),
            aphi: Vec::new(),
        }
    }

    /// `Phi(t) = b^T phi(t)` for tree `id` (every tree before it computed first).
    fn weight(&mut self, f: &Forest, k: &Coefs<S>, id: usize) -> Option<S> {
        while self.phi.len() <= id {
            let t = &f.trees[self.phi.len()];
            let mut phi = vec![S::int(1); k.s];
            for &(a, m) in &t.children {
                let v = match a {
                    Atom::T => &k.c,
                    Atom::Y(j) => &self.aphi[j],
                };
                for _ in 0..m {
                    for i in 0..k.s {
                        phi[i] = phi[i].mul(v[i])?;
                    }
                }
            }
            let aphi = if self.phi.is_empty() && self.leaf_is_c {
                k.c.clone()
            } else {
                k.apply(&phi)?
            };
            self.phi.push(phi);
            self.aphi.push(aphi);
        }
        k.dot_b(&self.phi[id])
    }
}

/// The order by the conditions of `forest` (with `leaf_is_c` for one-kind trees), and the
/// largest residual of each order checked.
fn order_by<S: Scalar>(
    k: &Coefs<S>,
    abs: &Coefs<f64>,
    forest: &mut Forest,
    leaf_is_c: bool,
) -> Option<(u32, Vec<f64>)> {
    let (mut w, mut m) = (Weights::<S>::new(leaf_is_c), Weights::<f64>::new(leaf_is_c));
    let mut worst = Vec::new();
    for n in 1..=MAX_ORDER {
        let ids = forest.ids(n).to_vec();
        let (mut ok, mut max) = (true, 0.0f64);
        for id in ids {
            let inv_gamma = S::int(1).div(S::int(forest.trees[id].gamma as i64))?;
            let r = w.weight(forest, k, id)?.sub(inv_gamma)?;
            let scale = if S::EXACT {
                0.0
            } else {
                m.weight(forest, abs, id)? + inv_gamma.f()
            };
            ok &= negligible(r, scale);
            max = max.max(r.f().abs());
        }
        worst.push(max);
        if !ok {
            return Some((n - 1, worst));
        }
    }
    Some((MAX_ORDER, worst))
}

/// nodepy's principal error norm at order `n` (one-kind trees, leaves weighted by `c`); with
/// `two_kinds` (an inconsistent `c`), over the two-kind trees instead, whose symmetries are
/// those of the coloured trees.
fn error_norm<S: Scalar>(k: &Coefs<S>, n: u32, two_kinds: bool) -> Option<f64> {
    let mut forest = Forest::new(two_kinds);
    let mut w = Weights::<S>::new(!two_kinds);
    let mut sum = S::int(0);
    for id in forest.ids(n).to_vec() {
        let t = &forest.trees[id];
        let (g, s) = (S::int(t.gamma as i64), S::int(t.sigma as i64));
        let tau = w.weight(&forest, k, id)?.sub(S::int(1).div(g)?)?.div(s)?;
        sum = sum.add(tau.mul(tau)?)?;
    }
    Some(sum.f().sqrt())
}

/// The largest q with `B(xi)`: `b^T c^(xi-1) = 1/xi` and `C(xi)`: `A c^(xi-1) = c^xi / xi` for
/// every `xi <= q` (nodepy's `stage_order`).
fn stage_order<S: Scalar>(k: &Coefs<S>, abs: &Coefs<f64>) -> Option<u32> {
    let s = k.s;
    let (mut pow, mut apow) = (vec![S::int(1); s], vec![1.0f64; s]); // c^(xi-1)
    for xi in 1..=(2 * s as u32 + 2) {
        let inv = S::int(1).div(S::int(i64::from(xi)))?;
        let b_ok = negligible(k.dot_b(&pow)?.sub(inv)?, abs.dot_b(&apow)? + inv.f());
        let next: Vec<S> = (0..s).map(|i| pow[i].mul(k.c[i])).collect::<Option<_>>()?;
        let anext: Vec<f64> = (0..s).map(|i| apow[i] * abs.c[i]).collect();
        let ac = k.apply(&pow)?;
        let aac = abs.apply(&apow)?;
        let c_ok = (0..s).try_fold(true, |ok, i| {
            let r = ac[i].sub(next[i].mul(inv)?)?;
            Some(ok && negligible(r, aac[i] + anext[i] * inv.f()))
        })?;
        if !(b_ok && c_ok) {
            return Some(xi - 1);
        }
        pow = next;
        apow = anext;
    }
    Some(2 * s as u32 + 2)
}

/// The coefficients of `det(I - z M)` from `z^0` (Faddeev-LeVerrier on M's characteristic
/// polynomial), trimmed of zero leading terms (exactly, or within [`POLY_TOL`]).
fn det_poly<S: Scalar>(m: &[S], s: usize) -> Option<Vec<S>> {
    let mul = |x: &[S], y: &[S]| -> Option<Vec<S>> {
        let mut out = vec![S::int(0); s * s];
        for i in 0..s {
            for j in 0..s {
                let mut acc = S::int(0);
                for l in 0..s {
                    acc = acc.add(x[i * s + l].mul(y[l * s + j])?)?;
                }
                out[i * s + j] = acc;
            }
        }
        Some(out)
    };
    // chi(lambda) = sum chi[j] lambda^j, chi[s] = 1; det(I - z M) = sum chi[s - k] z^k.
    let mut chi = vec![S::int(0); s + 1];
    chi[s] = S::int(1);
    let mut mk = vec![S::int(0); s * s];
    for k in 1..=s {
        let mut next = mul(m, &mk)?;
        for i in 0..s {
            next[i * s + i] = next[i * s + i].add(chi[s - k + 1])?;
        }
        let am = mul(m, &next)?;
        let tr = (0..s).try_fold(S::int(0), |acc, i| acc.add(am[i * s + i]))?;
        chi[s - k] = tr.div(S::int(k as i64))?.neg();
        mk = next;
    }
    let mut q: Vec<S> = (0..=s).map(|k| chi[s - k]).collect();
    let r = (0..s)
        .map(|i| (0..s).map(|j| m[i * s + j].f().abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let binom = |k: usize| (0..k).fold(1.0, |acc, j| acc * (s - j) as f64 / (j + 1) as f64);
    while q.len() > 1 {
        let k = q.len() - 1;
        let last = q[k];
        let zero = if S::EXACT {
            last.is_zero()
        } else {
            last.f().abs() <= POLY_TOL * binom(k) * r.powi(k as i32)
        };
        if !zero {
            break;
        }
        q.pop();
    }
    Some(q)
}

/// Everything but the SSP coefficient (the stability function and the error norm only when
/// `full`), in one arithmetic; None on an exact overflow.
fn analyze_in<S: Scalar>(
    t: &Tableau,
    k: &Coefs<S>,
    arithmetic: Arithmetic,
    full: bool,
) -> Option<Algebra> {
    let s = k.s;
    let abs = abs_coefs(t);
    let sums = k.row_sums()?;
    let abs_sums = abs.row_sums()?;
    let mut bad_rows = Vec::new();
    for i in 0..s {
        if !negligible(k.c[i].sub(sums[i])?, abs.c[i] + abs_sums[i]) {
            bad_rows.push(i);
        }
    }
    let consistent = bad_rows.is_empty();
    // With c = A 1, the one-kind trees (a leaf weighs c, nodepy's way, = A 1); otherwise the
    // two-kind trees, whose y-leaves weigh A 1 and t-leaves c.
    let (order, max_residual) = order_by(k, &abs, &mut Forest::new(!consistent), consistent)?;
    let order_autonomous = if consistent {
        None
    } else {
        Some(order_by(k, &abs, &mut Forest::new(false), false)?.0)
    };
    let lower_bound = order == MAX_ORDER;
    let principal_error_norm = if lower_bound || !full {
        None
    } else {
        Some(error_norm(k, order + 1, !consistent)?)
    };
    let stiffly_accurate = (0..s).try_fold(true, |ok, j| {
        let r = k.a(s - 1, j).sub(k.b[j])?;
        Some(ok && negligible(r, abs.a(s - 1, j) + abs.b[j]))
    })?;
    let stability = if full && s <= MAX_STABILITY_STAGES {
        Some(stability_of(t, k)?)
    } else {
        None
    };
    Some(Algebra {
        stages: s,
        kind: kind(t),
        arithmetic,
        order,
        order_is_lower_bound: lower_bound,
        order_autonomous,
        max_residual,
        stage_order: stage_order(k, &abs)?,
        c_consistent: consistent,
        c_inconsistent_rows: bad_rows,
        stiffly_accurate,
        a_stable: stability.as_ref().map(|x| x.a_stable),
        l_stable: stability.as_ref().map(|x| x.l_stable),
        rho_inf: stability.as_ref().map(|x| x.rho_inf),
        principal_error_norm,
        stability_numerator: stability.as_ref().map(|x| x.p.clone()).unwrap_or_default(),
        stability_denominator: stability.map(|x| x.q).unwrap_or_default(),
    })
}

struct Stability {
    a_stable: bool,
    l_stable: bool,
    rho_inf: f64,
    p: Vec<String>,
    q: Vec<String>,
}

/// `R(z) = P(z)/Q(z)`: `Q = det(I - z A)`, `P = det(I - z (A - e b^T))`, and what it says.
fn stability_of<S: Scalar>(t: &Tableau, k: &Coefs<S>) -> Option<Stability> {
    let s = k.s;
    let q = det_poly(&k.a, s)?;
    let pm: Vec<S> = (0..s * s)
        .map(|ij| k.a[ij].sub(k.b[ij % s]))
        .collect::<Option<_>>()?;
    let p = det_poly(&pm, s)?;
    let (p, q, a_stable) = S::stability(t, p, q)?;
    let rho_inf = match p.len().cmp(&q.len()) {
        std::cmp::Ordering::Greater => f64::INFINITY,
        std::cmp::Ordering::Equal => p[p.len() - 1].div(q[q.len() - 1])?.f().abs(),
        std::cmp::Ordering::Less => 0.0,
    };
    let l_stable = a_stable
        && if S::EXACT {
            p.len() < q.len()
        } else {
            rho_inf <= STABILITY_TOL
        };
    Some(Stability {
        a_stable,
        l_stable,
        rho_inf,
        p: p.iter().map(|x| x.text()).collect(),
        q: q.iter().map(|x| x.text()).collect(),
    })
}

fn kind(t: &Tableau) -> Kind {
    let s = t.stages();
    if t.is_explicit() {
        return Kind::Explicit;
    }
    if !t.is_lower_triangular() {
        return Kind::FullyImplicit;
    }
    let mut diag = (0..s).map(|i| t.a(i, i)).filter(|&d| d != 0.0);
    let first = diag.next();
    if diag.all(|d| Some(d) == first) {
        Kind::SinglyDiagonallyImplicit
    } else {
        Kind::DiagonallyImplicit
    }
}

/// Float A-stability (see [`STABILITY_TOL`]): no pole in `Re z <= 0` (every nonzero eigenvalue
/// `mu` of A, the poles being `1/mu`, with `Re mu > STABILITY_TOL |mu|`), `|R(inf)|` and
/// `|R(iy)|` on [`AXIS_SAMPLES`] log-spaced `y` in `[1e-4, 1e4]` at most `1 + STABILITY_TOL`.
fn float_a_stable(t: &Tableau, p: &[f64], q: &[f64]) -> bool {
    if p.len() > q.len() {
        return false;
    }
    let s = t.stages();
    let a = nalgebra::DMatrix::from_fn(s, s, |i, j| t.a(i, j));
    let norm = a.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let poles_ok = a
        .complex_eigenvalues()
        .iter()
        .all(|mu| mu.norm() <= 1e-12 * norm.max(1e-300) || mu.re > STABILITY_TOL * mu.norm());
    if !poles_ok {
        return false;
    }
    if p.len() == q.len() && (p[p.len() - 1] / q[q.len() - 1]).abs() > 1.0 + STABILITY_TOL {
        return false;
    }
    (0..AXIS_SAMPLES).all(|i| {
        let y = 10f64.powf(-4.0 + 8.0 * i as f64 / (AXIS_SAMPLES - 1) as f64);
        t.stability_function(nalgebra::Complex::new(0.0, y))
            .is_some_and(|r| r.norm() <= 1.0 + STABILITY_TOL)
    })
}

/// The algebra of a tableau: exact where its coefficients are, else in floats.
pub fn analyze(t: &Tableau) -> Algebra {
    analyze_depth(t, true)
}

/// The orders, stage order and consistency of `c` only (what loading a tableau file needs;
/// its stability fields and error norm are absent).
pub fn orders(t: &Tableau) -> Algebra {
    analyze_depth(t, false)
}

fn analyze_depth(t: &Tableau, full: bool) -> Algebra {
    let float = || Coefs {
        s: t.stages(),
        a: t.a.clone(),
        b: t.b.clone(),
        c: t.c.clone(),
    };
    if let Some(e) = &t.exact {
        let k = Coefs {
            s: t.stages(),
            a: e.a.clone(),
            b: e.b.clone(),
            c: e.c.clone(),
        };
        if let Some(r) = analyze_in(t, &k, Arithmetic::Exact, full) {
            return r;
        }
        return analyze_in(t, &float(), Arithmetic::FloatAfterOverflow, full)
            .expect("float arithmetic does not fail");
    }
    analyze_in(t, &float(), Arithmetic::Float, full).expect("float arithmetic does not fail")
}

/// Exact polynomial algebra for A-stability.
mod exact {
    use crate::num::rational::Rational;

    type Poly = Vec<Rational>;

    fn trim(mut p: Poly) -> Poly {
        while p.last().is_some_and(|x| x.is_zero()) {
            p.pop();
        }
        p
    }

    fn sub(a: &[Rational], b: &[Rational]) -> Option<Poly> {
        let n = a.len().max(b.len());
        let z = Rational::ZERO;
        let v = (0..n)
            .map(|i| a.get(i).unwrap_or(&z).checked_sub(*b.get(i).unwrap_or(&z)))
            .collect::<Option<Vec<_>>>()?;
        Some(trim(v))
    }

    fn mul(a: &[Rational], b: &[Rational]) -> Option<Poly> {
        if a.is_empty() || b.is_empty() {
            return Some(Vec::new());
        }
        let mut out = vec![Rational::ZERO; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                out[i + j] = out[i + j].checked_add(x.checked_mul(*y)?)?;
            }
        }
        Some(trim(out))
    }

    fn deriv(a: &[Rational]) -> Option<Poly> {
        let v = a
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, x)| x.checked_mul(Rational::int(i as i64)))
            .collect::<Option<Vec<_>>>()?;
        Some(trim(v))
    }

    /// Quotient and remainder; `b` nonzero.
    fn divrem(a: &[Rational], b: &[Rational]) -> Option<(Poly, Poly)> {
        let mut r = trim(a.to_vec());
        let db = b.len() - 1;
        let lead = b[db];
        if r.len() < b.len() {
            return Some((Vec::new(), r));
        }
        let mut q = vec![Rational::ZERO; r.len() - db];
        while r.len() >= b.len() {
            let k = r.len() - b.len();
            let f = r[r.len() - 1].checked_div(lead)?;
            q[k] = f;
            for (j, bj) in b.iter().enumerate() {
                r[k + j] = r[k + j].checked_sub(f.checked_mul(*bj)?)?;
            }
            r = trim(r);
        }
        Some((trim(q), r))
    }

    fn monic(a: Poly) -> Option<Poly> {
        let Some(&lead) = a.last() else {
            return Some(a);
        };
        a.iter().map(|x| x.checked_div(lead)).collect()
    }

    fn gcd(a: &[Rational], b: &[Rational]) -> Option<Poly> {
        let (mut x, mut y) = (trim(a.to_vec()), trim(b.to_vec()));
        while !y.is_empty() {
            let (_, r) = divrem(&x, &y)?;
            x = y;
            y = monic(r)?;
        }
        monic(x)
    }

    /// Q(z) has no zero in Re z <= 0: Q(-z) is Hurwitz (Routh's first column positive).
    fn no_poles_left(q: &[Rational]) -> Option<bool> {
        let mut g: Poly = q
            .iter()
            .enumerate()
            .map(|(k, x)| if k % 2 == 1 { -*x } else { *x })
            .collect();
        let n = g.len() - 1;
        if n == 0 {
            return Some(true);
        }
        if g[n].signum() < 0 {
            g = g.iter().map(|x| -*x).collect();
        }
        // Rows from the top coefficient: [g_n, g_{n-2}, ...], [g_{n-1}, g_{n-3}, ...].
        let row =
            |start: usize| -> Poly { (0..=n).rev().skip(start).step_by(2).map(|k| g[k]).collect() };
        let (mut r0, mut r1) = (row(0), row(1));
        let at = |r: &Poly, i: usize| r.get(i).copied().unwrap_or(Rational::ZERO);
        for step in 1..=n {
            let f = at(&r1, 0);
            if f.signum() <= 0 {
                return Some(false);
            }
            if step == n {
                break;
            }
            let len = r0.len().max(r1.len());
            let next = (0..len.saturating_sub(1))
                .map(|j| {
                    f.checked_mul(at(&r0, j + 1))?
                        .checked_sub(at(&r0, 0).checked_mul(at(&r1, j + 1))?)?
                        .checked_div(f)
                })
                .collect::<Option<Poly>>()?;
            r0 = r1;
            r1 = next;
        }
        Some(true)
    }

    /// The number of distinct zeros in (0, inf) of a square-free `p` with `p(0) != 0`
    /// (Sturm).
    fn positive_roots(p: &[Rational]) -> Option<usize> {
        let mut seq = vec![p.to_vec(), deriv(p)?];
        while !seq[seq.len() - 1].is_empty() {
            let n = seq.len();
            let (_, r) = divrem(&seq[n - 2], &seq[n - 1])?;
            seq.push(r.iter().map(|x| -*x).collect());
        }
        seq.pop();
        let changes = |signs: Vec<i32>| {
            let s: Vec<i32> = signs.into_iter().filter(|&x| x != 0).collect();
            s.windows(2).filter(|w| w[0] != w[1]).count()
        };
        let at0 = changes(seq.iter().map(|q| q[0].signum()).collect());
        let at_inf = changes(seq.iter().map(|q| q[q.len() - 1].signum()).collect());
        Some(at0.saturating_sub(at_inf))
    }

    /// The product of the factors of odd multiplicity of `f` (Yun's square-free
    /// factorization).
    fn odd_part(f: &[Rational]) -> Option<Poly> {
        let fp = deriv(f)?;
        let a0 = gcd(f, &fp)?;
        let mut b = divrem(f, &a0)?.0;
        let c = divrem(&fp, &a0)?.0;
        let mut d = sub(&c, &deriv(&b)?)?;
        let mut out = vec![Rational::ONE];
        let mut i = 1;
        while b.len() > 1 {
            let a = gcd(&b, &d)?;
            if i % 2 == 1 {
                out = mul(&out, &a)?;
            }
            b = divrem(&b, &a)?.0;
            let c = divrem(&d, &a)?.0;
            d = sub(&c, &deriv(&b)?)?;
            i += 1;
        }
        Some(out)
    }

    /// `|P(iy)|^2` as a polynomial in `w = y^2`.
    fn axis_square(p: &[Rational]) -> Option<Poly> {
        // P(iy) = Re + i Im with Re = sum_{k even} p_k (-1)^(k/2) y^k, Im likewise for odd k.
        let mut re = vec![Rational::ZERO; p.len()];
        let mut im = vec![Rational::ZERO; p.len()];
        for (k, x) in p.iter().enumerate() {
            let sign = if (k / 2) % 2 == 0 { *x } else { -*x };
            if k % 2 == 0 {
                re[k] = sign;
            } else {
                im[k] = sign;
            }
        }
        let sq = {
            let r = mul(&re, &re)?;
            let i = mul(&im, &im)?;
            sub(&r, &i.iter().map(|x| -*x).collect::<Vec<_>>())?
        };
        Some(trim(sq.iter().step_by(2).copied().collect()))
    }

    /// The stability function with common factors cancelled, and its A-stability: no pole in
    /// `Re z <= 0`, `deg P <= deg Q`, and `E(w) = |Q(iy)|^2 - |P(iy)|^2 >= 0` for every
    /// `w = y^2 >= 0` (Hairer and Wanner, *Solving ODEs II*, IV.3): E has no zero of odd
    /// multiplicity in (0, inf) and is positive just above 0.
    pub(super) fn stability(p: &[Rational], q: &[Rational]) -> Option<(Poly, Poly, bool)> {
        let g = gcd(p, q)?;
        let (mut p, mut q) = (divrem(p, &g)?.0, divrem(q, &g)?.0);
        // Normalize Q(0) = 1 (it is, before cancelling).
        let q0 = q[0];
        p = p.iter().map(|x| x.checked_div(q0)).collect::<Option<_>>()?;
        q = q.iter().map(|x| x.checked_div(q0)).collect::<Option<_>>()?;
        if p.len() > q.len() || !no_poles_left(&q)? {
            return Some((p, q, false));
        }
        let e = sub(&axis_square(&q)?, &axis_square(&p)?)?;
        let Some(low) = e.iter().position(|x| !x.is_zero()) else {
            return Some((p, q, true));
        };
        let f = e[low..].to_vec();
        if f[0].signum() < 0 || f[f.len() - 1].signum() < 0 {
            return Some((p, q, false));
        }
        let odd = odd_part(&f)?;
        let ok = odd.len() <= 1 || positive_roots(&odd)? == 0;
        Some((p, q, ok))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rooted_trees_per_order() {
        // OEIS A000081: 1, 1, 2, 4, 9, 20, 48, 115, 286, 719, 1842.
        let mut f = Forest::new(false);
        let counts: Vec<usize> = (1..=11).map(|n| f.ids(n).len()).collect();
        assert_eq!(counts, [1, 1, 2, 4, 9, 20, 48, 115, 286, 719, 1842]);
        for n in 1..=9u32 {
            // alpha(t) = n! / (gamma(t) sigma(t)) counts the monotone labellings of t, and
            // sum_t alpha(t) = (n-1)! (Butcher, Numerical Methods for ODEs, 2016, 3.2).
            let fact = |k: u32| (1..=u64::from(k)).product::<u64>();
            let total: u64 = f
                .ids(n)
                .to_vec()
                .iter()
                .map(|&id| {
                    let t = &f.trees[id];
                    fact(n) / (t.gamma * t.sigma)
                })
                .sum();
            assert_eq!(total, fact(n - 1), "order {n}");
        }
    }

    #[test]
    fn two_kind_trees_per_order() {
        // Rooted trees whose non-root leaves are of two kinds, counted independently by the
        // Euler transform a(n+1) = EULER(c)(n) with c(1) = a(1) + 1 and c(k) = a(k) beyond.
        let mut f = Forest::new(true);
        let counts: Vec<usize> = (1..=6).map(|n| f.ids(n).len()).collect();
        assert_eq!(counts, [1, 2, 5, 13, 37, 108]);
    }
}
