//! `teq advise`: the step a scene can take, from equation flags or a scene file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use serde::Deserialize;

use super::{ArgValue, EquationArgs, MethodArgs, OutputArgs};
use crate::Error;
use crate::analysis::advise::{AdviseOptions, Constraints, advise_with};
use crate::analysis::work::CostMeasure;
use crate::equations::{self, Flag, Kind, systems};

const ADVISE_HELP: &str = "\
Each method that meets every constraint is then timed on the scene at its substep, alone on one
thread, one method after another, with teq work's timer (a warm-up run, then repeats until at
least 20 ms are timed; the median): a run of one step gives the run's fixed costs (the
factorization, the start, one comparison with the exact solution), a run of S steps the steps,
S grown from 2 until the steps take 10 ms, and at least the fixed costs, beyond the fixed
costs; time_per_frame = substeps (T(S) - T(1)) / (S - 1) seconds, timed_steps = S. That is
about 60 ms per method where a step is cheap, more under load; where the fixed costs exceed
10 ms, about ten times those costs. A method meeting no constraint at any substep
count, or whose timed run fails, gets no time (null in JSON, empty in CSV, '-' in the table).
cheapest is the method meeting every constraint with the least time_per_frame (--cost time, the
default) or the fewest force evaluations plus linear solves per frame (--cost evals, and always
with --no-timings, which leaves the times out: the same inputs then give byte-identical output;
JSON then has no cost, time_per_frame or timed_steps fields).";

#[derive(Debug, Args)]
#[command(after_long_help = ADVISE_HELP)]
pub struct AdviseArgs {
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub equation: EquationArgs,
    /// A scene file (TOML): its equation, frame rate and tolerances (see docs/systems.md);
    /// the flags given here override it.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Frames per second [default: 60, or the scene's].
    #[arg(long)]
    pub fps: Option<f64>,
    /// Largest fraction of the visible mode's amplitude lost per second, beyond its physical
    /// decay.
    #[arg(long = "amplitude-loss", value_name = "FRACTION")]
    pub amplitude_loss: Option<f64>,
    /// Largest relative period error of the visible mode.
    #[arg(long = "period-error", value_name = "FRACTION")]
    pub period_error: Option<f64>,
    /// No overshoot: modes that decay without oscillating must stay monotone.
    #[arg(long = "no-overshoot")]
    pub no_overshoot: bool,
    /// Gravity, for the free-fall position error [default: the scene's, else none].
    #[arg(long, allow_hyphen_values = true)]
    pub gravity: Option<f64>,
    /// Step at which K_max, the stiffest spring each method can take, is given [default: the
    /// frame step].
    #[arg(long = "dt")]
    pub dt: Option<f64>,
    /// What `cheapest` is chosen by: the measured time per frame, or force evaluations plus
    /// linear solves per frame (evals with --no-timings).
    #[arg(long, value_enum, default_value_t = CostMeasure::Time)]
    pub cost: CostMeasure,
    /// Leave the times out: cheapest is then by force evaluations plus linear solves, and the
    /// same inputs give byte-identical output.
    #[arg(long)]
    pub no_timings: bool,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// A scene file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub fps: Option<f64>,
    pub methods: Option<String>,
    pub gravity: Option<f64>,
    /// The equation, as on the command line: `name` and the registry's parameters (matrix
    /// paths relative to the scene file).
    pub equation: Option<toml::Table>,
    /// Or the scene's extremes: its stiffest spring and largest damping per unit mass, and
    /// (optionally) its slowest visible mode.
    pub stiffest_k: Option<f64>,
    pub largest_d: Option<f64>,
    pub visible_k: Option<f64>,
    pub visible_d: Option<f64>,
    pub tolerances: Option<Tolerances>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    pub amplitude_loss_per_second: Option<f64>,
    pub period_error: Option<f64>,
    pub no_overshoot: Option<bool>,
}

/// A scene file read: its fields, and its text for the lines of errors.
struct SceneFile {
    label: String,
    text: String,
    scene: Scene,
}

fn load_scene(path: &Path) -> crate::Result<SceneFile> {
    let err = |m: String| Error::invalid_path("--scene", path, m);
    use crate::input::file;
    let text = file::read_text(path, file::MAX_DOCUMENT_BYTES).map_err(|e| err(e.to_string()))?;
    let scene = toml::from_str(&text).map_err(|e| err(file::toml_error(&text, &e)))?;
    Ok(SceneFile {
        label: crate::text::shown_path(path),
        text,
        scene,
    })
}

impl SceneFile {
    /// Where a field's value (`fps`, `equation.k`, `tolerances.period_error`) is in the text.
    fn span(&self, field: &str) -> Option<std::ops::Range<usize>> {
        let doc = self.text.parse::<toml_edit::Document<String>>().ok()?;
        let mut item = doc.as_table().get(field.split('.').next()?)?;
        for key in field.split('.').skip(1) {
            item = item.get(key)?;
        }
        item.span()
    }

    /// The line of a field, else 1.
    fn line(&self, field: &str) -> usize {
        self.span(field)
            .map(|s| {
                self.text[..s.start.min(self.text.len())]
                    .matches('\n')
                    .count()
                    + 1
            })
            .unwrap_or(1)
    }

    /// A field's value as written (a string without its quotes).
    fn written(&self, field: &str) -> String {
        self.span(field)
            .and_then(|s| self.text.get(s))
            // A string without its TOML quotes.
            .map(|t| crate::text::value(t.trim().trim_matches(['"', '\''])))
            .unwrap_or_default()
    }

    /// An error about one field of the scene: its file, line and name.
    fn err(&self, field: &str, message: impl Into<String>) -> Error {
        Error::CaseFile {
            file: self.label.clone(),
            line: self.line(field),
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// Every number of the scene within its range.
    fn validate(&self) -> crate::Result<()> {
        let s = &self.scene;
        let t = s.tolerances.as_ref();
        // (field, value, whether zero is allowed, what is allowed)
        let ranges: [(&str, Option<f64>, bool, &str); 7] = [
            ("fps", s.fps, false, "a finite frame rate > 0"),
            ("stiffest_k", s.stiffest_k, false, "a finite stiffness > 0"),
            ("largest_d", s.largest_d, true, "a finite damping >= 0"),
            ("visible_k", s.visible_k, false, "a finite stiffness > 0"),
            ("visible_d", s.visible_d, true, "a finite damping >= 0"),
            (
                "tolerances.amplitude_loss_per_second",
                t.and_then(|t| t.amplitude_loss_per_second),
                false,
                "a fraction > 0",
            ),
            (
                "tolerances.period_error",
                t.and_then(|t| t.period_error),
                false,
                "a fraction > 0",
            ),
        ];
        for (field, v, zero, allowed) in ranges {
            if let Some(v) = v
                && !(v.is_finite() && (v > 0.0 || (zero && v == 0.0)))
            {
                let v = self.written(field);
                return Err(self.err(field, format!("is {v}: give {allowed}")));
            }
        }
        if let Some(g) = s.gravity
            && !g.is_finite()
        {
            let g = self.written("gravity");
            return Err(self.err("gravity", format!("is {g}: give a finite acceleration")));
        }
        for (key, v) in s.equation.iter().flatten() {
            if let Some(f) = equations::flag(key)
                && f.kind == Kind::Pair
                && let Some(a) = v.as_array()
                && a.len() != 2
            {
                let names = f.value_name.to_lowercase().replace(',', ", ");
                return Err(self.err(
                    &format!("equation.{key}"),
                    format!("has {} numbers: give two, [{names}]", a.len()),
                ));
            }
        }
        if s.equation.is_some() {
            for (field, v) in [
                ("stiffest_k", s.stiffest_k),
                ("largest_d", s.largest_d),
                ("visible_k", s.visible_k),
                ("visible_d", s.visible_d),
            ] {
                if v.is_some() {
                    return Err(self.err(
                        field,
                        "is not used: the scene's [equation] gives its modes (give either \
                         [equation] or the extremes stiffest_k, largest_d, visible_k, visible_d)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// An error from resolving the scene's equation or methods, told as the field it came from.
    fn restate(&self, e: Error) -> Error {
        let from_equation = self.scene.equation.is_some();
        let field = match &e {
            Error::InvalidArgument { arg, .. } => {
                let long = arg.split('/').find_map(|p| p.strip_prefix("--"));
                match long {
                    Some("scene") | None => return e,
                    // The extremes become a two-mode system: K from stiffest_k and visible_k,
                    // D from largest_d and visible_d.
                    Some(l) if !from_equation && l == systems::STIFFNESS.name => {
                        "stiffest_k".to_string()
                    }
                    Some(l) if !from_equation && l == systems::DAMPING.name => {
                        "largest_d".to_string()
                    }
                    Some(l) if from_equation => format!("equation.{l}"),
                    Some(l) => l.to_string(),
                }
            }
            Error::UnknownEquation { .. } => "equation.name".to_string(),
            Error::UnknownMethod { .. } | Error::Tableau { .. } => "methods".to_string(),
            Error::Input(_) if from_equation => "equation".to_string(),
            _ => return e,
        };
        let message = match e {
            // Quoted as written in the file; a description of it stays beside it.
            Error::InvalidArgument { value, allowed, .. } => {
                let written = self.written(&field);
                if written.is_empty() || written.contains(value.as_str()) {
                    format!("invalid value '{value}': {allowed}")
                } else if value.contains(' ') {
                    format!("invalid value '{written}': {value}: {allowed}")
                } else {
                    format!("invalid value '{written}': {allowed}")
                }
            }
            other => other.to_string(),
        };
        self.err(&field, message)
    }
}

/// The scene's method list with every relative `tableau:PATH` made relative to `dir`, the
/// scene file's folder. The list is split as `-m` splits it (at commas outside parentheses:
/// `newmark(beta=0.3,gamma=0.6)` is one entry); a list that does not split is returned as
/// written, for the method parser to refuse with its own message.
fn tableaux_relative(dir: &Path, list: &str) -> String {
    let Ok(entries) = crate::methods::split_list(list) else {
        return list.to_string();
    };
    entries
        .into_iter()
        .map(|p| {
            let t = p.trim();
            match t.strip_prefix("tableau:") {
                Some(path) if Path::new(path.trim()).is_relative() => {
                    format!("tableau:{}", dir.join(path.trim()).display())
                }
                _ => t.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// A matrix path in a scene file is relative to the file.
fn relative(dir: &Path, s: &str) -> String {
    let t = s.trim();
    if t.starts_with('[') || Path::new(t).is_absolute() {
        t.to_string()
    } else {
        dir.join(t).display().to_string()
    }
}

/// One parameter of a scene's `[equation]` table, read as its flag's kind reads it.
fn scene_value(f: &SceneFile, dir: &Path, flag: &Flag, v: &toml::Value) -> crate::Result<ArgValue> {
    let field = format!("equation.{}", flag.name);
    let number = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let bad = |what: &str| f.err(&field, format!("must be {what}"));
    Ok(match flag.kind {
        Kind::Real => ArgValue::Real(number.ok_or_else(|| bad("a number"))?),
        Kind::Complex => match (number, v.as_str()) {
            (Some(x), _) => ArgValue::Complex(equations::Complex::new(x, 0.0)),
            (None, Some(s)) => {
                ArgValue::Complex(equations::parse_complex(s).map_err(|e| f.restate(e))?)
            }
            _ => return Err(bad("a number or a string such as \"-1+2i\"")),
        },
        Kind::State => match (number, v.as_str()) {
            (Some(x), _) => ArgValue::Text(x.to_string()),
            (None, Some(s)) => ArgValue::Text(s.to_string()),
            _ => return Err(bad("a number or a vector (a string: inline, .csv or .mtx)")),
        },
        Kind::Matrix => ArgValue::Text(relative(
            dir,
            v.as_str()
                .ok_or_else(|| bad("a string: an inline matrix, a .csv or a .mtx file"))?,
        )),
        Kind::Pair => {
            let nums: Option<Vec<f64>> = v.as_array().and_then(|a| {
                a.iter()
                    .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                    .collect()
            });
            match nums.as_deref() {
                Some([a, b]) => ArgValue::Text(format!("{a},{b}")),
                _ => return Err(bad("two numbers [a, b]")),
            }
        }
    })
}

fn scene_equation(
    f: &SceneFile,
    file: &Path,
    dir: &Path,
    base: &EquationArgs,
) -> crate::Result<EquationArgs> {
    let scene = &f.scene;
    let mut e = base.clone();
    if let Some(table) = &scene.equation {
        e.given.clear();
        e.equation = match table.get("name") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(_) => return Err(f.err("equation.name", "must be a string: the equation's name")),
            None => return Err(f.err("equation.name", "is missing: give the equation's name")),
        };
        for (key, v) in table.iter().filter(|(k, _)| *k != "name") {
            let Some(flag) = equations::flag(key) else {
                let fields: Vec<&str> = std::iter::once("name")
                    .chain(equations::flags().iter().map(|f| f.name))
                    .collect();
                return Err(f.err(
                    &format!("equation.{key}"),
                    format!(
                        "is not a field of [equation]; the fields are {}",
                        fields.join(", ")
                    ),
                ));
            };
            e.set(flag, Some(scene_value(f, dir, flag, v)?));
        }
        return Ok(e);
    }
    let Some(k) = scene.stiffest_k else {
        return Err(Error::invalid_path(
            "--scene",
            file,
            "a scene with an [equation] table, or stiffest_k (with largest_d, visible_k, \
             visible_d); this one has neither",
        ));
    };
    // The scene's extremes as two decoupled modes: the stiffest spring with the largest
    // damping, and the visible mode.
    let d = scene.largest_d.unwrap_or(0.0);
    let (vk, vd) = (scene.visible_k.unwrap_or(k), scene.visible_d.unwrap_or(0.0));
    e.equation = systems::SYSTEM.name.into();
    e.set(
        &systems::STIFFNESS,
        Some(ArgValue::Text(format!("[[{k},0],[0,{vk}]]"))),
    );
    e.set(
        &systems::DAMPING,
        (d > 0.0 || vd > 0.0).then(|| ArgValue::Text(format!("[[{d},0],[0,{vd}]]"))),
    );
    Ok(e)
}

pub fn run(a: AdviseArgs) -> anyhow::Result<ExitCode> {
    if a.no_timings && a.cost == CostMeasure::Time && super::work::cost_given() {
        return Err(Error::invalid(
            "--cost",
            "time",
            "evals when --no-timings leaves the times out",
        )
        .into());
    }
    if let Some(g) = a.gravity
        && !g.is_finite()
    {
        return Err(Error::invalid("--gravity", g, "a finite acceleration").into());
    }
    let no_scene = Scene::default();
    let scene_file;
    let (scene, equation, methods) = match &a.scene {
        None => {
            let equation = a.equation.resolve()?;
            let methods = a.methods.resolve(Some(&equation))?;
            (&no_scene, equation, methods)
        }
        Some(p) => {
            let f = load_scene(p)?;
            f.validate()?;
            let ids = EquationArgs::ids();
            // The equation flags, which a scene file replaces: given with --scene, they are
            // unused.
            if let Some(id) = ids.iter().find(|id| super::explicit(id)) {
                let given = super::Given::from_env();
                return Err(super::unused(
                    &given.flag(id),
                    given.value(id).unwrap_or_default(),
                    "with --scene: the scene file gives the equation",
                )
                .into());
            }
            let dir = p.parent().unwrap_or(Path::new(""));
            let equation = scene_equation(&f, p, dir, &a.equation)
                .and_then(|e| e.resolve())
                .map_err(|e| f.restate(e))?;
            let mut margs = a.methods.clone();
            let from_scene = margs.methods.is_none() && f.scene.methods.is_some();
            if margs.methods.is_none() {
                // A tableau path in the scene is relative to the scene file, as its matrices
                // are (one given with -m is relative to the current folder).
                margs.methods = f
                    .scene
                    .methods
                    .as_deref()
                    .map(|list| tableaux_relative(dir, list));
            }
            let methods = margs
                .resolve(Some(&equation))
                .map_err(|e| if from_scene { f.restate(e) } else { e })?;
            // Kept for the constraints below.
            scene_file = f;
            (&scene_file.scene, equation, methods)
        }
    };
    let t = scene.tolerances.as_ref();
    let c = Constraints {
        fps: a.fps.or(scene.fps).unwrap_or(60.0),
        amplitude_loss_per_second: a
            .amplitude_loss
            .or(t.and_then(|t| t.amplitude_loss_per_second)),
        period_error: a.period_error.or(t.and_then(|t| t.period_error)),
        no_overshoot: a.no_overshoot || t.and_then(|t| t.no_overshoot).unwrap_or(false),
        gravity: a.gravity.or(scene.gravity),
    };
    for (arg, v) in [
        ("--amplitude-loss", c.amplitude_loss_per_second),
        ("--period-error", c.period_error),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(Error::invalid(arg, v, "a fraction > 0").into());
        }
    }
    if let Some(dt) = a.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(Error::invalid("--dt", dt, "a finite step > 0").into());
    }
    let opts = AdviseOptions {
        timings: !a.no_timings,
        cost: a.cost,
    };
    let report = advise_with(&methods, &equation, c, a.dt, opts)?;
    a.output.write(&report)?;
    Ok(ExitCode::SUCCESS)
}
