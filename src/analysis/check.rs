//! `teq check`: regression cases, each a measured figure against an expected value written in
//! a TOML file (from the literature, never from teq's own output). CI runs `cases/`.
//!
//! # The case format
//! A file holds `[[case]]` tables with these fields (anything else is an error):
//!
//! | field | meaning |
//! |---|---|
//! | `name` | what the case shows (required) |
//! | `method` | a method name or alias, or `tableau:PATH` (relative to the case file) (required) |
//! | `beta`, `gamma` | Newmark's parameters |
//! | `equation` | `scalar`, `constant`, `spring`, `damping`, `oscillator`, `drag`, `linear`, `system` (required, except for `ssp` and `k-max`) |
//! | `lambda` | the scalar's eigenvalue: a number or a string such as `"-1+2i"` |
//! | `g`, `k`, `d`, `c` | the test equations' parameters |
//! | `x0`, `v0` | the initial state: a number, or an array for a system |
//! | `jacobian`, `mass`, `stiffness`, `damping` | a system's matrices: inline (`"[[2,-1],[-1,2]]"`) or a `.csv`/`.mtx` path relative to the case file |
//! | `rayleigh` | `[alpha, beta]`: D = alpha M + beta K |
//! | `check` | `stability`, `stability-dt` (the limit in seconds), `monotonicity`, `simulated-stability`, `simulated-monotonicity`, `order-x`, `order-v`, `ssp`, `rho-inf`, `substeps-per-frame`, `k-max`, and the algebra of a tableau (no equation): `algebraic-order`, `algebraic-order-autonomous`, `stage-order`, `c-consistent`, `a-stable`, `l-stable`, `principal-error-norm` (required) |
//! | `expect` | a number, or a word: `never`, `unconditional`, `not-applicable` (limits), `exact`, `floor` (orders), `none` (substeps), `true`/`false` (TOML booleans too: `c-consistent`, `a-stable`, `l-stable`); the TOML number `inf` means `unconditional` for a limit and an infinite SSP coefficient or K_max (required) |
//! | `tol` | tolerance, finite and >= 0: relative for limits, SSP coefficients, K_max and principal error norms (default 1e-8; 1e-2 for simulated limits), absolute for measured orders (0.2) and rho_inf (1e-6), exact for substeps and algebraic orders |
//! | `t_end` | end time of an order study (finite, > 0; default 10 / rate) |
//! | `fps`, `amplitude_loss_per_second`, `period_error`, `no_overshoot` | `substeps-per-frame`: the scene's frame rate (default 60) and tolerances |
//!
//! A malformed case (a missing or unknown field, a negative, NaN or infinite `tol`,
//! `expect = nan`, an unknown word, a bad `t_end`) is an error naming the file, the line and the
//! field (exit 2), never a failed case (exit 1) and never a pass.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;
use toml_edit::{Item, Table, Value};

use super::advise::{Constraints, advise};
use super::limits::{Analyzer, Limit, LimitKind};
use super::order::{FitKind, order_one, step_counts};
use super::ssp::ssp_coefficient;
use crate::equations::{AnyEquation, Kind, Params, Value as EqValue, parse_complex};
use crate::error::{Error, Result};
use crate::input::parse_matrix;
use crate::methods::{Method, MethodOptions};
use crate::num::field as num;

/// What a case measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    Stability,
    /// The stability limit in dt (seconds), for systems and scenes.
    StabilityDt,
    Monotonicity,
    SimulatedStability,
    SimulatedMonotonicity,
    OrderX,
    OrderV,
    Ssp,
    RhoInf,
    SubstepsPerFrame,
    KMax,
    /// The algebra of a tableau (no equation): the order from the order conditions with c
    /// as written, the order with c = A 1, the stage order, whether c = A 1, A- and
    /// L-stability, nodepy's principal error norm.
    AlgebraicOrder,
    AlgebraicOrderAutonomous,
    StageOrder,
    CConsistent,
    AStable,
    LStable,
    PrincipalErrorNorm,
}

const QUANTITIES: [(&str, Quantity); 18] = [
    ("stability", Quantity::Stability),
    ("stability-dt", Quantity::StabilityDt),
    ("monotonicity", Quantity::Monotonicity),
    ("simulated-stability", Quantity::SimulatedStability),
    ("simulated-monotonicity", Quantity::SimulatedMonotonicity),
    ("order-x", Quantity::OrderX),
    ("order-v", Quantity::OrderV),
    ("ssp", Quantity::Ssp),
    ("rho-inf", Quantity::RhoInf),
    ("substeps-per-frame", Quantity::SubstepsPerFrame),
    ("k-max", Quantity::KMax),
    ("algebraic-order", Quantity::AlgebraicOrder),
    (
        "algebraic-order-autonomous",
        Quantity::AlgebraicOrderAutonomous,
    ),
    ("stage-order", Quantity::StageOrder),
    ("c-consistent", Quantity::CConsistent),
    ("a-stable", Quantity::AStable),
    ("l-stable", Quantity::LStable),
    ("principal-error-norm", Quantity::PrincipalErrorNorm),
];

impl Quantity {
    fn words(self) -> &'static [&'static str] {
        match self {
            Quantity::Stability
            | Quantity::StabilityDt
            | Quantity::Monotonicity
            | Quantity::SimulatedStability
            | Quantity::SimulatedMonotonicity => &["never", "unconditional", "not-applicable"],
            Quantity::OrderX | Quantity::OrderV => &["exact", "floor", "no window"],
            Quantity::Ssp | Quantity::KMax => &["inf"],
            Quantity::RhoInf => &["none"],
            Quantity::SubstepsPerFrame => &["none"],
            Quantity::CConsistent => &["true", "false"],
            Quantity::AStable | Quantity::LStable => &["true", "false", "none"],
            Quantity::AlgebraicOrder
            | Quantity::AlgebraicOrderAutonomous
            | Quantity::StageOrder => &[],
            Quantity::PrincipalErrorNorm => &["none"],
        }
    }

    fn default_tol(self) -> f64 {
        match self {
            Quantity::OrderX | Quantity::OrderV => 0.2,
            Quantity::SimulatedStability | Quantity::SimulatedMonotonicity => 1e-2,
            Quantity::RhoInf => 1e-6,
            Quantity::SubstepsPerFrame
            | Quantity::AlgebraicOrder
            | Quantity::AlgebraicOrderAutonomous
            | Quantity::StageOrder => 0.0,
            _ => 1e-8,
        }
    }

    /// Whether `tol` is absolute.
    fn absolute(self) -> bool {
        matches!(
            self,
            Quantity::OrderX
                | Quantity::OrderV
                | Quantity::RhoInf
                | Quantity::SubstepsPerFrame
                | Quantity::AlgebraicOrder
                | Quantity::AlgebraicOrderAutonomous
                | Quantity::StageOrder
        )
    }

    /// A figure of the tableau alone, which no equation enters.
    fn algebraic(self) -> bool {
        matches!(
            self,
            Quantity::AlgebraicOrder
                | Quantity::AlgebraicOrderAutonomous
                | Quantity::StageOrder
                | Quantity::CConsistent
                | Quantity::AStable
                | Quantity::LStable
                | Quantity::PrincipalErrorNorm
        )
    }

    pub fn word(self) -> &'static str {
        QUANTITIES
            .iter()
            .find(|(_, q)| *q == self)
            .map(|(w, _)| *w)
            .unwrap_or("")
    }
}

/// The expected (or measured) value: a number or a word.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Expect {
    Number(#[serde(serialize_with = "num::f64")] f64),
    Word(String),
}

impl std::fmt::Display for Expect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Expect::Number(v) => write!(f, "{}", crate::num::Num(*v)),
            Expect::Word(w) => f.write_str(w),
        }
    }
}

/// A state given as a number or a vector.
#[derive(Clone, Debug, PartialEq)]
pub enum State {
    Number(f64),
    Vector(Vec<f64>),
}

/// One validated case.
#[derive(Clone, Debug)]
pub struct Case {
    pub file: String,
    pub line: usize,
    pub name: String,
    pub method: String,
    pub beta: Option<f64>,
    pub gamma: Option<f64>,
    pub equation: Option<String>,
    pub params: Params,
    pub check: Quantity,
    pub expect: Expect,
    pub tol: f64,
    pub t_end: Option<f64>,
    pub fps: Option<f64>,
    pub amplitude_loss_per_second: Option<f64>,
    pub period_error: Option<f64>,
    pub no_overshoot: bool,
    /// Every field given: its name, its line and its value as written.
    pub fields: Vec<Field>,
}

/// A field of a case as written in its file.
#[derive(Clone, Debug)]
pub struct Field {
    pub name: String,
    pub line: usize,
    pub text: String,
}

/// The fields a check reads beyond the method and the equation; any other of these is unused.
const CHECK_FIELDS: [(&str, &[Quantity]); 5] = [
    ("t_end", &[Quantity::OrderX, Quantity::OrderV]),
    ("fps", &[Quantity::SubstepsPerFrame, Quantity::KMax]),
    ("amplitude_loss_per_second", &[Quantity::SubstepsPerFrame]),
    ("period_error", &[Quantity::SubstepsPerFrame]),
    ("no_overshoot", &[Quantity::SubstepsPerFrame]),
];

/// A case-file field named by the flag the library's error gives (`--t-end` is `t_end`).
fn field_of_flag(arg: &str) -> Option<String> {
    let long = arg.split('/').find_map(|p| p.strip_prefix("--"))?;
    Some(match long {
        "methods" => "method".to_string(),
        "amplitude-loss" => "amplitude_loss_per_second".to_string(),
        other => other.replace('-', "_"),
    })
}

impl Case {
    fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// An error of measuring this case, told in the terms of its file: the field's line, its
    /// name and its value as written, when the error is about one of its fields.
    fn restate(&self, e: Error) -> Error {
        // A stop asked for (Ctrl-C, SIGTERM) is no fault of the case: it stays itself, so that
        // check exits 130 like every other command.
        if matches!(e, Error::Interrupted) {
            return e;
        }
        let at = |f: &Field, message: String| Error::CaseFile {
            file: self.file.clone(),
            line: f.line,
            field: f.name.clone(),
            message,
        };
        let field = match &e {
            Error::InvalidArgument { arg, .. } => field_of_flag(arg),
            Error::UnknownMethod { .. } | Error::Tableau { .. } => Some("method".into()),
            Error::UnknownEquation { .. } => Some("equation".into()),
            _ => None,
        };
        match (field.as_deref().and_then(|n| self.field(n)), e) {
            (Some(f), Error::InvalidArgument { value, allowed, .. }) => {
                // Quoted as written; a description (`a 1 x 2 matrix`) stays beside it.
                let text = crate::text::value(&f.text);
                let message = if f.text.contains(value.as_str()) {
                    format!("invalid value '{value}': {allowed}")
                } else if value.contains(' ') {
                    format!("invalid value '{text}': {value}: {allowed}")
                } else {
                    format!("invalid value '{text}': {allowed}")
                };
                at(f, message)
            }
            (Some(f), e) => at(f, e.to_string()),
            (None, e) => Error::CaseFile {
                file: self.file.clone(),
                line: self.line,
                field: self.name.clone(),
                message: e.to_string(),
            },
        }
    }
}

/// A case's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub file: String,
    pub line: usize,
    pub name: String,
    /// The check (`stability`, ...), or the figure's path in a baseline.
    pub check: String,
    pub expected: Expect,
    pub measured: Expect,
    #[serde(serialize_with = "num::f64")]
    pub tol: f64,
    pub absolute: bool,
    pub passed: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    pub teq: &'static str,
    pub passed: usize,
    pub failed: usize,
    pub outcomes: Vec<Outcome>,
}

/// The 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Reads one case table, with errors naming the file, line and field.
struct Reader<'a> {
    file: &'a str,
    dir: &'a Path,
    text: &'a str,
    table: &'a Table,
    line: usize,
}

impl Reader<'_> {
    fn err(&self, field: &str, item: Option<&Item>, message: impl Into<String>) -> Error {
        let line = item
            .and_then(|i| i.span())
            .map(|s| line_of(self.text, s.start))
            .unwrap_or(self.line);
        Error::CaseFile {
            file: self.file.to_string(),
            line,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// The line of a field's value (the case's line when it has no span).
    fn line_of(&self, item: &Item) -> usize {
        item.span()
            .map(|s| line_of(self.text, s.start))
            .unwrap_or(self.line)
    }

    /// A number > 0 and finite.
    fn positive(&self, field: &str, what: &str) -> Result<Option<f64>> {
        let v = self.number(field)?;
        if let Some(x) = v
            && !(x.is_finite() && x > 0.0)
        {
            return Err(self.err(
                field,
                self.item(field),
                format!(
                    "is {}: {what} must be finite and > 0",
                    self.item(field)
                        .map_or(x.to_string(), |i| i.to_string().trim().to_string())
                ),
            ));
        }
        Ok(v)
    }

    fn item(&self, field: &str) -> Option<&Item> {
        self.table.get(field)
    }

    fn string(&self, field: &str) -> Result<Option<String>> {
        match self.item(field) {
            None => Ok(None),
            Some(i) => i
                .as_str()
                .map(|s| Some(s.to_string()))
                .ok_or_else(|| self.err(field, Some(i), "must be a string")),
        }
    }

    fn required(&self, field: &str) -> Result<String> {
        self.string(field)?
            .ok_or_else(|| self.err(field, None, "is missing"))
    }

    fn number(&self, field: &str) -> Result<Option<f64>> {
        match self.item(field) {
            None => Ok(None),
            Some(i) => {
                let v = i
                    .as_float()
                    .or_else(|| i.as_integer().map(|v| v as f64))
                    .ok_or_else(|| self.err(field, Some(i), "must be a number"))?;
                Ok(Some(v))
            }
        }
    }

    fn finite(&self, field: &str) -> Result<Option<f64>> {
        let v = self.number(field)?;
        if let Some(x) = v
            && !x.is_finite()
        {
            return Err(self.err(field, self.item(field), format!("must be finite, not {x}")));
        }
        Ok(v)
    }

    fn bool(&self, field: &str) -> Result<Option<bool>> {
        match self.item(field) {
            None => Ok(None),
            Some(i) => i
                .as_bool()
                .map(Some)
                .ok_or_else(|| self.err(field, Some(i), "must be true or false")),
        }
    }

    fn numbers(&self, field: &str, i: &Item) -> Result<Vec<f64>> {
        let arr = i
            .as_array()
            .ok_or_else(|| self.err(field, Some(i), "must be a number or an array of numbers"))?;
        arr.iter()
            .map(|v| {
                v.as_float()
                    .or_else(|| v.as_integer().map(|x| x as f64))
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| self.err(field, Some(i), "must hold finite numbers only"))
            })
            .collect()
    }

    fn state(&self, field: &str) -> Result<Option<State>> {
        match self.item(field) {
            None => Ok(None),
            Some(i) if i.is_array() => Ok(Some(State::Vector(self.numbers(field, i)?))),
            Some(_) => Ok(self.finite(field)?.map(State::Number)),
        }
    }

    /// A real or complex number: a number, or a string such as "-1+2i".
    fn complex(&self, field: &str) -> Result<Option<crate::equations::Complex<f64>>> {
        let Some(i) = self.item(field) else {
            return Ok(None);
        };
        let text = match (i.as_str(), i.as_float(), i.as_integer()) {
            (Some(s), _, _) => s.to_string(),
            (_, Some(f), _) => f.to_string(),
            (_, _, Some(n)) => n.to_string(),
            _ => {
                return Err(self.err(
                    field,
                    Some(i),
                    "must be a number or a string such as \"-1+2i\"",
                ));
            }
        };
        parse_complex(&text)
            .map(Some)
            .map_err(|e| self.err(field, Some(i), e.to_string()))
    }

    /// Two numbers `[a, b]` (named as the flag's value name says, e.g. `[alpha, beta]`).
    fn pair(&self, flag: &crate::equations::Flag) -> Result<Option<(f64, f64)>> {
        let Some(i) = self.item(flag.name) else {
            return Ok(None);
        };
        match self.numbers(flag.name, i)?.as_slice() {
            [a, b] => Ok(Some((*a, *b))),
            _ => {
                let names = flag.value_name.to_lowercase().replace(',', ", ");
                Err(self.err(flag.name, Some(i), format!("must be [{names}]")))
            }
        }
    }

    fn matrix(&self, field: &str) -> Result<Option<crate::input::MatrixData>> {
        let Some(s) = self.string(field)? else {
            return Ok(None);
        };
        let t = s.trim();
        let value = if t.starts_with('[') || Path::new(t).is_absolute() {
            t.to_string()
        } else {
            self.dir.join(t).display().to_string()
        };
        parse_matrix(field, &value)
            .map(Some)
            .map_err(|e| self.err(field, self.item(field), e.to_string()))
    }
}

/// The case fields before and after the equation's parameters (which come from the registry).
const FIELDS_BEFORE: [&str; 5] = ["name", "method", "beta", "gamma", "equation"];
const FIELDS_AFTER: [&str; 10] = [
    "check",
    "expect",
    "tol",
    "t_end",
    "fps",
    "amplitude_loss_per_second",
    "period_error",
    "no_overshoot",
    "comment",
    "source",
];

/// Every field a case may have.
fn fields() -> Vec<&'static str> {
    FIELDS_BEFORE
        .into_iter()
        .chain(crate::equations::flags().iter().map(|f| f.name))
        .chain(FIELDS_AFTER)
        .collect()
}

/// The case's fields as written, each with its line; an unknown one is an error.
fn read_fields(r: &Reader) -> Result<Vec<Field>> {
    let all = fields();
    let mut fields = Vec::new();
    for (key, item) in r.table.iter() {
        if !all.contains(&key) {
            return Err(r.err(
                key,
                Some(item),
                format!("is not a case field; the fields are {}", all.join(", ")),
            ));
        }
        fields.push(Field {
            name: key.to_string(),
            line: r.line_of(item),
            text: match item.as_str() {
                Some(s) => s.to_string(),
                None => item.to_string().trim().to_string(),
            },
        });
    }
    Ok(fields)
}

/// The `check` field, and that no field is given that this check does not read.
fn read_check(r: &Reader) -> Result<(String, Quantity)> {
    let check_word = r.required("check")?;
    let check = QUANTITIES
        .iter()
        .find(|(w, _)| *w == check_word)
        .map(|(_, q)| *q)
        .ok_or_else(|| {
            r.err(
                "check",
                r.item("check"),
                format!(
                    "'{check_word}' is not a check; use one of {}",
                    QUANTITIES.map(|(w, _)| w).join(", ")
                ),
            )
        })?;
    for (field, checks) in CHECK_FIELDS {
        if let Some(i) = r.item(field)
            && !checks.contains(&check)
        {
            return Err(r.err(
                field,
                Some(i),
                format!(
                    "'{}' is not used by check '{check_word}' (it is read by {})",
                    i.to_string().trim(),
                    checks
                        .iter()
                        .map(|q| q.word())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    Ok((check_word, check))
}

/// The `expect` field: a number or one of the check's words.
fn read_expect(r: &Reader, check_word: &str, check: Quantity) -> Result<Expect> {
    let expect_item = r
        .item("expect")
        .ok_or_else(|| r.err("expect", None, "is missing"))?;
    let boolean = expect_item.as_bool().map(|b| b.to_string());
    if let Some(s) = expect_item.as_str().or(boolean.as_deref()) {
        if !check.words().contains(&s) {
            return Err(r.err(
                "expect",
                Some(expect_item),
                format!(
                    "'{s}' is not an expectation of check '{check_word}': give a number or one of {}",
                    check.words().join(", ")
                ),
            ));
        }
        return Ok(Expect::Word(s.to_string()));
    }
    let v = expect_item
        .as_float()
        .or_else(|| expect_item.as_integer().map(|x| x as f64))
        .ok_or_else(|| r.err("expect", Some(expect_item), "must be a number or a word"))?;
    if v.is_nan() {
        return Err(r.err(
            "expect",
            Some(expect_item),
            "is nan: give a number or a word",
        ));
    }
    if v == f64::INFINITY {
        Ok(match check {
            Quantity::Ssp | Quantity::KMax => Expect::Word("inf".into()),
            Quantity::Stability
            | Quantity::StabilityDt
            | Quantity::Monotonicity
            | Quantity::SimulatedStability
            | Quantity::SimulatedMonotonicity => Expect::Word("unconditional".into()),
            _ => {
                return Err(r.err(
                    "expect",
                    Some(expect_item),
                    format!("inf is not a value of check '{check_word}'"),
                ));
            }
        })
    } else if v == f64::NEG_INFINITY {
        Err(r.err("expect", Some(expect_item), "-inf is not an expectation"))
    } else {
        Ok(Expect::Number(v))
    }
}

/// `tol` (the check's default if absent) and `t_end`.
fn read_tol_t_end(r: &Reader, check: Quantity) -> Result<(f64, Option<f64>)> {
    let tol = match r.number("tol")? {
        None => check.default_tol(),
        Some(t) if t.is_finite() && t >= 0.0 => t,
        Some(t) => {
            return Err(r.err(
                "tol",
                r.item("tol"),
                format!(
                    "is {}: a tolerance must be finite and >= 0",
                    crate::num::Num(t)
                ),
            ));
        }
    };
    let t_end = match r.number("t_end")? {
        None => None,
        Some(t) if t.is_finite() && t > 0.0 => Some(t),
        Some(t) => {
            return Err(r.err(
                "t_end",
                r.item("t_end"),
                format!(
                    "is {}: an end time must be finite and > 0",
                    crate::num::Num(t)
                ),
            ));
        }
    };
    Ok((tol, t_end))
}

/// The equation's parameters of the kinds in `kinds`, as the registry names them, into `p`.
fn read_params(r: &Reader, kinds: &[Kind], p: &mut Params) -> Result<()> {
    for f in crate::equations::flags() {
        if !kinds.contains(&f.kind) {
            continue;
        }
        let v = match f.kind {
            Kind::Real => r.finite(f.name)?.map(EqValue::Real),
            Kind::Complex => r.complex(f.name)?.map(EqValue::Complex),
            Kind::State => r.state(f.name)?.map(|s| match s {
                State::Number(v) => EqValue::Number(v),
                State::Vector(v) => EqValue::Vector(v),
            }),
            Kind::Matrix => r.matrix(f.name)?.map(EqValue::Matrix),
            Kind::Pair => r.pair(f)?.map(|(a, b)| EqValue::Pair(a, b)),
        };
        if let Some(v) = v {
            p.set(f.name, v);
        }
    }
    Ok(())
}

fn read_case(r: &Reader) -> Result<Case> {
    let fields = read_fields(r)?;
    let name = r.required("name")?;
    let method = r.required("method")?;
    let (check_word, check) = read_check(r)?;
    let equation = r.string("equation")?;
    if equation.is_none() && !(matches!(check, Quantity::Ssp | Quantity::KMax) || check.algebraic())
    {
        return Err(r.err(
            "equation",
            None,
            format!("is missing (check '{check_word}' needs one)"),
        ));
    }
    let expect = read_expect(r, &check_word, check)?;
    let (tol, t_end) = read_tol_t_end(r, check)?;
    let mut params = Params::default();
    read_params(r, &[Kind::Complex, Kind::State, Kind::Pair], &mut params)?;
    // A tableau path is relative to the case file, not to the current directory.
    let method = crate::methods::expand_list(&method)
        .map_err(|e| r.err("method", r.item("method"), e.to_string()))?
        .iter()
        .map(|n| match n.strip_prefix("tableau:") {
            Some(p) if Path::new(p).is_relative() => format!("tableau:{}", r.dir.join(p).display()),
            _ => n.clone(),
        })
        .collect::<Vec<_>>()
        .join(",");
    read_params(r, &[Kind::Real, Kind::Matrix], &mut params)?;
    Ok(Case {
        file: r.file.to_string(),
        line: r.line,
        name,
        method,
        beta: r.finite("beta")?,
        gamma: r.finite("gamma")?,
        equation,
        params,
        check,
        expect,
        tol,
        t_end,
        fps: r.positive("fps", "a frame rate")?,
        amplitude_loss_per_second: r.positive("amplitude_loss_per_second", "a fraction")?,
        period_error: r.positive("period_error", "a fraction")?,
        no_overshoot: r.bool("no_overshoot")?.unwrap_or(false),
        fields,
    })
}

/// Parse and validate the cases of a file's text; `file` labels errors, `dir` resolves
/// relative paths.
pub fn parse(file: &str, dir: &Path, text: &str) -> Result<Vec<Case>> {
    let doc = toml_edit::Document::parse(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start)).unwrap_or(1);
        Error::CaseFile {
            file: file.to_string(),
            line,
            field: "toml".into(),
            message: e.message().to_string(),
        }
    })?;
    for (key, item) in doc.as_table().iter() {
        if key != "case" {
            return Err(Error::CaseFile {
                file: file.to_string(),
                line: item.span().map(|s| line_of(text, s.start)).unwrap_or(1),
                field: key.to_string(),
                message: "is not allowed at the top level: a case file holds [[case]] tables"
                    .into(),
            });
        }
    }
    let cases = match doc.get("case") {
        None => {
            return Err(Error::CaseFile {
                file: file.to_string(),
                line: 1,
                field: "case".into(),
                message: "no [[case]] table".into(),
            });
        }
        Some(Item::ArrayOfTables(a)) => a,
        Some(i) => {
            return Err(Error::CaseFile {
                file: file.to_string(),
                line: i.span().map(|s| line_of(text, s.start)).unwrap_or(1),
                field: "case".into(),
                message: "must be [[case]] tables".into(),
            });
        }
    };
    cases
        .iter()
        .map(|t| {
            let line = t.span().map(|s| line_of(text, s.start)).unwrap_or(1);
            read_case(&Reader {
                file,
                dir,
                text,
                table: t,
                line,
            })
        })
        .collect()
}

/// Read the cases of a file (`-` reads standard input, relative paths then from the current
/// directory).
pub fn load(path: &Path) -> Result<Vec<Case>> {
    let label = path.display().to_string();
    use crate::input::file;
    let text = if path.as_os_str() == "-" {
        file::read_text_from(std::io::stdin().lock(), file::MAX_DOCUMENT_BYTES)
            .map_err(|e| Error::invalid("FILE", "-", format!("standard input: {e}")))?
    } else {
        file::read_text(path, file::MAX_DOCUMENT_BYTES)
            .map_err(|e| Error::invalid_path("FILE", path, e.to_string()))?
    };
    let dir = if path.as_os_str() == "-" {
        PathBuf::from(".")
    } else {
        path.parent().map(Path::to_path_buf).unwrap_or_default()
    };
    parse(&label, &dir, &text)
}

fn measure_limit(l: &Limit, simulated: bool) -> Expect {
    let (kind, value) = if simulated {
        (
            l.simulated_kind.unwrap_or(LimitKind::NotApplicable),
            l.simulated_scaled,
        )
    } else {
        (l.kind, l.scaled.or(l.simulated_scaled))
    };
    match (kind, value) {
        (LimitKind::Conditional, Some(v)) => Expect::Number(v),
        (LimitKind::Never, _) => Expect::Word("never".into()),
        (LimitKind::Unconditional, _) => Expect::Word("unconditional".into()),
        (LimitKind::Conditional, None) => Expect::Word("conditional".into()),
        (LimitKind::NotApplicable, _) => Expect::Word("not-applicable".into()),
    }
}

/// The measured order of x or v of a case (`order-x`, `order-v`).
fn measure_order(
    c: &Case,
    m: &Method,
    eq: &AnyEquation,
    none: impl Fn() -> Error,
) -> Result<Expect> {
    let t = c.t_end.unwrap_or_else(|| eq.default_t_end());
    let r = eq.rate().unwrap_or(1.0);
    // The steps follow from the end time: with `t_end` given, it is the field at fault.
    let steps = step_counts(t, 1e-3 / r, 0.3 / r, 14).map_err(|e| match c.t_end {
        Some(t) => Error::invalid(
            "--t-end",
            t,
            format!("an end time whose order study has steps: {e}"),
        ),
        None => e,
    })?;
    let res = order_one(m, eq, t, &steps)?;
    let fit = if c.check == Quantity::OrderX {
        Some(&res.x)
    } else {
        res.v.as_ref()
    };
    let fit = fit.ok_or_else(none)?;
    Ok(match (fit.kind, fit.order) {
        (FitKind::Exact, _) => Expect::Word("exact".into()),
        (FitKind::Floor, _) => Expect::Word("floor".into()),
        (_, Some(p)) => Expect::Number(p),
        (_, None) => Expect::Word("no window".into()),
    })
}

/// An algebraic figure of a case's tableau (order, stage order, stability, error norm).
fn measure_algebra(q: Quantity, m: &Method) -> Result<Expect> {
    let t = m.tableau().ok_or_else(|| {
        Error::invalid(
            "check",
            q.word(),
            format!(
                "'{}' is not a Runge-Kutta method: the algebraic checks read a Butcher tableau",
                m.name
            ),
        )
    })?;
    let a = crate::methods::algebra::analyze(t);
    let word = |b: bool| Expect::Word(b.to_string());
    Ok(match q {
        Quantity::AlgebraicOrder => Expect::Number(f64::from(a.order)),
        Quantity::AlgebraicOrderAutonomous => {
            Expect::Number(f64::from(a.order_autonomous.unwrap_or(a.order)))
        }
        Quantity::StageOrder => Expect::Number(f64::from(a.stage_order)),
        Quantity::CConsistent => word(a.c_consistent),
        Quantity::AStable | Quantity::LStable => {
            match if q == Quantity::AStable {
                a.a_stable
            } else {
                a.l_stable
            } {
                Some(b) => word(b),
                None => Expect::Word("none".into()),
            }
        }
        _ => match a.principal_error_norm {
            Some(v) => Expect::Number(v),
            None => Expect::Word("none".into()),
        },
    })
}

/// Measure what a case asks for.
pub fn measure(c: &Case) -> Result<Expect> {
    let opts = MethodOptions {
        beta: c.beta,
        gamma: c.gamma,
    };
    let m = Method::parse_list(&c.method, &opts)?.remove(0);
    let spring = || crate::equations::SPRING.default_equation();
    let eq = match &c.equation {
        Some(name) => AnyEquation::from_name(name, &c.params)?,
        None => spring()?,
    };
    m.applies_to(&eq)?;
    let a = Analyzer::new(&m, &eq);
    let none = || {
        Error::invalid(
            "check",
            c.check.word(),
            format!("equation '{}' has no such figure", eq.name()),
        )
    };
    Ok(match c.check {
        Quantity::Stability => measure_limit(&a.stability(false)?, false),
        Quantity::StabilityDt => {
            let l = a.stability(false)?;
            match (measure_limit(&l, false), l.dt) {
                (Expect::Number(_), Some(dt)) => Expect::Number(dt),
                (other, _) => other,
            }
        }
        Quantity::SimulatedStability => measure_limit(&a.stability(true)?, true),
        Quantity::Monotonicity => {
            measure_limit(&a.monotonicity(false, None)?.ok_or_else(none)?, false)
        }
        Quantity::SimulatedMonotonicity => {
            measure_limit(&a.monotonicity(true, None)?.ok_or_else(none)?, true)
        }
        Quantity::RhoInf => match a.stability(false)?.rho_inf {
            Some(v) => Expect::Number(v),
            None => Expect::Word("none".into()),
        },
        Quantity::OrderX | Quantity::OrderV => measure_order(c, &m, &eq, none)?,
        q @ (Quantity::AlgebraicOrder
        | Quantity::AlgebraicOrderAutonomous
        | Quantity::StageOrder
        | Quantity::CConsistent
        | Quantity::AStable
        | Quantity::LStable
        | Quantity::PrincipalErrorNorm) => measure_algebra(q, &m)?,
        Quantity::Ssp => match m.tableau().map(ssp_coefficient) {
            Some(v) if v.is_infinite() => Expect::Word("inf".into()),
            Some(v) => Expect::Number(v),
            None => return Err(none()),
        },
        Quantity::SubstepsPerFrame | Quantity::KMax => {
            let r = advise(
                std::slice::from_ref(&m),
                &eq,
                Constraints {
                    fps: c.fps.unwrap_or(60.0),
                    amplitude_loss_per_second: c.amplitude_loss_per_second,
                    period_error: c.period_error,
                    no_overshoot: c.no_overshoot,
                    gravity: None,
                },
                None,
            )?;
            let adv = &r.methods[0];
            if c.check == Quantity::KMax {
                match adv.k_max {
                    Some(v) if v.is_infinite() => Expect::Word("inf".into()),
                    Some(v) => Expect::Number(v),
                    None => Expect::Word("none".into()),
                }
            } else {
                match adv.substeps_per_frame {
                    Some(n) => Expect::Number(n as f64),
                    None => Expect::Word("none".into()),
                }
            }
        }
    })
}

/// Run one case. An error (a method that does not apply, a bad parameter) names the case.
pub fn run_case(c: &Case) -> Result<Outcome> {
    let measured = measure(c).map_err(|e| c.restate(e))?;
    let passed = match (&c.expect, &measured) {
        (Expect::Number(e), Expect::Number(g)) if c.check.absolute() => (g - e).abs() <= c.tol,
        (Expect::Number(e), Expect::Number(g)) => (g - e).abs() <= c.tol * e.abs(),
        (Expect::Word(e), Expect::Word(g)) => e == g,
        _ => false,
    };
    Ok(Outcome {
        file: c.file.clone(),
        line: c.line,
        name: c.name.clone(),
        check: c.check.word().to_string(),
        expected: c.expect.clone(),
        measured,
        tol: c.tol,
        absolute: c.check.absolute(),
        passed,
    })
}

/// Run every case, in parallel, keeping their order.
pub fn check(cases: &[Case]) -> Result<CheckReport> {
    let outcomes = cases.par_iter().map(run_case).collect::<Result<Vec<_>>>()?;
    let passed = outcomes.iter().filter(|o| o.passed).count();
    Ok(CheckReport {
        teq: crate::VERSION,
        passed,
        failed: outcomes.len() - passed,
        outcomes,
    })
}

/// Rewrite the `expect` of every case of `text` with the measured values (in case order),
/// keeping tolerances, comments and the order of everything else.
pub fn update(text: &str, measured: &[Expect]) -> Result<String> {
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| Error::Numerical(e.to_string()))?;
    let cases = doc
        .get_mut("case")
        .and_then(Item::as_array_of_tables_mut)
        .ok_or_else(|| Error::Numerical("no [[case]] tables".into()))?;
    for (t, m) in cases.iter_mut().zip(measured) {
        let decor = t
            .get("expect")
            .and_then(|i| i.as_value())
            .map(|v| v.decor().clone());
        let mut v: Value = match m {
            Expect::Number(x) => Value::from(*x),
            Expect::Word(w) => Value::from(w.as_str()),
        };
        if let Some(d) = decor {
            *v.decor_mut() = d;
        }
        t["expect"] = Item::Value(v);
    }
    Ok(doc.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bad(text: &str, needles: &[&str]) {
        let e = parse("c.toml", Path::new("."), text)
            .unwrap_err()
            .to_string();
        for n in needles {
            assert!(e.contains(n), "{text:?}: {e} lacks {n}");
        }
    }

    const OK: &str =
        "[[case]]\nname = \"x\"\nmethod = \"fe\"\nequation = \"damping\"\ncheck = \"stability\"\n";

    #[test]
    fn malformed_expectations_name_the_file_line_and_field() {
        bad(
            &format!("{OK}expect = 2.0\ntol = -1\n"),
            &["c.toml", "line 7", "tol", "-1"],
        );
        bad(
            &format!("{OK}expect = 2.0\ntol = nan\n"),
            &["line 7", "tol", "NaN"],
        );
        bad(
            &format!("{OK}expect = 2.0\ntol = inf\n"),
            &["line 7", "tol", "inf"],
        );
        bad(&format!("{OK}expect = nan\n"), &["line 6", "expect", "nan"]);
        bad(
            &format!("{OK}expect = \"sometimes\"\n"),
            &["line 6", "expect", "sometimes"],
        );
        bad(
            &format!("{OK}expect = 2.0\nt_end = -1\n"),
            &["line 7", "t_end"],
        );
        bad(&format!("{OK}expect = 2.0\nt_end = nan\n"), &["t_end"]);
        bad(
            &format!("{OK}expect = 2.0\nwhatever = 1\n"),
            &["line 7", "whatever", "not a case field"],
        );
        bad(
            "[[case]]\nname = \"x\"\nmethod = \"fe\"\ncheck = \"stability\"\nexpect = 2\n",
            &["equation", "missing"],
        );
        bad("[[case]]\nname = \"x\"\n", &["line 1", "method", "missing"]);
        bad(
            "[[case]]\nname = \"x\"\nmethod = \"fe\"\nequation = \"spring\"\ncheck = \"stabilty\"\nexpect = 2\n",
            &["line 5", "stabilty"],
        );
        bad("x = 1\n", &["line 1", "x"]);
        bad("[[case]\n", &["line 1", "toml"]);
    }

    #[test]
    fn inf_means_unconditional_and_ssp_needs_no_equation() {
        let c = parse("c.toml", Path::new("."), &format!("{OK}expect = inf\n")).unwrap();
        assert_eq!(c[0].expect, Expect::Word("unconditional".into()));
        let c = parse(
            "c.toml",
            Path::new("."),
            "[[case]]\nname = \"x\"\nmethod = \"be\"\ncheck = \"ssp\"\nexpect = inf\n",
        )
        .unwrap();
        assert_eq!(c[0].expect, Expect::Word("inf".into()));
        assert!(run_case(&c[0]).unwrap().passed);
    }

    #[test]
    fn update_keeps_comments_tolerances_and_order() {
        let text = "# a comment\n[[case]]\nname = \"x\" # inline\nmethod = \"fe\"\nequation = \"damping\"\ncheck = \"stability\"\nexpect = 3.0 # wrong\ntol = 1e-6\n";
        let out = update(text, &[Expect::Number(2.0)]).unwrap();
        assert!(
            out.contains("# a comment") && out.contains("# inline") && out.contains("tol = 1e-6")
        );
        assert!(out.contains("expect = 2.0"), "{out}");
        let i = out.find("expect").unwrap();
        assert!(out.find("check").unwrap() < i && i < out.find("tol").unwrap());
    }
}
