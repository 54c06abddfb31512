//! The linear oscillator `a = -K x - D v` and its two pure cases, the spring `a = -K x` and
//! damping `a = -D v` (cs533d slides 11-15).

use nalgebra::DMatrix;

use super::{Block, Equation};

/// Which catalogue entry an [`Oscillator`] came from; they differ in defaults, rate and name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Spring,
    Damping,
    Oscillator,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Spring => "spring",
            Kind::Damping => "damping",
            Kind::Oscillator => "oscillator",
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
    pub kind: Kind,
    pub k: f64,
    pub d: f64,
    pub x0: f64,
    pub v0: f64,
}

impl Oscillator {
    pub fn new(kind: Kind, k: f64, d: f64, x0: f64, v0: f64) -> Self {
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
            let r_s = if s + m > 0.0 { -self.k / (s + m) } else { 0.0 };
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
    fn dim_x(&self) -> usize {
        1
    }
    fn dim_v(&self) -> usize {
        1
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel(&self, _t: f64, x: &[f64], v: &[f64], out: &mut [f64]) {
        out[0] = -self.k * x[0] - self.d * v[0];
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _v: &[f64],
        jx: &mut DMatrix<f64>,
        jv: &mut DMatrix<f64>,
    ) {
        jx[(0, 0)] = -self.k;
        jv[(0, 0)] = -self.d;
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        let (phi, dphi, xcoef) = self.impulse(t);
        x[0] = self.x0 * xcoef + self.v0 * phi;
        v[0] = -self.k * self.x0 * phi + self.v0 * dphi;
    }
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64 {
        (self.k * x[0] * x[0] + v[0] * v[0]).sqrt()
    }
    fn monotone_component(&self) -> Option<Block> {
        match self.kind {
            Kind::Damping => (self.v0 != 0.0).then_some(Block::V),
            Kind::Spring => None,
            Kind::Oscillator => {
                let disc = self.discriminant();
                if disc < 0.0 || self.x0 == 0.0 {
                    return None;
                }
                // x = c_s e^{r_s t} + c_f e^{r_f t} crosses zero for t > 0 iff the slow
                // coefficient c_s ~ v0 + (s+m) x0 has the opposite sign of x0.
                let fast = 0.5 * self.d + 0.5 * disc.sqrt();
                ((self.v0 + fast * self.x0) * self.x0 >= 0.0).then_some(Block::X)
            }
        }
    }
    fn bounded(&self) -> bool {
        true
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
                Kind::Damping
            } else {
                Kind::Oscillator
            };
            assert_satisfies(&Oscillator::new(kind, k, d, 1.0, 0.5), &TIMES);
            assert_satisfies(&Oscillator::new(kind, k, d, -0.3, 2.0), &TIMES);
        }
    }

    #[test]
    fn critical_case_is_continuous_with_its_neighbours() {
        // The critical formula and the near-critical overdamped and underdamped ones agree to
        // the size of the perturbation: no cancellation as D^2 - 4K -> 0.
        let crit = Oscillator::new(Kind::Oscillator, 1.0, 2.0, 1.0, 0.0);
        assert_eq!(crit.regime(), Regime::Critical);
        for eps in [1e-8, 1e-12] {
            for d in [2.0 + eps, 2.0 - eps] {
                let near = Oscillator::new(Kind::Oscillator, 1.0, d, 1.0, 0.0);
                for t in [0.5, 2.0, 10.0] {
                    let (mut x1, mut v1, mut x2, mut v2) = ([0.0], [0.0], [0.0], [0.0]);
                    crit.exact(t, &mut x1, &mut v1);
                    near.exact(t, &mut x2, &mut v2);
                    assert!(
                        (x1[0] - x2[0]).abs() < 100.0 * eps,
                        "{d} {t}: {} {}",
                        x1[0],
                        x2[0]
                    );
                    assert!(
                        (v1[0] - v2[0]).abs() < 100.0 * eps,
                        "{d} {t}: {} {}",
                        v1[0],
                        v2[0]
                    );
                }
            }
        }
    }

    #[test]
    fn pure_damping_keeps_relative_accuracy_for_long_times() {
        let e = Oscillator::new(Kind::Damping, 0.0, 1.0, 1.0, 1.0);
        let (mut x, mut v) = ([0.0], [0.0]);
        e.exact(30.0, &mut x, &mut v);
        let want = (-30.0f64).exp();
        assert!((v[0] - want).abs() < 1e-14 * want, "{} vs {want}", v[0]);
        assert!((x[0] - (2.0 - want)).abs() < 1e-15);
    }
}
