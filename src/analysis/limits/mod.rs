//! `teq limits`: stability, monotonicity and damping limits, each measured on the one-step
//! map (probed in double-double, see [`spectral`](super::spectral)) and confirmed by simulation
//! in `f64`, with the closed form beside it.
//!
//! An equation is analysed through its modes ([`Spectral::Modes`]): every method acts on each
//! mode separately, so the limit of the equation in dt is the smallest limit of its modes, and
//! the report names the governing mode. Each mode's limit is searched in its scaled step
//! `s = dt * rate`. A limit is "the largest s such that the property holds for every smaller
//! s": the property is tested on a log grid of s (12 points a decade) and the first failure is
//! bisected against the last success. The grid runs from `dt |lambda|_max = ` [`SCAN_MIN`] to
//! `dt |lambda|_max = ` [`SCAN_MAX`] (or `dt |lambda|_min = ` [`SLOW_MAX`] when later, up to
//! `dt |lambda|_max = ` [`FAST_MAX`]) over the
//! mode's Jacobian eigenvalues, so that a stiffly damped mode, whose fast eigenvalue is far from
//! its rate `sqrt(k)`, is scanned from where its fast part is resolved to where its slow part is
//! not.
//! - `never`: the property fails already at the grid's first step;
//! - `unconditional`: it holds on the whole grid;
//! - `not-applicable`: the equation poses no such question (constant acceleration).

use rayon::prelude::*;
use serde::Serialize;

use super::fullmap as full;
use super::overshoot::{Overshoot, overshoot};
use super::ssp::ssp_coefficient;
use super::theory;
use crate::equations::{AnyEquation, EquationSummary, ModeKind};
use crate::error::Result;
use crate::methods::{Method, MethodOptions};
use crate::num::field as num;

/// Smallest step tested, as `dt |lambda|` of the mode's largest Jacobian eigenvalue: the growth
/// `|R|^2 - 1 ~ (dt |lambda|)^(p+2)` of a method of order p <= 8 on the imaginary axis is still
/// far above the double-double probe's rounding there (1e-20 against 1e-27), so "never" is
/// decided by the method, not by rounding.
pub const SCAN_MIN: f64 = 1e-2;
/// Largest step tested, as `dt |lambda|` of the mode's largest Jacobian eigenvalue, or
/// [`SLOW_MAX`] of its smallest nonzero one when that is larger: stable up to here is
/// "unconditional".
pub const SCAN_MAX: f64 = 1e6;
/// The smallest damping ratio `|Re lambda| / |lambda|` a scan resolves (see [`scan_range`]).
pub const DAMPING_RESOLUTION_MIN: f64 = 1e-10;
/// The slow part of a stiffly damped mode is scanned to at least this `dt |lambda|`, unless
/// that takes the fast part past [`FAST_MAX`].
pub const SLOW_MAX: f64 = 1e3;
/// The largest `dt |lambda|_max` any scan reaches: a mode damped at `d = 1e100` has its slow
/// part at `1e-100`, and `SLOW_MAX` of it would be a step of `1e203` times the fast one, beyond
/// what the probe's entries resolve (the trapezoidal rule read as unstable at `1.6e86`, BDF2
/// on `d = 1e40` at `1e17`). From `s |lambda|_max ~ 1e30` the cancellation a step may do is at
/// the double-double unit roundoff (`5e-32`): no verdict there is the method's.
pub const FAST_MAX: f64 = 1e30;
/// Grid points per decade of the spectral scan.
pub const PER_DECADE: usize = 12;
/// Grid points per decade of the simulated scan (each point is a run; the bisection that
/// follows is as fine as the spectral one's).
pub const SIM_PER_DECADE: usize = 3;
/// Relative precision of the spectral bisection.
pub const SPECTRAL_TOL: f64 = 1e-10;
/// Relative precision of the bisection of a closed-form map (the theory column): a few
/// units of `f64` above its resolution, so that the column is the closed form's value to
/// about 13 digits, not to the measured scan's 10.
pub const THEORY_TOL: f64 = 1e-13;
/// Relative precision of the simulated bisection.
pub const SIMULATED_TOL: f64 = 1e-6;
/// Steps of a simulated stability run.
pub const SIM_STEPS: u64 = 50_000;
/// Widest simulated scan, in decades of the scaled step.
pub const SIM_DECADES_MAX: i32 = 12;
/// Steps of a simulated stability probe on a nonlinear equation, where simulation is the
/// measurement itself: drag's stiffness `2 c |v|` only falls as the run decays, so growth, if
/// any, shows in the first steps; a probe of [`SIM_STEPS`] gives the same limits to the digits
/// shown (docs/performance.md) at a tenth of the cost.
pub const SIM_STEPS_NONLINEAR: u64 = 5_000;
/// Steps of a simulated monotonicity run.
pub const MONO_STEPS: u64 = 2_000;
/// Systems up to this many degrees of freedom are simulated to confirm their limits.
pub const SIMULATED_DOF_MAX: usize = 64;

mod analyzer;
mod damping;
mod rho_inf;
mod verdict;

pub use analyzer::Analyzer;
pub use damping::{Oscillation, OscillationMode};
pub use rho_inf::{RHO_INF_SCALED, RHO_INF_SPURIOUS_SCALED};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitKind {
    Unconditional,
    Conditional,
    Never,
    NotApplicable,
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

/// Scan `holds` over a log grid from `lo` to `hi` with `per_decade` points, and `hi` itself
/// last, and bisect its first failure to `rel_tol`. `Unconditional` means it holds at every
/// point up to and including `hi`: a scan capped at another mode's limit (see
/// [`Analyzer::spectral_boundary`]) must not leave the stretch between its last grid point and
/// the cap untested, where a limit a few percent below the cap would hide.
pub fn boundary(
    mut holds: impl FnMut(f64) -> Result<bool>,
    (lo, hi): (f64, f64),
    per_decade: usize,
    rel_tol: f64,
) -> Result<Boundary> {
    crate::cancel::check()?;
    if !holds(lo)? {
        return Ok(Boundary::Never);
    }
    let ratio = 10f64.powf(1.0 / per_decade as f64);
    let mut good = lo;
    let mut k = 1;
    let bad = loop {
        let mut s = lo * ratio.powi(k);
        if s > hi * (1.0 + 1e-12) {
            if good >= hi * (1.0 - 1e-12) {
                return Ok(Boundary::Unconditional);
            }
            s = hi;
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
    /// The limit in the governing mode's scaled dt, from the one-step map; null unless
    /// conditional (and for a nonlinear equation, which has no one-step map).
    #[serde(serialize_with = "num::opt")]
    pub scaled: Option<f64>,
    /// The mode whose limit this is (the smallest over the modes).
    pub mode: Option<String>,
    /// The rate of that mode: `scaled` and `theory_scaled` are `dt * mode_rate`, while the
    /// simulated figures are in the equation's scaled step `dt * rate` (the two differ for a
    /// system whose limit a soft mode governs). Null when no mode governs.
    #[serde(serialize_with = "num::opt")]
    pub mode_rate: Option<f64>,
    /// What trajectories say; null when not simulated.
    pub simulated_kind: Option<LimitKind>,
    #[serde(serialize_with = "num::opt")]
    pub simulated_scaled: Option<f64>,
    /// |simulated - scaled| / scaled when both exist.
    #[serde(serialize_with = "num::opt")]
    pub agreement: Option<f64>,
    /// Stability only: the scaled step above which `f64` trajectories grow although the map
    /// is stable in exact arithmetic (rounding, not the method); null when they do not.
    #[serde(serialize_with = "num::opt")]
    pub float_growth_scaled: Option<f64>,
    /// The closed form (labelled theory, never used to produce the measured value).
    pub theory_kind: Option<LimitKind>,
    #[serde(serialize_with = "num::opt")]
    pub theory_scaled: Option<f64>,
    /// Stability only, for an unconditionally stable method on a linear equation: the
    /// spectral radius of the decaying modes as dt -> infinity.
    #[serde(serialize_with = "num::opt")]
    pub rho_inf: Option<f64>,
    /// Which eigenvalues rho_inf is of.
    pub rho_inf_mode: Option<String>,
    /// rho_inf by the theory (the generalized-alpha family's limit map, a two-step method's
    /// closed form, a Runge-Kutta tableau's `|R(inf)|`; labelled theory, never used for the
    /// measured value); absent for the other methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theory_rho_inf: Option<f64>,
    /// Monotonicity only: C times Forward Euler's measured monotone step, the step up to which
    /// the SSP theory guarantees monotonicity, in the equation's scaled step `dt * rate` (null
    /// for non-Runge-Kutta methods).
    #[serde(serialize_with = "num::opt")]
    pub ssp_bound_scaled: Option<f64>,
    /// Why the figure is what it is, when a reader could be misled (a disagreement between the
    /// map and the trajectories, a question that does not apply).
    pub note: Option<String>,
    /// A system's limit measured two ways: the modes and the full map.
    pub two_ways: Option<TwoWays>,
}

/// A system's limit by modal reduction and by the full one-step map.
#[derive(Clone, Debug, Serialize)]
pub struct TwoWays {
    pub modal_kind: LimitKind,
    #[serde(serialize_with = "num::opt")]
    pub modal_dt: Option<f64>,
    /// The modes decide exactly (they decouple, or a Runge-Kutta method on the Jacobian's
    /// eigenvalues); otherwise they are an estimate.
    pub modal_exact: bool,
    /// Null when the system is too large for its full map.
    pub full_map_kind: Option<LimitKind>,
    #[serde(serialize_with = "num::opt")]
    pub full_map_dt: Option<f64>,
    /// |full - modal| / modal when both are conditional.
    #[serde(serialize_with = "num::opt")]
    pub agreement: Option<f64>,
}

impl Limit {
    fn not_applicable(reason: &str) -> Limit {
        Limit {
            kind: LimitKind::NotApplicable,
            dt: None,
            scaled: None,
            mode: None,
            mode_rate: None,
            simulated_kind: None,
            simulated_scaled: None,
            agreement: None,
            float_growth_scaled: None,
            theory_kind: Some(LimitKind::NotApplicable),
            theory_scaled: None,
            rho_inf: None,
            rho_inf_mode: None,
            theory_rho_inf: None,
            ssp_bound_scaled: None,
            note: Some(reason.to_string()),
            two_ways: None,
        }
    }
}

/// Numerical damping of an oscillating mode at one step.
#[derive(Clone, Debug, Serialize)]
pub struct Damping {
    /// The oscillating mode the figures are of.
    pub mode: String,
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
    /// A small system's largest transient amplification `max_n ||M^n||_2` at the step of the
    /// damping figures, beside the spectral radius (a non-normal Jacobian grows before it
    /// decays), with the exact flow's `max_t ||exp(tJ)||_2`.
    pub transient_growth: Option<full::TransientGrowth>,
    /// A second-order method's overshoot on the undamped spring (of a system's stiffest mode:
    /// the figure is of the scaled problem), ten steps at scaled 10, 100 and 1000; absent for
    /// the other methods and on first-order equations.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overshoot: Option<Vec<Overshoot>>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LimitsReport {
    pub teq: &'static str,
    /// The command line that made the report (after `teq`), so that `teq check --baseline`
    /// can measure it again.
    pub command: Vec<String>,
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
    /// Confirm by simulation (the summary table does not).
    pub simulate: bool,
}

impl Default for LimitOptions {
    fn default() -> Self {
        LimitOptions {
            damping_dt: None,
            damping_tol: 0.01,
            simulate: true,
        }
    }
}

/// The range of scaled steps scanned for a mode (see the module documentation).
///
/// The grid starts at [`SCAN_MIN`] times the mode's shortest time scale over its (unit-rate)
/// Jacobian eigenvalues `lambda`: `1 / |lambda|` where it oscillates or decays fast, and
/// `|Re lambda| / |lambda|^2` (the damping ratio, for an underdamped mode) where it decays slowly.
/// Near `s = 0` every consistent method has `|R|^2 = 1 + 2 s Re(lambda) + O(s^2)`, so a lightly
/// damped mode is stable only once the step resolves its decay: Forward Euler on
/// `a = -w^2 x - d v` is stable for `s < d / w` exactly, below `SCAN_MIN` when `d < 0.01 w`. A grid
/// that started at `s = 0.01` would call it `never`. The damping term is floored at
/// [`DAMPING_RESOLUTION_MIN`]: below it, the decay per step is within the probe's rounding.
pub fn scan_range(mode: &ModeKind) -> (f64, f64) {
    match resolutions(mode) {
        Some((_, resolution, hi)) => (SCAN_MIN * resolution, hi),
        None => (SCAN_MIN, SCAN_MAX),
    }
}

/// A mode's shortest oscillation or decay time `1 / |lambda|_max` at unit rate, its shortest
/// time scale with the slow decay of a lightly damped mode included, and the scan's end (see
/// [`scan_range`]); None for a mode without a nonzero Jacobian eigenvalue.
fn resolutions(mode: &ModeKind) -> Option<(f64, f64, f64)> {
    let unit = mode.normalized()?;
    let lambdas: Vec<_> = theory::jacobian_eigenvalues(&unit)
        .into_iter()
        .filter(|l| l.norm() > 0.0)
        .collect();
    if lambdas.is_empty() {
        return None;
    }
    let (max, min) = lambdas.iter().fold((0.0f64, f64::INFINITY), |(a, b), l| {
        (a.max(l.norm()), b.min(l.norm()))
    });
    let resolution = lambdas.iter().fold(1.0 / max, |r, l| {
        let fast = 1.0 / l.norm();
        let decay = (l.re.abs() / l.norm_sqr()).max(DAMPING_RESOLUTION_MIN * fast);
        if l.re != 0.0 { r.min(decay) } else { r }
    });
    let slow_end = (SLOW_MAX / min).min(FAST_MAX / max);
    Some((1.0 / max, resolution, (SCAN_MAX / max).max(slow_end)))
}

/// The property a scan tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Property {
    Stability,
    Monotonicity,
}

/// A boundary in dt over the modes, with the mode that governs it.
#[derive(Clone, Debug)]
pub struct Governed {
    pub boundary: Boundary,
    pub dt: Option<f64>,
    pub mode: Option<usize>,
}

/// Relative difference beyond which the modal and the full-map limits of a system whose modes
/// decide exactly disagree: both are bisected to [`SPECTRAL_TOL`] on maps probed in
/// double-double (the full map's governing eigenvalues refined there, see
/// [`fullmap`](super::fullmap)), so where both are right they agree to about 1e-10; but the
/// `f64` eigenvalues of a defective Jacobian's map (`[[-1, 100], [0, -1]]`, a Jordan block at
/// -1 at Forward Euler's limit) split by `sqrt(eps)` and cannot be refined, which moves the
/// full map's limit by up to about 1e-7.
pub const TWO_WAYS_TOL: f64 = 1e-6;

/// Forward Euler's monotone step (in dt) on this equation, the reference of the SSP bound. In
/// dt, not in a mode's scaled step: on a system the mode that governs Forward Euler need not be
/// the one that governs the method the bound is for.
fn forward_euler_monotone(eq: &AnyEquation, simulate: bool) -> Result<Option<f64>> {
    let fe = Method::from_name("forward-euler", &MethodOptions::default())?;
    let a = Analyzer::new(&fe, eq);
    Ok(a.monotonicity(simulate, None)?
        .and_then(|l| l.dt.or(l.simulated_scaled.map(|s| s / a.rate))))
}

/// All limits of every method on one equation, in parallel across methods.
/// The methods must apply to the equation ([`Method::applies_to`], asked where the command's
/// plan is resolved).
pub fn limits(methods: &[Method], eq: &AnyEquation, opts: &LimitOptions) -> Result<LimitsReport> {
    let fe_monotone = if eq.is_linear() {
        forward_euler_monotone(eq, false)?
    } else {
        forward_euler_monotone(eq, opts.simulate)?
    };
    let results = methods
        .par_iter()
        .map(|m| -> Result<LimitsResult> {
            let a = Analyzer::new(m, eq);
            let s = opts.damping_dt.map(|dt| dt * a.rate).unwrap_or(0.1);
            Ok(LimitsResult {
                method: m.name.clone(),
                stability: a.stability(opts.simulate)?,
                monotonicity: a.monotonicity(opts.simulate, fe_monotone)?,
                damping: a.damping(s, opts.damping_tol)?,
                ssp_coefficient: m.tableau().map(ssp_coefficient),
                transient_growth: a.transient_growth(s)?,
                overshoot: if eq.is_first_order() {
                    None
                } else {
                    overshoot(m)?
                },
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(LimitsReport {
        teq: crate::VERSION,
        command: Vec::new(), // cli records the command line that asked for the report
        equation: eq.summary(),
        damping_tol: opts.damping_tol,
        results,
    })
}

/// Estimated work of `teq limits` for `method` on `eq`: the one-step maps it probes (each a
/// step from every basis state, in double-double arithmetic, about ten times a double step),
/// and the simulated confirmations (see [`budget`](super::budget) for the units).
pub fn limits_work(method: &Method, eq: &AnyEquation, simulate: bool) -> f64 {
    /// Map probes of a limits run (two properties, scans and bisections, rho_inf), per mode.
    const MAP_PROBES: f64 = 600.0;
    // Simulated runs of SIM_STEPS steps, counted (tests/calibrate.rs) on fixed chains of 5
    // to 50 masses, undamped to heavily damped: explicit methods do the work of about 24
    // whole runs (a run past the limit stops when it blows up), implicit ones about 6 (their
    // scans end at the first decades). The bound of the scan is 120 runs (two properties, 3
    // per decade over up to 12 decades and bisections); 120 overestimated 5 to 24 times.
    let sim_runs = if method.is_implicit() { 6.0 } else { 24.0 };
    // The maps are probed per mode (a one-degree-of-freedom map of two states) for every
    // linear equation; systems have at most `dof` distinct modes.
    let maps =
        MAP_PROBES * eq.dof().max(1) as f64 * super::budget::probe_work(method, eq.is_linear());
    let sims = if simulate && eq.dof() <= SIMULATED_DOF_MAX {
        sim_runs * super::budget::run_work(method, eq, SIM_STEPS)
    } else {
        0.0
    };
    maps + sims
}
