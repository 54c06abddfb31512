//! One trajectory of one method on one equation: the monomorphized step loop and what it
//! measures along the way. [`run`] is the one place that opens a method and an equation into
//! concrete types; sweeps, orders, work-precision, figures and the simulated limits all call it
//! and read the same [`RunRecord`].

use std::time::Instant;

use serde::Serialize;

use crate::equations::{AnyEquation, Block, Equation, Monitor};
use crate::error::Result;
use crate::methods::{Counts, Method, StepError, Stepper};
use crate::{with_equation, with_stepper};

/// A state component beyond this multiple of the solution's own scale (or not finite) is a
/// blow-up: the run stops and reports "overflow at step N".
pub const OVERFLOW_RATIO: f64 = 1e150;

/// A state that has decayed below this fraction of the solution's scale is numerically zero:
/// it is flushed to exactly zero (the rest of the run would otherwise crawl through subnormal
/// numbers, and their signs are rounding), or the run stops there when the plan asks.
pub const DECAY_FLOOR: f64 = 1e-280;

/// A run that stops on decay stops once its amplitude has fallen to this fraction of the initial
/// one: rounding seeds every mode at 1e-16 of the amplitude, so a growing mode would have kept
/// it above this.
pub const DECAY_STOP: f64 = 1e-100;

/// A run whose amplitude rose this many times above the exact solution's largest grew
/// ([`RunRecord::grew_beyond_exact`]).
pub const GREW_RATIO: f64 = 1e6;

/// Amplitudes below this fraction of the initial one count at this fraction in the growth test
/// ([`RunRecord::amplitude_grew`]): a state decayed to rounding wanders there (a free mode's
/// velocity, which no method damps, takes a random walk of rounding errors of about
/// `1e-16 sqrt(n)`, and doubles between the first and last quarter of a run of decayed Backward
/// Euler steps), which is not growth. A mode that rounding seeds and the map amplifies still
/// shows once it has grown ten thousandfold; the one-step map judges smaller growth.
pub const GROWTH_FLOOR: f64 = 1e-12;

/// A monitored value counts as having a sign only when it exceeds this many rounding errors of
/// the step that produced it (see [`Equation::monitor_scale`]).
pub const SIGN_ROUNDING: f64 = 64.0;

pub use super::budget::DEFAULT_SAMPLES;

/// Steps between overflow checks; a blow-up inside a block is replayed step by step from the
/// block's start, so the reported step is exact.
const CHECK_EVERY: u64 = 256;

/// What to run and what to measure.
#[derive(Clone, Copy, Debug)]
pub struct RunPlan {
    pub dt: f64,
    pub steps: u64,
    /// Sample times asked for (errors, amplitude, recording): a sample every `steps / samples`
    /// steps, and at the final step.
    pub samples: u64,
    /// The steps between samples, when [`run`] has bounded the exact solution's work (None:
    /// from `samples`).
    pub stride: Option<u64>,
    /// Keep the observed trajectory at the sample times.
    pub record: bool,
    /// Stop once the amplitude has decayed to [`DECAY_STOP`] (a stability run needs no more).
    pub stop_on_decay: bool,
    /// Compare with the exact solution at the samples (false for a timed repeat, whose
    /// errors nobody reads: on a large system the exact solution over the horizon can cost
    /// more than the run).
    pub compare: bool,
}

impl RunPlan {
    pub fn new(dt: f64, steps: u64) -> Self {
        RunPlan {
            dt,
            steps,
            samples: DEFAULT_SAMPLES,
            stride: None,
            record: false,
            stop_on_decay: false,
            compare: true,
        }
    }
}

/// Why a run stopped before its last step. Serialized as `{"kind": "overflow", "step": 4}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Failure {
    /// A state component passed [`OVERFLOW_RATIO`] times the solution's scale or stopped being
    /// finite at this step.
    Overflow { step: u64 },
    /// The implicit stage solve failed at this step.
    Solver {
        step: u64,
        singular: bool,
        iterations: u32,
    },
}

/// Points of the trajectory kept for a plot: `t`, and the first component of the observed x
/// and v (first order: y in `x`, `v` empty).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Recording {
    pub t: Vec<f64>,
    pub x: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
}

/// What one run measured: every counter, for every report.
#[derive(Clone, Debug)]
pub struct RunRecord {
    pub dt: f64,
    pub steps: u64,
    /// Steps actually taken (less than `steps` after a failure or a decay stop).
    pub steps_taken: u64,
    pub failure: Option<Failure>,
    /// |x(T) - x_T| and |v(T) - v_T| (Euclidean over components); infinite after a blow-up.
    pub error_x: f64,
    pub error_v: Option<f64>,
    /// Largest error over the sample times.
    pub max_error_x: f64,
    pub max_error_v: Option<f64>,
    /// Largest size of the exact solution over the samples (the scale of the errors).
    pub scale: f64,
    /// The size of the exact state at the last sample, by component block (x, then v), and its
    /// amplitude (in the equation's norm): the reference for the round-off floor of an order
    /// fit.
    pub final_scale: (f64, f64, f64),
    /// `(A_num(t_n) / A_exact(t_n))^(1/n)` at the last finite sample, in the equation's
    /// amplitude norm.
    pub growth_per_step: Option<f64>,
    /// Largest `A_num(t_n) / A_num(0)` over the samples: the transient growth of the run.
    pub peak_growth: f64,
    /// Largest `A_exact(t_n) / A_exact(0)` over the same samples: the exact solution's own.
    pub exact_peak_growth: f64,
    /// Sign changes of the monitored component beyond rounding, counted at every step.
    pub sign_changes: Option<u64>,
    /// Mean of ln A_num over the samples of the first and of the last quarter of the run, each
    /// amplitude taken at least [`GROWTH_FLOOR`] times the initial one.
    pub log_amplitude_quarters: (f64, f64),
    /// The step at which the state had decayed to [`DECAY_FLOOR`] and was flushed to zero.
    pub flushed_at: Option<u64>,
    pub counts: Counts,
    /// Seconds of the step loop: the run's own steps and bookkeeping, without the time spent
    /// evaluating the exact solution at the samples (on a large system the action of the
    /// exponential costs tens of products a sample, which is not the method's).
    pub wall_s: f64,
    pub recording: Option<Recording>,
}

impl RunRecord {
    /// Whether the run's amplitude rose more than [`GREW_RATIO`] times above the exact
    /// solution's largest (both relative to the start): a run whose one-step map is stable can
    /// still be ruined by f64 rounding (the trapezoidal rule at dt = 1e30 on a unit spring
    /// rounds its stage to an error of `u s^2` each step: 8.9e130 after three steps) or by its
    /// map's own transient growth.
    pub fn grew_beyond_exact(&self) -> bool {
        self.peak_growth > GREW_RATIO * self.exact_peak_growth.max(1.0)
    }

    pub fn t_end(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Trajectory test of growth: the mean log-amplitude of the last quarter of the run
    /// exceeds that of the first quarter by more than ln 2. A bounded orbit, however
    /// eccentric, has equal means; a defective unit eigenvalue (linear growth) or any
    /// exponential growth does not.
    /// A run whose state decayed to [`DECAY_FLOOR`] did not grow.
    pub fn amplitude_grew(&self) -> bool {
        self.failure.is_some()
            || (self.flushed_at.is_none()
                && self.log_amplitude_quarters.1 - self.log_amplitude_quarters.0
                    > std::f64::consts::LN_2)
    }
}

/// Euclidean norm of `a - b`, scaled by the largest entry first so that it neither overflows
/// nor underflows where the result is representable (a solution of size 1e200 has errors of
/// size 1e200, whose squares are not).
fn norm_diff(a: &[f64], b: &[f64]) -> f64 {
    scaled_norm(a.iter().zip(b).map(|(p, q)| p - q))
}

fn norm(a: &[f64]) -> f64 {
    scaled_norm(a.iter().copied())
}

fn scaled_norm(c: impl Iterator<Item = f64> + Clone) -> f64 {
    let m = c.clone().fold(
        0.0f64,
        |m, c| if c.is_nan() { f64::NAN } else { m.max(c.abs()) },
    );
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * c.map(|c| (c / m) * (c / m)).sum::<f64>().sqrt()
}

fn amax(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, c| m.max(c.abs()))
}

/// Run a method on an equation: the one dispatch from names to the monomorphized loop.
pub fn run(method: &Method, eq: &AnyEquation, plan: &RunPlan) -> Result<RunRecord> {
    let own = super::budget::run_work(method, eq, plan.steps);
    let plan = &RunPlan {
        stride: Some(super::budget::sample_stride(
            plan.steps,
            plan.dt,
            plan.samples,
            own,
            |i| eq.exact_work(i),
        )),
        ..*plan
    };
    with_equation!(eq, e => {
        let stepper = method.stepper::<_, f64>(e)?;
        let record = with_stepper!(stepper, s => integrate(e, &mut s, plan));
        super::budget::count_run(method, eq, record.steps_taken, &record.counts);
        crate::cancel::check()?;
        Ok(record)
    })
}

/// The monitored component of a state (0 without a monitor).
fn monitored(monitor: Option<Monitor>, x: &[f64], v: &[f64]) -> f64 {
    match monitor {
        Some(m) if m.block == Block::X => x[m.index],
        Some(m) => v[m.index],
        None => 0.0,
    }
}

/// Prepare the stepper for steps of `h` (a factorization) and start it from the initial
/// state; the failure of a preparation that cannot be done.
fn begin<E: Equation, S: Stepper<E, f64>>(
    eq: &E,
    stepper: &mut S,
    h: f64,
    (x0, v0): (&[f64], &[f64]),
    z: &mut S::State,
    counts: &mut Counts,
) -> Option<Failure> {
    if let Err(e) = stepper.prepare(eq, h, counts) {
        return Some(solver_failure(0, e));
    }
    stepper.start(eq, 0.0, x0, v0, z, counts);
    None
}

/// The exact solution at step `n` of a run, advanced from sample to sample (`t = n dt`); NaN
/// when the run does not compare with it.
struct Exact {
    x: Vec<f64>,
    v: Vec<f64>,
    n: u64,
    compare: bool,
}

impl Exact {
    fn new(x0: &[f64], v0: &[f64], compare: bool) -> Exact {
        Exact {
            x: x0.to_vec(),
            v: v0.to_vec(),
            n: 0,
            compare,
        }
    }

    /// Advance to step `n` of size `h`.
    fn advance<E: Equation>(&mut self, eq: &E, n: u64, h: f64) {
        if self.compare {
            eq.exact_advance(
                n as f64 * h,
                (n - self.n) as f64 * h,
                &mut self.x,
                &mut self.v,
            );
        } else {
            self.x.fill(f64::NAN);
            self.v.fill(f64::NAN);
        }
        self.n = n;
    }

    fn copy_to(&self, x: &mut [f64], v: &mut [f64]) {
        x.copy_from_slice(&self.x);
        v.copy_from_slice(&self.v);
    }
}

/// Sign bookkeeping of the monitored component.
#[derive(Clone, Copy, Debug, Default)]
struct Signs {
    last: f64,
    changes: u64,
}

/// Integrate from the equation's initial state with steps of size `plan.dt`, at times
/// `t_n = n dt`. Buffers are allocated before the loop; the loop itself allocates nothing.
pub fn integrate<E: Equation, S: Stepper<E, f64>>(
    eq: &E,
    stepper: &mut S,
    plan: &RunPlan,
) -> RunRecord {
    let (h, steps) = (plan.dt, plan.steps);
    let (nx, nv) = (eq.nx(), eq.nv());
    let first_order = nx == 0;
    let mut counts = Counts::default();
    let pair = || (vec![0.0; nx], vec![0.0; nv]);
    let ((mut x, mut v), (mut xe, mut ve)) = (pair(), pair());
    let ((mut xp, mut vp), (mut ck_xp, mut ck_vp)) = (pair(), pair());
    let mut z = stepper.new_state(eq);
    let mut checkpoint = z.clone();
    let monitor = eq.monitor();
    let stride = plan.stride.unwrap_or(steps / plan.samples.max(1)).max(1);
    // A stability probe (a run that stops on decay) reads only the run's own amplitude: it
    // leaves out an exact solution that is advanced (whose work grows with the horizon).
    let compare = plan.compare && !(plan.stop_on_decay && eq.exact_incremental());

    eq.initial(&mut xe, &mut ve);
    let a0 = eq.amplitude(&xe, &ve);
    let (overflow, floor) = bounds(eq, steps as f64 * h, &xe, &ve);
    let mut exact = Exact::new(&xe, &ve, compare);
    let mut out = RunRecord::start(plan, first_order, &xe, &ve, a0, counts);

    let timer = Instant::now();
    out.failure = begin(eq, stepper, h, (&xe, &ve), &mut z, &mut counts);
    if let Some(r) = out.recording.as_mut() {
        push(r, 0.0, first_order, &xe, &ve);
    }
    let mut signs = Signs {
        last: monitored(monitor, &xe, &ve).signum(),
        changes: 0,
    };
    xp.copy_from_slice(&xe);
    vp.copy_from_slice(&ve);
    let mut growth = Growth::default();
    let bad = |z: &S::State| z.as_ref().iter().any(|c| c.is_nan() || c.abs() > overflow);

    let mut n = 0u64;
    let mut exact_s = 0.0;
    'run: while n < steps && out.failure.is_none() {
        let next_sample = ((n / stride + 1) * stride).min(steps);
        while n < next_sample {
            if crate::cancel::requested() {
                break 'run;
            }
            let end = (n + CHECK_EVERY).min(next_sample);
            checkpoint.as_mut().copy_from_slice(z.as_ref());
            let (ck_counts, ck_signs) = (counts, signs);
            ck_xp.copy_from_slice(&xp);
            ck_vp.copy_from_slice(&vp);
            let mut replay = false;
            loop {
                let mut m = n;
                while m < end {
                    if let Err(e) = stepper.step(eq, m as f64 * h, &mut z, &mut counts) {
                        out.failure = Some(solver_failure(m + 1, e));
                        n = m;
                        break 'run;
                    }
                    m += 1;
                    if monitor.is_some() {
                        stepper.observe(&z, &mut x, &mut v);
                        let s = monitored(monitor, &x, &v);
                        // Below its rounding, or below the decay floor (subnormal numbers),
                        // a value has no sign.
                        let noise = (SIGN_ROUNDING * f64::EPSILON * eq.monitor_scale(h, &xp, &vp))
                            .max(floor);
                        signs.see(s, noise);
                        xp.copy_from_slice(&x);
                        vp.copy_from_slice(&v);
                    }
                    if replay && bad(&z) {
                        out.failure = Some(Failure::Overflow { step: m });
                        stepper.observe(&z, &mut x, &mut v);
                        if compare {
                            exact.copy_to(&mut xe, &mut ve);
                            growth.overflowed(eq, (exact.n, m), h, (&x, &v), (&mut xe, &mut ve));
                        }
                        n = m;
                        break 'run;
                    }
                }
                if !replay && bad(&z) {
                    // Replay the block one checked step at a time to find where it left.
                    z.as_mut().copy_from_slice(checkpoint.as_ref());
                    (counts, signs) = (ck_counts, ck_signs);
                    xp.copy_from_slice(&ck_xp);
                    vp.copy_from_slice(&ck_vp);
                    replay = true;
                    continue;
                }
                break;
            }
            n = end;
            if plan.stop_on_decay {
                stepper.observe(&z, &mut x, &mut v);
                if eq.amplitude(&x, &v) <= DECAY_STOP * a0 {
                    out.flushed_at = Some(n);
                    break 'run;
                }
            }
            out.flush(z.as_mut(), floor, n);
        }
        // A sample: errors against the exact solution at t_n = n h (its time is the exact
        // solution's, not the method's: left out of `wall_s`).
        stepper.observe(&z, &mut x, &mut v);
        let exact_start = Instant::now();
        exact.advance(eq, n, h);
        exact_s += exact_start.elapsed().as_secs_f64();
        exact.copy_to(&mut xe, &mut ve);
        out.sample(eq, &mut growth, n, a0, (&x, &v), (&xe, &ve));
    }
    out.wall_s = (timer.elapsed().as_secs_f64() - exact_s).max(0.0);
    let sign_changes = monitor.map(|_| signs.changes);
    out.finish(first_order, n, a0, &growth, sign_changes, counts);
    out
}

/// The run's bounds from the solution's own scale (its initial size and its size at the end
/// `t_end`): the overflow bound and the decay floor.
fn bounds<E: Equation>(eq: &E, t_end: f64, xe: &[f64], ve: &[f64]) -> (f64, f64) {
    let (nx, nv) = (eq.nx(), eq.nv());
    let mut scale = amax(xe).max(amax(ve));
    // An advanced exact solution would pay for the whole horizon here: its initial size is
    // the reference (the bounds are 1e150 and 1e-280 of it, far from any honest run).
    if !eq.exact_incremental() {
        let (mut xt, mut vt) = (vec![0.0; nx], vec![0.0; nv]);
        eq.exact(t_end, &mut xt, &mut vt);
        scale = scale.max(amax(&xt)).max(amax(&vt));
    }
    let reference = if scale.is_finite() && scale > 0.0 {
        scale
    } else {
        1.0
    };
    let overflow = (OVERFLOW_RATIO * reference).min(f64::MAX);
    let floor = DECAY_FLOOR * reference;
    (overflow, floor)
}

impl Signs {
    /// A value `s` of the monitored component: a change of sign unless it is below `noise`.
    fn see(&mut self, s: f64, noise: f64) {
        if s.abs() > noise {
            if self.last != 0.0 && s.signum() != self.last {
                self.changes += 1;
            }
            self.last = s.signum();
        }
    }
}

/// The amplitude's growth: the sums of its logarithm over the samples of the first and of the
/// last quarter of the run (and their counts), and its last log ratio to the exact solution's
/// amplitude with the step it was taken at.
#[derive(Default)]
struct Growth {
    q1: f64,
    q4: f64,
    n1: u64,
    n4: u64,
    last: Option<(u64, f64)>,
}

impl Growth {
    /// The state `x`, `v` overflowed at step `m`: its growth against the exact solution (into
    /// `xe`, `ve`, which hold the exact state at step `ns` of the last sample), if its amplitude
    /// is still finite and positive.
    fn overflowed<E: Equation>(
        &mut self,
        eq: &E,
        (ns, m): (u64, u64),
        h: f64,
        (x, v): (&[f64], &[f64]),
        (xe, ve): (&mut [f64], &mut [f64]),
    ) {
        let a = eq.amplitude(x, v);
        if a.is_finite() && a > 0.0 {
            eq.exact_advance(m as f64 * h, (m - ns) as f64 * h, xe, ve);
            self.last = Some((m, a.ln() - eq.amplitude(xe, ve).ln()));
        }
    }
}

impl RunRecord {
    /// The record before the first step, from the initial state `xe`, `ve` of amplitude `a0`.
    fn start(
        plan: &RunPlan,
        first_order: bool,
        xe: &[f64],
        ve: &[f64],
        a0: f64,
        counts: Counts,
    ) -> RunRecord {
        RunRecord {
            dt: plan.dt,
            steps: plan.steps,
            steps_taken: 0,
            failure: None,
            error_x: 0.0,
            error_v: (!first_order).then_some(0.0),
            max_error_x: 0.0,
            max_error_v: (!first_order).then_some(0.0),
            scale: norm(xe).max(norm(ve)),
            final_scale: (norm(xe), norm(ve), a0),
            growth_per_step: None,
            peak_growth: 1.0,
            exact_peak_growth: 1.0,
            sign_changes: None,
            log_amplitude_quarters: (0.0, 0.0),
            flushed_at: None,
            counts,
            wall_s: 0.0,
            recording: plan.record.then(Recording::default),
        }
    }

    /// A state `z` below the decay `floor` (but not zero) at step `n` is flushed to zero, once.
    fn flush(&mut self, z: &mut [f64], floor: f64, n: u64) {
        if amax(z) <= floor && self.flushed_at.is_none() && z.iter().any(|c| *c != 0.0) {
            self.flushed_at = Some(n);
            z.fill(0.0);
        }
    }

    /// A sample at step `n`: the errors of the observed `x`, `v` against the exact solution
    /// `xe`, `ve` at `t_n = n dt`, the scale, the amplitude's growth, and the recording.
    fn sample<E: Equation>(
        &mut self,
        eq: &E,
        growth: &mut Growth,
        n: u64,
        a0: f64,
        (x, v): (&[f64], &[f64]),
        (xe, ve): (&[f64], &[f64]),
    ) {
        let (h, steps, first_order) = (self.dt, self.steps, eq.nx() == 0);
        let out = self;
        let t = n as f64 * h;
        let (ex, ev) = if first_order {
            (norm_diff(v, ve), 0.0)
        } else {
            (norm_diff(x, xe), norm_diff(v, ve))
        };
        out.error_x = ex;
        out.max_error_x = out.max_error_x.max(ex);
        if !first_order {
            out.error_v = Some(ev);
            out.max_error_v = Some(out.max_error_v.unwrap_or(0.0).max(ev));
        }
        out.scale = out.scale.max(norm(xe)).max(norm(ve));
        let (a, ae) = (eq.amplitude(x, v), eq.amplitude(xe, ve));
        out.final_scale = (norm(xe), norm(ve), ae);
        if a0 > 0.0 && a.is_finite() {
            out.peak_growth = out.peak_growth.max(a / a0);
            if ae.is_finite() {
                out.exact_peak_growth = out.exact_peak_growth.max(ae / a0);
            }
        }
        let la = a.ln().max(-745.0);
        let la_floor = if a0.is_finite() {
            (a0 * GROWTH_FLOOR).ln().max(-745.0)
        } else {
            -745.0
        };
        if 4 * n <= steps {
            growth.q1 += la.max(la_floor);
            growth.n1 += 1;
        }
        if 4 * n > 3 * steps {
            growth.q4 += la.max(la_floor);
            growth.n4 += 1;
        }
        if ae > 0.0 && a.is_finite() && a > 0.0 {
            growth.last = Some((n, la - ae.ln()));
        }
        if let Some(r) = out.recording.as_mut() {
            push(r, t, first_order, x, v);
        }
    }

    /// The record after `n` steps: infinite errors after a failure, the growth per step, the
    /// sign changes of the monitored component and the work counts.
    fn finish(
        &mut self,
        first_order: bool,
        n: u64,
        a0: f64,
        growth: &Growth,
        sign_changes: Option<u64>,
        counts: Counts,
    ) {
        let out = self;
        out.steps_taken = n;
        if out.failure.is_some() {
            out.error_x = f64::INFINITY;
            out.max_error_x = f64::INFINITY;
            if !first_order {
                out.error_v = Some(f64::INFINITY);
                out.max_error_v = Some(f64::INFINITY);
            }
        }
        if a0 > 0.0 {
            out.growth_per_step = growth
                .last
                .filter(|(m, _)| *m > 0)
                .map(|(m, l)| (l / m as f64).exp());
        }
        out.sign_changes = sign_changes;
        out.log_amplitude_quarters = (
            growth.q1 / growth.n1.max(1) as f64,
            growth.q4 / growth.n4.max(1) as f64,
        );
        out.counts = counts;
    }
}

/// The first component of the state at `t` (what a trajectory figure draws; a large
/// system's whole states would fill the memory).
fn push(r: &mut Recording, t: f64, first_order: bool, x: &[f64], v: &[f64]) {
    let first = |c: &[f64]| c[..c.len().min(1)].to_vec();
    r.t.push(t);
    if first_order {
        r.x.push(first(v));
    } else {
        r.x.push(first(x));
        r.v.push(first(v));
    }
}

pub(crate) fn solver_failure(step: u64, e: StepError) -> Failure {
    match e {
        StepError::Singular => Failure::Solver {
            step,
            singular: true,
            iterations: 0,
        },
        StepError::NoConvergence { iterations } => Failure::Solver {
            step,
            singular: false,
            iterations,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::{norm, norm_diff};

    #[test]
    fn norms_do_not_overflow_or_underflow_where_the_result_is_finite() {
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b;
        assert!(close(norm(&[3e200, 4e200]), 5e200));
        assert!(close(norm(&[3e-200, 4e-200]), 5e-200));
        assert!(close(norm_diff(&[1e300], &[-1e300]), 2e300));
        assert_eq!(norm(&[0.0, 0.0]), 0.0);
        assert!(norm(&[f64::NAN, 1.0]).is_nan());
        assert_eq!(norm(&[f64::INFINITY, 1.0]), f64::INFINITY);
    }
}
