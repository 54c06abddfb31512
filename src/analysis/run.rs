//! One trajectory of one method on one equation: the monomorphized step loop and what it
//! measures along the way.

use std::time::Instant;

use serde::Serialize;

use crate::equations::{Block, Equation};
use crate::methods::{Counts, StepError, Stepper};

/// A state component beyond this magnitude (or not finite) is a blow-up: the run stops and
/// reports "overflow at step N".
pub const OVERFLOW: f64 = 1e150;

/// Monitored values smaller than this are treated as zero when counting sign changes: so far
/// below the initial size the arithmetic runs in subnormal numbers and has lost its relative
/// precision, so a sign there is rounding, not the method.
pub const SIGN_FLOOR: f64 = 1e-250;

/// Fewest times at which the error against the exact solution is sampled (every step when
/// the run is shorter).
pub const MIN_SAMPLES: u64 = 1000;

/// Why a run stopped before its last step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Failure {
    /// A state component passed [`OVERFLOW`] or stopped being finite at this step.
    Overflow { step: u64 },
    /// The implicit stage solve failed at this step.
    Solver {
        step: u64,
        singular: bool,
        iterations: u32,
    },
}

/// Points of the trajectory kept for a plot: `t`, and the observed x and v (first-order: y in
/// `x`, `v` empty).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Recording {
    pub t: Vec<f64>,
    pub x: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
}

/// What one run measured.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    pub steps: u64,
    /// Steps actually taken (less than `steps` after a failure).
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
    /// `(A_num(t_n) / A_exact(t_n))^(1/n)` at the last finite sample, in the equation's
    /// amplitude norm.
    pub growth_per_step: Option<f64>,
    /// Sign changes of the monitored component, counted at every step.
    pub sign_changes: Option<u64>,
    /// Mean of ln A_num over the samples of the first and of the last quarter of the run.
    pub log_amplitude_quarters: (f64, f64),
    pub counts: Counts,
    pub wall_s: f64,
}

fn norm_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q) * (p - q))
        .sum::<f64>()
        .sqrt()
}

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|p| p * p).sum::<f64>().sqrt()
}

/// Integrate `steps` steps of size `h` from the equation's initial state, at times
/// `t_n = n h`. Buffers are allocated before the loop; the loop itself allocates nothing.
pub fn integrate<E: Equation, S: Stepper>(
    eq: &E,
    stepper: &mut S,
    h: f64,
    steps: u64,
    mut record: Option<&mut Recording>,
) -> RunOutcome {
    let (nx, nv) = (eq.dim_x(), eq.dim_v());
    let mut counts = Counts::default();
    let mut x = vec![0.0; nx];
    let mut v = vec![0.0; nv];
    let mut xe = vec![0.0; nx];
    let mut ve = vec![0.0; nv];
    let mut z = vec![0.0; stepper.state_len()];
    let first_order = nx == 0;
    let monitor = eq.monotone_component();
    let stride = (steps / MIN_SAMPLES).max(1);

    let mut out = RunOutcome {
        steps,
        steps_taken: 0,
        failure: None,
        error_x: 0.0,
        error_v: (!first_order).then_some(0.0),
        max_error_x: 0.0,
        max_error_v: (!first_order).then_some(0.0),
        scale: 0.0,
        growth_per_step: None,
        sign_changes: monitor.map(|_| 0),
        log_amplitude_quarters: (0.0, 0.0),
        counts,
        wall_s: 0.0,
    };

    eq.exact(0.0, &mut xe, &mut ve);
    let a0 = eq.amplitude(&xe, &ve);
    out.scale = norm(&xe).max(norm(&ve));
    let timer = Instant::now();
    if let Err(e) = stepper.prepare(eq, h, &mut counts) {
        out.failure = Some(solver_failure(0, e));
    } else {
        stepper.start(eq, 0.0, &xe, &ve, &mut z, &mut counts);
    }
    if let Some(r) = record.as_deref_mut() {
        push(r, 0.0, first_order, &xe, &ve);
    }
    let monitored = |x: &[f64], v: &[f64]| match monitor {
        Some(Block::X) => x[0],
        Some(Block::V) => v[0],
        None => 0.0,
    };
    let mut last_sign = monitored(&xe, &ve).signum();
    let mut sign_changes = 0u64;
    let (mut q1, mut q4, mut n1, mut n4) = (0.0, 0.0, 0u64, 0u64);
    let mut last_growth: Option<(u64, f64)> = None;

    let mut n = 0u64;
    'run: while n < steps && out.failure.is_none() {
        let chunk_end = (n + stride).min(steps);
        while n < chunk_end {
            let t = n as f64 * h;
            if let Err(e) = stepper.step(eq, t, &mut z, &mut counts) {
                out.failure = Some(solver_failure(n + 1, e));
                break 'run;
            }
            n += 1;
            if z.iter().any(|c| c.is_nan() || c.abs() > OVERFLOW) {
                out.failure = Some(Failure::Overflow { step: n });
                stepper.observe(&z, &mut x, &mut v);
                let a = eq.amplitude(&x, &v);
                if a.is_finite() && a > 0.0 {
                    eq.exact(n as f64 * h, &mut xe, &mut ve);
                    last_growth = Some((n, a.ln() - eq.amplitude(&xe, &ve).ln()));
                }
                break 'run;
            }
            if monitor.is_some() {
                stepper.observe(&z, &mut x, &mut v);
                let s = monitored(&x, &v);
                if s.abs() > SIGN_FLOOR {
                    if last_sign != 0.0 && s.signum() != last_sign {
                        sign_changes += 1;
                    }
                    last_sign = s.signum();
                }
            }
        }
        // A sample: errors against the exact solution at t_n = n h.
        let t = n as f64 * h;
        stepper.observe(&z, &mut x, &mut v);
        eq.exact(t, &mut xe, &mut ve);
        let (ex, ev) = if first_order {
            (norm_diff(&v, &ve), 0.0)
        } else {
            (norm_diff(&x, &xe), norm_diff(&v, &ve))
        };
        out.error_x = ex;
        out.max_error_x = out.max_error_x.max(ex);
        if !first_order {
            out.error_v = Some(ev);
            out.max_error_v = Some(out.max_error_v.unwrap_or(0.0).max(ev));
        }
        out.scale = out.scale.max(norm(&xe)).max(norm(&ve));
        let (a, ae) = (eq.amplitude(&x, &v), eq.amplitude(&xe, &ve));
        let la = a.ln().max(-745.0);
        if 4 * n <= steps {
            q1 += la;
            n1 += 1;
        }
        if 4 * n > 3 * steps {
            q4 += la;
            n4 += 1;
        }
        if ae > 0.0 && a.is_finite() {
            last_growth = Some((n, la - ae.ln()));
        }
        if let Some(r) = record.as_deref_mut() {
            push(r, t, first_order, &x, &v);
        }
    }
    out.wall_s = timer.elapsed().as_secs_f64();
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
        out.growth_per_step = last_growth
            .filter(|(m, _)| *m > 0)
            .map(|(m, l)| (l / m as f64).exp());
    }
    out.sign_changes = monitor.map(|_| sign_changes);
    out.log_amplitude_quarters = (q1 / n1.max(1) as f64, q4 / n4.max(1) as f64);
    out.counts = counts;
    out
}

fn push(r: &mut Recording, t: f64, first_order: bool, x: &[f64], v: &[f64]) {
    r.t.push(t);
    if first_order {
        r.x.push(v.to_vec());
    } else {
        r.x.push(x.to_vec());
        r.v.push(v.to_vec());
    }
}

fn solver_failure(step: u64, e: StepError) -> Failure {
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
