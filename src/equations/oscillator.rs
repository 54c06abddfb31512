//! The linear oscillator `a = -K x - D v` and its two pure cases, the spring `a = -K x` and
//! damping `a = -D v` (cs533d slides 11-15).

use crate::num::Num;
use serde_json::json;

use super::catalogue::{V0, X0, representable};
use super::{
    AnyEquation, Block, Check, Default, Description, Equation, EquationSummary, Flag, Kind, Mode,
    ModeKind, Monitor, Param, RegionPlane, Spectral, Values, params,
};
use crate::dim::Fixed;
use crate::error::Result;
use crate::error::StepError;
use crate::linalg::{SmallFactor, stage_matrix};
use crate::real::Real;

/// `--k`: the stiffness per unit mass.
pub static K: Flag = Flag {
    name: "k",
    kind: Kind::Real,
    help: "Stiffness K (acceleration per unit displacement)",
    note: None,
    value_name: "K",
};

/// `--d`: the damping per unit mass.
pub static D: Flag = Flag {
    name: "d",
    kind: Kind::Real,
    help: "Damping D (acceleration per unit velocity)",
    note: None,
    value_name: "D",
};

const fn param(flag: &'static Flag, default: f64, meaning: &'static str, check: Check) -> Param {
    Param {
        flag,
        default: Default::Number(default),
        meaning,
        check,
    }
}

const START: Param = param(&X0, 1.0, "initial position", Check::Finite);

static SPRING_PARAMS: [Param; 3] = [
    param(&K, 1.0, "stiffness per unit mass", Check::Positive),
    START,
    param(&V0, 0.0, "initial velocity", Check::Finite),
];

static DAMPING_PARAMS: [Param; 3] = [
    param(&D, 1.0, "damping per unit mass", Check::Positive),
    START,
    param(&V0, 1.0, "initial velocity", Check::Finite),
];

static OSCILLATOR_PARAMS: [Param; 4] = [
    param(&K, 1.0, "stiffness", Check::Positive),
    param(&D, 0.2, "damping", Check::NonNegative),
    START,
    param(&V0, 0.0, "initial velocity", Check::Finite),
];

/// `-e spring`.
pub static SPRING: Description = Description {
    name: "spring",
    aliases: &[],
    formula: "a = -K x",
    order: 2,
    params: &SPRING_PARAMS,
    rate: "sqrt(K)",
    scaled_label: "dt·√K",
    plane: Some(RegionPlane::SecondOrder),
    one_dof: true,
    build: |v| {
        let [k, x0, v0] = &SPRING_PARAMS;
        let x0 = v.real(x0)?;
        build(OscillatorKind::Spring, v.real(k)?, 0.0, x0, v, v0)
    },
};

/// `-e damping`.
pub static DAMPING: Description = Description {
    name: "damping",
    aliases: &[],
    formula: "a = -D v",
    order: 2,
    params: &DAMPING_PARAMS,
    rate: "D",
    scaled_label: "dt·D",
    plane: Some(RegionPlane::SecondOrder),
    one_dof: true,
    build: |v| {
        let [d, x0, v0] = &DAMPING_PARAMS;
        let x0 = v.real(x0)?;
        build(OscillatorKind::Damping, 0.0, v.real(d)?, x0, v, v0)
    },
};

/// `-e oscillator`.
pub static OSCILLATOR: Description = Description {
    name: "oscillator",
    aliases: &[],
    formula: "a = -K x - D v (under-, critically or over-damped)",
    order: 2,
    params: &OSCILLATOR_PARAMS,
    rate: "sqrt(K)",
    scaled_label: "dt·√K",
    plane: Some(RegionPlane::SecondOrder),
    one_dof: true,
    build: |v| {
        let [k, d, x0, v0] = &OSCILLATOR_PARAMS;
        let x0 = v.real(x0)?;
        let k = v.real(k)?;
        build(OscillatorKind::Oscillator, k, v.real(d)?, x0, v, v0)
    },
};

/// Check that `K` and `D` set representable rates (`sqrt(K)`, `D`, `K / D`).
pub fn representable_rates(k: f64, d: f64) -> Result<()> {
    representable(&K.long(), k, k.sqrt(), "sqrt(K)")?;
    representable(&D.long(), d, d, "D")?;
    if k > 0.0 && d > 0.0 {
        representable(&D.long(), d, k / d, "K / D")?;
    }
    Ok(())
}

fn build(
    kind: OscillatorKind,
    k: f64,
    d: f64,
    x0: f64,
    v: &Values,
    v0: &Param,
) -> Result<AnyEquation> {
    representable_rates(k, d)?;
    Ok(AnyEquation::Oscillator(Oscillator::new(
        kind,
        k,
        d,
        x0,
        v.real(v0)?,
    )))
}

/// Which catalogue entry an [`Oscillator`] came from; they differ in defaults, rate and name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OscillatorKind {
    Spring,
    Damping,
    Oscillator,
}

impl OscillatorKind {
    pub fn name(self) -> &'static str {
        match self {
            OscillatorKind::Spring => "spring",
            OscillatorKind::Damping => "damping",
            OscillatorKind::Oscillator => "oscillator",
        }
    }
}

/// Under-, critically or over-damped, from the sign of `D^2 - 4K`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Regime {
    Underdamped,
    Critical,
    Overdamped,
}

impl Regime {
    pub fn name(self) -> &'static str {
        match self {
            Regime::Underdamped => "underdamped",
            Regime::Critical => "critically damped",
            Regime::Overdamped => "overdamped",
        }
    }
}

/// `x'' = -K x - D v`, K >= 0, D >= 0.
///
/// The exact solution is written with the impulse response `phi` (phi(0) = 0, phi'(0) = 1):
/// `x = x0 (phi' + D phi) + v0 phi`, `v = -K x0 phi + v0 phi'`. With `s = D/2`:
/// - underdamped, `w = sqrt(K - s^2)`: `phi = e^{-st} sin(wt)/w`;
/// - critical: `phi = t e^{-st}`;
/// - overdamped, `m = sqrt(s^2 - K)`, roots `r_f = -(s+m)`, `r_s = -K/(s+m)` (the slow root
///   without cancellation): `phi = e^{r_s t} (1 - e^{-2mt}) / (2m)` evaluated with `expm1`, so
///   that it tends to the critical `t e^{-st}` as m -> 0 with no loss of digits, and
///   `phi' = r_s phi + e^{r_f t}`, `phi' + D phi = (s+m) phi + e^{r_f t}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator {
    pub kind: OscillatorKind,
    pub k: f64,
    pub d: f64,
    pub x0: f64,
    pub v0: f64,
}

impl Oscillator {
    pub fn new(kind: OscillatorKind, k: f64, d: f64, x0: f64, v0: f64) -> Self {
        Oscillator { kind, k, d, x0, v0 }
    }

    /// `D^2 - 4K`, factored so that `D = 2 sqrt(K)` gives exactly zero.
    fn discriminant(&self) -> f64 {
        let r = 2.0 * self.k.sqrt();
        (self.d - r) * (self.d + r)
    }

    pub fn regime(&self) -> Regime {
        let disc = self.discriminant();
        if disc < 0.0 {
            Regime::Underdamped
        } else if disc == 0.0 {
            Regime::Critical
        } else {
            Regime::Overdamped
        }
    }

    /// The damped angular frequency `sqrt(K - D^2/4)` of an underdamped oscillator.
    pub fn damped_frequency(&self) -> Option<f64> {
        let disc = self.discriminant();
        (disc < 0.0).then(|| 0.5 * (-disc).sqrt())
    }

    /// The impulse response: `(phi, phi', phi' + D phi)` at time t.
    fn impulse(&self, t: f64) -> (f64, f64, f64) {
        let s = 0.5 * self.d;
        let disc = self.discriminant();
        if disc < 0.0 {
            let w = 0.5 * (-disc).sqrt();
            let e = (-s * t).exp();
            let (sn, cs) = (w * t).sin_cos();
            let phi = e * sn / w;
            (phi, e * cs - s * phi, e * cs + s * phi)
        } else {
            let m = 0.5 * disc.sqrt();
            let r_f = -(s + m);
            // The slow root -s + m = -K / (s + m), formed without cancellation; with negative
            // damping (s + m <= 0) both roots are >= 0 and -s + m has no cancellation.
            let r_s = if s + m > 0.0 {
                -self.k / (s + m)
            } else {
                m - s
            };
            let growth = if m > 0.0 {
                -(-2.0 * m * t).exp_m1() / (2.0 * m)
            } else {
                t
            };
            let phi = (r_s * t).exp() * growth;
            let fast = (r_f * t).exp();
            (phi, r_s * phi + fast, (s + m) * phi + fast)
        }
    }
}

impl Equation for Oscillator {
    type Dim = Fixed<2>;
    type Factor<T: Real> = SmallFactor<T, 1>;

    fn dim(&self) -> Fixed<2> {
        Fixed
    }
    fn nx(&self) -> usize {
        1
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel<T: Real>(&self, _t: f64, x: &[T], v: &[T], out: &mut [T]) {
        // The undamped spring skips the damping term (a predictable branch, not a multiply on
        // the velocity's critical path).
        let spring = T::from_f64(-self.k) * x[0];
        out[0] = if self.d == 0.0 {
            spring
        } else {
            spring - T::from_f64(self.d) * v[0]
        };
    }
    fn new_factor<T: Real>(&self, stages: usize) -> SmallFactor<T, 1> {
        SmallFactor::new(stages)
    }
    fn factor<T: Real>(
        &self,
        f: &mut SmallFactor<T, 1>,
        hcx: &[T],
        hcv: &[T],
        _at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError> {
        let s = f.n();
        let mut m = vec![T::zero(); s * s];
        stage_matrix(
            s,
            1,
            None,
            &[T::from_f64(-self.k)],
            &[T::from_f64(-self.d)],
            false,
            hcx,
            hcv,
            &mut m,
        );
        f.factor_from(&m).map_err(|_| StepError::Singular)
    }
    fn initial(&self, x: &mut [f64], v: &mut [f64]) {
        x[0] = self.x0;
        v[0] = self.v0;
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        if t == 0.0 {
            return self.initial(x, v);
        }
        let (phi, dphi, xcoef) = self.impulse(t);
        x[0] = self.x0 * xcoef + self.v0 * phi;
        v[0] = -self.k * self.x0 * phi + self.v0 * dphi;
    }
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64 {
        (self.k.sqrt() * x[0]).hypot(v[0])
    }
    fn monitor(&self) -> Option<Monitor> {
        let x = Monitor {
            block: Block::X,
            index: 0,
        };
        match self.kind {
            OscillatorKind::Damping => (self.v0 != 0.0).then_some(Monitor {
                block: Block::V,
                index: 0,
            }),
            OscillatorKind::Spring => None,
            OscillatorKind::Oscillator => {
                let disc = self.discriminant();
                if disc < 0.0 || self.x0 == 0.0 {
                    return None;
                }
                // x = c_s e^{r_s t} + c_f e^{r_f t} crosses zero for t > 0 iff the slow
                // coefficient c_s ~ v0 + (s+m) x0 has the opposite sign of x0.
                let fast = 0.5 * self.d + 0.5 * disc.sqrt();
                ((self.v0 + fast * self.x0) * self.x0 >= 0.0).then_some(x)
            }
        }
    }
    fn monitor_scale(&self, h: f64, x: &[f64], v: &[f64]) -> f64 {
        let a = self.k * x[0].abs() + self.d * v[0].abs();
        match self.monitor().map(|m| m.block) {
            Some(Block::X) => x[0].abs() + h * v[0].abs() + h * h * a,
            _ => v[0].abs() + h * a,
        }
    }
    fn bounded(&self) -> bool {
        true
    }
    fn damped(&self) -> bool {
        self.d > 0.0
    }
    fn spectral(&self) -> Spectral {
        Spectral::Modes(vec![Mode {
            label: self.kind.name().into(),
            kind: ModeKind::Second {
                k: self.k,
                d: self.d,
            },
        }])
    }
    fn summary(&self) -> EquationSummary {
        let (description, parameters) = match self.kind {
            OscillatorKind::Spring => (
                format!(
                    "spring a = -K x, K = {}, x0 = {}, v0 = {}",
                    Num(self.k),
                    Num(self.x0),
                    Num(self.v0)
                ),
                params(&[
                    ("k", json!(self.k)),
                    ("x0", json!(self.x0)),
                    ("v0", json!(self.v0)),
                ]),
            ),
            OscillatorKind::Damping => (
                format!(
                    "damping a = -D v, D = {}, x0 = {}, v0 = {}",
                    Num(self.d),
                    Num(self.x0),
                    Num(self.v0)
                ),
                params(&[
                    ("d", json!(self.d)),
                    ("x0", json!(self.x0)),
                    ("v0", json!(self.v0)),
                ]),
            ),
            OscillatorKind::Oscillator => (
                format!(
                    "oscillator a = -K x - D v, K = {}, D = {} ({}), x0 = {}, v0 = {}",
                    Num(self.k),
                    Num(self.d),
                    self.regime().name(),
                    Num(self.x0),
                    Num(self.v0)
                ),
                params(&[
                    ("k", json!(self.k)),
                    ("d", json!(self.d)),
                    ("x0", json!(self.x0)),
                    ("v0", json!(self.v0)),
                ]),
            ),
        };
        EquationSummary {
            name: self.kind.name(),
            description,
            parameters,
            dof: 1,
            first_order: false,
            rate: ModeKind::Second {
                k: self.k,
                d: self.d,
            }
            .rate(),
            period: self
                .damped_frequency()
                .map(|w| 2.0 * std::f64::consts::PI / w),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::tests::assert_satisfies;

    const TIMES: [f64; 5] = [0.0, 0.1, 1.0, 3.7, 12.0];

    #[test]
    fn every_regime_satisfies_the_equation() {
        for (k, d) in [
            (1.0, 0.0),
            (4.0, 0.5),
            (1.0, 2.0),
            (1.0, 3.0),
            (1e-6, 1.0),
            (0.0, 1.0),
            (1.0, 2.0 + 1e-9),
        ] {
            let kind = if k == 0.0 {
                OscillatorKind::Damping
            } else {
                OscillatorKind::Oscillator
            };
            assert_satisfies(&Oscillator::new(kind, k, d, 1.0, 0.5), &TIMES);
            assert_satisfies(&Oscillator::new(kind, k, d, -0.3, 2.0), &TIMES);
        }
    }

    #[test]
    fn critical_case_is_continuous_with_its_neighbours() {
        // The critical formula and the near-critical overdamped and underdamped ones agree to
        // the size of the perturbation: no cancellation as D^2 - 4K -> 0.
        let crit = Oscillator::new(OscillatorKind::Oscillator, 1.0, 2.0, 1.0, 0.0);
        assert_eq!(crit.regime(), Regime::Critical);
        for eps in [1e-8, 1e-12] {
            for d in [2.0 + eps, 2.0 - eps] {
                let near = Oscillator::new(OscillatorKind::Oscillator, 1.0, d, 1.0, 0.0);
                for t in [0.5, 2.0, 10.0] {
                    let (mut x1, mut v1, mut x2, mut v2) = ([0.0], [0.0], [0.0], [0.0]);
                    crit.exact(t, &mut x1, &mut v1);
                    near.exact(t, &mut x2, &mut v2);
                    assert!((x1[0] - x2[0]).abs() < 100.0 * eps, "{d} {t}");
                    assert!((v1[0] - v2[0]).abs() < 100.0 * eps, "{d} {t}");
                }
            }
        }
    }

    #[test]
    fn pure_damping_keeps_relative_accuracy_for_long_times() {
        let e = Oscillator::new(OscillatorKind::Damping, 0.0, 1.0, 1.0, 1.0);
        let (mut x, mut v) = ([0.0], [0.0]);
        e.exact(30.0, &mut x, &mut v);
        let want = (-30.0f64).exp();
        assert!((v[0] - want).abs() < 1e-14 * want, "{} vs {want}", v[0]);
        assert!((x[0] - (2.0 - want)).abs() < 1e-15);
    }
}
