//! Butcher tableaux as data, with cited constructors, and user tableaux from TOML or JSON files.

use std::path::Path;

use serde::Deserialize;

use super::algebra::Exact;
use crate::error::{Error, Result};
use crate::num::rational::Rational;

/// A Runge-Kutta method in Butcher form: stages `K_i = f(t + c_i h, y + h sum_j a_ij K_j)`,
/// update `y1 = y0 + h sum_i b_i K_i` (Hairer, Norsett and Wanner, *Solving ODEs I*, II.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Tableau {
    /// Row-major s x s.
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    /// The same coefficients as exact rationals, where every one is known exactly (given as
    /// a fraction or an integer, or a float that is a multiple of 2^-10); the algebra
    /// ([`super::algebra`]) is then exact.
    pub exact: Option<Exact>,
    /// `A^2`, formed once and shared by the tableau's clones ([`Tableau::a_squared`]).
    a2: Derived,
}

/// A value derived from a tableau's coefficients, formed at its first use and shared by the
/// clones of the tableau (every run builds its stepper from a clone). Not part of the
/// tableau's identity: two tableaux are equal when their coefficients are.
#[derive(Clone, Debug, Default)]
struct Derived(std::sync::Arc<std::sync::OnceLock<Vec<f64>>>);

impl PartialEq for Derived {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Tableau {
    /// A tableau from floats: exact where every float is a dyadic rational
    /// ([`Rational::from_dyadic`]).
    pub fn new(a: Vec<Vec<f64>>, b: Vec<f64>, c: Vec<f64>) -> Self {
        let a: Vec<f64> = a.into_iter().flatten().collect();
        let exact = (|| {
            let conv = |v: &[f64]| {
                v.iter()
                    .map(|&x| Rational::from_dyadic(x))
                    .collect::<Option<Vec<_>>>()
            };
            Some(Exact {
                a: conv(&a)?,
                b: conv(&b)?,
                c: conv(&c)?,
            })
        })();
        Tableau {
            a,
            b,
            c,
            exact,
            a2: Derived::default(),
        }
    }

    /// The tableau of a compile-time one.
    pub fn of<R: ConstTableau<S>, const S: usize>() -> Self {
        Tableau::new(
            R::A.iter().map(|r| r.to_vec()).collect(),
            R::B.to_vec(),
            R::C.to_vec(),
        )
    }

    /// A built-in tableau whose floats are fractions with small denominators (1/6, 2/3): each
    /// is read as the fraction p/q, q <= 24, whose nearest float it is. For the built-in
    /// constants only, whose fractions are known; a user's floats are never guessed at.
    fn with_small_fractions(mut self) -> Self {
        let guess = |x: f64| {
            (1..=24i128).find_map(|q| {
                let p = (x * q as f64).round();
                (p / q as f64 == x).then(|| Rational::new(p as i128, q))?
            })
        };
        let conv = |v: &[f64]| v.iter().map(|&x| guess(x)).collect::<Option<Vec<_>>>();
        self.exact = (|| {
            Some(Exact {
                a: conv(&self.a)?,
                b: conv(&self.b)?,
                c: conv(&self.c)?,
            })
        })();
        self
    }

    pub fn stages(&self) -> usize {
        self.b.len()
    }

    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.stages() + j]
    }

    /// `A^2`, row-major: `(A^2)_ij = sum_k a_ik a_kj` summed in the order of `k`, formed at
    /// the first call (skipping the zero `a_ik`, which add nothing; `s nnz(A)` multiply-adds,
    /// 1.7e8 for a full lower-triangular 1000-stage tableau) and kept.
    pub fn a_squared(&self) -> &[f64] {
        self.a2.0.get_or_init(|| {
            let s = self.stages();
            let mut a2 = vec![0.0; s * s];
            for i in 0..s {
                for k in (0..s).filter(|&k| self.a(i, k) != 0.0) {
                    let aik = self.a(i, k);
                    for j in 0..s {
                        a2[i * s + j] += aik * self.a(k, j);
                    }
                }
            }
            a2
        })
    }

    /// Whether `a` is lower triangular (its diagonal may be nonzero): the stages can be
    /// solved one after another.
    pub fn is_lower_triangular(&self) -> bool {
        let s = self.stages();
        (0..s).all(|i| (i + 1..s).all(|j| self.a(i, j) == 0.0))
    }

    /// Explicit when `a` is strictly lower triangular: each stage uses only earlier ones.
    pub fn is_explicit(&self) -> bool {
        let s = self.stages();
        (0..s).all(|i| (i..s).all(|j| self.a(i, j) == 0.0))
    }

    pub fn forward_euler() -> Self {
        Self::of::<ForwardEuler, 1>()
    }
    pub fn midpoint() -> Self {
        Self::of::<Midpoint, 2>()
    }
    pub fn heun() -> Self {
        Self::of::<Heun, 2>()
    }
    pub fn rk3() -> Self {
        Self::of::<Rk3, 3>().with_small_fractions()
    }
    pub fn ssprk3() -> Self {
        Self::of::<Ssprk3, 3>().with_small_fractions()
    }
    pub fn rk4() -> Self {
        Self::of::<Rk4, 4>().with_small_fractions()
    }

    /// Backward Euler: `y1 = y0 + h f(y1)`.
    pub fn backward_euler() -> Self {
        Self::new(vec![vec![1.0]], vec![1.0], vec![1.0])
    }

    /// The trapezoidal rule `y1 = y0 + h/2 (f(y0) + f(y1))` as the two-stage Lobatto IIIA
    /// tableau (its first stage is explicit).
    pub fn trapezoidal() -> Self {
        Self::new(
            vec![vec![0.0, 0.0], vec![0.5, 0.5]],
            vec![0.5, 0.5],
            vec![0.0, 1.0],
        )
    }

    /// The implicit midpoint rule `y1 = y0 + h f((y0 + y1)/2)` (Gauss-Legendre, one stage).
    pub fn implicit_midpoint() -> Self {
        Self::new(vec![vec![0.5]], vec![1.0], vec![0.5])
    }

    /// The stability function `R(z) = 1 + z b^T (I - z A)^{-1} e` at complex `z`: the factor by
    /// which the method multiplies `y` on `y' = lambda y`, `z = h lambda` (Hairer and Wanner,
    /// *Solving ODEs II*, IV.3). None where `I - z A` is singular. Used for theory shown
    /// beside the probed maps, never for a measured figure. A lower-triangular `A` is solved
    /// by forward substitution (`s^2`), any other by LU (`s^3`).
    pub fn stability_function(&self, z: nalgebra::Complex<f64>) -> Option<nalgebra::Complex<f64>> {
        let w = if self.is_lower_triangular() {
            self.stages_forward(z)?
        } else {
            self.stages_lu(z)?
        };
        self.r_of_stages(z, &w)
    }

    /// `R = 1 + z b^T w`, None unless finite.
    fn r_of_stages(
        &self,
        z: nalgebra::Complex<f64>,
        w: &[nalgebra::Complex<f64>],
    ) -> Option<nalgebra::Complex<f64>> {
        let bx: nalgebra::Complex<f64> = w.iter().zip(&self.b).map(|(w, b)| w * *b).sum();
        let r = nalgebra::Complex::new(1.0, 0.0) + z * bx;
        (r.re.is_finite() && r.im.is_finite()).then_some(r)
    }

    /// `w = (I - z A)^{-1} e` for a lower-triangular `A`: `w_i = (1 + z sum_{j<i} a_ij w_j) /
    /// (1 - z a_ii)`.
    fn stages_forward(&self, z: nalgebra::Complex<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
        use nalgebra::Complex;
        let (s, one) = (self.stages(), Complex::new(1.0, 0.0));
        let mut w: Vec<Complex<f64>> = Vec::with_capacity(s);
        for i in 0..s {
            let d = one - z * self.a(i, i);
            if d == Complex::new(0.0, 0.0) {
                return None;
            }
            let sum: Complex<f64> = (0..i).map(|j| w[j] * self.a(i, j)).sum();
            w.push((one + z * sum) / d);
        }
        Some(w)
    }

    /// `w = (I - z A)^{-1} e` by LU with partial pivoting.
    fn stages_lu(&self, z: nalgebra::Complex<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
        use nalgebra::{Complex, DMatrix, DVector};
        let s = self.stages();
        let m = DMatrix::from_fn(s, s, |i, j| {
            Complex::new(f64::from(u8::from(i == j)), 0.0) - z * self.a(i, j)
        });
        let x = m
            .lu()
            .solve(&DVector::from_element(s, Complex::new(1.0, 0.0)))?;
        Some(x.iter().copied().collect())
    }
}

/// A complex double-double `(re, im)`.
type DdComplex = (crate::real::Dd, crate::real::Dd);

impl Tableau {
    /// [`Tableau::stability_function`] in double-double at `z = re + i im`; returns
    /// `(Re R, Im R)`, None where `I - z A` is singular. A lower-triangular `A` is solved by
    /// forward substitution, any other in the real form `[[I - re A, im A], [-im A, I - re A]]`
    /// of `I - z A` by LU.
    pub fn stability_function_dd(
        &self,
        re: crate::real::Dd,
        im: crate::real::Dd,
    ) -> Option<DdComplex> {
        use crate::real::{Dd, Real};
        let w = if self.is_lower_triangular() {
            self.stages_forward_dd(re, im)?
        } else {
            self.stages_lu_dd(re, im)?
        };
        let (mut br, mut bi) = (Dd::zero(), Dd::zero());
        for (&(wr, wi), &b) in w.iter().zip(&self.b) {
            let b = Dd::from_f64(b);
            br += b * wr;
            bi += b * wi;
        }
        let r = (Dd::one() + re * br - im * bi, re * bi + im * br);
        (r.0.is_finite() && r.1.is_finite()).then_some(r)
    }

    /// [`Tableau::stages_forward`] in double-double, dividing by Smith's rule (the ratio of the
    /// smaller part of the divisor to the larger, so that no square of a large step overflows).
    fn stages_forward_dd(
        &self,
        re: crate::real::Dd,
        im: crate::real::Dd,
    ) -> Option<Vec<DdComplex>> {
        use crate::real::{Dd, Real};
        let s = self.stages();
        let mut w: Vec<DdComplex> = Vec::with_capacity(s);
        for i in 0..s {
            let (mut sr, mut si) = (Dd::zero(), Dd::zero());
            for (j, &(wr, wi)) in w.iter().enumerate() {
                let a = Dd::from_f64(self.a(i, j));
                sr += a * wr;
                si += a * wi;
            }
            // (nr + i ni) / (dr + i di) = (1 + z sum) / (1 - z a_ii).
            let (nr, ni) = (Dd::one() + re * sr - im * si, re * si + im * sr);
            let aii = Dd::from_f64(self.a(i, i));
            let (dr, di) = (Dd::one() - re * aii, -(im * aii));
            if dr == Dd::zero() && di == Dd::zero() {
                return None;
            }
            w.push(if dr.abs() >= di.abs() {
                let q = di / dr;
                let den = dr + di * q;
                ((nr + ni * q) / den, (ni - nr * q) / den)
            } else {
                let q = dr / di;
                let den = di + dr * q;
                ((nr * q + ni) / den, (ni * q - nr) / den)
            });
        }
        Some(w)
    }

    /// [`Tableau::stages_lu`] in double-double, on the real form of `I - z A`.
    fn stages_lu_dd(&self, re: crate::real::Dd, im: crate::real::Dd) -> Option<Vec<DdComplex>> {
        use crate::linalg::DenseLu;
        use crate::real::{Dd, Real};
        let s = self.stages();
        let mut lu = DenseLu::<Dd>::new(2 * s);
        let m = lu.matrix_mut();
        for i in 0..s {
            for j in 0..s {
                let a = Dd::from_f64(self.a(i, j));
                let d = if i == j { Dd::one() } else { Dd::zero() };
                m[i * 2 * s + j] = d - re * a;
                m[i * 2 * s + s + j] = im * a;
                m[(s + i) * 2 * s + j] = -(im * a);
                m[(s + i) * 2 * s + s + j] = d - re * a;
            }
        }
        lu.factor().ok()?;
        let mut w = vec![Dd::zero(); 2 * s];
        w[..s].fill(Dd::one());
        lu.solve(&mut w);
        Some((0..s).map(|i| (w[i], w[s + i])).collect())
    }
}

/// A Butcher tableau known at compile time, so that an explicit stepper's stage loop unrolls
/// and its zero coefficients cost nothing.
pub trait ConstTableau<const S: usize>: Send + Sync + 'static {
    const A: [[f64; S]; S];
    const B: [f64; S];
    const C: [f64; S];
}

macro_rules! const_tableau {
    ($(#[$doc:meta])* $name:ident, $s:literal, $a:expr, $b:expr, $c:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default)]
        pub struct $name;
        impl ConstTableau<$s> for $name {
            const A: [[f64; $s]; $s] = $a;
            const B: [f64; $s] = $b;
            const C: [f64; $s] = $c;
        }
    };
}

const_tableau!(
    /// Forward Euler: `y1 = y0 + h f(y0)`.
    ForwardEuler, 1, [[0.0]], [1.0], [0.0]
);
const_tableau!(
    /// Explicit midpoint ("modified Euler" in the notes): `K2 = f(y0 + h/2 K1)`, `y1 = y0 + h K2`.
    Midpoint, 2, [[0.0, 0.0], [0.5, 0.0]], [0.0, 1.0], [0.0, 0.5]
);
const_tableau!(
    /// Heun's method (explicit trapezoid): `y1 = y0 + h/2 (f(y0) + f(y0 + h f(y0)))`.
    Heun, 2, [[0.0, 0.0], [1.0, 0.0]], [0.5, 0.5], [0.0, 1.0]
);
const_tableau!(
    /// Kutta's third-order method (Kutta 1901; Hairer-Norsett-Wanner Table II.1.1).
    Rk3, 3,
    [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [-1.0, 2.0, 0.0]],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [0.0, 0.5, 1.0]
);
const_tableau!(
    /// TVD-RK3 of Shu and Osher (1988), in Shu-Osher form `y(1) = y0 + h f(y0)`,
    /// `y(2) = 3/4 y0 + 1/4 (y(1) + h f(y(1)))`, `y1 = 1/3 y0 + 2/3 (y(2) + h f(y(2)))`: convex
    /// combinations of Forward Euler steps, so it keeps every monotonicity property of Forward
    /// Euler at the same step (SSP coefficient 1). Its Butcher form is `c = (0, 1, 1/2)`,
    /// `a21 = 1`, `a31 = a32 = 1/4`, `b = (1/6, 1/6, 2/3)`.
    Ssprk3, 3,
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.25, 0.25, 0.0]],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
    [0.0, 1.0, 0.5]
);
const_tableau!(
    /// The classic fourth-order Runge-Kutta method (Kutta 1901).
    Rk4, 4,
    [[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
    [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    [0.0, 0.5, 0.5, 1.0]
);

/// A coefficient as a file writes it: an integer, a float, or a string holding a fraction
/// (`"1/6"`) or a decimal (`"0.3"`), both exact.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Coef {
    Int(i64),
    Float(f64),
    Text(String),
}

/// A tableau file as written by a user.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TableauFile {
    name: Option<String>,
    order: Option<u32>,
    a: Vec<Vec<Coef>>,
    b: Vec<Coef>,
    c: Vec<Coef>,
}

/// A tableau loaded from a file, with its optional name and stated order, its algebra, and
/// the warnings that validation raised (for the command line to print).
#[derive(Clone, Debug)]
pub struct LoadedTableau {
    pub name: Option<String>,
    /// The order the file states (`order = 4`); the order teq claims is the algebra's.
    pub order: Option<u32>,
    pub tableau: Tableau,
    /// Its orders and the consistency of `c` ([`super::algebra::orders`]: no stability).
    pub algebra: super::algebra::Algebra,
    pub warnings: Vec<String>,
}

/// A coefficient's float value and, where it is exact, its rational value; `Err` says what is
/// wrong with it.
fn coefficient(v: &Coef) -> std::result::Result<(f64, Option<Rational>), String> {
    match v {
        Coef::Int(n) => Ok((*n as f64, Some(Rational::int(*n)))),
        Coef::Float(x) => Ok((*x, Rational::from_dyadic(*x))),
        Coef::Text(t) => {
            let bad = |why: String| {
                format!(
                    "'{}' is {why}; give a number, or a string holding a fraction such as \"1/6\" or a decimal such as \"0.3\"",
                    crate::text::value(t)
                )
            };
            match Rational::parse(t).map_err(|e| bad(e.to_string()))? {
                Some(r) => Ok((r.to_f64(), Some(r))),
                // Too long for 128 bits: the float value, and a float algebra.
                None => {
                    let x = match t.split_once('/') {
                        Some((p, q)) => {
                            p.trim().parse::<f64>().unwrap_or(f64::NAN)
                                / q.trim().parse::<f64>().unwrap_or(f64::NAN)
                        }
                        None => t.trim().parse::<f64>().unwrap_or(f64::NAN),
                    };
                    if x.is_finite() {
                        Ok((x, None))
                    } else {
                        Err(bad("not a finite number".into()))
                    }
                }
            }
        }
    }
}

/// Read and validate a Butcher tableau from a `.toml` or `.json` file (by extension; other
/// extensions try TOML, then JSON). Errors name the file and the field.
pub fn load(path: &Path) -> Result<LoadedTableau> {
    let err = |field: &str, message: String| Error::Tableau {
        path: path.to_path_buf(),
        field: field.to_string(),
        message,
    };
    use crate::input::file;
    let text =
        file::read_text(path, file::MAX_DOCUMENT_BYTES).map_err(|e| err("file", e.to_string()))?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let parsed: TableauFile = if is_json {
        serde_json::from_str(&text).map_err(|e| err("json", file::json_error(&e)))?
    } else {
        toml::from_str(&text).map_err(|e| err("toml", file::toml_error(&text, &e)))?
    };
    let s = parsed.b.len();
    if s == 0 {
        return Err(err("b", "must have at least one entry".into()));
    }
    if parsed.a.len() != s {
        return Err(err(
            "a",
            format!(
                "has {} rows but b has {s} entries; a must be {s} x {s}",
                parsed.a.len()
            ),
        ));
    }
    for (i, row) in parsed.a.iter().enumerate() {
        if row.len() != s {
            return Err(err(
                &format!("a[{i}]"),
                format!("has {} entries; a must be square, {s} x {s}", row.len()),
            ));
        }
    }
    if parsed.c.len() != s {
        return Err(err(
            "c",
            format!("has {} entries but b has {s} entries", parsed.c.len()),
        ));
    }
    let read = |name: &str, v: &[Coef]| -> Result<Vec<(f64, Option<Rational>)>> {
        v.iter()
            .enumerate()
            .map(|(i, x)| {
                let field = format!("{name}[{i}]");
                let (f, r) = coefficient(x).map_err(|m| err(&field, m))?;
                if !f.is_finite() {
                    return Err(err(&field, format!("{f} is not finite")));
                }
                Ok((f, r))
            })
            .collect()
    };
    let mut a = Vec::new();
    for (i, row) in parsed.a.iter().enumerate() {
        a.extend(read(&format!("a[{i}]"), row)?);
    }
    let (b, c) = (read("b", &parsed.b)?, read("c", &parsed.c)?);
    let floats = |v: &[(f64, Option<Rational>)]| v.iter().map(|x| x.0).collect::<Vec<_>>();
    let exacts = |v: &[(f64, Option<Rational>)]| v.iter().map(|x| x.1).collect::<Option<Vec<_>>>();
    let exact = (|| {
        Some(Exact {
            a: exacts(&a)?,
            b: exacts(&b)?,
            c: exacts(&c)?,
        })
    })();
    let tableau = Tableau {
        a: floats(&a),
        b: floats(&b),
        c: floats(&c),
        exact,
        a2: Derived::default(),
    };
    let algebra = super::algebra::orders(&tableau);
    let warnings = warnings(path, &tableau, &algebra, parsed.order);
    Ok(LoadedTableau {
        name: parsed.name,
        order: parsed.order,
        tableau,
        algebra,
        warnings,
    })
}

/// What a user should hear about a tableau file's coefficients: a `c` that is not the row
/// sums of `a` (naming the rows), weights that do not sum to 1, a stated order the
/// coefficients do not have.
fn warnings(
    path: &Path,
    t: &Tableau,
    alg: &super::algebra::Algebra,
    stated: Option<u32>,
) -> Vec<String> {
    use crate::num::Num;
    let mut out = Vec::new();
    let file = path.display();
    if !alg.c_consistent {
        // The first few rows by name, and how many more (a 1000-stage file may differ in all).
        const NAMED: usize = 4;
        let bad = &alg.c_inconsistent_rows;
        let more = match bad.len().saturating_sub(NAMED) {
            0 => String::new(),
            n => format!(" and {n} more"),
        };
        let rows: Vec<String> = bad
            .iter()
            .take(NAMED)
            .map(|&i| {
                let sum: f64 = (0..t.stages()).map(|j| t.a(i, j)).sum();
                format!("c[{i}] = {} (row sum {})", Num(t.c[i]), Num(sum))
            })
            .collect();
        let names: Vec<String> = bad.iter().take(NAMED).map(|i| i.to_string()).collect();
        out.push(format!(
            "tableau file '{file}': c differs from the row sums of a in {} {}{more}: {}{}; the times of the stages use c as written, so the method has order {} on time-dependent problems{}",
            if bad.len() == 1 { "row" } else { "rows" },
            names.join(", "),
            rows.join(", "),
            if more.is_empty() { "" } else { ", ..." },
            alg.order,
            alg.order_autonomous
                .map(|p| format!(" and {p} on autonomous ones"))
                .unwrap_or_default()
        ));
    }
    let bsum: f64 = t.b.iter().sum();
    if alg.order_autonomous.unwrap_or(alg.order) == 0 {
        out.push(format!(
            "tableau file '{file}': the weights b sum to {}, not 1: the method is not consistent",
            Num(bsum)
        ));
    }
    if let Some(p) = stated
        && p != alg.order
        && !(alg.order_is_lower_bound && p > alg.order)
    {
        let next = alg.max_residual.get(alg.order as usize).copied();
        out.push(format!(
            "tableau file '{file}' states order {p}, but its coefficients satisfy the order conditions to order {}{}; teq claims {}",
            alg.order,
            match next {
                Some(r) if p > alg.order => format!(
                    " (the largest residual of order {} is {})",
                    alg.order + 1,
                    Num(r)
                ),
                _ => String::new(),
            },
            alg.order
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions up to 4 (Hairer-Norsett-Wanner Table II.2.2), checked on each
    /// built-in tableau to its claimed order.
    fn order_conditions(t: &Tableau) -> Vec<(u32, f64)> {
        let s = t.stages();
        let (a, b, c) = (|i, j| t.a(i, j), &t.b, &t.c);
        let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
        let ac = |i: usize| sum(&|j| a(i, j) * c[j]);
        let aac = |i: usize| sum(&|j| a(i, j) * ac(j));
        vec![
            (1, sum(&|i| b[i]) - 1.0),
            (2, sum(&|i| b[i] * c[i]) - 0.5),
            (3, sum(&|i| b[i] * c[i] * c[i]) - 1.0 / 3.0),
            (3, sum(&|i| b[i] * ac(i)) - 1.0 / 6.0),
            (4, sum(&|i| b[i] * c[i].powi(3)) - 0.25),
            (4, sum(&|i| b[i] * c[i] * ac(i)) - 0.125),
            (
                4,
                sum(&|i| b[i] * sum(&|j| a(i, j) * c[j] * c[j])) - 1.0 / 12.0,
            ),
            (4, sum(&|i| b[i] * aac(i)) - 1.0 / 24.0),
        ]
    }

    #[test]
    fn builtin_tableaux_satisfy_their_order_conditions() {
        let cases = [
            (Tableau::forward_euler(), 1),
            (Tableau::midpoint(), 2),
            (Tableau::heun(), 2),
            (Tableau::rk3(), 3),
            (Tableau::ssprk3(), 3),
            (Tableau::rk4(), 4),
            (Tableau::backward_euler(), 1),
            (Tableau::trapezoidal(), 2),
            (Tableau::implicit_midpoint(), 2),
        ];
        for (t, p) in cases {
            for (q, r) in order_conditions(&t) {
                if q <= p {
                    assert!(r.abs() < 1e-15, "{t:?} fails an order-{q} condition by {r}");
                }
            }
            // One condition of order p + 1 fails, so the order is exactly p.
            assert!(
                order_conditions(&t)
                    .iter()
                    .any(|&(q, r)| q == p + 1 && r.abs() > 1e-6)
                    || p == 4
            );
        }
    }

    /// A lower-triangular tableau of `s` stages with entries from a fixed linear
    /// congruential sequence: diagonal in [0.2, 1.2), below it in [-0.5, 0.5).
    fn dirk(s: usize, seed: u64) -> Tableau {
        let mut x = seed;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let a = (0..s)
            .map(|i| {
                (0..s)
                    .map(|j| match j.cmp(&i) {
                        std::cmp::Ordering::Less => next() - 0.5,
                        std::cmp::Ordering::Equal => 0.2 + next(),
                        std::cmp::Ordering::Greater => 0.0,
                    })
                    .collect()
            })
            .collect();
        let b = (0..s).map(|_| next() - 0.3).collect();
        Tableau::new(a, b, vec![0.0; s])
    }

    /// Forward substitution and LU solve the same stage system: on built-in and random
    /// lower-triangular tableaux (explicit ones too), at steps from 1e-3 to 1e12 on the
    /// negative axis, the imaginary axis and off them, `R` agrees in f64 to 1e-13 of the
    /// terms it cancels (`|z| |w|`), the stage vectors in double-double to 1e-26 of `|z| |w|`;
    /// and both against `R = 1/(1 - z)` of Backward Euler and
    /// `(1 + z/2)/(1 - z/2)` of the trapezoidal rule, closed forms.
    #[test]
    fn forward_substitution_and_lu_give_one_stability_function() {
        use crate::real::{Dd, Real};
        use nalgebra::Complex;
        let mut tableaux = vec![
            Tableau::backward_euler(),
            Tableau::trapezoidal(),
            Tableau::implicit_midpoint(),
            Tableau::rk4(),
        ];
        tableaux.extend((1..=12).map(|s| dirk(s, s as u64)));
        tableaux.push(dirk(40, 7));
        let dirs = [(-1.0, 0.0), (0.0, 1.0), (-0.6, 0.8), (0.3, -0.95)];
        for t in &tableaux {
            assert!(t.is_lower_triangular());
            for k in -3..=12 {
                for (dr, di) in dirs {
                    let m = 10f64.powi(k) * 1.37;
                    let z = Complex::new(m * dr, m * di);
                    let close = |x: Complex<f64>, y: Complex<f64>, tol: f64| {
                        (x - y).norm() <= tol * x.norm().max(1.0)
                    };
                    let (fw, lu) = (t.stages_forward(z), t.stages_lu(z));
                    if let (Some(fw), Some(lu)) = (&fw, &lu) {
                        let (a, b) = (t.r_of_stages(z, fw), t.r_of_stages(z, lu));
                        // `1 + z b^T w` cancels terms of size `|z| |w|`.
                        let wmax = fw.iter().map(|w| w.norm()).fold(1.0, f64::max);
                        let tol = 1e-13 * (1.0 + m) * wmax;
                        if let (Some(a), Some(b)) = (a, b) {
                            assert!(close(a, b, tol), "s={} z={z}: {a} vs {b}", t.stages());
                        }
                    }
                    let (re, im) = (Dd::from_f64(z.re), Dd::from_f64(z.im));
                    let (Some(fw), Some(lu)) =
                        (t.stages_forward_dd(re, im), t.stages_lu_dd(re, im))
                    else {
                        continue;
                    };
                    for ((ar, ai), (br, bi)) in fw.iter().zip(&lu) {
                        let d = ((*ar - *br).abs() + (*ai - *bi).abs()).to_f64();
                        let size = (ar.abs() + ai.abs()).to_f64().max(1.0);
                        assert!(
                            d <= 1e-26 * size * m.max(1.0),
                            "s={} z={z}: {d:e}",
                            t.stages()
                        );
                    }
                }
            }
        }
        // Closed forms, at the same steps.
        for k in -3..=12 {
            let z = Complex::new(-1.37 * 10f64.powi(k), 0.4 * 10f64.powi(k));
            let one = Complex::new(1.0, 0.0);
            let be = Tableau::backward_euler().stability_function(z).unwrap();
            // `1 + z w` cancels to `|R|` from terms of size 1 and `|z|`.
            let tol = 1e-15 * (1.0 + z.norm());
            let exact = one / (one - z);
            assert!(
                (be - exact).norm() <= tol * exact.norm(),
                "{z}: {be} vs {exact}"
            );
            let tr = Tableau::trapezoidal().stability_function(z).unwrap();
            let exact = (one + z / 2.0) / (one - z / 2.0);
            assert!(
                (tr - exact).norm() <= tol * exact.norm(),
                "{z}: {tr} vs {exact}"
            );
        }
    }

    fn write(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn loads_toml_and_json() {
        let (_d, p) = write(
            "h.toml",
            "name = \"heun\"\norder = 2\na = [[0, 0], [1, 0]]\nb = [0.5, 0.5]\nc = [0, 1]\n",
        );
        let t = load(&p).unwrap();
        assert_eq!(t.tableau, Tableau::heun());
        assert_eq!(t.order, Some(2));
        assert!(t.warnings.is_empty());
        let (_d, p) = write("h.json", r#"{"a": [[0.5]], "b": [1], "c": [0.5]}"#);
        assert_eq!(load(&p).unwrap().tableau, Tableau::implicit_midpoint());
    }

    #[test]
    fn rejects_malformed_files_naming_the_field() {
        let cases = [
            ("a = [[0, 0]]\nb = [0.5, 0.5]\nc = [0, 1]\n", "a"),
            ("a = [[0, 0], [1]]\nb = [0.5, 0.5]\nc = [0, 1]\n", "a[1]"),
            ("a = [[0, 0], [1, 0]]\nb = [0.5, 0.5]\nc = [0]\n", "c"),
            ("a = []\nb = []\nc = []\n", "b"),
            (
                "a = [[0, 0], [nan, 0]]\nb = [0.5, 0.5]\nc = [0, 1]\n",
                "a[1][0]",
            ),
            ("a = [[0]]\nb = [1]\n", "toml"),
            ("a = [[0]]\nb = [1]\nc = [0]\nextra = 1\n", "toml"),
        ];
        for (text, field) in cases {
            let (_d, p) = write("bad.toml", text);
            let e = load(&p).unwrap_err().to_string();
            assert!(e.contains("bad.toml") && e.contains(field), "{text:?}: {e}");
        }
        let e = load(Path::new("/no/such/file.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/no/such/file.toml"), "{e}");
    }

    #[test]
    fn warns_when_c_is_not_the_row_sum() {
        let (_d, p) = write(
            "w.toml",
            "a = [[0, 0], [1, 0]]\nb = [0.5, 0.5]\nc = [0, 0.9]\n",
        );
        let t = load(&p).unwrap();
        assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
        assert!(t.warnings[0].contains("in row 1: c[1] = 0.9 (row sum 1);"));
    }

    /// A file whose every row differs names four and counts the rest, at the source.
    #[test]
    fn a_c_that_differs_in_many_rows_names_four() {
        let s = 300;
        let rows: Vec<String> = (0..s)
            .map(|i| {
                let r: Vec<&str> = (0..s).map(|j| if j < i { "0.001" } else { "0" }).collect();
                format!("[{}]", r.join(","))
            })
            .collect();
        let text = format!(
            "a = [{}]\nb = [{}]\nc = [{}]\n",
            rows.join(","),
            vec!["0.0033333333333333335"; s].join(","),
            vec!["0.5"; s].join(",")
        );
        let (_d, p) = write("many.toml", &text);
        let w = &load(&p).unwrap().warnings[0];
        assert!(
            w.contains("in rows 0, 1, 2, 3 and 296 more: c[0] = 0.5 (row sum 0), "),
            "{w}"
        );
        assert!(w.contains("c[3] = 0.5 (row sum 0.003), ...;"), "{w}");
        assert!(w.len() < 400, "{} bytes: {w}", w.len());
    }
}
