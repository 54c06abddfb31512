//! The generalized-alpha family (Chung & Hulbert 1993) and its members HHT-alpha (Hilber,
//! Hughes & Taylor 1977) and WBZ-alpha (Wood, Bossak & Zienkiewicz 1980): the parameters, how
//! they are read from a method's name, and the stepper.
//!
//! # The scheme
//! `M a(n+1-alpha_m) + D v(n+1-alpha_f) + K x(n+1-alpha_f) = 0`, with
//! `y(n+1-alpha) = (1-alpha) y(n+1) + alpha y(n)`, and Newmark's updates
//! `x1 = x0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1)`, `v1 = v0 + h ((1 - gamma) a0 + gamma a1)`.
//! With `W = (1 - alpha_m) a1 + alpha_m a0` the balance is one stage of the implicit stage solver,
//! `M W = F(t + (1 - alpha_f) h, X, V)`, where `X = x(n+1-alpha_f)` and `V = v(n+1-alpha_f)` are
//! affine in W with coefficients `(1 - alpha_f) beta / (1 - alpha_m)` (of `h^2 W`) and
//! `(1 - alpha_f) gamma / (1 - alpha_m)` (of `h W`): one Newton solve per step, so the nonlinear
//! drag is stepped like Newmark. The internal state is `[x; v; a]`; unlike Newmark's, the carried
//! `a` is not the acceleration of `(x, v)` (for `alpha_m` or `alpha_f` nonzero it depends on the
//! previous one), so the one-step map of a mode is a full 3 x 3 map with a third, spurious
//! eigenvalue. The starting acceleration is the equation's, `M a0 = f(x0, v0)` (one force
//! evaluation).

use super::implicit::OneStage;
use super::{Counts, StepError, Stepper, start_with_acceleration};
use crate::dim::Dim;
use crate::equations::Equation;
use crate::error::{Error, Result};
use crate::real::Real;

/// Which member of the family a method is, and the parameters it was given; the four
/// coefficients follow ([`AlphaParams::coefficients`]) in the number type of the computation,
/// so that a double-double probe has the family's relations (`beta = (1 - alpha_m +
/// alpha_f)^2 / 4`, ...) to its own precision: at large steps the three eigenvalues of the map
/// meet in a triple root, and a relation rounded to `f64` would split it by `eps^(1/3)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaParams {
    /// Chung & Hulbert's optimal set from the spectral radius at infinity.
    GeneralizedRho(f64),
    /// All four, as given.
    Explicit {
        alpha_m: f64,
        alpha_f: f64,
        beta: f64,
        gamma: f64,
    },
    /// HHT from rho_inf: `alpha_m = 0`, `alpha_f = (1 - rho_inf) / (1 + rho_inf)`.
    HhtRho(f64),
    /// HHT from its own `alpha = -alpha_f`, in [-1/3, 0].
    HhtAlpha(f64),
    /// WBZ (Bossak) from rho_inf: `alpha_f = 0`, `alpha_m = (rho_inf - 1) / (rho_inf + 1)`.
    WbzRho(f64),
}

/// The members of the family, as the catalogue names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlphaFamily {
    Generalized,
    Hht,
    Wbz,
}

/// The default spectral radius at infinity of every member.
pub const RHO_INF_DEFAULT: f64 = 0.8;

/// Relative slack of the theory's equalities and inequalities on parameters given in `f64`
/// (`0.5 - 0.2 + 0.4` is not `0.7` in binary).
const RELATION_TOL: f64 = 1e-12;

impl AlphaParams {
    /// `[alpha_m, alpha_f, beta, gamma]`, formed in `T` from the parameters given.
    pub fn coefficients<T: Real>(&self) -> [T; 4] {
        let (one, half, quarter) = (T::one(), T::from_f64(0.5), T::from_f64(0.25));
        match *self {
            AlphaParams::GeneralizedRho(r) => {
                let r = T::from_f64(r);
                let am = (r + r - one) / (r + one);
                let af = r / (r + one);
                let g = half - am + af;
                let s = one - am + af;
                [am, af, quarter * s * s, g]
            }
            AlphaParams::Explicit {
                alpha_m,
                alpha_f,
                beta,
                gamma,
            } => [alpha_m, alpha_f, beta, gamma].map(T::from_f64),
            AlphaParams::HhtRho(r) => {
                let r = T::from_f64(r);
                hht((one - r) / (one + r))
            }
            AlphaParams::HhtAlpha(a) => hht(-T::from_f64(a)),
            AlphaParams::WbzRho(r) => {
                let r = T::from_f64(r);
                let am = (r - one) / (r + one);
                let s = one - am;
                [am, T::zero(), quarter * s * s, half - am]
            }
        }
    }

    /// Second order: `gamma = 1/2 - alpha_m + alpha_f` (Chung & Hulbert 1993, eq. 17).
    pub fn second_order(&self) -> bool {
        let [am, af, _, g] = self.coefficients::<f64>();
        (g - (0.5 - am + af)).abs() <= RELATION_TOL * (1.0 + g.abs())
    }

    /// Unconditionally stable on the undamped oscillator: `alpha_m <= alpha_f <= 1/2` and
    /// `beta >= 1/4 + (alpha_f - alpha_m)/2` (Chung & Hulbert 1993, eq. 22).
    pub fn unconditionally_stable(&self) -> bool {
        let [am, af, b, _] = self.coefficients::<f64>();
        let t = RELATION_TOL;
        am <= af + t && af <= 0.5 + t && b >= 0.25 + 0.5 * (af - am) - t * (1.0 + b.abs())
    }
}

/// HHT's coefficients from `alpha_f`.
fn hht<T: Real>(af: T) -> [T; 4] {
    let (one, half, quarter) = (T::one(), T::from_f64(0.5), T::from_f64(0.25));
    let s = one + af;
    [T::zero(), af, quarter * s * s, half + af]
}

/// The parameters a member's name may take, and how its errors describe them.
fn takes(family: AlphaFamily) -> (&'static [&'static str], &'static str) {
    match family {
        AlphaFamily::Generalized => (
            &["rho_inf", "alpha_m", "alpha_f", "beta", "gamma"],
            "rho_inf (in [0, 1], default 0.8), or all four of alpha_m (in [-1, 1)), alpha_f \
             (in [0, 1]), beta (>= 0) and gamma (>= 0)",
        ),
        AlphaFamily::Hht => (
            &["rho_inf", "alpha"],
            "rho_inf (in [1/2, 1], default 0.8), or alpha (in [-1/3, 0], HHT's own: alpha = \
             -alpha_f)",
        ),
        AlphaFamily::Wbz => (&["rho_inf"], "rho_inf (in [0, 1], default 0.8)"),
    }
}

/// A member's name as written (`full`), for the errors of its parameters.
struct Named<'a> {
    name: &'a str,
    full: &'a str,
    params: &'a [(String, f64)],
}

impl Named<'_> {
    fn bad(&self, msg: String) -> Error {
        Error::invalid("--methods", self.full, msg)
    }

    fn given(&self, k: &str) -> Option<f64> {
        self.params.iter().find(|(q, _)| q == k).map(|p| p.1)
    }

    /// `v` when finite and in `[lo, hi]` (`[lo, hi)` when `hi_open`), else the error naming the
    /// method, the parameter and its `range`.
    fn in_range(
        &self,
        key: &str,
        v: f64,
        (lo, hi, hi_open): (f64, f64, bool),
        range: &str,
    ) -> Result<f64> {
        let ok = v.is_finite() && v >= lo && if hi_open { v < hi } else { v <= hi };
        if ok {
            return Ok(v);
        }
        Err(self.bad(format!(
            "{}'s {key} is in {range} (got {})",
            self.name,
            crate::num::Num(v)
        )))
    }

    /// rho_inf, in `[lo, 1]`, or its default.
    fn rho(&self, lo: f64, range: &str) -> Result<f64> {
        match self.given("rho_inf") {
            Some(v) => self.in_range("rho_inf", v, (lo, 1.0, false), range),
            None => Ok(RHO_INF_DEFAULT),
        }
    }

    /// The name teq prints for a member from rho_inf.
    fn rho_name(&self, r: f64) -> String {
        if r == RHO_INF_DEFAULT {
            self.name.to_string()
        } else {
            format!("{}(rho_inf={})", self.name, crate::num::Num(r))
        }
    }

    /// The four explicit parameters of generalized-alpha.
    fn four(&self) -> Result<(AlphaParams, String)> {
        let get = |k: &str, bounds: (f64, f64, bool), range: &str| {
            self.in_range(k, self.given(k).unwrap_or(f64::NAN), bounds, range)
        };
        let am = get("alpha_m", (-1.0, 1.0, true), "[-1, 1)")?;
        let af = get("alpha_f", (0.0, 1.0, false), "[0, 1]")?;
        let b = get("beta", (0.0, f64::MAX, false), "[0, inf)")?;
        let g = get("gamma", (0.0, f64::MAX, false), "[0, inf)")?;
        let num = crate::num::Num;
        let printed = format!(
            "{}(alpha_m={},alpha_f={},beta={},gamma={})",
            self.name,
            num(am),
            num(af),
            num(b),
            num(g)
        );
        let p = AlphaParams::Explicit {
            alpha_m: am,
            alpha_f: af,
            beta: b,
            gamma: g,
        };
        Ok((p, printed))
    }
}

/// Read a member's parameters from the `(key, value)` pairs of its name (`full` is the name as
/// written, for errors): the parameters, and the name teq prints for them (which reads back to
/// the same method).
pub fn parse(
    family: AlphaFamily,
    name: &str,
    full: &str,
    params: &[(String, f64)],
) -> Result<(AlphaParams, String)> {
    let n = Named { name, full, params };
    let (allowed, described) = takes(family);
    if let Some((k, _)) = params.iter().find(|(k, _)| !allowed.contains(&k.as_str())) {
        return Err(n.bad(format!(
            "{name} has no parameter '{}'; its parameters are {described}",
            crate::text::value(k)
        )));
    }
    Ok(match family {
        AlphaFamily::Generalized => {
            let four = ["alpha_m", "alpha_f", "beta", "gamma"];
            match four.iter().filter(|k| n.given(k).is_some()).count() {
                0 => {
                    let r = n.rho(0.0, "[0, 1]")?;
                    (AlphaParams::GeneralizedRho(r), n.rho_name(r))
                }
                4 if n.given("rho_inf").is_none() => n.four()?,
                _ => {
                    return Err(n.bad(format!(
                        "{name} takes rho_inf, or all four of alpha_m, alpha_f, beta and gamma \
                         (not some of them, nor both): its parameters are {described}"
                    )));
                }
            }
        }
        AlphaFamily::Hht => match n.given("alpha") {
            Some(_) if n.given("rho_inf").is_some() => {
                return Err(n.bad(format!(
                    "{name} takes rho_inf or alpha, not both: its parameters are {described}"
                )));
            }
            Some(a) => {
                let a = n.in_range("alpha", a, (-1.0 / 3.0, 0.0, false), "[-1/3, 0]")?;
                (
                    AlphaParams::HhtAlpha(a),
                    format!("{name}(alpha={})", crate::num::Num(a)),
                )
            }
            None => {
                let r = n.rho(0.5, "[1/2, 1]")?;
                (AlphaParams::HhtRho(r), n.rho_name(r))
            }
        },
        AlphaFamily::Wbz => {
            let r = n.rho(0.0, "[0, 1]")?;
            (AlphaParams::WbzRho(r), n.rho_name(r))
        }
    })
}

/// What the theory says of explicit parameters that leave its guarantees, as warnings naming
/// the method (the parameters are accepted).
pub fn warnings(p: &AlphaParams, name: &str) -> Vec<String> {
    let [am, af, b, g] = p.coefficients::<f64>();
    let num = crate::num::Num;
    let mut out = Vec::new();
    if !p.second_order() {
        out.push(format!(
            "{name}: gamma = {} is not 1/2 - alpha_m + alpha_f = {}: first order (Chung & \
             Hulbert 1993)",
            num(g),
            num(0.5 - am + af)
        ));
    }
    if !p.unconditionally_stable() {
        out.push(format!(
            "{name}: not unconditionally stable by the theory (Chung & Hulbert 1993 need \
             alpha_m <= alpha_f <= 1/2 and beta >= 1/4 + (alpha_f - alpha_m)/2 = {}; here \
             alpha_m = {}, alpha_f = {}, beta = {})",
            num(0.25 + 0.5 * (af - am)),
            num(am),
            num(af),
            num(b)
        ));
    }
    out
}

/// The generalized-alpha stepper (see the module documentation).
pub struct GeneralizedAlpha<E: Equation, T: Real> {
    solver: OneStage<E, T>,
    params: AlphaParams,
    /// Formed in `T` by `prepare`: the predictors' `(1 - af) h`, `(1 - af) h^2 cxa`,
    /// `(1 - af) h cva`; the updates' `h`, `h^2 (1/2 - beta)`, `h (1 - gamma)`, `h^2 beta`,
    /// `h gamma`; and `alpha_m / (1 - alpha_m)`, so that `a1 = W + c (W - a0)` (exactly `W`
    /// when the acceleration is constant).
    c: [T; 10],
}

impl<E: Equation, T: Real> GeneralizedAlpha<E, T> {
    pub fn new(params: AlphaParams, eq: &E) -> Self {
        let [am, af, b, g] = params.coefficients::<T>();
        let one = T::one();
        let k = one / (one - am);
        let (cx, cv) = ((one - af) * b * k, (one - af) * g * k);
        let solver = OneStage::new(
            eq,
            1,
            vec![cx.to_f64()],
            vec![cv.to_f64()],
            vec![(one - af).to_f64()],
        )
        .with_coefficients(vec![cx], vec![cv]);
        GeneralizedAlpha {
            solver,
            params,
            c: [T::zero(); 10],
        }
    }
}

impl<E: Equation, T: Real> Stepper<E, T> for GeneralizedAlpha<E, T> {
    type State = <<E::Dim as Dim>::Ext as Dim>::Buf<T>;

    fn new_state(&self, eq: &E) -> Self::State {
        eq.dim().ext().zeros()
    }

    fn prepare(&mut self, eq: &E, h: f64, counts: &mut Counts) -> Result<(), StepError> {
        let [am, af, b, g] = self.params.coefficients::<T>();
        let (ht, half, one) = (T::from_f64(h), T::from_f64(0.5), T::one());
        let k = one / (one - am);
        // a1 = (W - am a0) k: the predictors hold the a0 terms of x1 and v1.
        let cxa = (half - b) - b * am * k;
        let cva = (one - g) - g * am * k;
        let f = one - af;
        self.c = [
            f * ht,
            f * ht * ht * cxa,
            f * ht * cva,
            ht,
            ht * ht * (half - b),
            ht * (one - g),
            ht * ht * b,
            ht * g,
            am * k,
            T::zero(),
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
        let [fh, fh2x, fhv, ht, h2b0, hg0, h2b, hg, c, _] = self.c;
        let (x, rest) = z.as_mut().split_at_mut(n);
        let (v, a) = rest.split_at_mut(n);
        let (px, pv) = self.solver.predictors_mut(0, n, n);
        for i in 0..n {
            px[i] = x[i] + fh * v[i] + fh2x * a[i];
            pv[i] = v[i] + fhv * a[i];
        }
        self.solver.solve(eq, t, counts)?;
        let w = self.solver.w(0, n);
        for i in 0..n {
            let a1 = w[i] + c * (w[i] - a[i]);
            x[i] += ht * v[i] + h2b0 * a[i] + h2b * a1;
            v[i] += hg0 * a[i] + hg * a1;
            a[i] = a1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::Dd;

    #[test]
    fn the_rho_inf_members_satisfy_the_family_relations_in_double_double() {
        for r in [0.0, 0.3, 0.5, 0.8, 1.0] {
            for p in [
                AlphaParams::GeneralizedRho(r),
                AlphaParams::WbzRho(r),
                AlphaParams::HhtRho(0.5 + 0.5 * r),
            ] {
                let [am, af, b, g] = p.coefficients::<Dd>();
                let (one, half) = (Dd::one(), Dd::from_f64(0.5));
                let second = g - (half - am + af);
                let s = one - am + af;
                let opt = b - Dd::from_f64(0.25) * s * s;
                assert!(second.to_f64().abs() < 1e-30, "{p:?}: {second:?}");
                assert!(opt.to_f64().abs() < 1e-30, "{p:?}: {opt:?}");
                assert!(p.second_order() && p.unconditionally_stable(), "{p:?}");
            }
        }
        // HHT's alpha is minus alpha_f; rho_inf = (1 - alpha_f) / (1 + alpha_f).
        let [am, af, _, _] = AlphaParams::HhtAlpha(-0.1).coefficients::<f64>();
        assert_eq!((am, af), (0.0, 0.1));
        let [_, af, _, _] = AlphaParams::HhtRho(0.9 / 1.1).coefficients::<f64>();
        assert!((af - 0.1).abs() < 1e-15, "{af}");
        // Chung & Hulbert's rho_inf = 0.8: alpha_m = 1/3, alpha_f = 4/9.
        let [am, af, _, _] = AlphaParams::GeneralizedRho(0.8).coefficients::<f64>();
        assert!((am - 1.0 / 3.0).abs() < 1e-15 && (af - 4.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn explicit_parameters_are_judged_by_the_theory() {
        let p = |am, af, beta, gamma| AlphaParams::Explicit {
            alpha_m: am,
            alpha_f: af,
            beta,
            gamma,
        };
        // Newmark's average acceleration: both.
        assert!(p(0.0, 0.0, 0.25, 0.5).second_order());
        assert!(p(0.0, 0.0, 0.25, 0.5).unconditionally_stable());
        // gamma off 1/2 - am + af, and am > af.
        assert!(!p(0.3, 0.1, 0.25, 0.6).second_order());
        assert!(!p(0.3, 0.1, 0.25, 0.6).unconditionally_stable());
        // beta below 1/4 + (af - am)/2.
        assert!(!p(0.0, 0.2, 0.3, 0.7).unconditionally_stable());
        assert!(p(0.0, 0.2, 0.36, 0.7).unconditionally_stable());
        assert_eq!(warnings(&p(0.0, 0.2, 0.36, 0.7), "x"), Vec::<String>::new());
        assert_eq!(warnings(&p(0.3, 0.1, 0.25, 0.6), "x").len(), 2);
    }

    #[test]
    fn names_are_printed_so_that_they_read_back() {
        let parse_one = |fam, name: &str, params: &[(&str, f64)]| {
            let params: Vec<(String, f64)> =
                params.iter().map(|(k, v)| (k.to_string(), *v)).collect();
            parse(fam, name, name, &params)
        };
        let (p, n) = parse_one(AlphaFamily::Generalized, "generalized-alpha", &[]).unwrap();
        assert_eq!(
            (p, n.as_str()),
            (AlphaParams::GeneralizedRho(0.8), "generalized-alpha")
        );
        let (_, n) = parse_one(
            AlphaFamily::Generalized,
            "generalized-alpha",
            &[("rho_inf", 0.5)],
        )
        .unwrap();
        assert_eq!(n, "generalized-alpha(rho_inf=0.5)");
        let (_, n) = parse_one(AlphaFamily::Hht, "hht-alpha", &[("alpha", -0.1)]).unwrap();
        assert_eq!(n, "hht-alpha(alpha=-0.1)");
        let e = parse_one(AlphaFamily::Hht, "hht-alpha", &[("rho_inf", 0.4)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("[1/2, 1]") && e.contains("rho_inf"), "{e}");
    }
}
