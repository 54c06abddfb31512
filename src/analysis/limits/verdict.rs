//! The verdict of a limit: the modal, full-map and simulated boundaries compared, the safe one
//! shown, and the notes that say why.

use super::analyzer::Simulated;
use super::{
    Analyzer, Boundary, Governed, Limit, LimitKind, MONO_STEPS, Property, SIMULATED_TOL,
    TWO_WAYS_TOL, TwoWays,
};
use crate::error::Result;
use crate::num::field as num;

/// The figure a limit reports, and the rate its scaled step is in.
struct Measured {
    kind: LimitKind,
    dt: Option<f64>,
    scaled: Option<f64>,
    mode: Option<String>,
    rate: f64,
    theory: Option<Boundary>,
    /// The end of the governing mode's scan, in its scaled step ([`super::scan_range`]).
    scan_end: Option<f64>,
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
            scan_end: None,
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

/// What the trajectories add to a measured limit.
struct Confirmation {
    /// |simulated - measured| / measured in the measured mode's scaled step.
    agreement: Option<f64>,
    /// The scaled step above which `f64` trajectories grow where the exact map does not.
    float_growth: Option<f64>,
}

impl Analyzer<'_> {
    /// The limit of property `p`, from the modes' boundary (`spectral`), the full map's
    /// (`full`) and the simulated one: the measured figure, its confirmation, the theory
    /// beside it and the notes where the ways disagree.
    pub(super) fn limit(
        &self,
        p: Property,
        spectral: Option<Governed>,
        full: Option<Boundary>,
        simulated: Option<Simulated>,
    ) -> Result<Limit> {
        let linear = spectral.is_some() || full.is_some();
        let measured_by_full = !self.modal_exact && full.is_some();
        let mut notes: Vec<String> = Vec::new();
        let mut m = self.measured(p, spectral.as_ref(), full, simulated, measured_by_full)?;
        self.two_ways_safe(spectral.as_ref(), full, &mut m, &mut notes);
        // The simulated scan is in the equation's scaled step; the spectral one in the
        // governing mode's.
        let sim_scaled = simulated.and_then(|b| b.boundary.value());
        let confirmed = match (simulated, linear) {
            (Some(sim), true) => self.confirm(p, sim, &mut m, &mut notes)?,
            _ => Confirmation {
                agreement: None,
                float_growth: None,
            },
        };
        let (rho_inf, rho_inf_mode) =
            if p == Property::Stability && m.kind == LimitKind::Unconditional && linear {
                self.rho_inf()?
                    .map_or((None, None), |(r, m)| (Some(r), Some(m)))
            } else {
                (None, None)
            };
        let theory_rho_inf = rho_inf.and_then(|_| self.theory_rho_inf());
        if p == Property::Stability
            && let Some(note) = self.theory_note()
        {
            notes.push(note);
        }
        if p == Property::Stability
            && m.kind == LimitKind::Unconditional
            && let Some(Boundary::At(s)) = m.theory
        {
            notes.push(if m.scan_end.is_none_or(|end| s > end) {
                // The scan ends where double-double cannot resolve a step (FAST_MAX): a limit
                // beyond it (Newmark(0.1, 0.6) on a mode damped beyond d ~ 1e16) is not
                // measured.
                format!(
                    "no growth measured up to the scan's end (dt |lambda|_max = {}), but theory \
                     is conditional at scaled {}: the measured verdict cannot reach that step",
                    num::human(super::FAST_MAX),
                    num::human(s)
                )
            } else {
                // Within the scan the two must agree: a gap is a defect of one of them.
                format!(
                    "defect: theory is conditional at scaled {}, within the scan, where the \
                     measured map found no growth: trust no step above it",
                    num::human(s)
                )
            });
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
            mode_rate: m.mode.is_some().then_some(m.rate),
            mode: m.mode,
            simulated_kind: simulated.map(|b| b.boundary.kind()),
            simulated_scaled: sim_scaled,
            agreement: confirmed.agreement,
            float_growth_scaled: confirmed.float_growth,
            theory_kind: m.theory.map(|b| b.kind()),
            theory_scaled: m.theory.and_then(|b| b.value()),
            rho_inf,
            rho_inf_mode,
            theory_rho_inf,
            ssp_bound_scaled: None,
            note: (!notes.is_empty()).then(|| notes.join(". ")),
            two_ways: self.two_ways(spectral.as_ref(), full),
        })
    }

    /// A system's limit the two ways, the modes and the full map.
    fn two_ways(&self, spectral: Option<&Governed>, full: Option<Boundary>) -> Option<TwoWays> {
        let g = spectral.filter(|_| self.eq.dof() > 1)?;
        let full_dt = full.and_then(|b| b.value());
        Some(TwoWays {
            modal_kind: g.boundary.kind(),
            modal_dt: g.dt,
            modal_exact: self.modal_exact,
            full_map_kind: full.map(|b| b.kind()),
            full_map_dt: full_dt,
            agreement: match (g.dt, full_dt) {
                (Some(a), Some(b)) => Some((b - a).abs() / a),
                _ => None,
            },
        })
    }

    /// The figure first measured: the full map's where the modes do not decide, else the
    /// governing mode's (with its closed form), else (a nonlinear equation) the simulation's.
    fn measured(
        &self,
        p: Property,
        spectral: Option<&Governed>,
        full: Option<Boundary>,
        simulated: Option<Simulated>,
        measured_by_full: bool,
    ) -> Result<Measured> {
        Ok(match (spectral, full) {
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
                    scan_end: Some(super::scan_range(&self.modes()[i].kind).1),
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
                    scan_end: None,
                }
            }
        })
    }

    /// Two exact ways that disagree are a defect of one of them: say so, and show the smaller
    /// (safe) limit.
    fn two_ways_safe(
        &self,
        spectral: Option<&Governed>,
        full: Option<Boundary>,
        m: &mut Measured,
        notes: &mut Vec<String>,
    ) {
        let (Some(g), Some(f), true) = (spectral, full, self.modal_exact) else {
            return;
        };
        let (modal, whole) = (in_dt(g.boundary, g.dt), in_dt(f, f.value()));
        let apart = g.boundary.kind() != f.kind()
            || (g.dt.is_some() && (whole - modal).abs() > TWO_WAYS_TOL * modal);
        if !apart {
            return;
        }
        notes.push(format!(
            "defect: the two ways disagree (the modes: {}; the full one-step map: {}; they agree to {TWO_WAYS_TOL:e} where both are right): the smaller, safe limit is shown",
            describe_dt(g.boundary.kind(), g.dt),
            describe_dt(f.kind(), f.value()),
        ));
        if whole < modal {
            *m = Measured::whole(
                f,
                self.rate,
                "the full one-step map (below the modes' limit: see the note)",
            );
        }
    }

    /// The simulated boundary against the measured one (compared in dt): where they disagree,
    /// growth the exact map does not have is rounding, and growth it has, or that no exact map
    /// can judge, makes the smaller, simulated limit the one shown.
    fn confirm(
        &self,
        p: Property,
        sim: Simulated,
        m: &mut Measured,
        notes: &mut Vec<String>,
    ) -> Result<Confirmation> {
        let sim_scaled = sim.boundary.value();
        let sim_in_mode = sim_scaled.map(|s| s / self.rate * m.rate);
        let mut agreement = match (m.scaled, sim_in_mode) {
            (Some(a), Some(b)) => Some((b - a).abs() / a),
            _ => None,
        };
        let mut float_growth = None;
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
        if !disagree {
            return Ok(Confirmation {
                agreement,
                float_growth,
            });
        }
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
                    *m = Measured {
                        kind: sim.boundary.kind(),
                        dt: sim_dt,
                        scaled: sim_scaled,
                        mode: Some("simulation (see the note)".into()),
                        rate: self.rate,
                        theory: None,
                        scan_end: None,
                    };
                    agreement = sim_scaled.map(|_| 0.0);
                }
            },
            (Property::Stability, None) => {
                notes.push(
                    "the growth the map predicts is too slow for the simulated run to see".into(),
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
        Ok(Confirmation {
            agreement,
            float_growth,
        })
    }

    /// The method's own closed-form verdict on stability and order, where it has one (the
    /// generalized-alpha family's Chung-Hulbert relations).
    fn theory_note(&self) -> Option<String> {
        let a = self.method.alpha()?;
        Some(format!(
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
        ))
    }
}
