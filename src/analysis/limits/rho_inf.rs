//! rho_inf: the spectral radius of a method's one-step map as the step grows without bound,
//! measured on the modes (extrapolated from large scaled steps), with the generalized-alpha
//! family's closed form beside it.

use super::Analyzer;
use crate::analysis::spectral::{self, mode_map};
use crate::analysis::theory;
use crate::equations::ModeKind;
use crate::error::Result;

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

impl Analyzer<'_> {
    /// rho_inf of the generalized-alpha family by the theory, over the modes as [`Self::rho_inf`]
    /// takes them: an oscillating mode's limit is the undamped oscillator's
    /// ([`theory::alpha_rho_inf`]), a damper's (`K = 0`) the limit of its velocity and
    /// acceleration ([`theory::alpha_rho_inf_damper`]).
    pub(super) fn alpha_rho_inf_theory(&self, p: &crate::methods::AlphaParams) -> Option<f64> {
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

    /// rho_inf by the theory where the method has a closed form for it (the generalized-alpha
    /// family, [`Self::alpha_rho_inf_theory`]; a two-step method, [`theory::multistep_rho_inf`];
    /// a Runge-Kutta tableau, `|R(inf)|` of its stability function `P/Q` from the tableau's
    /// algebra, exact where its coefficients are rational: 0 for the Bathe method at every
    /// gamma, 1 for the trapezoidal rule); labelled theory beside the measured value, never used
    /// for it.
    pub(super) fn theory_rho_inf(&self) -> Option<f64> {
        self.method
            .alpha()
            .and_then(|p| self.alpha_rho_inf_theory(p))
            .or_else(|| {
                theory::multistep_rho_inf(self.method, self.modes().iter().map(|m| &m.kind))
            })
            .or_else(|| {
                let t = self.method.tableau()?;
                crate::methods::algebra::analyze(t)
                    .rho_inf
                    .filter(|r| r.is_finite())
            })
    }

    /// rho_inf of the decaying modes, extrapolated from two large scaled steps.
    pub(super) fn rho_inf(&self) -> Result<Option<(f64, String)>> {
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
