//! The registry's machinery: how an equation describes itself ([`Description`]: its name,
//! formula, typed parameters, construction, rate and figure labels), the parameter values a
//! user gives ([`Params`], [`Values`]), and what the rest of teq derives from the registry
//! ([`super::EQUATIONS`]): `-e` names and suggestions, `teq equations`, the command-line flags
//! and their help, the fields of case and scene files, unused-parameter errors, figure labels.
//! Nothing outside `src/equations/` names an equation or spells one of its parameters.

use serde::Serialize;

use std::collections::BTreeMap;

use super::{AnyEquation, Complex, EQUATIONS, RATE_RANGE};
use crate::error::{Error, Result};
use crate::input::MatrixData;

/// What a parameter's value is, and so how each input reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A real number.
    Real,
    /// A real or complex number (`-1`, `2i`, `-1+2i`).
    Complex,
    /// An initial state: a number, or a vector for a system (inline, .csv or .mtx).
    State,
    /// A matrix: inline `[[..],[..]]`, a .csv or a .mtx file.
    Matrix,
    /// Two numbers `A,B` (`[a, b]` in a case or scene file).
    Pair,
}

impl Kind {
    /// Where the flags of this kind stand among the others (coefficients, then the initial
    /// state, then matrices), so that the help lists them in that order.
    fn rank(self) -> u8 {
        match self {
            Kind::Real | Kind::Complex => 0,
            Kind::State => 1,
            Kind::Matrix | Kind::Pair => 2,
        }
    }
}

/// A flag a parameter is given by: `--NAME` on the command line, `NAME` in a case file and
/// in a scene file's `[equation]` table. Equations that share a flag share its definition.
#[derive(Debug, PartialEq)]
pub struct Flag {
    pub name: &'static str,
    pub kind: Kind,
    /// The help text before its default (the registry adds `[default: ...]` from the
    /// equations that take the flag).
    pub help: &'static str,
    /// Said after the defaults in the help.
    pub note: Option<&'static str>,
    /// The value's name in the help (`K`, `MATRIX`, `ALPHA,BETA`).
    pub value_name: &'static str,
}

impl Flag {
    /// `--NAME`.
    pub fn long(&self) -> String {
        format!("--{}", self.name)
    }

    /// The help text: the flag's meaning and the defaults of the equations that take it,
    /// e.g. `[default: 0; 1 for damping and drag]`.
    pub fn help_text(&'static self) -> String {
        // (default, equations), in the registry's order.
        let mut groups: Vec<(String, Vec<&str>)> = Vec::new();
        for d in EQUATIONS {
            for p in d.params.iter().filter(|p| std::ptr::eq(p.flag, self)) {
                if let Default::Number(v) = p.default {
                    match groups.iter_mut().find(|(g, _)| *g == v.to_string()) {
                        Some((_, names)) => names.push(d.name),
                        None => groups.push((v.to_string(), vec![d.name])),
                    }
                }
            }
        }
        let mut parts: Vec<String> = Vec::new();
        let largest = groups.iter().map(|(_, n)| n.len()).max().unwrap_or(0);
        let leads = groups.first().is_some_and(|(_, n)| {
            n.len() == largest && groups.iter().skip(1).all(|(_, m)| m.len() < largest)
        });
        let sep = if leads || groups.len() <= 1 {
            "; "
        } else {
            ", "
        };
        for (i, (v, names)) in groups.iter().enumerate() {
            if groups.len() == 1 || (i == 0 && leads) {
                parts.push(v.clone());
            } else {
                parts.push(format!("{v} for {}", and_list(names)));
            }
        }
        let mut default = parts.join(sep);
        if let Some(note) = self.note {
            if !default.is_empty() {
                default.push_str("; ");
            }
            default.push_str(note);
        }
        if default.is_empty() {
            self.help.to_string()
        } else {
            format!("{} [default: {default}]", self.help)
        }
    }
}

/// The initial position (or the state of a first-order equation), which every equation takes.
pub static X0: Flag = Flag {
    name: "x0",
    kind: Kind::State,
    help: "Initial position: a number, or a vector for a system (inline `[1, 0.5]`, .csv or .mtx)",
    note: Some("a system's excites every mode, see docs/systems.md"),
    value_name: "X0",
};

/// The initial velocity of a second-order equation.
pub static V0: Flag = Flag {
    name: "v0",
    kind: Kind::State,
    help: "Initial velocity, a number or a vector",
    note: None,
    value_name: "V0",
};

/// `a`, `a and b`, `a, b and c`.
fn and_list(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// A parameter's default: a number, or a description (`(required)`, `identity`, a formula).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Default {
    Number(f64),
    Text(&'static str),
}

impl std::fmt::Display for Default {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Default::Number(v) => write!(f, "{v}"),
            Default::Text(t) => f.write_str(t),
        }
    }
}

/// What a real parameter's value must be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Check {
    /// Finite.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
}

impl Check {
    pub fn apply(self, arg: &str, v: f64) -> Result<f64> {
        match self {
            Check::Finite => finite(arg, v),
            Check::Positive => positive(arg, v),
            Check::NonNegative => non_negative(arg, v),
        }
    }
}

/// One parameter of one equation.
#[derive(Debug)]
pub struct Param {
    pub flag: &'static Flag,
    pub default: Default,
    /// Its meaning, as `teq equations` shows it.
    pub meaning: &'static str,
    /// What a real value (or one number of a state) must be.
    pub check: Check,
}

/// The plane of a region map of an equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RegionPlane {
    /// `z = h lambda`.
    Complex,
    /// `(dt sqrt(K), dt D)`.
    SecondOrder,
}

/// An equation's description of itself: everything the rest of teq knows about it.
pub struct Description {
    pub name: &'static str,
    /// Other names `-e` accepts.
    pub aliases: &'static [&'static str],
    pub formula: &'static str,
    /// 1 for `y' = f(t, y)`, 2 for `a = a(t, x, v)`.
    pub order: u32,
    /// Its parameters, in the order `teq equations` lists them.
    pub params: &'static [Param],
    /// The rate that scales dt, as `teq equations` states it.
    pub rate: &'static str,
    /// The label of the scaled-step axis of its figures (`dt·√K`).
    pub scaled_label: &'static str,
    /// The plane of its region map, if it has one.
    pub plane: Option<RegionPlane>,
    /// One degree of freedom: a vector state must have exactly one entry.
    pub one_dof: bool,
    /// Build the validated equation from the given values.
    pub build: fn(&Values) -> Result<AnyEquation>,
}

impl std::fmt::Debug for Description {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Description")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl Description {
    /// The equation with the parameters `p` (its defaults for the rest), as `-e` builds it.
    pub fn with(&self, p: &Params) -> Result<AnyEquation> {
        AnyEquation::from_name(self.name, p)
    }

    /// The equation with its defaults.
    pub fn default_equation(&self) -> Result<AnyEquation> {
        self.with(&Params::default())
    }

    /// The flags this equation takes, as `--NAME`.
    pub fn takes(&self) -> Vec<String> {
        self.params.iter().map(|p| p.flag.long()).collect()
    }

    pub fn takes_flag(&self, flag: &Flag) -> bool {
        self.params.iter().any(|p| std::ptr::eq(p.flag, flag))
    }

    /// The parameter given by `flag`, if this equation takes it.
    pub fn param(&self, flag: &Flag) -> Option<&'static Param> {
        self.params.iter().find(|p| std::ptr::eq(p.flag, flag))
    }
}

/// The description of the equation named `name` (or one of its aliases).
pub fn lookup(name: &str) -> Option<&'static Description> {
    EQUATIONS
        .iter()
        .copied()
        .find(|d| d.name == name || d.aliases.contains(&name))
}

/// The names `-e` accepts, in the registry's order.
pub fn names() -> Vec<&'static str> {
    EQUATIONS.iter().map(|d| d.name).collect()
}

/// Every flag of the registry once: coefficients, then initial state, then matrices, each
/// in the order of first appearance.
pub fn flags() -> Vec<&'static Flag> {
    let mut out: Vec<&'static Flag> = Vec::new();
    for d in EQUATIONS {
        for p in d.params {
            if !out.iter().any(|f| std::ptr::eq(*f, p.flag)) {
                out.push(p.flag);
            }
        }
    }
    out.sort_by_key(|f| f.kind.rank());
    out
}

/// The flag named `name` (without dashes).
pub fn flag(name: &str) -> Option<&'static Flag> {
    flags().into_iter().find(|f| f.name == name)
}

/// A parameter's value as given.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Complex(Complex<f64>),
    /// A state given as one number.
    Number(f64),
    /// A state given as a vector.
    Vector(Vec<f64>),
    Matrix(MatrixData),
    Pair(f64, f64),
}

impl Value {
    /// How an error quotes the value.
    fn shown(&self) -> String {
        match self {
            Value::Real(v) | Value::Number(v) => v.to_string(),
            Value::Complex(z) => z.to_string(),
            Value::Vector(v) => format!("a vector of {} entries", v.len()),
            Value::Matrix(m) => format!("a {} x {} matrix", m.rows(), m.cols()),
            Value::Pair(a, b) => format!("{},{}", crate::num::Num(*a), crate::num::Num(*b)),
        }
    }
}

/// The parameters a user gives, by flag name without dashes (`k`, `x0`, `stiffness`): how the
/// command line, case files and scene files pass them. The named fields are a typed shorthand
/// for the parameters the first equations introduced (`Params { k: Some(4.0), ..default() }`);
/// a value in `values` is given the same way.
#[derive(Clone, Debug, Default)]
pub struct Params {
    pub lambda: Option<Complex<f64>>,
    pub g: Option<f64>,
    pub k: Option<f64>,
    pub d: Option<f64>,
    pub c: Option<f64>,
    pub x0: Option<f64>,
    pub v0: Option<f64>,
    /// A system's initial state (a vector, one entry per degree of freedom).
    pub x0_vec: Option<Vec<f64>>,
    pub v0_vec: Option<Vec<f64>>,
    /// `-e linear`: the Jacobian.
    pub jacobian: Option<MatrixData>,
    /// `-e system`: mass, stiffness, damping matrices or Rayleigh coefficients.
    pub mass: Option<MatrixData>,
    pub stiffness: Option<MatrixData>,
    pub damping: Option<MatrixData>,
    pub rayleigh: Option<(f64, f64)>,
    /// Any parameter by its flag name (without dashes).
    pub values: BTreeMap<String, Value>,
}

impl Params {
    /// Set the parameter `name` (without dashes).
    pub fn set(&mut self, name: &str, v: Value) {
        self.values.insert(name.to_string(), v);
    }

    /// Every value given, by flag name (the typed fields first, `values` over them).
    fn all(&self) -> BTreeMap<String, Value> {
        let mut m = BTreeMap::new();
        let mut put = |name: &str, v: Option<Value>| {
            if let Some(v) = v {
                m.insert(name.to_string(), v);
            }
        };
        put("lambda", self.lambda.map(Value::Complex));
        put("g", self.g.map(Value::Real));
        put("k", self.k.map(Value::Real));
        put("d", self.d.map(Value::Real));
        put("c", self.c.map(Value::Real));
        put(
            "x0",
            (self.x0_vec.clone().map(Value::Vector)).or(self.x0.map(Value::Number)),
        );
        put(
            "v0",
            (self.v0_vec.clone().map(Value::Vector)).or(self.v0.map(Value::Number)),
        );
        put("jacobian", self.jacobian.clone().map(Value::Matrix));
        put("mass", self.mass.clone().map(Value::Matrix));
        put("stiffness", self.stiffness.clone().map(Value::Matrix));
        put("damping", self.damping.clone().map(Value::Matrix));
        put("rayleigh", self.rayleigh.map(|(a, b)| Value::Pair(a, b)));
        for (k, v) in &self.values {
            m.insert(k.clone(), v.clone());
        }
        m
    }
}

/// The values given to one equation, read through its parameters: a missing value takes the
/// parameter's default, a real one is checked against the parameter's [`Check`].
pub struct Values {
    pub name: &'static str,
    map: BTreeMap<String, Value>,
}

impl Values {
    fn get(&self, p: &Param) -> Option<&Value> {
        self.map.get(p.flag.name)
    }

    /// A real parameter (or a state given as one number), its default if not given.
    pub fn real(&self, p: &Param) -> Result<f64> {
        let v = match self.get(p) {
            Some(Value::Real(v) | Value::Number(v)) => *v,
            Some(Value::Complex(z)) if z.im == 0.0 => z.re,
            Some(other) => {
                return Err(Error::invalid(&p.flag.long(), other.shown(), "a number"));
            }
            None => match p.default {
                Default::Number(v) => v,
                Default::Text(_) => {
                    return Err(Error::invalid(
                        &p.flag.long(),
                        "(missing)",
                        format!("equation '{}' needs {}", self.name, p.flag.long()),
                    ));
                }
            },
        };
        p.check.apply(&p.flag.long(), v)
    }

    /// A real or complex parameter, its default if not given (unchecked).
    pub fn complex(&self, p: &Param) -> Complex<f64> {
        match self.get(p) {
            Some(Value::Complex(z)) => *z,
            Some(Value::Real(v) | Value::Number(v)) => Complex::new(*v, 0.0),
            _ => match p.default {
                Default::Number(v) => Complex::new(v, 0.0),
                Default::Text(_) => Complex::new(0.0, 0.0),
            },
        }
    }

    /// A state as given (a number becomes a vector of one entry), None for its default.
    pub fn vector(&self, p: &Param) -> Option<Vec<f64>> {
        match self.get(p)? {
            Value::Vector(v) => Some(v.clone()),
            Value::Number(v) | Value::Real(v) => Some(vec![*v]),
            _ => None,
        }
    }

    /// Whether the parameter was given.
    pub fn given(&self, p: &Param) -> bool {
        self.get(p).is_some()
    }

    pub fn matrix(&self, p: &Param) -> Option<MatrixData> {
        match self.get(p)? {
            Value::Matrix(m) => Some(m.clone()),
            _ => None,
        }
    }

    /// A required matrix: `Err` naming the flag when it is missing.
    pub fn required_matrix(&self, p: &Param, what: &str) -> Result<MatrixData> {
        self.matrix(p).ok_or_else(|| {
            Error::invalid(
                &p.flag.long(),
                "(missing)",
                format!("equation '{}' needs {} {what}", self.name, p.flag.long()),
            )
        })
    }

    pub fn pair(&self, p: &Param) -> Option<(f64, f64)> {
        match self.get(p)? {
            Value::Pair(a, b) => Some((*a, *b)),
            _ => None,
        }
    }
}

/// One row of `teq equations`.
#[derive(Clone, Debug, Serialize)]
pub struct EquationInfo {
    pub name: &'static str,
    pub formula: &'static str,
    pub order: u32,
    pub parameters: Vec<ParamInfo>,
    pub rate: &'static str,
}

#[derive(Clone, Debug, Serialize)]
pub struct ParamInfo {
    pub flag: String,
    pub default: String,
    pub meaning: &'static str,
}

/// The catalogue shown by `teq equations`, from the registry.
pub fn catalogue() -> Vec<EquationInfo> {
    EQUATIONS
        .iter()
        .map(|d| EquationInfo {
            name: d.name,
            formula: d.formula,
            order: d.order,
            parameters: d
                .params
                .iter()
                .map(|p| ParamInfo {
                    flag: p.flag.long(),
                    default: p.default.to_string(),
                    meaning: p.meaning,
                })
                .collect(),
            rate: d.rate,
        })
        .collect()
}

pub fn finite(arg: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(arg, v, "a finite number"))
    }
}

pub fn positive(arg: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(arg, v, "a finite number > 0"))
    }
}

pub fn non_negative(arg: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(arg, v, "a finite number >= 0"))
    }
}

/// Whether the rate that `v` sets (`rate`) is zero or within [`RATE_RANGE`].
pub fn representable(arg: &str, v: impl ToString, rate: f64, what: &str) -> Result<()> {
    if rate == 0.0 || (1.0 / RATE_RANGE..=RATE_RANGE).contains(&rate) {
        Ok(())
    } else {
        Err(Error::invalid(
            arg,
            v,
            format!(
                "a value whose rate {what} = {} lies within 1e-150 to 1e150 (the one-step maps \
                 square rates and multiply them by steps; beyond this double precision \
                 overflows or underflows)",
                crate::num::Num(rate)
            ),
        ))
    }
}

impl AnyEquation {
    /// Build an equation from its name and the user's parameters, rejecting parameters that
    /// the equation does not take (so that a typo is not silently ignored).
    pub fn from_name(name: &str, p: &Params) -> Result<Self> {
        let d = lookup(name).ok_or_else(|| Error::UnknownEquation {
            name: name.to_string(),
            suggestion: crate::error::suggest(name, names()),
        })?;
        let mut map = p.all();
        for f in flags() {
            if let Some(v) = map.get(f.name)
                && !d.takes_flag(f)
            {
                return Err(Error::invalid(
                    &f.long(),
                    v.shown(),
                    format!(
                        "equation '{}' does not take {}; it takes {}",
                        d.name,
                        f.long(),
                        d.takes().join(", ")
                    ),
                ));
            }
        }
        if let Some(unknown) = map.keys().find(|k| flag(k).is_none()) {
            return Err(Error::invalid(
                &format!("--{unknown}"),
                map[unknown].shown(),
                format!(
                    "a parameter of some equation; equation '{}' takes {}",
                    d.name,
                    d.takes().join(", ")
                ),
            ));
        }
        if d.one_dof {
            // One degree of freedom: a vector state must have one entry.
            for param in d.params.iter().filter(|p| p.flag.kind == Kind::State) {
                if let Some(Value::Vector(v)) = map.get(param.flag.name) {
                    if v.len() != 1 {
                        return Err(Error::invalid(
                            &param.flag.long(),
                            format!("a vector of {} entries", v.len()),
                            format!(
                                "one number: equation '{}' has one degree of freedom",
                                d.name
                            ),
                        ));
                    }
                    let one = Value::Number(v[0]);
                    map.insert(param.flag.name.to_string(), one);
                }
            }
        }
        (d.build)(&Values { name: d.name, map })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_equation_suggests_nearest() {
        let err = AnyEquation::from_name("sprng", &Params::default()).unwrap_err();
        assert!(err.to_string().contains("did you mean 'spring'"), "{err}");
    }

    #[test]
    fn rejects_parameters_the_equation_does_not_take() {
        let p = Params {
            d: Some(1.0),
            ..Params::default()
        };
        let err = AnyEquation::from_name("spring", &p)
            .unwrap_err()
            .to_string();
        assert!(err.contains("--d") && err.contains("'1'"), "{err}");
    }

    #[test]
    fn rejects_non_positive_stiffness() {
        for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let p = Params {
                k: Some(k),
                ..Params::default()
            };
            let err = AnyEquation::from_name("spring", &p).unwrap_err();
            assert!(err.to_string().contains("--k"), "{err}");
        }
    }

    #[test]
    fn every_name_is_unique_and_every_flag_has_one_kind() {
        let names = names();
        for (i, n) in names.iter().enumerate() {
            assert!(!names[i + 1..].contains(n), "{n} twice");
        }
        let fs = flags();
        for (i, f) in fs.iter().enumerate() {
            assert!(
                fs[i + 1..].iter().all(|g| g.name != f.name),
                "{} twice",
                f.name
            );
        }
    }

    #[test]
    fn help_states_each_equations_default() {
        assert_eq!(and_list(&["a", "b", "c"]), "a, b and c");
        for f in flags() {
            let h = f.help_text();
            for d in EQUATIONS {
                if let Some(p) = d.param(f)
                    && let Default::Number(v) = p.default
                {
                    assert!(h.contains(&v.to_string()), "{}: {h}", f.name);
                }
            }
        }
    }
}
