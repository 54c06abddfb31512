//! One method on one equation: the one-step maps of its modes and of the whole system, the
//! scans over them, and the simulations that confirm them.

use super::{
    Boundary, Governed, Limit, MONO_STEPS, PER_DECADE, Property, SCAN_MAX, SCAN_MIN,
    SIM_DECADES_MAX, SIM_PER_DECADE, SIM_STEPS, SIM_STEPS_NONLINEAR, SIMULATED_DOF_MAX,
    SIMULATED_TOL, SPECTRAL_TOL, THEORY_TOL, boundary, resolutions, scan_range,
};
use crate::analysis::fullmap::{self as full, FULL_MAP_MAX};
use crate::analysis::run::{RunPlan, run};
use crate::analysis::spectral::{ModeMap, mode_map};
use crate::analysis::ssp::ssp_coefficient;
use crate::analysis::theory;
use crate::equations::{AnyEquation, Mode, ModeKind, Spectral};
use crate::error::Result;
use crate::methods::Method;

/// A simulated boundary, with the first step of its scan (in the equation's scaled step).
#[derive(Clone, Copy, Debug)]
pub(super) struct Simulated {
    pub(super) boundary: Boundary,
    pub(super) lo: f64,
}

/// The smaller of the modal and the full-map limits in dt, where the simulated scan must
/// start from.
pub(super) fn map_hint(spectral: &Governed, full: Option<Boundary>) -> Option<f64> {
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
    pub(super) modes: Vec<Mode>,
    /// Whether the modes decide exactly: they decouple, or the method is a Runge-Kutta one and
    /// they are the Jacobian's eigenvalues.
    pub modal_exact: bool,
    /// Why the modes do not decouple.
    pub coupled: Option<String>,
    /// The Jacobian's Jordan blocks at 0 (free modes), which the full map may share at 1.
    pub(super) free_blocks: usize,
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
    pub(super) fn dt_range(&self) -> (f64, f64) {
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

    pub(super) fn holds(&self, i: usize, s: f64, p: Property) -> Result<bool> {
        Ok(self.mode_map(i, s)?.is_some_and(|m| match p {
            Property::Stability => m.is_stable(),
            Property::Monotonicity => m.is_monotone(),
        }))
    }

    /// Modes a property applies to: every mode with a time scale for stability, the modes that
    /// decay without oscillating for monotonicity.
    pub(super) fn applies(mode: &ModeKind, p: Property) -> bool {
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
    pub(super) fn theory_boundary(&self, i: usize, p: Property) -> Result<Option<Boundary>> {
        let mode = self.modes()[i].kind;
        if p == Property::Stability
            && let Some(s) = theory::newmark_critical(self.method, &mode)
        {
            return Ok(Some(if s.is_finite() {
                Boundary::At(s)
            } else {
                Boundary::Unconditional
            }));
        }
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
            THEORY_TOL,
        )?;
        Ok(Some(b))
    }

    /// A simulation of the actual equation at scaled step `s` (the equation's rate).
    pub fn simulate(
        &self,
        s: f64,
        steps: u64,
        sample: bool,
    ) -> Result<crate::analysis::run::RunRecord> {
        let mut plan = RunPlan::new(s / self.rate, steps);
        plan.stop_on_decay = true;
        if !sample {
            plan.samples = 64;
        }
        run(self.method, &self.eq, &plan)
    }

    pub(super) fn stable_simulated(&self, s: f64) -> Result<bool> {
        let steps = if self.eq.is_linear() {
            SIM_STEPS
        } else {
            SIM_STEPS_NONLINEAR
        };
        Ok(!self.simulate(s, steps, false)?.amplitude_grew())
    }

    pub(super) fn monotone_simulated(&self, s: f64) -> Result<bool> {
        let o = self.simulate(s, MONO_STEPS, false)?;
        Ok(!o.amplitude_grew() && o.sign_changes == Some(0))
    }

    /// The simulated scan's range in the equation's scaled step: the union of its modes'
    /// ranges (converted from each mode's rate), from where each mode's fastest time scale is
    /// resolved, or the default one without modes; it starts a decade below `map_dt`, the
    /// limit the one-step map found, when that is earlier (a lightly damped mode's limit can
    /// be far below its fastest time scale, see [`scan_range`]; a run per point there would
    /// cost decades of 50 000-step runs where nothing changes).
    pub(super) fn simulated_range(&self, map_dt: Option<f64>) -> (f64, f64) {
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
    pub(super) fn simulation_affordable(&self) -> bool {
        self.eq.dof() <= SIMULATED_DOF_MAX
    }

    /// The simulated boundary on the equation's scaled step (`map_dt`: see
    /// [`Self::simulated_range`]).
    pub(super) fn simulated(&self, p: Property, map_dt: Option<f64>) -> Result<Boundary> {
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

    /// Whether the one-step map, in exact arithmetic (probed in double-double), is stable at
    /// `dt`: every mode's map when the modes decide exactly, and the full map of a small
    /// system. None when neither is available (a large coupled system's modes are an estimate).
    pub(super) fn map_stable_at(&self, dt: f64) -> Result<Option<bool>> {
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
    pub(super) fn simulate_property(&self, p: Property, map: Option<f64>) -> Result<Simulated> {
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

    /// The monotonicity limit; None when no mode decays without oscillating. `fe_monotone` is
    /// Forward Euler's monotone limit in dt on the same equation: the SSP bound is C times it,
    /// in the equation's scaled step.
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
        if let (Some(t), Some(fe_dt)) = (self.method.tableau(), fe_monotone) {
            l.ssp_bound_scaled = Some(ssp_coefficient(t) * fe_dt * self.rate);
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
}
