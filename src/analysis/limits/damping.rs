//! Numerical damping of a method on an equation's oscillating mode: spectral radius, damping
//! ratio, period error and the damping limit, from the mode's one-step map.

use super::{Analyzer, Damping, PER_DECADE, SCAN_MAX, SPECTRAL_TOL, boundary};
use crate::equations::Mode;
use crate::error::Result;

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

impl Analyzer<'_> {
    /// The oscillating mode whose damping is reported: the slowest one (the visible motion).
    pub(super) fn damping_mode(&self) -> Option<usize> {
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
            // A property of the map, bisected as finely as the spectral limits.
            SPECTRAL_TOL,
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
