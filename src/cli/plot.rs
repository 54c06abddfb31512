//! `teq plot KIND`.
//!
//! The arguments become a validated plan before any numerics run: inputs that the kind does
//! not use are refused (not silently drawn on the same figure), and the work a figure asks for
//! is estimated and refused above a budget, so that no input makes a plot run for hours.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use super::{EquationArgs, MethodArgs, TimeArgs};
use crate::Error;
use crate::analysis::budget::Budget;
use crate::analysis::figures::{
    Change, Plane, Scene, amplification, region_extent, regions, scene_cells, trajectories,
};
use crate::analysis::order::{order, order_varied, step_counts};
use crate::analysis::work::{CostMeasure, ErrorMeasure, WorkOptions, work};
use crate::analysis::{Grid, Spacing, parse_range};
use crate::equations::AnyEquation;
use crate::methods::Method;
use crate::report::plot::{
    Figure, MAX_DECADES, PlotOptions, Window, check_size, fit_window, open, panel_aspect,
    write_figure,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// x(t) (and v(t) with --velocity) of each method at --dt against the exact solution.
    Trajectory,
    /// Error against dt on log-log axes, with slope triangles and fitted orders.
    Convergence,
    /// Measured order of x against a parameter varied by --vary (as `teq order --vary`), one
    /// curve per method, its classical and stage orders marked.
    OrderReduction,
    /// Spectral radius, damping ratio and period error against the scaled step.
    Amplification,
    /// Stability regions: the (dt sqrt(K), dt D) plane, or the complex plane with -e scalar.
    Region,
    /// Work-precision: error against wall time and against force evaluations (`teq work`),
    /// log-log, one curve per method, the Pareto front ringed.
    Work,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Trajectory => "trajectory",
            Kind::Convergence => "convergence",
            Kind::OrderReduction => "order-reduction",
            Kind::Amplification => "amplification",
            Kind::Region => "region",
            Kind::Work => "work",
        }
    }
}

/// Most cells (`--points` squared, times the methods) a region figure classifies.
pub const REGION_BUDGET: u64 = 5_000_000;
/// Most points (`--points` times the methods) of an amplification figure.
pub const AMPLIFICATION_BUDGET: u64 = 1_000_000;
/// Most step sizes of a convergence figure.
pub const CONVERGENCE_POINTS_MAX: usize = 1000;
/// Most steps (summed over the runs, times the degrees of freedom) of a trajectory or
/// convergence figure.
pub const STEP_BUDGET: u64 = 1_000_000_000;
/// Where region windows stop: scaled steps beyond say nothing a map can show.
pub const WINDOW_MAX: f64 = 1e4;
/// How far from the origin a fitted region window looks for the maps' boundaries.
pub const EXTENT_MAX: f64 = 1e3;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// What to draw.
    #[arg(value_enum)]
    pub kind: Kind,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub equation: EquationArgs,
    /// trajectory: the step (default scaled 0.5); convergence: MIN:MAX (default scaled
    /// 1e-3:0.3); amplification: the scaled range LO:HI (default 1e-2:1e2); work: MIN:MAX
    /// (default scaled 1e-3:0.5, as `teq work`). Ranges span at most 24 decades; the runs of a
    /// trajectory or convergence figure at most 1e9 steps (summed, times the degrees of
    /// freedom), of a work figure the budget of `teq work`. Not for region maps (see --window).
    #[arg(long = "dt", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// convergence: step sizes (default 14, at most 1000); amplification: points per curve
    /// (default 300; points x methods at most 1,000,000); region: cells per side (default 160;
    /// points^2 x methods at most 5,000,000); work: step sizes (default 12, at most 1000).
    /// Not for trajectories.
    #[arg(long)]
    pub points: Option<usize>,
    /// region: the part of the plane drawn, RE_MIN:RE_MAX,IM_MIN:IM_MAX of h lambda with -e
    /// scalar (e.g. -6:1,-3.5:3.5), else X_MIN:X_MAX,Y_MIN:Y_MAX of (dt sqrt(K), dt D), each
    /// from 0 (e.g. 0:4,0:4). Finite, MIN < MAX, within +-1e4 [default: fitted to the methods'
    /// regions; the complex plane with equal scales].
    #[arg(
        long,
        value_name = "X_MIN:X_MAX,Y_MIN:Y_MAX",
        allow_hyphen_values = true
    )]
    pub window: Option<String>,
    #[command(flatten)]
    pub time: TimeArgs,
    /// trajectory: also draw v(t) (second-order equations).
    #[arg(long)]
    pub velocity: bool,
    /// work: one panel, error against this cost [default: both panels, wall time and force
    /// evaluations; evals with --no-timings].
    #[arg(long, value_enum)]
    pub cost: Option<CostMeasure>,
    /// work: which error a run is judged by [default: max, as `teq work`].
    #[arg(long, value_enum)]
    pub error: Option<ErrorMeasure>,
    /// work: time nothing and draw error against force evaluations only, so that the same
    /// inputs give the same figure byte for byte.
    #[arg(long)]
    pub no_timings: bool,
    /// work: the budget of `teq work` in step-evaluations (`inf` lifts it); the other figures
    /// have fixed budgets [default: 3e10].
    #[arg(long = "max-steps", value_name = "N")]
    pub max_steps: Option<f64>,
    /// Output file: FILE.png or FILE.svg.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
    /// Width in pixels (100 to 10000); text and lines scale with the figure.
    #[arg(long, default_value_t = 1600)]
    pub width: u32,
    /// region of a system: its modes are drawn at the frame step 1/F [default: 60, the step
    /// of `teq advise`]; --dt DT gives the step instead.
    #[arg(long, value_name = "F")]
    pub fps: Option<f64>,
    /// order-reduction: the parameter varied, NAME=A:B[:N] as `teq order --vary` (required).
    #[arg(long, value_name = "NAME=A:B[:N]", allow_hyphen_values = true)]
    pub vary: Option<String>,
    /// Height in pixels (100 to 10000).
    #[arg(long, default_value_t = 1000)]
    pub height: u32,
    /// Title (default: the equation and its parameters).
    #[arg(long)]
    pub title: Option<String>,
}

fn single(s: &str) -> crate::Result<f64> {
    let (a, b) = parse_range(s)?;
    if a != b || !(a.is_finite() && a > 0.0) {
        return Err(Error::invalid(
            "--dt",
            s,
            "one finite step > 0 for a trajectory",
        ));
    }
    Ok(a)
}

/// A log-axis range of `--dt`: valid, and at most [`MAX_DECADES`] wide.
/// A swept figure's step range (`--dt MIN:MAX`, else from 1e-3 to `default_max` of the
/// equation's own scale) and its number of step sizes (`--points`, else `default_points`, at
/// most [`CONVERGENCE_POINTS_MAX`]).
fn step_sizes(
    a: &PlotArgs,
    equation: &AnyEquation,
    what: &str,
    default_max: f64,
    default_points: usize,
) -> crate::Result<(f64, f64, usize)> {
    let (min, max) = match &a.dt {
        Some(s) => log_range(s, what)?,
        None => super::default_dt_range(equation, 1e-3, default_max)?,
    };
    let points = a.points.unwrap_or(default_points);
    if points > CONVERGENCE_POINTS_MAX {
        return Err(Error::invalid(
            "--points",
            points,
            format!("at most {CONVERGENCE_POINTS_MAX} step sizes"),
        ));
    }
    Ok((min, max, points))
}

fn log_range(s: &str, what: &str) -> crate::Result<(f64, f64)> {
    let (lo, hi) = parse_range(s)?;
    crate::analysis::check_range(lo, hi)?;
    let decades = hi.log10() - lo.log10();
    if decades > MAX_DECADES {
        return Err(Error::invalid(
            "--dt",
            s,
            format!(
                "{what} spans at most {MAX_DECADES} decades (this one spans {decades:.0}), e.g. 1e-2:1e2"
            ),
        ));
    }
    Ok((lo, hi))
}

/// The plane of a region map: the complex plane of h lambda or the (dt sqrt(K), dt D) plane,
/// as the equation's description gives it; an equation without one is refused.
pub fn region_plane(equation: &str) -> crate::Result<Plane> {
    use crate::equations::RegionPlane;
    let plane = crate::equations::lookup(&equation.to_ascii_lowercase()).and_then(|d| d.plane);
    match plane {
        Some(RegionPlane::Complex) => Ok(Plane::Complex),
        Some(RegionPlane::SecondOrder) => Ok(Plane::SecondOrder),
        None => {
            let with = |p: RegionPlane| {
                crate::equations::EQUATIONS
                    .iter()
                    .filter(|d| d.plane == Some(p))
                    .map(|d| d.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            Err(Error::invalid(
                "--equation",
                equation,
                format!(
                    "a region map is of a linear test equation: {} (the complex plane of h \
                     lambda) or {} (the (dt sqrt(K), dt D) plane)",
                    with(RegionPlane::Complex),
                    with(RegionPlane::SecondOrder)
                ),
            ))
        }
    }
}

/// Parse `--window`: `X_MIN:X_MAX,Y_MIN:Y_MAX`, finite, MIN < MAX, within [`WINDOW_MAX`]; from 0
/// in the second-order plane.
pub fn parse_window(s: &str, plane: Plane) -> crate::Result<Window> {
    let syntax = match plane {
        Plane::Complex => "RE_MIN:RE_MAX,IM_MIN:IM_MAX of h lambda, e.g. -6:1,-3.5:3.5",
        Plane::SecondOrder => "X_MIN:X_MAX,Y_MIN:Y_MAX of (dt sqrt(K), dt D), e.g. 0:4,0:4",
    };
    let bad = |why: String| Error::invalid("--window", s, format!("{why}; expected {syntax}"));
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| bad("two ranges separated by a comma".into()))?;
    let range = |r: &str, axis: &str| -> crate::Result<(f64, f64)> {
        let (lo, hi) = r
            .split_once(':')
            .ok_or_else(|| bad(format!("the {axis} range '{r}' is not MIN:MAX")))?;
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("'{}' is not a finite number", v.trim())))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        if lo.abs() > WINDOW_MAX || hi.abs() > WINDOW_MAX {
            return Err(bad(format!("the {axis} range lies within ±{WINDOW_MAX}")));
        }
        if hi - lo < 1e-6 * lo.abs().max(hi.abs()).max(1.0) {
            return Err(bad(format!("the {axis} range needs MIN < MAX")));
        }
        if plane == Plane::SecondOrder && lo < 0.0 {
            return Err(bad(format!(
                "the {axis} range starts at 0 or above (dt sqrt(K) and dt D are not negative)"
            )));
        }
        Ok((lo, hi))
    };
    Ok(Window {
        x: range(a, "first")?,
        y: range(b, "second")?,
    })
}

/// Refuse the inputs a kind does not use: each named with its value and what the kind takes.
fn refuse_ignored(a: &PlotArgs) -> crate::Result<()> {
    let e = &a.equation;
    // Every equation flag, given or not, by its long name.
    let longs: Vec<String> = crate::equations::flags().iter().map(|f| f.long()).collect();
    let params: Vec<(&str, Option<String>)> = crate::equations::flags()
        .iter()
        .zip(&longs)
        .map(|(f, long)| (long.as_str(), e.get(f.name).map(|v| v.to_string())))
        .collect();
    let states: Vec<(&str, Option<String>)> = crate::equations::flags()
        .iter()
        .zip(&longs)
        .filter(|(f, _)| f.kind == crate::equations::Kind::State)
        .map(|(f, long)| (long.as_str(), e.get(f.name).map(|v| v.to_string())))
        .collect();
    let time: Vec<(&str, Option<String>)> = vec![
        ("--t-end", a.time.t_end.map(|v| v.to_string())),
        ("--periods", a.time.periods.map(|v| v.to_string())),
    ];
    let velocity = ("--velocity", a.velocity.then(|| "true".to_string()));
    let window = ("--window", a.window.clone());
    let work_only: Vec<(&str, Option<String>)> = vec![
        ("--cost", a.cost.map(|c| cost_name(c).to_string())),
        (
            "--error",
            a.error.map(|e| {
                match e {
                    ErrorMeasure::Final => "final",
                    ErrorMeasure::Max => "max",
                }
                .to_string()
            }),
        ),
        ("--no-timings", a.no_timings.then(|| "true".to_string())),
        ("--max-steps", a.max_steps.map(|m| m.to_string())),
    ];
    let points = ("--points", a.points.map(|p| p.to_string()));
    let dt = ("--dt", a.dt.clone());
    let vary = ("--vary", a.vary.clone());
    let fps = ("--fps", a.fps.map(|f| f.to_string()));
    let kind = a.kind.name();
    let (refused, why): (Vec<(&str, Option<String>)>, String) = match a.kind {
        Kind::Trajectory => (
            [vec![points, window, vary, fps.clone()], work_only].concat(),
            "a trajectory takes --dt (one step), --t-end or --periods, --velocity and the \
             equation's parameters"
                .into(),
        ),
        Kind::Convergence => (
            [vec![velocity, window, vary, fps.clone()], work_only].concat(),
            "a convergence figure takes --dt MIN:MAX, --points, --t-end or --periods and the \
             equation's parameters"
                .into(),
        ),
        Kind::OrderReduction => (
            [vec![velocity, window, fps.clone()], work_only].concat(),
            "an order-reduction figure takes --vary NAME=A:B[:N], --dt MIN:MAX, --points, \
             --t-end or --periods and the equation's other parameters"
                .into(),
        ),
        Kind::Amplification => (
            [
                vec![velocity, window, vary.clone(), fps.clone()],
                time,
                work_only,
            ]
            .concat()
            .into_iter()
            .chain(states)
            .collect(),
            "an amplification figure is of the one-step map over scaled steps: it takes --dt \
             LO:HI, --points and the equation's coefficients, not a start or an end"
                .into(),
        ),
        Kind::Region if scene_equation(&e.equation) => (
            [vec![velocity, vary.clone()], time, work_only].concat(),
            "a region map of a system takes its matrices, --dt DT or --fps F (the step its \
             modes are drawn at), --points and --window"
                .into(),
        ),
        Kind::Region => (
            [
                vec![dt, velocity, vary.clone(), fps],
                time,
                params,
                work_only,
            ]
            .concat(),
            "a region map covers every step and every coefficient of its plane: it takes \
             --points and --window"
                .into(),
        ),
        Kind::Work => (
            vec![velocity, window, vary, fps],
            "a work-precision figure takes --dt MIN:MAX, --points, --t-end or --periods, \
             --cost, --error, --no-timings, --max-steps and the equation's parameters"
                .into(),
        ),
    };
    for (flag, value) in refused {
        if let Some(v) = value {
            return Err(Error::invalid(
                flag,
                v,
                format!("'teq plot {kind}' does not use {flag}; {why}"),
            ));
        }
    }
    Ok(())
}

fn cost_name(c: CostMeasure) -> &'static str {
    match c {
        CostMeasure::Time => "time",
        CostMeasure::Evals => "evals",
    }
}

fn over_budget(flag: &str, value: impl ToString, what: String) -> Error {
    Error::invalid(flag, value, what)
}

/// What every figure kind works from once the shared arguments are resolved: the equation, the
/// methods, and the sizes the budgets are counted in.
struct Plan {
    equation: AnyEquation,
    methods: Vec<Method>,
    /// The equation's rate, 1 when it has none: the scale of the default steps.
    rate: f64,
    n_methods: u64,
    dof: u64,
}

pub fn run(a: PlotArgs) -> anyhow::Result<ExitCode> {
    check_size(a.width, a.height)?;
    refuse_ignored(&a)?;
    if let Some(0 | 1) = a.points {
        return Err(Error::invalid("--points", a.points.unwrap_or(0), "at least 2").into());
    }
    let plane = match a.kind {
        Kind::Region => Some(region_plane(&a.equation.equation)?),
        _ => None,
    };
    let equation = a.equation.resolve()?;
    let methods = a.methods.resolve(Some(&equation))?;
    let opts = PlotOptions {
        width: a.width,
        height: a.height,
        title: a.title.clone(),
        custom: methods.iter().map(|m| m.source.is_some()).collect(),
    };
    let plan = Plan {
        rate: equation.rate().unwrap_or(1.0),
        n_methods: methods.len().max(1) as u64,
        dof: equation.dof().max(1) as u64,
        equation,
        methods,
    };
    // The file is opened (its folder checked) before anything is computed; nothing appears at
    // its name unless the figure is drawn whole.
    let (format, sink) = open(&a.output, &opts)?;
    let draw = |figure: &Figure| write_figure(figure, format, &opts, sink);
    match a.kind {
        Kind::Trajectory => trajectory_figure(&a, &plan, draw)?,
        Kind::Convergence => convergence_figure(&a, &plan, draw)?,
        Kind::OrderReduction => order_reduction_figure(&a, &plan, draw)?,
        Kind::Amplification => amplification_figure(&a, &plan, draw)?,
        Kind::Region => region_figure(&a, &plan, plane.expect("set for regions"), draw)?,
        Kind::Work => work_figure(&a, &plan, draw)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// `teq plot trajectory`: one step `--dt`, checked against the step budget.
fn trajectory_figure(
    a: &PlotArgs,
    p: &Plan,
    draw: impl FnOnce(&Figure) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let (equation, n_methods, dof) = (&p.equation, p.n_methods, p.dof);
    let dt = match &a.dt {
        Some(s) => single(s)?,
        None => 0.5 / p.rate,
    };
    let t_end = a.time.resolve(equation)?;
    if a.velocity && equation.is_first_order() {
        return Err(Error::invalid(
            "--velocity",
            "true",
            format!(
                "equation '{}' is first order: it has no velocity to draw",
                equation.name()
            ),
        )
        .into());
    }
    let steps = (t_end / dt).round().max(1.0);
    let work = steps * (n_methods * dof) as f64;
    if work.is_nan() || work > STEP_BUDGET as f64 {
        return Err(over_budget(
            "--dt",
            a.dt.clone().unwrap_or_else(|| dt.to_string()),
            format!(
                "T / dt = {steps:.3e} steps x {n_methods} methods x {dof} degrees of freedom \
                 = {work:.3e}, over the budget of {STEP_BUDGET:.0e}; raise --dt or lower \
                 --t-end/--periods"
            ),
        )
        .into());
    }
    let data = trajectories(&p.methods, equation, dt, t_end)?;
    draw(&Figure::Trajectory {
        data: &data,
        velocity: a.velocity,
    })
}

/// Refuse the order studies of a convergence or order-reduction figure above [`STEP_BUDGET`]:
/// the steps of `counts` for every method, degree of freedom and (order reduction) each of
/// `values` values of the varied parameter.
fn check_steps(
    p: &Plan,
    (min, max): (f64, f64),
    counts: &[u64],
    values: usize,
) -> crate::Result<()> {
    let (n_methods, dof) = (p.n_methods, p.dof);
    let steps: f64 = counts.iter().map(|&n| n as f64).sum();
    let work = steps * (n_methods * dof) as f64 * values as f64;
    if work <= STEP_BUDGET as f64 {
        return Ok(());
    }
    let (per_value, lower) = if values > 1 {
        (
            format!(" x {values} values"),
            "lower --t-end/--periods, --points or N",
        )
    } else {
        (String::new(), "lower --t-end/--periods or --points")
    };
    Err(over_budget(
        "--dt",
        format!("{}:{}", crate::num::Num(min), crate::num::Num(max)),
        format!(
            "{steps:.3e} steps over the step sizes x {n_methods} methods x {dof} degrees of \
             freedom{per_value} = {work:.3e}, over the budget of {STEP_BUDGET:.0e}; raise MIN, \
             {lower}"
        ),
    ))
}

/// `teq plot convergence`: a log range of steps, checked against the step budget.
fn convergence_figure(
    a: &PlotArgs,
    p: &Plan,
    draw: impl FnOnce(&Figure) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let equation = &p.equation;
    let t_end = a.time.resolve(equation)?;
    let (min, max, points) = step_sizes(a, equation, "a convergence figure's step range", 0.3, 14)?;
    let counts = step_counts(t_end, min, max, points)?;
    check_steps(p, (min, max), &counts, 1)?;
    let report = order(&p.methods, equation, t_end, &counts)?;
    draw(&Figure::Convergence(&report))
}

/// `teq plot order-reduction`: the convergence study of each value of `--vary`, on the
/// steps of the first value, checked against the step budget summed over the values.
fn order_reduction_figure(
    a: &PlotArgs,
    p: &Plan,
    draw: impl FnOnce(&Figure) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let Some(spec) = &a.vary else {
        return Err(Error::invalid(
            "--vary",
            "(none)",
            "'teq plot order-reduction' needs the parameter to vary, NAME=A:B[:N], e.g. \
             --vary lambda=-1:-1e8",
        )
        .into());
    };
    let vary = super::order::Vary::resolve(spec, &a.equation)?;
    let first = vary.equations.first().unwrap_or(&p.equation);
    let t_end = a.time.resolve(first)?;
    let (min, max, points) =
        step_sizes(a, first, "an order-reduction figure's step range", 0.3, 14)?;
    let counts = step_counts(t_end, min, max, points)?;
    check_steps(p, (min, max), &counts, vary.values.len())?;
    let report = order_varied(
        &p.methods,
        vary.name,
        &vary.values,
        &vary.equations,
        t_end,
        &counts,
    )?;
    draw(&Figure::OrderReduction(&report))
}

/// `teq plot amplification`: a scaled range on an oscillating equation, within its point budget.
fn amplification_figure(
    a: &PlotArgs,
    p: &Plan,
    draw: impl FnOnce(&Figure) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let (equation, n_methods) = (&p.equation, p.n_methods);
    let (lo, hi) = match &a.dt {
        Some(s) => log_range(s, "an amplification figure's scaled range")?,
        None => (1e-2, 1e2),
    };
    if equation.period().is_none() {
        return Err(Error::invalid(
            "--equation",
            equation.name(),
            "an oscillating equation (spring, or an underdamped oscillator) for an amplification plot",
        )
        .into());
    }
    let points = a.points.unwrap_or(300);
    let work = points as u64 * n_methods;
    if work > AMPLIFICATION_BUDGET {
        return Err(over_budget(
            "--points",
            points,
            format!(
                "{points} points x {n_methods} methods = {work}, over the budget of \
                 {AMPLIFICATION_BUDGET}; lower --points"
            ),
        )
        .into());
    }
    let data = amplification(&p.methods, equation, lo, hi, points)?;
    draw(&Figure::Amplification(&data))
}

/// `teq plot region`: a grid of cells on `plane`, within the cell budget, over `--window` or a
/// window fitted to the methods' regions.
fn region_figure(
    a: &PlotArgs,
    p: &Plan,
    plane: Plane,
    draw: impl FnOnce(&Figure) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let (methods, n_methods) = (&p.methods, p.n_methods);
    let n = a.points.unwrap_or(160);
    let work = (n as u64)
        .saturating_mul(n as u64)
        .saturating_mul(n_methods);
    if work > REGION_BUDGET {
        return Err(over_budget(
            "--points",
            n,
            format!(
                "{n}^2 cells x {n_methods} methods = {work:.3e} one-step maps, over the budget \
                 of {REGION_BUDGET:.0e}; lower --points (at most {} for {n_methods} methods)",
                ((REGION_BUDGET / n_methods) as f64).sqrt().floor(),
                work = work as f64,
                REGION_BUDGET = REGION_BUDGET as f64,
            ),
        )
        .into());
    }
    if plane == Plane::Complex {
        // The complex plane is that of the scalar test equation y' = lambda y.
        let scalar = AnyEquation::from_name("scalar", &Default::default())?;
        for m in methods {
            m.applies_to(&scalar)?;
        }
    }
    let scene = if scene_equation(&a.equation.equation) {
        let dt = match (&a.dt, a.fps) {
            (Some(_), Some(f)) => {
                return Err(Error::invalid("--fps", f, "either --dt or --fps, not both").into());
            }
            (Some(s), None) => single(s)?,
            (None, Some(f)) if f.is_finite() && f > 0.0 => 1.0 / f,
            (None, Some(f)) => {
                return Err(Error::invalid("--fps", f, "frames per second > 0").into());
            }
            (None, None) => 1.0 / 60.0,
        };
        Some(Scene::of(&p.equation, plane, dt)?)
    } else {
        None
    };
    let window = match &a.window {
        Some(s) => parse_window(s, plane)?,
        None => {
            let mut features = region_extent(methods, plane, EXTENT_MAX)?;
            // The scene's farthest modes are shown too (within the windows' limit).
            if let Some(sc) = &scene {
                let clamp = |v: f64| v.clamp(-WINDOW_MAX / 1.25, WINDOW_MAX / 1.25);
                for &(x, y, _) in &sc.points {
                    features.push(vec![Change {
                        x: clamp(x),
                        y: clamp(y),
                        stability: true,
                    }]);
                }
            }
            fit_window(
                plane,
                &features,
                panel_aspect(a.width, a.height, methods.len()),
            )
        }
    };
    let mut data = regions(methods, plane, window.x, window.y, n)?;
    if let Some(sc) = scene {
        for (r, cells) in data
            .regions
            .iter_mut()
            .zip(scene_cells(methods, plane, &sc)?)
        {
            r.scene_cells = cells;
        }
        data.scene = Some(sc);
    }
    draw(&Figure::Region(&data))
}

/// Whether `-e` names a system, whose region map draws its modes as points (an equation of
/// more than one degree of freedom, as its description says).
fn scene_equation(equation: &str) -> bool {
    crate::equations::lookup(&equation.to_ascii_lowercase()).is_some_and(|d| !d.one_dof)
}

/// `teq plot work`: the runs of `teq work` over a log range of steps, within its budgets, drawn
/// on one panel per cost.
fn work_figure(
    a: &PlotArgs,
    p: &Plan,
    draw: impl FnOnce(&Figure) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let (methods, equation) = (&p.methods, &p.equation);
    let t_end = a.time.resolve(equation)?;
    let (min, max, points) =
        step_sizes(a, equation, "a work-precision figure's step range", 0.5, 12)?;
    if a.no_timings && a.cost == Some(CostMeasure::Time) {
        return Err(Error::invalid(
            "--cost",
            "time",
            "evals when --no-timings leaves the times out",
        )
        .into());
    }
    let dts = Grid::new(min, max, points, Spacing::Log)?.values();
    let steps = super::sweep::step_counts(t_end, &dts)?;
    let runs = methods.len() * dts.len();
    let estimate: f64 = methods
        .iter()
        .flat_map(|m| steps.iter().map(move |&n| (m, n)))
        .map(|(m, n)| {
            let dt = t_end / n.max(1) as f64;
            crate::analysis::budget::work_run_work(m, equation, n, dt, !a.no_timings)
        })
        .sum();
    let budget = match a.max_steps {
        Some(m) => Budget::new(m)?,
        None => Budget::default(),
    };
    budget.check("this figure", estimate, runs)?;
    if !a.no_timings && runs > super::work::TIMED_RUNS_MAX {
        return Err(Error::invalid(
            "--points",
            points,
            format!(
                "{runs} runs to time is over {}; ask for fewer points or methods, or \
                 --no-timings",
                super::work::TIMED_RUNS_MAX
            ),
        )
        .into());
    }
    let panels = match (a.no_timings, a.cost) {
        (true, _) => vec![CostMeasure::Evals],
        (false, Some(c)) => vec![c],
        (false, None) => vec![CostMeasure::Time, CostMeasure::Evals],
    };
    let progress =
        super::ui::Progress::bar(runs as u64, if a.no_timings { "runs" } else { "timing" });
    let data = work(
        methods,
        equation,
        &dts,
        t_end,
        WorkOptions {
            timings: !a.no_timings,
            cost: panels[0],
            error: a.error.unwrap_or(ErrorMeasure::Max),
            target: None,
        },
        &mut |done, _| progress.set(done as u64),
    )?;
    drop(progress);
    draw(&Figure::Work {
        data: &data,
        panels: &panels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse_and_say_what_is_wrong() {
        assert_eq!(
            parse_window("-6:1,-3.5:3.5", Plane::Complex).unwrap(),
            Window {
                x: (-6.0, 1.0),
                y: (-3.5, 3.5)
            }
        );
        assert_eq!(
            parse_window(" 0 : 4 , 0:2.5", Plane::SecondOrder).unwrap(),
            Window {
                x: (0.0, 4.0),
                y: (0.0, 2.5)
            }
        );
        for (s, plane, says) in [
            ("-6:1", Plane::Complex, "two ranges"),
            ("-6:1,3", Plane::Complex, "not MIN:MAX"),
            ("1:-6,0:1", Plane::Complex, "MIN < MAX"),
            ("0:nan,0:1", Plane::Complex, "not a finite number"),
            ("0:inf,0:1", Plane::Complex, "not a finite number"),
            ("x:1,0:1", Plane::Complex, "'x' is not a finite number"),
            ("0:1e9,0:1", Plane::Complex, "within"),
            ("-1:4,0:4", Plane::SecondOrder, "starts at 0"),
        ] {
            let e = parse_window(s, plane).unwrap_err().to_string();
            assert!(
                e.contains("--window") && e.contains(s) && e.contains(says),
                "{s}: {e}"
            );
            assert!(e.contains("e.g."), "{e}");
        }
    }

    #[test]
    fn region_maps_are_of_linear_test_equations() {
        assert_eq!(region_plane("scalar").unwrap(), Plane::Complex);
        assert_eq!(region_plane("Spring").unwrap(), Plane::SecondOrder);
        // A system's region map draws its modes as points of the plane.
        assert_eq!(region_plane("system").unwrap(), Plane::SecondOrder);
        assert_eq!(region_plane("linear").unwrap(), Plane::Complex);
        for e in ["drag", "constant"] {
            let msg = region_plane(e).unwrap_err().to_string();
            assert!(msg.contains("--equation") && msg.contains(e), "{msg}");
        }
    }
}
