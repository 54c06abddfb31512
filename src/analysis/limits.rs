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
//! `dt |lambda|_max = ` [`SCAN_MAX`] (or `dt |lambda|_min = ` [`SLOW_MAX`] when later) over the
//! mode's Jacobian eigenvalues, so that a stiffly damped mode, whose fast eigenvalue is far from
//! its rate `sqrt(k)`, is scanned from where its fast part is resolved to where its slow part is
//! not.
//! - `never`: the property fails already at the grid's first step;
//! - `unconditional`: it holds on the whole grid;
//! - `not-applicable`: the equation poses no such question (constant acceleration).

use rayon::prelude::*;
use serde::Serialize;

use super::fullmap::{self as full, FULL_MAP_MAX};
use super::overshoot::{Overshoot, overshoot};
use super::run::{RunPlan, run};
use super::spectral::{self, ModeMap, mode_map};
use super::ssp::ssp_coefficient;
use super::theory;
use crate::equations::{AnyEquation, EquationSummary, Mode, ModeKind, Spectral};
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
/// The slow part of a stiffly damped mode is scanned to at least this `dt |lambda|`.
pub const SLOW_MAX: f64 = 1e3;
/// Grid points per decade of the spectral scan.
pub const PER_DECADE: usize = 12;
/// Grid points per decade of the simulated scan (each point is a run; the bisection that
/// follows is as fine as the spectral one's).
pub const SIM_PER_DECADE: usize = 3;
/// Relative precision of the spectral bisection.
pub const SPECTRAL_TOL: f64 = 1e-10;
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
/// How much slower than its rate an overdamped second-order mode's slow eigenvalue is: with
/// `d' = d / sqrt(k)`, `|mu_fast| / sqrt(k) = d'/2 + sqrt(d'^2/4 - 1)` and `|mu_slow| = k /
/// |mu_fast|`, so the factor is `d'/2 + sqrt((d'/2 - 1)(d'/2 + 1))` (1 for every other mode).
/// On `k = 1, d = 1e10` the steps 1e8 and 1e9 left the slow eigenvalue at `h mu = -0.01`:
/// the trapezoidal rule's rho_inf came out 0 (it is 1) and Backward Euler's 0.395 (it is 0).
fn slow_factor(kind: &ModeKind) -> f64 {
    match kind.normalized() {
        Some(ModeKind::Second { k, d }) if k > 0.0 && d > 2.0 * k.sqrt() => {
            let h = d / (2.0 * k.sqrt());
            (h + ((h - 1.0) * (h + 1.0)).sqrt()).min(1e200)
        }
        _ => 1.0,
    }
}

/// Scaled steps at which rho_inf is extrapolated (`rho(s) = rho_inf + c/s`).
pub const RHO_INF_SCALED: [f64; 2] = [1e8, 1e9];
/// Scaled steps at which rho_inf of a map with a spurious eigenvalue (the generalized-alpha
/// family: three eigenvalues, none carried) is extrapolated by Aitken's delta-squared: its three
/// eigenvalues meet in a triple root at infinity, which they approach as `s^(-2/3)` (a Jordan
/// block of size 3 perturbed by `1/s^2`), too slowly for the `c/s` model; Aitken takes the
/// power from the three values.
pub const RHO_INF_SPURIOUS_SCALED: [f64; 3] = [1e10, 1e12, 1e14];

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
    /// rho_inf by the theory (the generalized-alpha family's limit map; labelled theory,
    /// never used for the measured value); absent for the other methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theory_rho_inf: Option<f64>,
    /// Monotonicity only: C times Forward Euler's measured monotone scaled step, the step up
    /// to which the SSP theory guarantees monotonicity (null for non-Runge-Kutta methods).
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
    Some((1.0 / max, resolution, (SCAN_MAX / max).max(SLOW_MAX / min)))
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

/// A simulated boundary, with the first step of its scan (in the equation's scaled step).
#[derive(Clone, Copy, Debug)]
struct Simulated {
    boundary: Boundary,
    lo: f64,
}

/// The figure a limit reports, and the rate its scaled step is in.
struct Measured {
    kind: LimitKind,
    dt: Option<f64>,
    scaled: Option<f64>,
    mode: Option<String>,
    rate: f64,
    theory: Option<Boundary>,
}

impl Measured {
    /// A limit of the full map, in the equation's scaled step.
    fn whole(b: Boundary, rate: f64, mode: &str) -> Measured {
        Measured {
            kind: b.kind(),
            dt: b.value(),
            scaled: b.value().map(|dt| dt * rate),
            mode: Some(mode.to_string()),
            rate,
            theory: None,
        }
    }
}

/// A boundary as a dt to order limits by: never 0, unconditional infinity.
fn in_dt(b: Boundary, dt: Option<f64>) -> f64 {
    match b {
        Boundary::Never => 0.0,
        Boundary::At(_) => dt.unwrap_or(0.0),
        Boundary::Unconditional => f64::INFINITY,
    }
}

/// `dt <= 0.402466` / `unconditional` / `never`, for notes.
fn describe_dt(kind: LimitKind, dt: Option<f64>) -> String {
    match (kind, dt) {
        (LimitKind::Conditional, Some(dt)) => format!("dt <= {}", num::human(dt)),
        (LimitKind::Conditional, None) => "conditional".into(),
        (LimitKind::Unconditional, _) => "unconditional".into(),
        (LimitKind::Never, _) => "never".into(),
        (LimitKind::NotApplicable, _) => "not applicable".into(),
    }
}

/// The smaller of the modal and the full-map limits in dt, where the simulated scan must
/// start from.
fn map_hint(spectral: &Governed, full: Option<Boundary>) -> Option<f64> {
    let whole = full.and_then(|b| b.value());
    match (spectral.dt, whole) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// A mode's form at unit rate, the key under which its scaled limit is computed once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum FormKey {
    First([u64; 2]),
    Second([u64; 2]),
    Free,
}

impl FormKey {
    fn of(k: &ModeKind) -> FormKey {
        match k.normalized() {
            Some(ModeKind::First { re, im }) => FormKey::First([re.to_bits(), im.to_bits()]),
            Some(ModeKind::Second { k, d }) => FormKey::Second([k.to_bits(), d.to_bits()]),
            None => FormKey::Free,
        }
    }
}

/// One method on one equation: maps of its modes and simulations at any step.
pub struct Analyzer<'a> {
    pub method: &'a Method,
    /// The equation whose one-step map and trajectories decide the limits: a time-dependent
    /// equation's homogeneous part ([`AnyEquation::homogeneous`]: the force does not enter
    /// the map, and a forced trajectory's size is not the map's growth), else the equation.
    pub eq: std::borrow::Cow<'a, AnyEquation>,
    /// The rate that scales the equation's dt (its stiffest mode's).
    pub rate: f64,
    pub spectral: Spectral,
    /// The modes analysed for this method.
    modes: Vec<Mode>,
    /// Whether the modes decide exactly: they decouple, or the method is a Runge-Kutta one and
    /// they are the Jacobian's eigenvalues.
    pub modal_exact: bool,
    /// Why the modes do not decouple.
    pub coupled: Option<String>,
    /// The Jacobian's Jordan blocks at 0 (free modes), which the full map may share at 1.
    free_blocks: usize,
}

impl<'a> Analyzer<'a> {
    pub fn new(method: &'a Method, eq: &'a AnyEquation) -> Self {
        // Scaled steps stay the equation's own (its rate), whatever part decides them.
        let rate = eq.rate().unwrap_or(1.0);
        let eq = eq
            .homogeneous()
            .map_or(std::borrow::Cow::Borrowed(eq), std::borrow::Cow::Owned);
        let spectral = eq.spectral();
        let (modes, modal_exact, coupled) = match &spectral {
            Spectral::Modes(m) => (m.clone(), true, None),
            Spectral::Coupled {
                estimate,
                jacobian,
                reason,
            } => match (method.tableau(), jacobian) {
                (Some(_), Some(j)) => (j.clone(), true, Some(reason.clone())),
                _ => (estimate.clone(), false, Some(reason.clone())),
            },
            _ => (Vec::new(), false, None),
        };
        let n = eq.dof();
        let free_blocks = if n > 1 && n <= FULL_MAP_MAX && eq.is_linear() {
            full::free_blocks(&eq)
        } else {
            0
        };
        Analyzer {
            method,
            eq,
            rate,
            spectral,
            modes,
            modal_exact,
            coupled,
            free_blocks,
        }
    }

    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// Whether the full one-step map is analysed too (a small system).
    pub fn has_full_map(&self) -> bool {
        let n = self.eq.dof();
        n > 1 && n <= FULL_MAP_MAX && self.eq.is_linear()
    }

    /// The range of dt the full map is scanned over: the union of the modes' ranges.
    fn dt_range(&self) -> (f64, f64) {
        let mut range = (f64::INFINITY, 0.0f64);
        for m in self.modes() {
            let Some(r) = m.kind.rate() else { continue };
            let (lo, hi) = scan_range(&m.kind);
            range = (range.0.min(lo / r), range.1.max(hi / r));
        }
        if range.0.is_finite() {
            range
        } else {
            (SCAN_MIN / self.rate, SCAN_MAX / self.rate)
        }
    }

    /// The boundary of the full map in dt.
    pub fn full_boundary(&self, p: Property) -> Result<Boundary> {
        let per_decade = if self.modal_exact {
            SIM_PER_DECADE
        } else {
            PER_DECADE
        };
        boundary(
            |dt| {
                full::holds(
                    self.method,
                    &self.eq,
                    dt,
                    p == Property::Monotonicity,
                    self.free_blocks,
                )
            },
            self.dt_range(),
            per_decade,
            SPECTRAL_TOL,
        )
    }

    /// The map of mode `i` at its scaled step `s`; None when the step cannot be taken.
    pub fn mode_map(&self, i: usize, s: f64) -> Result<Option<ModeMap>> {
        mode_map(self.method, &self.modes()[i].kind, s)
    }

    fn holds(&self, i: usize, s: f64, p: Property) -> Result<bool> {
        Ok(self.mode_map(i, s)?.is_some_and(|m| match p {
            Property::Stability => m.is_stable(),
            Property::Monotonicity => m.is_monotone(),
        }))
    }

    /// Modes a property applies to: every mode with a time scale for stability, the modes that
    /// decay without oscillating for monotonicity.
    fn applies(mode: &ModeKind, p: Property) -> bool {
        mode.rate().is_some()
            && match p {
                Property::Stability => true,
                Property::Monotonicity => mode.decays_monotonically(),
            }
    }

    /// The spectral boundary of each applicable mode and the smallest in dt: the minimum over
    /// every mode, whichever governs (with mass-proportional damping `D = alpha M` every mode
    /// has `d = alpha`, and the softest, the most overdamped, has the fastest eigenvalue
    /// `-d/2 - sqrt(d^2/4 - w^2)`).
    pub fn spectral_boundary(&self, p: Property) -> Result<Option<Governed>> {
        let mut best: Option<Governed> = None;
        // Modes with the same form at unit rate (every undamped mode, say) have the same
        // scaled limit over the same scan range (both depend on the form only): each form is
        // scanned once.
        let mut seen: std::collections::HashMap<FormKey, Boundary> = Default::default();
        // The stiffest modes first: once a limit dt is known, a softer mode need only be
        // scanned up to that dt (if its property holds on the whole grid up to and including
        // that dt, it cannot govern).
        let mut order: Vec<usize> = (0..self.modes().len())
            .filter(|&i| Self::applies(&self.modes()[i].kind, p))
            .collect();
        order.sort_by(|&a, &b| {
            let r = |i: usize| self.modes()[i].kind.rate().unwrap_or(0.0);
            r(b).total_cmp(&r(a))
        });
        for i in order {
            if best.as_ref().is_some_and(|g| g.boundary == Boundary::Never) {
                break;
            }
            let mode = &self.modes()[i];
            let r = mode.kind.rate().expect("applies has a rate");
            let (lo, hi) = scan_range(&mode.kind);
            let cap = best.as_ref().and_then(|g| g.dt).map(|dt| dt * r);
            let key = FormKey::of(&mode.kind);
            let b = match (seen.get(&key), cap) {
                (Some(b), _) => *b,
                (None, Some(c)) if c < hi => {
                    let b = boundary(
                        |s| self.holds(i, s, p),
                        (lo, c.max(lo)),
                        PER_DECADE,
                        SPECTRAL_TOL,
                    )?;
                    if b == Boundary::Unconditional {
                        continue;
                    }
                    b
                }
                (None, _) => {
                    let b = boundary(|s| self.holds(i, s, p), (lo, hi), PER_DECADE, SPECTRAL_TOL)?;
                    seen.insert(key, b);
                    b
                }
            };
            let dt = match b {
                Boundary::Never => 0.0,
                Boundary::At(s) => s / r,
                Boundary::Unconditional => f64::INFINITY,
            };
            let better = best.as_ref().is_none_or(|g| match g.boundary {
                Boundary::Never => false,
                Boundary::At(_) => dt < g.dt.unwrap_or(f64::INFINITY),
                Boundary::Unconditional => b != Boundary::Unconditional,
            });
            if better {
                best = Some(Governed {
                    boundary: b,
                    dt: b.value().map(|_| dt),
                    mode: Some(i),
                });
            }
        }
        Ok(best)
    }

    /// The closed-form boundary of the governing mode, for the theory column.
    fn theory_boundary(&self, i: usize, p: Property) -> Result<Option<Boundary>> {
        let mode = self.modes()[i].kind;
        if theory::map(self.method, &mode, 1.0).is_none() {
            return Ok(None);
        }
        let b = boundary(
            |s| {
                Ok(theory::map(self.method, &mode, s).is_some_and(|m| match p {
                    Property::Stability => m.is_stable(),
                    Property::Monotonicity => m.is_monotone(),
                }))
            },
            scan_range(&mode),
            PER_DECADE,
            SPECTRAL_TOL,
        )?;
        Ok(Some(b))
    }

    /// A simulation of the actual equation at scaled step `s` (the equation's rate).
    pub fn simulate(&self, s: f64, steps: u64, sample: bool) -> Result<super::run::RunRecord> {
        let mut plan = RunPlan::new(s / self.rate, steps);
        plan.stop_on_decay = true;
        if !sample {
            plan.samples = 64;
        }
        run(self.method, &self.eq, &plan)
    }

    fn stable_simulated(&self, s: f64) -> Result<bool> {
        let steps = if self.eq.is_linear() {
            SIM_STEPS
        } else {
            SIM_STEPS_NONLINEAR
        };
        Ok(!self.simulate(s, steps, false)?.amplitude_grew())
    }

    fn monotone_simulated(&self, s: f64) -> Result<bool> {
        let o = self.simulate(s, MONO_STEPS, false)?;
        Ok(!o.amplitude_grew() && o.sign_changes == Some(0))
    }

    /// The simulated scan's range in the equation's scaled step: the union of its modes'
    /// ranges (converted from each mode's rate), from where each mode's fastest time scale is
    /// resolved, or the default one without modes; it starts a decade below `map_dt`, the
    /// limit the one-step map found, when that is earlier (a lightly damped mode's limit can
    /// be far below its fastest time scale, see [`scan_range`]; a run per point there would
    /// cost decades of 50 000-step runs where nothing changes).
    fn simulated_range(&self, map_dt: Option<f64>) -> (f64, f64) {
        let mut range = (f64::INFINITY, 0.0f64);
        for m in self.modes() {
            let Some(r) = m.kind.rate() else { continue };
            let Some((fast, _, hi)) = resolutions(&m.kind) else {
                continue;
            };
            range = (
                range.0.min(SCAN_MIN * fast / r * self.rate),
                range.1.max(hi / r * self.rate),
            );
        }
        if let Some(dt) = map_dt.filter(|dt| *dt > 0.0) {
            range.0 = range.0.min(0.1 * dt * self.rate);
        }
        if range.0.is_finite() && range.0 > 0.0 {
            // Modes of wildly different rates (an overdamped oscillator with D = 1e300 has
            // rates 1e300 and 1e-300) would stretch the scan over hundreds of decades of
            // 50 000-step runs: the simulation confirms the fastest modes' limits, which are
            // the binding ones, within SIM_DECADES_MAX decades of the lowest.
            (range.0, range.1.min(range.0 * 10f64.powi(SIM_DECADES_MAX)))
        } else {
            (1e-2, SCAN_MAX)
        }
    }

    /// Whether simulating the equation itself fits the budget of a limits run (a large system
    /// is confirmed through its full map and modes only).
    fn simulation_affordable(&self) -> bool {
        self.eq.dof() <= SIMULATED_DOF_MAX
    }

    /// The simulated boundary on the equation's scaled step (`map_dt`: see
    /// [`Self::simulated_range`]).
    fn simulated(&self, p: Property, map_dt: Option<f64>) -> Result<Boundary> {
        boundary(
            |s| match p {
                Property::Stability => self.stable_simulated(s),
                Property::Monotonicity => self.monotone_simulated(s),
            },
            self.simulated_range(map_dt),
            SIM_PER_DECADE,
            SIMULATED_TOL,
        )
    }

    /// rho_inf of the generalized-alpha family by the theory, over the modes as [`Self::rho_inf`]
    /// takes them: an oscillating mode's limit is the undamped oscillator's
    /// ([`theory::alpha_rho_inf`]), a damper's (`K = 0`) the limit of its velocity and
    /// acceleration ([`theory::alpha_rho_inf_damper`]).
    fn alpha_rho_inf_theory(&self, p: &crate::methods::AlphaParams) -> Option<f64> {
        let c = p.coefficients();
        self.modes()
            .iter()
            .filter(|m| m.kind.rate().is_some())
            .filter_map(|m| match m.kind {
                ModeKind::Second { k: 0.0, .. } => theory::alpha_rho_inf_damper(c),
                ModeKind::Second { .. } => theory::alpha_rho_inf(c),
                ModeKind::First { .. } => None,
            })
            .reduce(f64::max)
    }

    /// rho_inf of the decaying modes, extrapolated from two large scaled steps.
    fn rho_inf(&self) -> Result<Option<(f64, String)>> {
        let mut best: Option<(f64, String)> = None;
        for mode in self.modes().iter() {
            if mode.kind.rate().is_none() {
                continue;
            }
            // rho_inf is the limit as every eigenvalue's h |mu| grows: an overdamped mode's
            // slow one is |mu_slow| = rate / f, so its steps are f times larger.
            // A Runge-Kutta map is R(h J): on an overdamped mode its eigenvalues are R(h mu) of
            // the two real rates, whose limit is R(-inf) on the negative real axis, probed there
            // (the mode's own map at the slow rate's large steps puts the fast one at h |mu|
            // = 1e28 on d = 1e10, beyond what even a double-double probe resolves).
            let mut f = slow_factor(&mode.kind);
            let mut kind = mode.kind;
            if f > 1.0 && self.method.family() == crate::methods::Family::RungeKutta {
                (f, kind) = (1.0, ModeKind::First { re: -1.0, im: 0.0 });
            }
            let [s1, s2] = RHO_INF_SCALED.map(|s| s * f);
            let (Some(m1), Some(m2)) = (
                mode_map(self.method, &kind, s1)?,
                mode_map(self.method, &kind, s2)?,
            ) else {
                continue;
            };
            let r = if m1.eigenvalues.len() >= 3 {
                let mut r = [0.0; 3];
                for (ri, s) in r.iter_mut().zip(RHO_INF_SPURIOUS_SCALED) {
                    let Some(m) = spectral::mode_map_scaled(self.method, &kind, s * f)? else {
                        return Ok(best);
                    };
                    *ri = m.decaying_radius;
                }
                aitken(r).max(0.0)
            } else {
                let (r1, r2) = (m1.decaying_radius, m2.decaying_radius);
                ((s2 * r2 - s1 * r1) / (s2 - s1)).max(0.0)
            };
            let label = if mode.kind.neutral() {
                format!(
                    "{} (the decaying eigenvalue; the position's is 1)",
                    mode.label
                )
            } else {
                mode.label.clone()
            };
            if best.as_ref().is_none_or(|b| r > b.0) {
                best = Some((r, label));
            }
        }
        Ok(best)
    }

    fn limit(
        &self,
        p: Property,
        spectral: Option<Governed>,
        full: Option<Boundary>,
        simulated: Option<Simulated>,
    ) -> Result<Limit> {
        let linear = spectral.is_some() || full.is_some();
        let two_ways = spectral.as_ref().filter(|_| self.eq.dof() > 1).map(|g| {
            let full_dt = full.and_then(|b| b.value());
            TwoWays {
                modal_kind: g.boundary.kind(),
                modal_dt: g.dt,
                modal_exact: self.modal_exact,
                full_map_kind: full.map(|b| b.kind()),
                full_map_dt: full_dt,
                agreement: match (g.dt, full_dt) {
                    (Some(a), Some(b)) => Some((b - a).abs() / a),
                    _ => None,
                },
            }
        });
        let measured_by_full = !self.modal_exact && full.is_some();
        let mut notes: Vec<String> = Vec::new();
        let mut m = match (&spectral, full) {
            (_, Some(b)) if measured_by_full => Measured::whole(
                b,
                self.rate,
                "the full one-step map (the modes do not decouple)",
            ),
            (Some(g), _) => {
                let i = g.mode.expect("a governed boundary names its mode");
                Measured {
                    kind: g.boundary.kind(),
                    dt: g.dt,
                    scaled: g.boundary.value(),
                    mode: Some(self.modes()[i].label.clone()),
                    rate: self.modes()[i].kind.rate().unwrap_or(self.rate),
                    theory: if self.modal_exact {
                        self.theory_boundary(i, p)?
                    } else {
                        None
                    },
                }
            }
            (None, _) => {
                let b = simulated.expect("a nonlinear limit is simulated").boundary;
                Measured {
                    kind: b.kind(),
                    dt: b.value().map(|s| s / self.rate),
                    scaled: None,
                    mode: None,
                    rate: self.rate,
                    theory: None,
                }
            }
        };
        // Two exact ways that disagree are a defect of one of them: say so, and show the
        // smaller (safe) limit.
        if let (Some(g), Some(f), true) = (&spectral, full, self.modal_exact) {
            let (modal, whole) = (in_dt(g.boundary, g.dt), in_dt(f, f.value()));
            let apart = g.boundary.kind() != f.kind()
                || (g.dt.is_some() && (whole - modal).abs() > TWO_WAYS_TOL * modal);
            if apart {
                notes.push(format!(
                    "defect: the two ways disagree (the modes: {}; the full one-step map: {}; they agree to {TWO_WAYS_TOL:e} where both are right): the smaller, safe limit is shown",
                    describe_dt(g.boundary.kind(), g.dt),
                    describe_dt(f.kind(), f.value()),
                ));
                if whole < modal {
                    m = Measured::whole(
                        f,
                        self.rate,
                        "the full one-step map (below the modes' limit: see the note)",
                    );
                }
            }
        }
        // The simulated scan is in the equation's scaled step; the spectral one in the
        // governing mode's. Compare in dt.
        let sim_scaled = simulated.and_then(|b| b.boundary.value());
        let sim_in_mode = sim_scaled.map(|s| s / self.rate * m.rate);
        let mut agreement = match (m.scaled, sim_in_mode) {
            (Some(a), Some(b)) if linear => Some((b - a).abs() / a),
            _ => None,
        };
        let mut float_growth = None;
        if let (Some(sim), true) = (simulated, linear) {
            let exact_dt = in_dt(
                match m.kind {
                    LimitKind::Conditional => Boundary::At(0.0),
                    LimitKind::Unconditional => Boundary::Unconditional,
                    _ => Boundary::Never,
                },
                m.dt,
            );
            let sim_dt = sim.boundary.value().map(|s| s / self.rate);
            let disagree = match (m.kind, sim.boundary.kind()) {
                (a, b) if a != b => true,
                (LimitKind::Conditional, LimitKind::Conditional) => agreement.unwrap_or(0.0) > 1e-2,
                _ => false,
            };
            // Where the trajectories first grew, in dt.
            let grew_at = match sim.boundary {
                Boundary::At(s) => Some(s * (1.0 + 2.0 * SIMULATED_TOL) / self.rate),
                Boundary::Never => Some(sim.lo / self.rate),
                Boundary::Unconditional => None,
            }
            .filter(|&d| d < exact_dt);
            if disagree {
                match (p, grew_at) {
                    (Property::Stability, Some(at)) => match self.map_stable_at(at)? {
                        // Floating-point growth only where the exact map is shown not to grow.
                        Some(true) => {
                            float_growth = Some(at * self.rate);
                            notes.push(format!(
                                "f64 trajectories grow above scaled {}, where the one-step map probed in double-double is stable: rounding, not the method",
                                num::human(at * self.rate)
                            ));
                        }
                        shown => {
                            notes.push(match shown {
                                Some(_) => format!(
                                    "defect: the trajectories grow above scaled {}, and the one-step map is unstable there too, below the limit its scan found ({}): the smaller, simulated limit is shown",
                                    num::human(at * self.rate),
                                    describe_dt(m.kind, m.dt)
                                ),
                                None => format!(
                                    "the trajectories grow above scaled {}, below the modal estimate ({}): the smaller, simulated limit is shown",
                                    num::human(at * self.rate),
                                    describe_dt(m.kind, m.dt)
                                ),
                            });
                            m = Measured {
                                kind: sim.boundary.kind(),
                                dt: sim_dt,
                                scaled: sim_scaled,
                                mode: Some("simulation (see the note)".into()),
                                rate: self.rate,
                                theory: None,
                            };
                            agreement = sim_scaled.map(|_| 0.0);
                        }
                    },
                    (Property::Stability, None) => {
                        notes.push(
                            "the growth the map predicts is too slow for the simulated run to see"
                                .into(),
                        );
                    }
                    (Property::Monotonicity, Some(_)) => {
                        notes.push("the map's eigenvalues are real in [0, 1], yet the trajectory from the initial state changes sign: with a double eigenvalue or two real modes of opposite amplitude, x_n = c1 mu1^n + c2 mu2^n can cross zero once (see docs/limits.md)".into());
                    }
                    (Property::Monotonicity, None) => {
                        notes.push(format!(
                            "the map has a complex or negative eigenvalue, yet the trajectory from the initial state does not change sign within {MONO_STEPS} steps (the oscillating part is not excited, or too slow to cross)"
                        ));
                    }
                }
            }
        }
        let (rho_inf, rho_inf_mode) =
            if p == Property::Stability && m.kind == LimitKind::Unconditional && linear {
                self.rho_inf()?
                    .map_or((None, None), |(r, m)| (Some(r), Some(m)))
            } else {
                (None, None)
            };
        let theory_rho_inf = rho_inf
            .and(self.method.alpha())
            .and_then(|p| self.alpha_rho_inf_theory(p))
            .or(rho_inf.and_then(|_| {
                theory::multistep_rho_inf(self.method, self.modes().iter().map(|m| &m.kind))
            }));
        if p == Property::Stability
            && let Some(a) = self.method.alpha()
        {
            notes.push(format!(
                "theory (Chung & Hulbert 1993): {}, {}{}",
                if a.unconditionally_stable() {
                    "unconditionally stable"
                } else {
                    "not unconditionally stable"
                },
                if a.second_order() {
                    "second order"
                } else {
                    "first order"
                },
                self.alpha_rho_inf_theory(a)
                    .map(|r| format!(", rho_inf = {}", num::human(r)))
                    .unwrap_or_default()
            ));
        }
        if let Some(reason) = &self.coupled {
            let how = if self.modal_exact {
                "the Jacobian's eigenvalues decide this Runge-Kutta method exactly"
            } else if measured_by_full {
                "the full one-step map decides"
            } else {
                "the system is too large for its full map: the modal figure is an estimate"
            };
            notes.insert(0, format!("{reason}; {how}"));
        }
        Ok(Limit {
            kind: m.kind,
            dt: m.dt,
            scaled: m.scaled,
            mode: m.mode,
            simulated_kind: simulated.map(|b| b.boundary.kind()),
            simulated_scaled: sim_scaled,
            agreement,
            float_growth_scaled: float_growth,
            theory_kind: m.theory.map(|b| b.kind()),
            theory_scaled: m.theory.and_then(|b| b.value()),
            rho_inf,
            rho_inf_mode,
            theory_rho_inf,
            ssp_bound_scaled: None,
            note: (!notes.is_empty()).then(|| notes.join(". ")),
            two_ways,
        })
    }

    /// Whether the one-step map, in exact arithmetic (probed in double-double), is stable at
    /// `dt`: every mode's map when the modes decide exactly, and the full map of a small
    /// system. None when neither is available (a large coupled system's modes are an estimate).
    fn map_stable_at(&self, dt: f64) -> Result<Option<bool>> {
        let mut probed = false;
        if self.modal_exact {
            for (i, mode) in self.modes().iter().enumerate() {
                let Some(r) = mode.kind.rate() else { continue };
                probed = true;
                if !self.holds(i, dt * r, Property::Stability)? {
                    return Ok(Some(false));
                }
            }
        }
        if self.has_full_map() {
            probed = true;
            if !full::holds(self.method, &self.eq, dt, false, self.free_blocks)? {
                return Ok(Some(false));
            }
        }
        Ok(probed.then_some(true))
    }

    /// The simulated scan, started where `map` (the one-step map's limit) is resolved.
    fn simulate_property(&self, p: Property, map: Option<f64>) -> Result<Simulated> {
        Ok(Simulated {
            boundary: self.simulated(p, map)?,
            lo: self.simulated_range(map).0,
        })
    }

    /// The stability limit.
    pub fn stability(&self, simulate: bool) -> Result<Limit> {
        match &self.spectral {
            Spectral::NotApplicable { reason } => Ok(Limit::not_applicable(reason)),
            Spectral::Nonlinear => self.limit(
                Property::Stability,
                None,
                None,
                Some(self.simulate_property(Property::Stability, None)?),
            ),
            Spectral::Modes(_) | Spectral::Coupled { .. } => {
                let spectral = self.spectral_boundary(Property::Stability)?;
                let Some(spectral) = spectral else {
                    return Ok(Limit::not_applicable(
                        "no mode has a time scale (every mode is free)",
                    ));
                };
                let full = self
                    .has_full_map()
                    .then(|| self.full_boundary(Property::Stability))
                    .transpose()?;
                let simulated = if simulate && self.eq.bounded() && self.simulation_affordable() {
                    let map = map_hint(&spectral, full);
                    Some(self.simulate_property(Property::Stability, map)?)
                } else {
                    None
                };
                self.limit(Property::Stability, Some(spectral), full, simulated)
            }
        }
    }

    /// The monotonicity limit; None when no mode decays without oscillating.
    pub fn monotonicity(&self, simulate: bool, fe_monotone: Option<f64>) -> Result<Option<Limit>> {
        let simulated = |this: &Self, map: Option<f64>| -> Result<Option<Simulated>> {
            Ok(if simulate && this.eq.monitor().is_some() {
                Some(this.simulate_property(Property::Monotonicity, map)?)
            } else {
                None
            })
        };
        let mut l = match &self.spectral {
            Spectral::NotApplicable { .. } => return Ok(None),
            Spectral::Nonlinear => {
                if self.eq.monitor().is_none() {
                    return Ok(None);
                }
                self.limit(Property::Monotonicity, None, None, simulated(self, None)?)?
            }
            Spectral::Modes(_) | Spectral::Coupled { .. } => {
                let Some(spectral) = self.spectral_boundary(Property::Monotonicity)? else {
                    return Ok(None);
                };
                let full = self
                    .has_full_map()
                    .then(|| self.full_boundary(Property::Monotonicity))
                    .transpose()?;
                let map = map_hint(&spectral, full);
                self.limit(
                    Property::Monotonicity,
                    Some(spectral),
                    full,
                    simulated(self, map)?,
                )?
            }
        };
        if let (Some(t), Some(fe)) = (self.method.tableau(), fe_monotone) {
            l.ssp_bound_scaled = Some(ssp_coefficient(t) * fe);
        }
        Ok(Some(l))
    }

    /// The transient growth of the full map at the equation's scaled step `s` (small systems).
    pub fn transient_growth(&self, s: f64) -> Result<Option<full::TransientGrowth>> {
        if !self.has_full_map() {
            return Ok(None);
        }
        let dt = s / self.rate;
        let Some(map) = full::full_map_with(self.method, &self.eq, dt, self.free_blocks)? else {
            return Ok(None);
        };
        let (g, at) = full::transient_growth(&map.matrix, 10_000);
        let slowest = self
            .modes()
            .iter()
            .filter_map(|m| m.kind.rate())
            .fold(f64::INFINITY, f64::min);
        let exact = self
            .eq
            .jacobian_matrix()
            .and_then(|j| full::exact_transient_growth(&j, 20.0 / slowest));
        Ok(Some(full::TransientGrowth {
            dt,
            map: g,
            at_step: at,
            exact,
        }))
    }

    /// The oscillating mode whose damping is reported: the slowest one (the visible motion).
    fn damping_mode(&self) -> Option<usize> {
        self.modes()
            .iter()
            .enumerate()
            .filter(|(_, m)| m.kind.oscillates())
            .min_by(|a, b| {
                let w = |m: &Mode| m.kind.oscillation().map_or(f64::INFINITY, |o| o.0);
                w(a.1).total_cmp(&w(b.1))
            })
            .map(|(i, _)| i)
    }

    /// Figures of mode i's oscillating eigenvalue at its scaled step `s`.
    pub fn oscillation_at(&self, i: usize, s: f64) -> Result<Option<Oscillation>> {
        let Some(unit) = self.modes()[i].kind.normalized() else {
            return Ok(None);
        };
        let Some((w, decay)) = unit.oscillation() else {
            return Ok(None);
        };
        let Some(map) = self.mode_map(i, s)? else {
            return Ok(Some(Oscillation {
                radius: f64::INFINITY,
                mode: None,
            }));
        };
        let mode = map.oscillating().map(|mu| {
            let period = 2.0 * std::f64::consts::PI / w;
            let amplitude_per_period = mu.norm().powf(period / s);
            OscillationMode {
                damping_ratio: map.damping_ratio().unwrap_or(f64::NAN),
                period_error: w * s / mu.arg() - 1.0,
                amplitude_per_period,
                amplitude_error: 1.0 - amplitude_per_period / (-decay * period).exp(),
            }
        });
        Ok(Some(Oscillation {
            radius: map.radius,
            mode,
        }))
    }

    /// Damping figures at the equation's scaled step `s` (converted to the reported mode's).
    pub fn damping(&self, s: f64, tol: f64) -> Result<Option<Damping>> {
        let Some(i) = self.damping_mode() else {
            return Ok(None);
        };
        let r = self.modes()[i].kind.rate().unwrap_or(1.0);
        let dt = s / self.rate;
        let at = self.oscillation_at(i, dt * r)?.ok_or_else(|| {
            crate::error::Error::Numerical(format!(
                "mode {} has no oscillation at scaled step {}",
                i + 1,
                dt * r
            ))
        })?;
        let limit = boundary(
            |s| {
                Ok(self
                    .oscillation_at(i, s)?
                    .and_then(|o| o.mode)
                    .is_some_and(|m| m.amplitude_error.abs() <= tol))
            },
            (1e-6, SCAN_MAX),
            PER_DECADE,
            SIMULATED_TOL,
        )?;
        Ok(Some(Damping {
            mode: self.modes()[i].label.clone(),
            dt,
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
    pub mode: Option<OscillationMode>,
}

/// Figures of the oscillating eigenvalue mu (see [`Damping`]).
#[derive(Clone, Copy, Debug)]
pub struct OscillationMode {
    pub damping_ratio: f64,
    pub period_error: f64,
    pub amplitude_per_period: f64,
    /// `1 - amplitude_per_period / exp(-D T / 2)`: amplitude lost beyond the physical decay.
    pub amplitude_error: f64,
}

/// Forward Euler's monotone scaled step on this equation, the reference of the SSP bound.
fn forward_euler_monotone(eq: &AnyEquation, simulate: bool) -> Result<Option<f64>> {
    let fe = Method::from_name("forward-euler", &MethodOptions::default())?;
    let a = Analyzer::new(&fe, eq);
    Ok(a.monotonicity(simulate, None)?
        .and_then(|l| l.scaled.or(l.simulated_scaled)))
}

/// All limits of every method on one equation, in parallel across methods.
pub fn limits(methods: &[Method], eq: &AnyEquation, opts: &LimitOptions) -> Result<LimitsReport> {
    for m in methods {
        m.applies_to(eq)?;
    }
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

/// Aitken's delta-squared limit of three values of a sequence that converges geometrically
/// (`r_k = r + c q^k`); the last value where the differences do not shrink by one ratio (a
/// sequence already converged to its rounding).
fn aitken(r: [f64; 3]) -> f64 {
    let (d1, d2) = (r[1] - r[0], r[2] - r[1]);
    let q = d2 / d1;
    if d1 == 0.0 || !(q > 0.0 && q < 0.9) {
        return r[2];
    }
    r[2] + d2 * q / (1.0 - q)
}
