//! `teq table`: the notes' summary (cs533d slides 16, 17, 22, 24, 25, 27) rebuilt by
//! measurement. For each method, the three test equations of slide 15 with the numbers behind
//! each verdict, and the verdict derived from them by the notes' own criteria:
//! - constant acceleration `a = g`: `great` when x converges at order >= 2 or is exact, `bad`
//!   when first order;
//! - spring `a = -K x`: `very bad` when unstable for every dt, `ok` when stable (conditionally
//!   or not) but damping the oscillation, `good` when conditionally stable without damping,
//!   `great` when unconditionally stable without damping;
//! - damping `a = -D v`: `ok` when conditionally monotone and conditionally stable, `good`
//!   when unconditionally stable but only conditionally monotone, `great` when
//!   unconditionally monotone (and `bad` when never stable).

use rayon::prelude::*;
use serde::Serialize;

use super::limits::{Analyzer, LimitKind};
use super::order::{FitKind, order_one, step_counts};
use crate::equations::AnyEquation;
use crate::error::Result;
use crate::num::field as num;

/// A verdict word of the notes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    #[serde(rename = "great")]
    Great,
    #[serde(rename = "good")]
    Good,
    #[serde(rename = "ok")]
    Ok,
    #[serde(rename = "bad")]
    Bad,
    #[serde(rename = "very bad")]
    VeryBad,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Great => "great",
            Verdict::Good => "good",
            Verdict::Ok => "ok",
            Verdict::Bad => "bad",
            Verdict::VeryBad => "very bad",
        }
    }
}

/// A damping ratio below this at every probed step counts as "no damping" (rounding only).
pub const NO_DAMPING: f64 = 1e-10;
/// Scaled steps at which the spring's numerical damping is probed (where stable).
pub const DAMPING_PROBES: [f64; 2] = [0.1, 1.0];

#[derive(Clone, Debug, Serialize)]
pub struct ConstantCell {
    pub verdict: Verdict,
    /// Observed order of x on `a = g`; null when exact.
    #[serde(serialize_with = "num::opt")]
    pub order_x: Option<f64>,
    pub exact_x: bool,
    /// A constant error that does not fall with dt (a tableau's rounded coefficients): x is
    /// exact up to it.
    #[serde(serialize_with = "num::opt")]
    pub floor_x: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SpringCell {
    pub verdict: Verdict,
    pub stability: LimitKind,
    #[serde(serialize_with = "num::opt")]
    pub stability_scaled: Option<f64>,
    /// Largest numerical damping ratio over the probed steps where the method is stable.
    #[serde(serialize_with = "num::opt")]
    pub damping_ratio: Option<f64>,
    pub damps: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct DampingCell {
    pub verdict: Verdict,
    pub stability: LimitKind,
    #[serde(serialize_with = "num::opt")]
    pub stability_scaled: Option<f64>,
    pub monotonicity: LimitKind,
    #[serde(serialize_with = "num::opt")]
    pub monotonicity_scaled: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct TableRow {
    pub method: String,
    pub constant: ConstantCell,
    pub spring: SpringCell,
    pub damping: DampingCell,
}

#[derive(Clone, Debug, Serialize)]
pub struct SummaryTable {
    pub teq: &'static str,
    /// The command line that made the report (after `teq`), so that `teq check --baseline`
    /// can measure it again.
    pub command: Vec<String>,
    /// The three test equations as run: `a = g` (g = -9.81), `a = -K x` (K = 1),
    /// `a = -D v` (D = 1).
    pub equations: Vec<String>,
    pub rows: Vec<TableRow>,
}

fn constant_cell(m: &crate::methods::Method, eq: &AnyEquation) -> Result<ConstantCell> {
    let t = 10.0;
    let r = order_one(m, eq, t, &step_counts(t, 1e-3, 0.5, 10)?)?;
    let (order, exact) = (r.x.order, r.x.exact);
    let floor = (r.x.kind == FitKind::Floor).then_some(r.x.floor).flatten();
    let verdict = if exact || floor.is_some() || order.is_some_and(|p| p >= 1.8) {
        Verdict::Great
    } else {
        Verdict::Bad
    };
    Ok(ConstantCell {
        verdict,
        order_x: order,
        exact_x: exact,
        floor_x: floor,
    })
}

fn spring_cell(m: &crate::methods::Method, eq: &AnyEquation) -> Result<SpringCell> {
    let a = Analyzer::new(m, eq);
    let stab = a.stability(false)?;
    let mut xi: Option<f64> = None;
    for s in DAMPING_PROBES {
        if let Some(map) = a.mode_map(0, s)?
            && map.is_stable()
            && let Some(r) = map.damping_ratio()
        {
            xi = Some(xi.map_or(r, |x: f64| x.max(r)));
        }
    }
    let damps = xi.is_some_and(|x| x > NO_DAMPING);
    let verdict = match stab.kind {
        LimitKind::Never | LimitKind::NotApplicable => Verdict::VeryBad,
        _ if damps => Verdict::Ok,
        LimitKind::Conditional => Verdict::Good,
        LimitKind::Unconditional => Verdict::Great,
    };
    Ok(SpringCell {
        verdict,
        stability: stab.kind,
        stability_scaled: stab.scaled,
        damping_ratio: xi,
        damps,
    })
}

fn damping_cell(m: &crate::methods::Method, eq: &AnyEquation) -> Result<DampingCell> {
    let a = Analyzer::new(m, eq);
    let stab = a.stability(false)?;
    let mono = a
        .monotonicity(false, None)?
        .expect("damping has a monotone component");
    let verdict = match (stab.kind, mono.kind) {
        (_, LimitKind::Unconditional) => Verdict::Great,
        (LimitKind::Unconditional, _) => Verdict::Good,
        (LimitKind::Conditional, LimitKind::Conditional) => Verdict::Ok,
        _ => Verdict::Bad,
    };
    Ok(DampingCell {
        verdict,
        stability: stab.kind,
        stability_scaled: stab.scaled,
        monotonicity: mono.kind,
        monotonicity_scaled: mono.scaled,
    })
}

/// Build the summary for these methods.
pub fn summary(methods: &[crate::methods::Method]) -> Result<SummaryTable> {
    let constant = crate::equations::CONSTANT.default_equation()?;
    let spring = crate::equations::SPRING.default_equation()?;
    let damping = crate::equations::DAMPING.default_equation()?;
    for m in methods {
        m.applies_to(&spring)?;
    }
    let rows = methods
        .par_iter()
        .map(|m| {
            Ok(TableRow {
                method: m.name.clone(),
                constant: constant_cell(m, &constant)?,
                spring: spring_cell(m, &spring)?,
                damping: damping_cell(m, &damping)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(SummaryTable {
        teq: crate::VERSION,
        command: Vec::new(), // cli records the command line that asked for the report
        equations: [constant, spring, damping]
            .iter()
            .map(|e| e.describe())
            .collect(),
        rows,
    })
}
/// Estimated work of `teq table` for `method`: the stability and monotonicity scans of the
/// spring and the damping equation (one mode each) and the order study of `a = g`.
pub fn table_work(method: &crate::methods::Method) -> Result<f64> {
    let constant = crate::equations::CONSTANT.default_equation()?;
    let spring = crate::equations::SPRING.default_equation()?;
    let counts = step_counts(10.0, 1e-3, 0.5, 10)?;
    let order: f64 = counts
        .iter()
        .map(|&n| super::budget::run_work(method, &constant, n))
        .sum();
    // The damping equation's scans probe as many maps as the spring's.
    Ok(order + 2.0 * super::limits::limits_work(method, &spring, false))
}
