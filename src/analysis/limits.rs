//! `teq limits`: stability, monotonicity and damping limits, each measured on the one-step
//! map and confirmed by simulation, with the closed form beside it where one is known.
//!
//! All limits are searched in the scaled step `s = dt * rate` (see
//! [`AnyEquation::rate`]). A limit is "the largest s such that the property holds for every
//! smaller s": the property is tested on a log grid of s from [`SCAN_MIN`] to [`SCAN_MAX`]
//! (12 points a decade) and the first failure is bisected against the last success.
//! - `never`: the property fails already at [`SCAN_MIN`] (below it, growth of a consistent
//!   method of order <= 5 is under the rounding tolerance);
//! - `unconditional`: it holds on the whole grid.

use rayon::prelude::*;
use serde::Serialize;

use super::run::{RunOutcome, integrate};
use super::ssp::ssp_coefficient;
use super::stepmap::{Spectrum, probe, spectrum};
use super::sweep::amplitude_grew;
use super::theory::{self, Theory};
use crate::equations::{AnyEquation, Equation, EquationSummary};
use crate::error::Result;
use crate::methods::{Method, MethodOptions};
use crate::report::num;
use crate::{with_equation, with_stepper};

/// Smallest scaled step tested.
pub const SCAN_MIN: f64 = 1e-2;
/// Largest scaled step tested: stable up to here is "unconditional".
pub const SCAN_MAX: f64 = 1e6;
const PER_DECADE: usize = 12;
/// Relative precision of the spectral bisection.
pub const SPECTRAL_TOL: f64 = 1e-10;
/// Relative precision of the simulated bisection.
pub const SIMULATED_TOL: f64 = 1e-6;
/// Steps of a simulated stability run.
pub const SIM_STEPS: u64 = 50_000;
/// Steps of a simulated monotonicity run.
pub const MONO_STEPS: u64 = 2_000;
/// Scaled step at which rho_inf is evaluated.
pub const RHO_INF_SCALED: f64 = 1e8;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitKind {
    Unconditional,
    Conditional,
    Never,
}

/// Where a property stops holding on the scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Boundary {
    Never,
    Unconditional,
    At(f64),
}

impl Boundary {
    pub fn kind(self) -> LimitKind {
        match self {
            Boundary::Never => LimitKind::Never,
            Boundary::Unconditional => LimitKind::Unconditional,
            Boundary::At(_) => LimitKind::Conditional,
        }
    }
    pub fn value(self) -> Option<f64> {
        match self {
            Boundary::At(s) => Some(s),
            _ => None,
        }
    }
}

/// Scan `holds` over the log grid and bisect its first failure.
pub fn boundary(
    mut holds: impl FnMut(f64) -> Result<bool>,
    lo: f64,
    rel_tol: f64,
) -> Result<Boundary> {
    if !holds(lo)? {
        return Ok(Boundary::Never);
    }
    let ratio = 10f64.powf(1.0 / PER_DECADE as f64);
    let mut good = lo;
    let mut k = 1;
    let bad = loop {
        let s = lo * ratio.powi(k);
        if s > SCAN_MAX * (1.0 + 1e-12) {
            return Ok(Boundary::Unconditional);
        }
        if !holds(s)? {
            break s;
        }
        good = s;
        k += 1;
    };
    let mut bad = bad;
    while bad - good > rel_tol * good {
        let mid = 0.5 * (good + bad);
        if holds(mid)? { good = mid } else { bad = mid }
    }
    Ok(Boundary::At(good))
}

/// A measured limit with its simulated confirmation and its theory value.
#[derive(Clone, Debug, Serialize)]
pub struct Limit {
    /// From the one-step map (from simulation for a nonlinear equation).
    pub kind: LimitKind,
    /// The limit in dt; null unless conditional.
    #[serde(serialize_with = "num::opt")]
    pub dt: Option<f64>,
    /// The limit in scaled dt from the one-step map; null unless conditional (and for a
    /// nonlinear equation, which has no one-step map).
    #[serde(serialize_with = "num::opt")]
    pub scaled: Option<f64>,
    /// What trajectories say: `unconditional`, `conditional` or `never`.
    pub simulated_kind: LimitKind,
    #[serde(serialize_with = "num::opt")]
    pub simulated_scaled: Option<f64>,
    /// |simulated - scaled| / scaled when both exist.
    #[serde(serialize_with = "num::opt")]
    pub agreement: Option<f64>,
    /// The closed form, where the catalogue knows one: its kind and value (labelled theory,
    /// never used to produce the measured value).
    pub theory_kind: Option<LimitKind>,
    #[serde(serialize_with = "num::opt")]
    pub theory_scaled: Option<f64>,
    /// Stability only, for an unconditionally stable method on a linear equation: the
    /// spectral radius as dt -> infinity (evaluated at scaled dt 1e8).
    #[serde(serialize_with = "num::opt")]
    pub rho_inf: Option<f64>,
    /// Monotonicity only: C times Forward Euler's measured monotone scaled step, the step up
    /// to which the SSP theory guarantees monotonicity (null for non-Runge-Kutta methods).
    #[serde(serialize_with = "num::opt")]
    pub ssp_bound_scaled: Option<f64>,
}

/// Numerical damping of the oscillation at one step.
#[derive(Clone, Debug, Serialize)]
pub struct Damping {
    #[serde(serialize_with = "num::f64")]
    pub dt: f64,
    #[serde(serialize_with = "num::f64")]
    pub spectral_radius: f64,
    /// `xi = -ln|mu| / arg(mu)` of the eigenvalue mu that approximates `exp(h (-D/2 + i w))`;
    /// null when the map has no oscillating eigenvalue at this step.
    #[serde(serialize_with = "num::opt")]
    pub damping_ratio: Option<f64>,
    /// `w dt / arg(mu) - 1`: positive when the numerical period is longer.
    #[serde(serialize_with = "num::opt")]
    pub period_error: Option<f64>,
    /// `|mu|^(T/dt)` with `T = 2 pi / w`: the amplitude left after one true period.
    #[serde(serialize_with = "num::opt")]
    pub amplitude_per_period: Option<f64>,
    /// Largest scaled dt up to which `|1 - amplitude_per_period / exp(-D T / 2)|` (the
    /// amplitude lost, or gained, per true period beyond the physical decay) stays <= TOL;
    /// null when it does on the whole scan (from scaled 1e-6 to 1e6).
    #[serde(serialize_with = "num::opt")]
    pub limit_scaled: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LimitsResult {
    pub method: String,
    pub stability: Limit,
    pub monotonicity: Option<Limit>,
    pub damping: Option<Damping>,
    /// Kraaijevanger's coefficient for Runge-Kutta methods ("inf" when unconditional).
    #[serde(serialize_with = "num::opt")]
    pub ssp_coefficient: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LimitsReport {
    pub teq: &'static str,
    pub equation: EquationSummary,
    #[serde(serialize_with = "num::f64")]
    pub damping_tol: f64,
    pub results: Vec<LimitsResult>,
}

/// Options of `teq limits`.
#[derive(Clone, Copy, Debug)]
pub struct LimitOptions {
    /// The step of the damping figures; default scaled 0.1.
    pub damping_dt: Option<f64>,
    /// Amplitude loss per true period allowed by the damping limit.
    pub damping_tol: f64,
}

impl Default for LimitOptions {
    fn default() -> Self {
        LimitOptions {
            damping_dt: None,
            damping_tol: 0.01,
        }
    }
}

/// One method on one equation: probes and simulations at any step.
pub struct Analyzer<'a> {
    pub method: &'a Method,
    pub eq: &'a AnyEquation,
    pub rate: f64,
}

impl<'a> Analyzer<'a> {
    pub fn new(method: &'a Method, eq: &'a AnyEquation) -> Self {
        Analyzer {
            method,
            eq,
            rate: eq.rate().unwrap_or(1.0),
        }
    }

    /// The spectrum of the one-step map at scaled step s; None when the step cannot be taken
    /// (a singular Newton matrix), which counts as unstable.
    pub fn spectrum(&self, s: f64) -> Result<Option<Spectrum>> {
        let h = s / self.rate;
        with_equation!(self.eq, e => {
            let st = self.method.stepper(self.eq.name(), e.dim_x(), e.dim_v())?;
            with_stepper!(st, st => match probe(e, &mut st, h) {
                Ok(map) => Ok(Some(spectrum(&map)?)),
                Err(_) => Ok(None),
            })
        })
    }

    pub fn simulate(&self, s: f64, steps: u64) -> Result<RunOutcome> {
        let h = s / self.rate;
        with_equation!(self.eq, e => {
            let st = self.method.stepper(self.eq.name(), e.dim_x(), e.dim_v())?;
            Ok(with_stepper!(st, st => integrate(e, &mut st, h, steps, None)))
        })
    }

    fn stable(&self, s: f64) -> Result<bool> {
        Ok(self.spectrum(s)?.is_some_and(|sp| sp.is_stable()))
    }

    fn monotone(&self, s: f64) -> Result<bool> {
        Ok(self.spectrum(s)?.is_some_and(|sp| monotone_spectrum(&sp)))
    }

    fn stable_simulated(&self, s: f64) -> Result<bool> {
        Ok(!amplitude_grew(&self.simulate(s, SIM_STEPS)?))
    }

    fn monotone_simulated(&self, s: f64) -> Result<bool> {
        let o = self.simulate(s, MONO_STEPS)?;
        Ok(!amplitude_grew(&o) && o.sign_changes == Some(0))
    }

    /// The stability limit, spectral (linear equations) and simulated.
    /// The stability boundary of the one-step map alone (a linear equation).
    pub fn spectral_stability(&self) -> Result<Boundary> {
        boundary(|s| self.stable(s), SCAN_MIN, SPECTRAL_TOL)
    }

    /// The monotonicity boundary of the one-step map alone (a linear equation).
    pub fn spectral_monotonicity(&self) -> Result<Boundary> {
        boundary(|s| self.monotone(s), SCAN_MIN, SPECTRAL_TOL)
    }

    pub fn stability(&self) -> Result<Limit> {
        let linear = self.eq.is_linear();
        let simulated = boundary(|s| self.stable_simulated(s), SCAN_MIN, SIMULATED_TOL)?;
        let spectral = if linear {
            self.spectral_stability()?
        } else {
            simulated
        };
        let rho_inf = if linear && spectral == Boundary::Unconditional {
            self.spectrum(RHO_INF_SCALED)?.map(|sp| sp.radius)
        } else {
            None
        };
        Ok(self.limit(
            spectral,
            simulated,
            linear,
            theory::stability(&self.method.name, self.eq),
            rho_inf,
        ))
    }

    /// The monotonicity limit; None when the equation has no sign-definite decaying component.
    pub fn monotonicity(&self, fe_monotone: Option<f64>) -> Result<Option<Limit>> {
        let has = with_equation!(self.eq, e => e.monotone_component().is_some());
        if !has {
            return Ok(None);
        }
        let linear = self.eq.is_linear();
        let simulated = boundary(|s| self.monotone_simulated(s), SCAN_MIN, SIMULATED_TOL)?;
        let spectral = if linear {
            self.spectral_monotonicity()?
        } else {
            simulated
        };
        let mut l = self.limit(
            spectral,
            simulated,
            linear,
            theory::monotonicity(&self.method.name, self.eq),
            None,
        );
        if let (Some(t), Some(fe)) = (self.method.tableau(), fe_monotone) {
            l.ssp_bound_scaled = Some(ssp_coefficient(t) * fe);
        }
        Ok(Some(l))
    }

    fn limit(
        &self,
        spectral: Boundary,
        simulated: Boundary,
        linear: bool,
        theory: Option<Theory>,
        rho_inf: Option<f64>,
    ) -> Limit {
        let (theory_kind, theory_scaled) = match theory {
            Some(Theory::Scaled(s)) => (Some(LimitKind::Conditional), Some(s)),
            Some(Theory::Never) => (Some(LimitKind::Never), None),
            Some(Theory::Unconditional) => (Some(LimitKind::Unconditional), None),
            None => (None, None),
        };
        let value = spectral.value();
        Limit {
            kind: spectral.kind(),
            dt: value.map(|s| s / self.rate),
            scaled: if linear { value } else { None },
            simulated_kind: simulated.kind(),
            simulated_scaled: simulated.value(),
            agreement: match (value, simulated.value()) {
                (Some(a), Some(b)) if linear => Some((b - a).abs() / a),
                _ => None,
            },
            theory_kind,
            theory_scaled,
            rho_inf,
            ssp_bound_scaled: None,
        }
    }

    /// The oscillating mode of the one-step map at scaled step `s`: the eigenvalue mu
    /// nearest the exact `exp(h (-D/2 + i w))`, among those with positive imaginary part.
    /// None for an equation that does not oscillate.
    pub fn oscillation_at(&self, s: f64) -> Result<Option<Oscillation>> {
        let Some((w, decay)) = oscillation(self.eq) else {
            return Ok(None);
        };
        let h = s / self.rate;
        let Some(sp) = self.spectrum(s)? else {
            return Ok(Some(Oscillation {
                radius: f64::INFINITY,
                mode: None,
            }));
        };
        let exact = nalgebra::Complex::new(-decay * h, w * h).exp();
        let mode = sp
            .eigenvalues
            .iter()
            .filter(|z| z.im > 1e-12 * z.norm())
            .min_by(|a, b| (*a - exact).norm().total_cmp(&(*b - exact).norm()))
            .map(|mu| {
                let arg = mu.arg();
                let period = 2.0 * std::f64::consts::PI / w;
                let amplitude_per_period = mu.norm().powf(period / h);
                Mode {
                    damping_ratio: -mu.norm().ln() / arg,
                    period_error: w * h / arg - 1.0,
                    amplitude_per_period,
                    amplitude_error: 1.0 - amplitude_per_period / (-decay * period).exp(),
                }
            });
        Ok(Some(Oscillation {
            radius: sp.radius,
            mode,
        }))
    }

    /// Damping figures at scaled step `s`, for an oscillating equation.
    pub fn damping(&self, s: f64, tol: f64) -> Result<Option<Damping>> {
        let Some(at) = self.oscillation_at(s)? else {
            return Ok(None);
        };
        let limit = boundary(
            |s| {
                Ok(self
                    .oscillation_at(s)?
                    .and_then(|o| o.mode)
                    .is_some_and(|m| m.amplitude_error.abs() <= tol))
            },
            1e-6,
            SIMULATED_TOL,
        )?;
        Ok(Some(Damping {
            dt: s / self.rate,
            spectral_radius: at.radius,
            damping_ratio: at.mode.map(|m| m.damping_ratio),
            period_error: at.mode.map(|m| m.period_error),
            amplitude_per_period: at.mode.map(|m| m.amplitude_per_period),
            limit_scaled: limit.value(),
        }))
    }
}

/// The spectral radius and the oscillating mode of a one-step map.
#[derive(Clone, Copy, Debug)]
pub struct Oscillation {
    pub radius: f64,
    /// None when the map has no oscillating eigenvalue at this step.
    pub mode: Option<Mode>,
}

/// Figures of the oscillating eigenvalue mu (see [`Damping`]).
#[derive(Clone, Copy, Debug)]
pub struct Mode {
    pub damping_ratio: f64,
    pub period_error: f64,
    pub amplitude_per_period: f64,
    /// `1 - amplitude_per_period / exp(-D T / 2)`: amplitude lost beyond the physical decay.
    pub amplitude_error: f64,
}

/// `(w, D/2)` of an oscillating equation (spring, underdamped oscillator).
fn oscillation(eq: &AnyEquation) -> Option<(f64, f64)> {
    match eq {
        AnyEquation::Oscillator(o) => o.damped_frequency().map(|w| (w, 0.5 * o.d)),
        _ => None,
    }
}

/// Every eigenvalue real and in [0, 1]: no mode of the map changes sign or grows.
pub fn monotone_spectrum(sp: &Spectrum) -> bool {
    sp.eigenvalues.iter().all(|z| {
        z.im.abs() <= 1e-7 * z.norm().max(1e-300) && z.re >= -sp.tol && z.re <= 1.0 + sp.tol
    })
}

/// All limits of every method on one equation, in parallel across methods.
pub fn limits(methods: &[Method], eq: &AnyEquation, opts: &LimitOptions) -> Result<LimitsReport> {
    for m in methods {
        with_equation!(eq, e => m.stepper(eq.name(), e.dim_x(), e.dim_v()).map(|_| ()))?;
    }
    let has_mono = with_equation!(eq, e => e.monotone_component().is_some());
    // Forward Euler's monotone step, the reference of the SSP bound.
    let fe_monotone = if has_mono {
        let fe = Method::from_name("forward-euler", &MethodOptions::default())?;
        let l = Analyzer::new(&fe, eq)
            .monotonicity(None)?
            .expect("has a monotone component");
        if eq.is_linear() {
            l.scaled
        } else {
            l.simulated_scaled
        }
    } else {
        None
    };
    let results = methods
        .par_iter()
        .map(|m| -> Result<LimitsResult> {
            let a = Analyzer::new(m, eq);
            let s = opts.damping_dt.map(|dt| dt * a.rate).unwrap_or(0.1);
            Ok(LimitsResult {
                method: m.name.clone(),
                stability: a.stability()?,
                monotonicity: a.monotonicity(fe_monotone)?,
                damping: if eq.is_linear() {
                    a.damping(s, opts.damping_tol)?
                } else {
                    None
                },
                ssp_coefficient: m.tableau().map(ssp_coefficient),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(LimitsReport {
        teq: crate::VERSION,
        equation: eq.summary(),
        damping_tol: opts.damping_tol,
        results,
    })
}
