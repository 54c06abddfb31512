//! The forced oscillator `a = -K x - D v + F cos(omega t)`: the first time-dependent test
//! equation, in which the times a method evaluates its force at (the `c` of a Runge-Kutta
//! tableau, the end or middle of a partitioned step) enter the error.
//!
//! # Exact solution
//! `x = x_h + x_p`: `x_h` is the free oscillator from `(x0, v0)` ([`Oscillator`]), and `x_p`,
//! the response from rest, is the convolution of the impulse response with the force. With the
//! roots `r1, r2` of `r^2 + D r + K` and `q = i omega`,
//! `x_p(t) = F Re e[q, r1, r2]`, the second divided difference of `e(z) = exp(z t)` at the
//! three points, and `v_p(t) = F Re (q e[q, r1, r2] + e[r1, r2])` (the Leibniz rule for
//! `z exp(z t)`). The divided differences are formed without dividing by a small difference
//! of points ([`divided2`]), so that resonance (`D = 0`, `omega = sqrt K`, where `q = r1` and
//! `x_p = F t sin(omega t) / (2 omega)`), near-resonance and `D -> 0` need no special case and
//! lose no digits: there is no `1 / (K - omega^2)` anywhere.

use crate::num::Num;
use serde_json::json;

use super::catalogue::{Check, V0, X0, representable};
use super::oscillator::{D, K, representable_rates};
use super::{
    AnyEquation, Complex, Default, Description, Equation, EquationSummary, Flag, Kind, Mode,
    ModeKind, Monitor, Oscillator, OscillatorKind, Param, RegionPlane, Spectral, Values, params,
};
use crate::dim::Fixed;
use crate::error::{Result, StepError};
use crate::linalg::{SmallFactor, stage_matrix};
use crate::real::Real;

/// `--f`: the force's amplitude per unit mass.
pub static F: Flag = Flag {
    name: "f",
    kind: Kind::Real,
    help: "Amplitude F of the force F cos(omega t) of -e forced",
    note: None,
    value_name: "F",
};

/// `--omega`: the force's angular frequency.
pub static OMEGA: Flag = Flag {
    name: "omega",
    kind: Kind::Real,
    help: "Angular frequency omega of the force F cos(omega t) of -e forced",
    note: None,
    value_name: "OMEGA",
};

const fn param(flag: &'static Flag, default: f64, meaning: &'static str, check: Check) -> Param {
    Param {
        flag,
        default: Default::Number(default),
        meaning,
        check,
    }
}

static PARAMS: [Param; 6] = [
    param(&K, 1.0, "stiffness", Check::Positive),
    param(&D, 0.0, "damping", Check::NonNegative),
    param(&F, 1.0, "force amplitude", Check::Finite),
    param(&OMEGA, 0.5, "force frequency", Check::NonNegative),
    param(&X0, 1.0, "initial position", Check::Finite),
    param(&V0, 0.0, "initial velocity", Check::Finite),
];

/// `-e forced`.
pub static FORCED: Description = Description {
    name: "forced",
    aliases: &[],
    formula: "a = -K x - D v + F cos(omega t) (time-dependent; limits are those of a = -K x - D v)",
    order: 2,
    params: &PARAMS,
    rate: "sqrt(K)",
    scaled_label: "dt·√K",
    plane: Some(RegionPlane::SecondOrder),
    one_dof: true,
    build,
};

fn build(v: &Values) -> Result<AnyEquation> {
    let [k, d, f, omega, x0, v0] = &PARAMS;
    let x0 = v.real(x0)?;
    let (k, d) = (v.real(k)?, v.real(d)?);
    representable_rates(k, d)?;
    let f = v.real(f)?;
    let omega_v = v.real(omega)?;
    representable(&omega.flag.long(), omega_v, omega_v, "omega")?;
    Ok(AnyEquation::Forced(Forced::new(
        k,
        d,
        f,
        omega_v,
        x0,
        v.real(v0)?,
    )))
}

/// `a = -K x - D v + F cos(omega t)`, `K > 0`, `D >= 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Forced {
    pub k: f64,
    pub d: f64,
    pub f: f64,
    pub omega: f64,
    pub x0: f64,
    pub v0: f64,
}

impl Forced {
    pub fn new(k: f64, d: f64, f: f64, omega: f64, x0: f64, v0: f64) -> Self {
        Forced {
            k,
            d,
            f,
            omega,
            x0,
            v0,
        }
    }

    /// The free oscillator: the homogeneous part, which sets stability and damping.
    fn free(&self) -> Oscillator {
        Oscillator::new(OscillatorKind::Oscillator, self.k, self.d, self.x0, self.v0)
    }

    /// The roots of `r^2 + D r + K`, each formed without cancellation (as the oscillator's).
    fn roots(&self) -> (Complex<f64>, Complex<f64>) {
        let s = 0.5 * self.d;
        let r = 2.0 * self.k.sqrt();
        let disc = (self.d - r) * (self.d + r);
        if disc < 0.0 {
            let w = 0.5 * (-disc).sqrt();
            (Complex::new(-s, w), Complex::new(-s, -w))
        } else {
            let m = 0.5 * disc.sqrt();
            let fast = -(s + m);
            (
                Complex::new(-self.k / (s + m), 0.0),
                Complex::new(fast, 0.0),
            )
        }
    }

    /// The response from rest to the force, `(x_p, v_p)` at time `t`.
    pub fn particular(&self, t: f64) -> (f64, f64) {
        if t == 0.0 || self.f == 0.0 {
            return (0.0, 0.0);
        }
        let q = Complex::new(0.0, self.omega);
        let (r1, r2) = self.roots();
        let e2 = divided2(q * t, r1 * t, r2 * t);
        let e1 = divided1(r1 * t, r2 * t);
        // e[q, r1, r2] = t^2 E[qt, r1 t, r2 t], e[r1, r2] = t E[r1 t, r2 t].
        let x = self.f * t * t * e2.re;
        let v = self.f * (q * (t * t) * e2 + e1 * t).re;
        (x, v)
    }
}

/// `phi_1(z) = (e^z - 1) / z`, accurate for every `z` (its series near 0).
fn phi1(z: Complex<f64>) -> Complex<f64> {
    if z.norm() < 0.5 {
        // sum z^k / (k+1)!: |z| < 0.5 makes 18 terms exact to rounding.
        let mut term = Complex::new(1.0, 0.0);
        let mut sum = term;
        for k in 1..18 {
            term = term * z / (k as f64 + 1.0);
            sum += term;
        }
        return sum;
    }
    // e^z - 1 with its real part from expm1 and a half-angle sine (no 1 - cos).
    let (s, c) = z.im.sin_cos();
    let h = (0.5 * z.im).sin();
    let em1 = Complex::new(z.re.exp_m1() * c - 2.0 * h * h, z.re.exp() * s);
    em1 / z
}

/// The divided difference `E[a, b] = (e^a - e^b) / (a - b)` (`e^a` when `a = b`), taken about
/// the point of larger real part so that `phi_1`'s argument has a real part <= 0.
pub fn divided1(a: Complex<f64>, b: Complex<f64>) -> Complex<f64> {
    if a.re >= b.re {
        a.exp() * phi1(b - a)
    } else {
        b.exp() * phi1(a - b)
    }
}

/// The second divided difference `E[a, b, c]` of `exp`, for any three points (equal ones
/// included). When all three lie within 1 of each other it is the series
/// `e^p sum_k h_k(x, y) / (k+2)!` about the point `p` of largest real part (`x`, `y` the
/// others less `p`, `h_k` the complete homogeneous polynomials); else the two closest points
/// `a, c` are taken apart from the third, `E[a, b, c] = (E[a, c] - E[b, c]) / (a - b)`, where
/// `|a - b|` is at least half the largest distance (> 1/2), so that nothing small divides.
pub fn divided2(a: Complex<f64>, b: Complex<f64>, c: Complex<f64>) -> Complex<f64> {
    let pts = [a, b, c];
    let dist = |i: usize, j: usize| (pts[i] - pts[j]).norm();
    let pairs = [(0, 1), (0, 2), (1, 2)];
    let far = pairs.iter().map(|&(i, j)| dist(i, j)).fold(0.0, f64::max);
    if far <= 1.0 {
        let p = (0..3)
            .max_by(|&i, &j| pts[i].re.total_cmp(&pts[j].re))
            .unwrap_or(0);
        let others: Vec<Complex<f64>> = (0..3)
            .filter(|&i| i != p)
            .map(|i| pts[i] - pts[p])
            .collect();
        let (x, y) = (others[0], others[1]);
        // h_k(x, y) = x h_{k-1} + y^k; the k-th term is h_k / (k+2)!.
        let mut h = Complex::new(1.0, 0.0);
        let mut yk = Complex::new(1.0, 0.0);
        let mut fact = 2.0;
        let mut sum = h / fact;
        for k in 1..30 {
            yk *= y;
            h = x * h + yk;
            fact *= k as f64 + 2.0;
            sum += h / fact;
        }
        return pts[p].exp() * sum;
    }
    let (i, j) = pairs
        .iter()
        .copied()
        .min_by(|&(a1, b1), &(a2, b2)| dist(a1, b1).total_cmp(&dist(a2, b2)))
        .unwrap_or((0, 2));
    let k = 3 - i - j;
    let (pa, pc, pb) = (pts[i], pts[j], pts[k]);
    (divided1(pa, pc) - divided1(pb, pc)) / (pa - pb)
}

impl Equation for Forced {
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
    fn accel<T: Real>(&self, t: f64, x: &[T], v: &[T], out: &mut [T]) {
        let force = T::from_f64(self.f * (self.omega * t).cos());
        out[0] = T::from_f64(-self.k) * x[0] - T::from_f64(self.d) * v[0] + force;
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
    ) -> std::result::Result<(), StepError> {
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
        self.free().exact(t, x, v);
        let (xp, vp) = self.particular(t);
        x[0] += xp;
        v[0] += vp;
    }
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64 {
        (self.k.sqrt() * x[0]).hypot(v[0])
    }
    fn monitor(&self) -> Option<Monitor> {
        None
    }
    fn monitor_scale(&self, h: f64, x: &[f64], v: &[f64]) -> f64 {
        v[0].abs() + h * (self.k * x[0].abs() + self.d * v[0].abs() + self.f.abs())
    }
    fn bounded(&self) -> bool {
        // Undamped at resonance the response grows like t: growth is then not instability.
        !(self.d == 0.0 && self.f != 0.0 && self.omega == self.k.sqrt())
    }
    fn damped(&self) -> bool {
        self.d > 0.0
    }
    fn spectral(&self) -> Spectral {
        // The force does not enter the one-step map: its modes are the free oscillator's.
        Spectral::Modes(vec![Mode {
            label: "forced (free part)".into(),
            kind: ModeKind::Second {
                k: self.k,
                d: self.d,
            },
        }])
    }
    fn homogeneous(&self) -> Option<AnyEquation> {
        // From the given state, or from (1, 0) when it is at rest (a free oscillator at rest
        // would show no growth at any step).
        let mut free = self.free();
        if free.x0 == 0.0 && free.v0 == 0.0 {
            free.x0 = 1.0;
        }
        Some(AnyEquation::Oscillator(free))
    }
    fn summary(&self) -> EquationSummary {
        EquationSummary {
            name: "forced",
            description: format!(
                "forced a = -K x - D v + F cos(omega t), K = {}, D = {}, F = {}, omega = {}, x0 = {}, v0 = {}",
                Num(self.k),
                Num(self.d),
                Num(self.f),
                Num(self.omega),
                Num(self.x0),
                Num(self.v0)
            ),
            parameters: params(&[
                ("k", json!(self.k)),
                ("d", json!(self.d)),
                ("f", json!(self.f)),
                ("omega", json!(self.omega)),
                ("x0", json!(self.x0)),
                ("v0", json!(self.v0)),
            ]),
            dof: 1,
            first_order: false,
            rate: ModeKind::Second {
                k: self.k,
                d: self.d,
            }
            .rate(),
            // The steady state's period (the force's), else the free oscillation's.
            period: if self.omega > 0.0 && self.f != 0.0 {
                Some(2.0 * std::f64::consts::PI / self.omega)
            } else {
                self.free()
                    .damped_frequency()
                    .map(|w| 2.0 * std::f64::consts::PI / w)
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::tests::assert_satisfies;

    /// `[K, D, F, omega, x0, v0, t, x, v]`: 60-digit values from tests/ref/forced_mpmath.py
    /// (steady state plus transient in mpmath, the secular form at exact resonance, checked
    /// against mpmath's Taylor ODE solver), rounded to the nearest double, not from this code:
    /// exact resonance, omega = sqrt(K) (1 +- 1e-8), D = 1e-9, under-, over- and critically
    /// damped.
    #[rustfmt::skip]
    const REFERENCE: [[f64; 9]; 44] = [
        [1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.3, 0.999664520124807, -0.0044596299618288844],
        [1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 2.5, -0.0530534354169881, -1.3006655914856453],
        [1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 10.1, -3.937174957078238, -3.629333985407937],
        [1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 57.1, 15.806960600048852, 24.057761670961025],
        [1.0, 0.0, 1.0, 1.00000001, 1.0, 0.0, 0.3, 0.9996645201181175, -0.00445963005061908],
        [1.0, 0.0, 1.0, 1.00000001, 1.0, 0.0, 2.5, -0.05305345167530789, -1.3006656073401004],
        [1.0, 0.0, 1.0, 1.00000001, 1.0, 0.0, 10.1, -3.937175140359597, -3.629333844145958],
        [1.0, 0.0, 1.0, 1.00000001, 1.0, 0.0, 57.1, 15.80696746853892, 24.057757521557996],
        [1.0, 0.0, 1.0, 0.99999999, 1.0, 0.0, 0.3, 0.9996645201314964, -0.004459629873038688],
        [1.0, 0.0, 1.0, 0.99999999, 1.0, 0.0, 2.5, -0.05305341915866812, -1.30066557563119],
        [1.0, 0.0, 1.0, 0.99999999, 1.0, 0.0, 10.1, -3.9371747737968645, -3.629334126669902],
        [1.0, 0.0, 1.0, 0.99999999, 1.0, 0.0, 57.1, 15.806953731557012, 24.057765820361418],
        [4.0, 0.0, 0.5, 2.00000002, 0.2, -1.0, 0.3, -0.09608002097628839, -0.9187121241455324],
        [4.0, 0.0, 0.5, 2.00000002, 0.2, -1.0, 2.5, 0.2365307423064138, 0.15733087245261693],
        [4.0, 0.0, 0.5, 2.00000002, 0.2, -1.0, 10.1, 0.7877778400653322, 0.0649734967775771],
        [4.0, 0.0, 0.5, 2.00000002, 0.2, -1.0, 57.1, 6.013635675849809, 5.744523654064308],
        [4.0, 0.0, 0.5, 1.99999998, 0.2, -1.0, 0.3, -0.09608002095024797, -0.918712123804642],
        [4.0, 0.0, 0.5, 1.99999998, 0.2, -1.0, 2.5, 0.2365307348775538, 0.15733083951468937],
        [4.0, 0.0, 0.5, 1.99999998, 0.2, -1.0, 10.1, 0.7877777966433932, 0.06497399019563005],
        [4.0, 0.0, 0.5, 1.99999998, 0.2, -1.0, 57.1, 6.013632061640941, 5.7445381389260755],
        [4.0, 0.0, 0.5, 2.0, 0.2, -1.0, 0.3, -0.09608002096326818, -0.9187121239750872],
        [4.0, 0.0, 0.5, 2.0, 0.2, -1.0, 2.5, 0.23653073859198373, 0.15733085598365326],
        [4.0, 0.0, 0.5, 2.0, 0.2, -1.0, 10.1, 0.7877778183543713, 0.06497374348660721],
        [4.0, 0.0, 0.5, 2.0, 0.2, -1.0, 57.1, 6.013633868746778, 5.744530896496588],
        [1.0, 1e-09, 1.0, 1.0, 1.0, 0.0, 0.3, 0.9996645201248271, -0.0044596299614944115],
        [1.0, 1e-09, 1.0, 1.0, 1.0, 0.0, 2.5, -0.053053434909045266, -1.3006655906727294],
        [1.0, 1e-09, 1.0, 1.0, 1.0, 0.0, 10.1, -3.9371749463858055, -3.6293339762438683],
        [1.0, 1e-09, 1.0, 1.0, 1.0, 0.0, 57.1, 15.806960368521006, 24.057761327536483],
        [2.0, 0.3, 1.0, 0.5, 1.0, 0.0, 0.3, 0.9568851917851369, -0.27945655553481363],
        [2.0, 0.3, 1.0, 0.5, 1.0, 0.0, 2.5, -0.0590952023194888, -0.09205481666214592],
        [2.0, 0.3, 1.0, 0.5, 1.0, 0.0, 10.1, 0.14209483287646177, 0.1416024682144286],
        [2.0, 0.3, 1.0, 0.5, 1.0, 0.0, 57.1, -0.5590681119588714, 0.05392149994053577],
        [1.0, 3.0, 1.0, 0.7, 1.0, 0.5, 0.3, 1.0973087107078743, 0.18896992790650133],
        [1.0, 3.0, 1.0, 0.7, 1.0, 0.5, 2.5, 0.8559227671804626, -0.2959313511755775],
        [1.0, 3.0, 1.0, 0.7, 1.0, 0.5, 10.1, 0.41929381746258676, 0.15904993038994447],
        [1.0, 3.0, 1.0, 0.7, 1.0, 0.5, 57.1, 0.27353964926127355, -0.26126438048054346],
        [1.0, 2.0, 1.0, 1.3, -1.0, 2.0, 0.3, -0.4821405746843704, 1.4751282298775028],
        [1.0, 2.0, 1.0, 1.3, -1.0, 2.0, 2.5, 0.1105874777622831, -0.48086989534417834],
        [1.0, 2.0, 1.0, 1.3, -1.0, 2.0, 10.1, 0.11158156755610475, 0.4608816668642098],
        [1.0, 2.0, 1.0, 1.3, -1.0, 2.0, 57.1, -0.3679438725763015, 0.06895266894206875],
        [1.0, 0.0, 1.0, 0.5, 1.0, 0.0, 0.3, 0.9999159408728544, -0.001118686095286289],
        [1.0, 0.0, 1.0, 0.5, 1.0, 0.0, 2.5, 0.6874776883760028, -0.4331656982024053],
        [1.0, 0.0, 1.0, 0.5, 1.0, 0.0, 10.1, 0.7018346203720662, 0.420675562792977],
        [1.0, 0.0, 1.0, 0.5, 1.0, 0.0, 57.1, -1.5669346103009372, 0.3560661527711879],
    ];

    #[test]
    fn exact_solution_matches_high_precision_values_at_and_near_resonance() {
        let mut worst: f64 = 0.0;
        for [k, d, f, omega, x0, v0, t, xr, vr] in REFERENCE {
            let e = Forced::new(k, d, f, omega, x0, v0);
            let (mut x, mut v) = ([0.0], [0.0]);
            e.exact(t, &mut x, &mut v);
            for (got, want) in [(x[0], xr), (v[0], vr)] {
                let rel = (got - want).abs() / want.abs();
                worst = worst.max(rel);
                assert!(
                    rel < 1e-12,
                    "K={k} D={d} omega={omega} t={t}: {got} vs {want} (rel {rel:e})"
                );
            }
        }
        // The secular term at exact resonance, in closed form: x_p = F t sin(w t) / (2 w).
        let e = Forced::new(4.0, 0.0, 3.0, 2.0, 0.0, 0.0);
        for t in [0.5f64, 7.0, 1234.5] {
            let want = 3.0 * t * (2.0 * t).sin() / 4.0;
            let (xp, _) = e.particular(t);
            assert!(
                (xp - want).abs() <= 1e-13 * (1.0 + want.abs()) * (1.0 + t),
                "{xp} vs {want}"
            );
        }
        eprintln!("forced exact vs 60-digit values: worst relative error {worst:e}");
        assert!(worst < 1e-12, "{worst}");
    }

    #[test]
    fn exact_solution_satisfies_the_equation() {
        for (k, d, omega) in [
            (1.0, 0.0, 1.0),
            (1.0, 0.0, 1.0 + 1e-8),
            (1.0, 0.0, 0.5),
            (4.0, 0.3, 2.0),
            (1.0, 2.0, 1.3),
            (1.0, 3.0, 0.7),
            (2.0, 1e-12, 2f64.sqrt()),
            (1.0, 0.5, 0.0),
        ] {
            assert_satisfies(
                &Forced::new(k, d, 1.5, omega, 0.4, -0.3),
                &[0.0, 0.1, 1.0, 3.7, 12.0],
            );
        }
    }

    #[test]
    fn response_from_rest_has_no_cancellation_at_small_times() {
        // x_p = F t^2 / 2 (1 + O(t)), v_p = F t (1 + O(t)), whatever the coefficients.
        for (k, d, omega) in [(1.0, 0.0, 1.0), (1.0, 0.0, 1.0 + 1e-8), (1e4, 300.0, 0.3)] {
            let e = Forced::new(k, d, 2.0, omega, 0.0, 0.0);
            for t in [1e-12, 1e-8, 1e-6] {
                let (x, v) = e.particular(t);
                assert!(
                    (x / (t * t) - 1.0).abs() < 1e-3 * (1.0 + k * t),
                    "x_p({t}) = {x}"
                );
                assert!(
                    (v / (2.0 * t) - 1.0).abs() < 1e-3 * (1.0 + d * t + k * t),
                    "v_p({t}) = {v}"
                );
            }
        }
    }

    #[test]
    fn divided_differences_of_exp_are_exact_at_coinciding_points() {
        let z = Complex::new(-0.3, 2.0);
        let e = divided2(z, z, z);
        let want = z.exp() / 2.0;
        assert!((e - want).norm() < 1e-15, "{e} vs {want}");
        let (a, b) = (Complex::new(0.0, 5.0), Complex::new(-1.0, -5.0));
        let e = divided2(a, a, b);
        let want = (a.exp() - divided1(a, b)) / (a - b);
        assert!((e - want).norm() < 1e-14, "{e} vs {want}");
    }
}
