//! `teq advise`: the step a scene can take. The notes' "need to guarantee a frame-rate"
//! question (cs533d slide 5), answered by measurement: for each method, whether it is stable
//! and free of overshoot at the frame step, the fewest substeps per frame that meet every
//! constraint of the scene, what a frame then costs, how much the slowest visible mode loses
//! per second and how far its period is off, and the stiffest spring the method could take at
//! the frame step.
//!
//! Every verdict is read from the one-step maps of the scene's modes (probed through the
//! method's own stepper, see [`spectral`](super::spectral)); the cost from counting what the
//! method does in a short run, and (with timings) from timing it on the scene at its substep,
//! with `teq work`'s timer ([`time_run`]).

use rayon::prelude::*;
use serde::Serialize;

use super::limits::{Analyzer, LimitKind};
use super::run::{RunPlan, run};
use super::spectral::mode_map;
use super::work::{CostMeasure, time_run};
use crate::equations::{AnyEquation, EquationSummary, ModeKind};
use crate::error::{Error, Result};
use crate::methods::Method;
use crate::num::field as num;

/// The most substeps per frame tried.
pub const MAX_SUBSTEPS: u64 = 10_000_000;

/// A timed run holds enough steps (from 2) that they take at least this long, and at least the
/// run's fixed costs, beyond those fixed costs.
pub const TIMED_STEPS_S: f64 = 0.01;
/// The most steps in a timed run (a step of a nanosecond stops here).
pub const MAX_TIMED_STEPS: u64 = 1 << 24;

/// What `advise` measures beyond the one-step maps and the counts.
#[derive(Clone, Copy, Debug)]
pub struct AdviseOptions {
    /// Time each method on the scene at its substep.
    pub timings: bool,
    /// What `cheapest` is chosen by (with timings; without, always the counts).
    pub cost: CostMeasure,
}

impl AdviseOptions {
    /// No timings, `cheapest` by the counts: the same inputs give the same report.
    pub const COUNTS: AdviseOptions = AdviseOptions {
        timings: false,
        cost: CostMeasure::Evals,
    };
}

/// One method's frame, timed on the scene at its substep `h = frame dt / substeps`.
///
/// A timed run starts the method (its factorization, its starting steps), takes `steps` steps
/// of `h` and compares its last state with the exact solution once. Its fixed costs are
/// measured by a run of one step and taken out: `time_per_frame = substeps (T(steps) - T(1)) /
/// (steps - 1)`, each `T` the median of `teq work`'s timed repeats (a warm-up, then repeats
/// until 20 ms are timed). The steps are as many (from 2, multiplied by 2 to 64 a try) as take
/// [`TIMED_STEPS_S`], and at least the fixed costs, beyond the fixed costs; should the
/// difference still not be positive at [`MAX_TIMED_STEPS`], `time_per_frame = substeps
/// T(steps) / steps`, an upper bound.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FrameTiming {
    /// Seconds of wall time a frame takes at the substep, on this machine; null when the
    /// method meets no constraint at any substep count, or its timed run failed.
    #[serde(serialize_with = "num::opt")]
    pub time_per_frame: Option<f64>,
    /// Steps of the timed run (null: not timed).
    pub timed_steps: Option<u64>,
}

impl FrameTiming {
    const NONE: FrameTiming = FrameTiming {
        time_per_frame: None,
        timed_steps: None,
    };
}

/// What the scene cares about.
#[derive(Clone, Debug, Serialize)]
pub struct Constraints {
    #[serde(serialize_with = "num::f64")]
    pub fps: f64,
    /// Largest fraction of the visible mode's amplitude that may be lost per second beyond its
    /// physical decay (or gained).
    #[serde(serialize_with = "num::opt")]
    pub amplitude_loss_per_second: Option<f64>,
    /// Largest relative error of the visible mode's period.
    #[serde(serialize_with = "num::opt")]
    pub period_error: Option<f64>,
    /// No overshoot under damping: the modes that decay without oscillating must stay
    /// spectrally monotone.
    pub no_overshoot: bool,
    /// The scene's gravity, for the position error of a free fall.
    #[serde(serialize_with = "num::opt")]
    pub gravity: Option<f64>,
}

/// One method's answer.
#[derive(Clone, Debug, Serialize)]
pub struct MethodAdvice {
    pub method: String,
    /// Stable at one step per frame.
    pub stable_at_frame: bool,
    /// Free of overshoot at one step per frame; null when no mode decays without oscillating.
    pub monotone_at_frame: Option<bool>,
    /// The fewest substeps per frame meeting every constraint; null when none up to 1e7 does.
    pub substeps_per_frame: Option<u64>,
    /// `frame step / substeps`.
    #[serde(serialize_with = "num::opt")]
    pub max_substep: Option<f64>,
    /// The constraints that need more than one step per frame.
    pub limited_by: Vec<String>,
    pub force_evals_per_frame: Option<u64>,
    pub linear_solves_per_frame: Option<u64>,
    /// Factorizations per step size (a linear scene factors once and reuses it every frame).
    pub factorizations: u64,
    /// The visible mode's amplitude lost per second beyond its physical decay, at the substep.
    #[serde(serialize_with = "num::opt")]
    pub amplitude_loss_per_second: Option<f64>,
    /// The visible mode's relative period error at the substep.
    #[serde(serialize_with = "num::opt")]
    pub period_error: Option<f64>,
    /// With gravity: the position error after one second of free fall from rest, at the
    /// substep (zero for the methods exact on constant acceleration).
    #[serde(serialize_with = "num::opt")]
    pub gravity_error: Option<f64>,
    /// The stiffest spring (per unit mass) the method can take at the frame step:
    /// `K_max = (Omega_crit / dt)^2`, Omega_crit its stability limit on the spring.
    #[serde(serialize_with = "num::opt")]
    pub k_max: Option<f64>,
    /// Meets every constraint at some substep count.
    pub meets: bool,
    /// With timings: `time_per_frame` and `timed_steps` (absent without timings).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub timing: Option<FrameTiming>,
}

impl MethodAdvice {
    /// Force evaluations plus linear solves per frame (None: it meets no constraint).
    pub fn evals_and_solves(&self) -> Option<u64> {
        self.force_evals_per_frame
            .map(|f| f + self.linear_solves_per_frame.unwrap_or(0))
    }

    /// The measured time of a frame, when timed.
    pub fn time_per_frame(&self) -> Option<f64> {
        self.timing.and_then(|t| t.time_per_frame)
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct AdviceReport {
    pub teq: &'static str,
    pub equation: EquationSummary,
    pub constraints: Constraints,
    #[serde(serialize_with = "num::f64")]
    pub frame_dt: f64,
    /// The slowest oscillating mode, whose amplitude and period the figures are of.
    pub visible_mode: Option<String>,
    pub methods: Vec<MethodAdvice>,
    /// With timings, what `cheapest` was chosen by: `time` or `evals` (absent without
    /// timings: then always the counts).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost: Option<CostMeasure>,
    /// The method meeting every constraint with the least measured time per frame (`cost`
    /// time), else with the fewest force evaluations plus linear solves per frame; null when
    /// none does.
    pub cheapest: Option<String>,
}

/// Figures of the visible mode at step h: (amplitude lost per second, period error).
fn visible_figures(method: &Method, mode: &ModeKind, h: f64) -> Result<Option<(f64, f64)>> {
    let (Some(r), Some((w, decay))) = (mode.rate(), mode.oscillation()) else {
        return Ok(None);
    };
    let Some(map) = mode_map(method, mode, h * r)? else {
        return Ok(None);
    };
    let Some(mu) = map.oscillating() else {
        // No oscillating eigenvalue: the oscillation is lost entirely.
        return Ok(Some((1.0, f64::INFINITY)));
    };
    // Per second: |mu|^(1/h) against the physical e^(-decay).
    let per_second = (mu.norm().ln() / h + decay).exp();
    Ok(Some((1.0 - per_second, w * h / mu.arg() - 1.0)))
}

struct Check<'a> {
    a: Analyzer<'a>,
    visible: Option<ModeKind>,
    c: &'a Constraints,
}

impl Check<'_> {
    fn stable(&self, h: f64) -> Result<bool> {
        for m in self.a.modes() {
            let Some(r) = m.kind.rate() else { continue };
            if !mode_map(self.a.method, &m.kind, h * r)?.is_some_and(|map| map.is_stable()) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    fn monotone(&self, h: f64) -> Result<Option<bool>> {
        let mut any = false;
        for m in self.a.modes() {
            let (Some(r), true) = (m.kind.rate(), m.kind.decays_monotonically()) else {
                continue;
            };
            any = true;
            if !mode_map(self.a.method, &m.kind, h * r)?.is_some_and(|map| map.is_monotone()) {
                return Ok(Some(false));
            }
        }
        Ok(any.then_some(true))
    }

    /// The constraints that fail at h.
    fn failing(&self, h: f64) -> Result<Vec<String>> {
        let mut out = Vec::new();
        if !self.stable(h)? {
            out.push("stability".to_string());
            return Ok(out);
        }
        if self.c.no_overshoot && self.monotone(h)? == Some(false) {
            out.push("overshoot".to_string());
        }
        if let Some(mode) = &self.visible
            && let Some((loss, period)) = visible_figures(self.a.method, mode, h)?
        {
            if self
                .c
                .amplitude_loss_per_second
                .is_some_and(|t| loss.abs() > t)
            {
                out.push("amplitude".to_string());
            }
            if self
                .c
                .period_error
                .is_some_and(|t| period.is_nan() || period.abs() > t)
            {
                out.push("period".to_string());
            }
        }
        Ok(out)
    }
}

fn advise_one(
    method: &Method,
    eq: &AnyEquation,
    frame: f64,
    c: &Constraints,
    k_max_dt: f64,
) -> Result<MethodAdvice> {
    let a = Analyzer::new(method, eq);
    let visible = a
        .modes()
        .iter()
        .filter(|m| m.kind.oscillates())
        .min_by(|p, q| {
            let w =
                |m: &crate::equations::Mode| m.kind.oscillation().map_or(f64::INFINITY, |o| o.0);
            w(p).total_cmp(&w(q))
        })
        .map(|m| m.kind);
    let check = Check { a, visible, c };
    let stable_at_frame = check.stable(frame)?;
    let monotone_at_frame = check.monotone(frame)?;
    let limited_by = check.failing(frame)?;
    // The fewest substeps: doubling until every constraint holds, then bisection.
    let substeps = if limited_by.is_empty() {
        Some(1)
    } else {
        let mut hi = 2u64;
        let found = loop {
            crate::cancel::check()?;
            if check.failing(frame / hi as f64)?.is_empty() {
                break true;
            }
            if hi >= MAX_SUBSTEPS {
                break false;
            }
            hi = (hi * 2).min(MAX_SUBSTEPS);
        };
        if found {
            let mut lo = hi / 2;
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if check.failing(frame / mid as f64)?.is_empty() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            Some(hi)
        } else {
            None
        }
    };
    // Cost per step, counted in a short run at the substep.
    let (mut evals, mut solves, mut factorizations) = (None, None, 0);
    let (mut loss, mut period, mut gravity_error) = (None, None, None);
    if let Some(n) = substeps {
        let h = frame / n as f64;
        let steps = 8;
        let r = run(method, eq, &RunPlan::new(h, steps))?;
        let counts = r.counts;
        factorizations = counts.factorizations;
        let start = method.start_force_evals();
        evals = Some((counts.force_evals.saturating_sub(start)) / steps * n);
        solves = Some(counts.linear_solves / steps * n);
        if let Some(mode) = &check.visible
            && let Some((l, p)) = visible_figures(method, mode, h)?
        {
            loss = Some(l);
            period = Some(p);
        }
        if let Some(g) = c.gravity {
            let fall = crate::equations::CONSTANT.with(&crate::equations::Params {
                g: Some(g),
                x0: Some(0.0),
                v0: Some(0.0),
                ..Default::default()
            })?;
            let steps = (1.0 / h).round().max(1.0) as u64;
            let r = run(method, &fall, &RunPlan::new(1.0 / steps as f64, steps))?;
            gravity_error = Some(r.error_x);
        }
    }
    let spring = crate::equations::SPRING.default_equation()?;
    let crit = Analyzer::new(method, &spring).stability(false)?;
    let k_max = match crit.kind {
        LimitKind::Conditional => crit.scaled.map(|s| (s / k_max_dt).powi(2)),
        LimitKind::Unconditional => Some(f64::INFINITY),
        LimitKind::Never => Some(0.0),
        LimitKind::NotApplicable => None,
    };
    Ok(MethodAdvice {
        method: method.name.clone(),
        stable_at_frame,
        monotone_at_frame,
        substeps_per_frame: substeps,
        max_substep: substeps.map(|n| frame / n as f64),
        limited_by,
        force_evals_per_frame: evals,
        linear_solves_per_frame: solves,
        factorizations,
        amplitude_loss_per_second: loss,
        period_error: period,
        gravity_error,
        k_max,
        meets: substeps.is_some(),
        timing: None,
    })
}

/// Time a method's frame of `substeps` steps of `h` on the scene (see [`FrameTiming`]).
fn time_frame(method: &Method, eq: &AnyEquation, h: f64, substeps: u64) -> Result<FrameTiming> {
    let fixed = time_run(method, eq, h, 1)?;
    // The steps must take TIMED_STEPS_S, and at least the fixed costs, beyond the one-step run.
    let want = TIMED_STEPS_S.max(fixed.median_s);
    // Enough steps (from 2) that one run takes that long: each try multiplies the steps by
    // what the last one says is missing (with a margin), by 2 to 64.
    let mut steps = 2u64;
    loop {
        crate::cancel::check()?;
        let plan = RunPlan {
            samples: 1,
            ..RunPlan::new(h, steps)
        };
        let r = run(method, eq, &plan)?;
        if r.failure.is_some() {
            return Ok(FrameTiming::NONE);
        }
        let beyond = r.wall_s - fixed.median_s;
        if beyond >= want || steps >= MAX_TIMED_STEPS {
            break;
        }
        let factor = if beyond > 0.0 {
            (1.25 * want / beyond).clamp(2.0, 64.0)
        } else {
            2.0
        };
        steps = ((steps as f64 * factor).ceil() as u64).min(MAX_TIMED_STEPS);
    }
    // Timed; a median under 3/4 of that beyond the fixed run (the machine was busy while the
    // steps were chosen: a run is only ever slowed by what else it does) doubles the steps and
    // times them again.
    let timed = loop {
        let t = time_run(method, eq, h, steps)?;
        if t.median_s - fixed.median_s >= 0.75 * want || steps >= MAX_TIMED_STEPS {
            break t;
        }
        steps = (steps * 2).min(MAX_TIMED_STEPS);
    };
    let per_step = if timed.median_s > fixed.median_s {
        (timed.median_s - fixed.median_s) / (steps - 1) as f64
    } else {
        timed.median_s / steps as f64
    };
    Ok(FrameTiming {
        time_per_frame: Some(per_step * substeps as f64),
        timed_steps: Some(steps),
    })
}

/// Advise every method on a scene, without timings: `cheapest` by the counts.
pub fn advise(
    methods: &[Method],
    eq: &AnyEquation,
    c: Constraints,
    k_max_dt: Option<f64>,
) -> Result<AdviceReport> {
    advise_with(methods, eq, c, k_max_dt, AdviseOptions::COUNTS)
}

/// Advise every method on a scene; with `opts.timings`, each method that meets every
/// constraint is then timed at its substep, alone on this thread, one method after another.
pub fn advise_with(
    methods: &[Method],
    eq: &AnyEquation,
    c: Constraints,
    k_max_dt: Option<f64>,
    opts: AdviseOptions,
) -> Result<AdviceReport> {
    if !(c.fps.is_finite() && c.fps > 0.0) {
        return Err(Error::invalid("--fps", c.fps, "a finite frame rate > 0"));
    }
    if !eq.is_linear() {
        return Err(Error::invalid(
            "--equation",
            eq.name(),
            "a linear scene (advise reads the one-step maps of its modes)",
        ));
    }
    let frame = 1.0 / c.fps;
    let kdt = k_max_dt.unwrap_or(frame);
    let mut out = methods
        .par_iter()
        .map(|m| advise_one(m, eq, frame, &c, kdt))
        .collect::<Result<Vec<_>>>()?;
    if opts.timings {
        for (m, row) in methods.iter().zip(out.iter_mut()) {
            row.timing = Some(match row.substeps_per_frame {
                Some(n) => time_frame(m, eq, frame / n as f64, n)?,
                None => FrameTiming::NONE,
            });
        }
    }
    let cost = if opts.timings {
        opts.cost
    } else {
        CostMeasure::Evals
    };
    let meeting = out.iter().filter(|m| m.meets);
    let cheapest = match cost {
        CostMeasure::Evals => meeting.min_by_key(|m| m.evals_and_solves().unwrap_or(u64::MAX)),
        CostMeasure::Time => meeting
            .filter_map(|m| m.time_per_frame().map(|t| (m, t)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(m, _)| m),
    }
    .map(|m| m.method.clone());
    let a = Analyzer::new(&methods[0], eq);
    let visible_mode = a
        .modes()
        .iter()
        .filter(|m| m.kind.oscillates())
        .min_by(|p, q| {
            let w =
                |m: &crate::equations::Mode| m.kind.oscillation().map_or(f64::INFINITY, |o| o.0);
            w(p).total_cmp(&w(q))
        })
        .map(|m| m.label.clone());
    Ok(AdviceReport {
        teq: crate::VERSION,
        equation: eq.summary(),
        constraints: c,
        frame_dt: frame,
        visible_mode,
        methods: out,
        cost: opts.timings.then_some(cost),
        cheapest,
    })
}
