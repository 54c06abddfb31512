//! The command line: clap definitions, shared argument groups, and one file per subcommand.
//! Arguments are resolved into validated library values (methods, equation, grid) before any
//! numerics run.

mod advise;
mod catalogue;
mod check;
mod given;
mod limits;
mod order;
mod plot;
mod shell;
mod sweep;
pub mod ui;
mod work;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use crate::analysis::{Grid, Spacing, parse_range};
use crate::equations::{
    self, AnyEquation, Flag, Kind, Params, Value, parse_complex as scalar_parse_complex,
};
use crate::methods::{Method, MethodOptions};
use crate::report::{self, Format, Report};

pub use given::Given;
pub use ui::ColorChoice;

/// teq: measure how time integrators behave on the test equations of the cs533d notes:
/// stability, monotonicity and damping limits, and convergence order.
#[derive(Debug, Parser)]
#[command(
    name = "teq",
    version,
    about,
    long_about = None,
    propagate_version = true,
    after_help = "Start with `teq sweep`, `teq limits` or `teq table`; docs/guide.md walks through them."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// When to colour status words and errors: auto (on a terminal, unless NO_COLOR is set),
    /// always, never.
    #[arg(long, global = true, value_enum, default_value_t = ui::ColorChoice::Auto)]
    pub color: ui::ColorChoice,
    /// Worker threads for the parallel runs [default: one per core]. Results do not depend on
    /// it.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
}

impl Cli {
    /// The command line as clap sees it, with negative numbers accepted as values everywhere
    /// (`--t-end -1` reaches teq's own check rather than clap's "unexpected argument").
    pub fn command_line() -> clap::Command {
        fn negative_numbers(cmd: clap::Command) -> clap::Command {
            let cmd = cmd.mut_args(|a| {
                if a.get_action().takes_values() {
                    a.allow_negative_numbers(true)
                } else {
                    a
                }
            });
            let names: Vec<String> = cmd
                .get_subcommands()
                .map(|c| c.get_name().to_string())
                .collect();
            names
                .iter()
                .fold(cmd, |cmd, name| cmd.mut_subcommand(name, negative_numbers))
        }
        negative_numbers(<Cli as clap::CommandFactory>::command())
    }

    /// Parse `teq` and the words after it as the process's arguments are parsed (a baseline's
    /// recorded command): negative numbers are values everywhere ([`negative_values`]).
    pub fn try_parse_words(words: &[String]) -> Result<Cli, clap::Error> {
        use clap::FromArgMatches;
        let args = std::iter::once("teq".to_string())
            .chain(words.iter().cloned())
            .map(std::ffi::OsString::from);
        let matches = Cli::command_line().try_get_matches_from(negative_values(args))?;
        Cli::from_arg_matches(&matches)
    }

    /// Parse the process's arguments (exits with clap's message and code 2 on a usage error).
    pub fn parse_args() -> Cli {
        use clap::FromArgMatches;
        let matches = Cli::command_line()
            .try_get_matches_from(negative_values(std::env::args_os()))
            .unwrap_or_else(|e| match e.kind() {
                clap::error::ErrorKind::InvalidUtf8 => {
                    eprintln!("{} {}", ui::error_prefix(), not_utf8_message());
                    std::process::exit(2)
                }
                // clap's message quotes a value whole (`--points` followed by 100 000
                // characters): printed through the same shortening as teq's own.
                _ if e.use_stderr() => {
                    let text = if clap_color() {
                        e.render().ansi().to_string()
                    } else {
                        e.render().to_string()
                    };
                    eprint!("{}", crate::text::message(&text));
                    std::process::exit(e.exit_code())
                }
                _ => e.exit(),
            });
        let mut explicit = Vec::new();
        let mut m = Some(&matches);
        while let Some(sub) = m {
            explicit.extend(
                sub.ids()
                    .filter(|id| {
                        sub.value_source(id.as_str())
                            == Some(clap::parser::ValueSource::CommandLine)
                    })
                    .map(|id| id.as_str().to_string()),
            );
            m = sub.subcommand().map(|(_, s)| s);
        }
        let _ = EXPLICIT.set(explicit);
        Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    }
}

/// Whether clap's own message would be coloured: on a terminal, unless `NO_COLOR` is set or
/// `--color never` was asked for (the command line did not parse, so as typed).
fn clap_color() -> bool {
    use std::io::IsTerminal;
    let args: Vec<String> = process_args();
    let never = args
        .windows(2)
        .any(|w| w[0] == "--color" && w[1] == "never")
        || args.iter().any(|a| a == "--color=never");
    let always = args
        .windows(2)
        .any(|w| w[0] == "--color" && w[1] == "always")
        || args.iter().any(|a| a == "--color=always");
    always
        || (!never
            && std::io::stderr().is_terminal()
            && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()))
}

/// Whether `s` reads as a negative number that clap's own test misses: `-inf`, `-nan`, an
/// exponent with a sign (`-1e-320`, `-2E+3`), a leading point (`-.5`). clap takes such a word
/// for a flag (`unexpected argument '-i' found`, naming neither the flag it was given to nor
/// what is allowed); joined to its flag, it reaches teq's own check of the value.
fn negative_number(s: &str) -> bool {
    let Some(rest) = s.strip_prefix('-') else {
        return false;
    };
    let lower = rest.to_ascii_lowercase();
    rest.starts_with(|c: char| c.is_ascii_digit() || c == '.')
        || lower.starts_with("inf")
        || lower.starts_with("nan")
}

/// The command line with each negative number that follows a flag joined to it
/// (`--t-end -inf` -> `--t-end=-inf`, `-m -1e-5` -> `-m-1e-5`), so that every value-taking flag
/// accepts every negative number as its value, as `allow_negative_numbers` does for the plain
/// ones (`-1`, `-0.5`, `-1e5`). Nothing after `--` is touched; a joined value is judged by the
/// flag's own parser (a switch such as `--no-timings` then says it takes no value).
pub fn negative_values<I: IntoIterator<Item = std::ffi::OsString>>(
    args: I,
) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    let mut done = false;
    for a in args {
        let text = a.to_str().map(str::to_string);
        let flag = out.last().and_then(|p| p.to_str()).and_then(|p| {
            let long = p.starts_with("--") && p.len() > 2 && !p.contains('=');
            let short = p.len() == 2 && p.starts_with('-') && p != "--" && !negative_number(p);
            (long || short).then(|| p.to_string())
        });
        if let (Some(v), Some(f), false) = (&text, flag, done)
            && negative_number(v)
        {
            let sep = if f.starts_with("--") { "=" } else { "" };
            *out.last_mut().expect("a flag before") = format!("{f}{sep}{v}").into();
            continue;
        }
        done |= text.as_deref() == Some("--");
        out.push(a);
    }
    out
}

/// clap's "invalid UTF-8" for a text argument (an inline matrix or a path read as text, such as
/// `--stiffness`, `-m tableau:PATH`), told with the argument and its value: file arguments
/// (`-o`, `--scene`, `--baseline`, case files) take any bytes, these take UTF-8 only.
fn not_utf8_message() -> String {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    let bad = args.iter().position(|a| a.to_str().is_none());
    let Some(i) = bad else {
        return "an argument is not UTF-8 text".into();
    };
    let value = args[i].to_string_lossy();
    // `--flag=VALUE`, `--flag VALUE`, or a positional.
    let (flag, value) = match value.split_once('=') {
        Some((f, v)) if f.starts_with('-') => (f.to_string(), v.to_string()),
        _ => match i.checked_sub(1).and_then(|p| args[p].to_str()) {
            Some(f) if f.starts_with('-') => (f.to_string(), value.to_string()),
            _ => ("an argument".to_string(), value.to_string()),
        },
    };
    format!(
        "invalid value '{}' for {flag}: not UTF-8 text; this argument is read as text (an inline \
         value or a file name), so give a file whose name is UTF-8",
        crate::text::value(&value)
    )
}

static EXPLICIT: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();

/// Whether the argument `id` (a field name: `damping_tol`, `equation`) was given on the command
/// line rather than taken from its default. False outside [`Cli::parse_args`] (a baseline's
/// recorded command, tests).
pub fn explicit(id: &str) -> bool {
    EXPLICIT.get().is_some_and(|e| e.iter().any(|x| x == id))
}

/// `long` given where nothing reads it: an error quoting the value.
pub fn unused(long: &str, value: impl ToString, why: &str) -> crate::Error {
    crate::Error::invalid(long, value, format!("{long} is not used {why}"))
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the methods: name, aliases, family, explicit or implicit, claimed order; with
    /// `-m`, what their tableaux' coefficients say (order conditions, stability function).
    Methods(catalogue::MethodsArgs),
    /// List the test equations with their parameters and defaults.
    Equations(catalogue::CatalogueArgs),
    /// Integrate each method at each step of a grid and report errors, growth and status.
    Sweep(Box<sweep::SweepArgs>),
    /// Stability, monotonicity and damping limits, measured and beside their closed forms.
    Limits(Box<limits::LimitsArgs>),
    /// Observed convergence order of x and v against the analytic solution.
    Order(Box<order::OrderArgs>),
    /// The notes' summary table (constant acceleration, spring, damping) rebuilt by measurement.
    Table(Box<order::TableArgs>),
    /// Draw a figure (PNG or SVG): trajectory, convergence, amplification, region.
    Plot(Box<plot::PlotArgs>),
    /// The step a scene can take: substeps per frame, cost, damping, the cheapest method.
    Advise(Box<advise::AdviseArgs>),
    /// Run regression cases (TOML files): exit 1 when a measured figure misses its expectation.
    Check(check::CheckArgs),
    /// Cost against error: errors, force evaluations, solves and timed runs; the Pareto front.
    Work(Box<work::WorkArgs>),
    /// Print a shell completion script (bash, zsh, fish, powershell, elvish).
    Completions(shell::CompletionsArgs),
    /// Print a man page (roff): `teq man > teq.1`, `teq man sweep > teq-sweep.1`.
    Man(shell::ManArgs),
}

thread_local! {
    static COMMAND: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The command line being run (after `teq`), recorded in the reports that `teq check
/// --baseline` measures again: the analyses leave their report's `command` empty, and the
/// command that asked for the report fills it in from here. Set by `main` (and by a baseline
/// for its re-run).
pub fn command_line() -> Vec<String> {
    COMMAND.with(|c| c.borrow().clone())
}

/// The process's arguments after the program name, as text: an argument that is not UTF-8 (a
/// file name such as `$'\377.csv'`) is read with U+FFFD in place of its bad bytes, here only,
/// where it is recorded or quoted; clap reads the arguments themselves as `OsString`s, so the
/// path is still opened as given.
pub fn process_args() -> Vec<String> {
    std::env::args_os()
        .skip(1)
        .map(|a| a.to_string_lossy().into_owned())
        .collect()
}

/// Record the command line of the reports that follow.
pub fn set_command_line(args: Vec<String>) {
    COMMAND.with(|c| *c.borrow_mut() = args);
}

/// Run a parsed command line. Ok(code) is 0 on success, 1 when a check failed.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    ui::set_color(cli.color);
    if let Some(n) = cli.threads {
        if !(1..=1024).contains(&n) {
            return Err(crate::Error::invalid("--threads", n, "from 1 to 1024 threads").into());
        }
        // Fails only when a pool exists already (a second call in one process): keep it.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    match cli.command {
        Command::Methods(a) => catalogue::methods(a),
        Command::Equations(a) => catalogue::equations(a),
        Command::Sweep(a) => sweep::run(*a),
        Command::Limits(a) => {
            limits_unused(&a)?;
            limits::run(*a)
        }
        Command::Order(a) => order::run(*a),
        Command::Table(a) => order::table(*a),
        Command::Plot(a) => plot::run(*a),
        Command::Advise(a) => advise::run(*a),
        Command::Check(a) => check::run(a),
        Command::Work(a) => work::run(*a),
        Command::Completions(a) => shell::completions(a),
        Command::Man(a) => shell::man(a),
    }
}

/// `--dt` and `--damping-tol` of `teq limits` where its equation has no figure they set: the
/// damping figures need an oscillating mode, the transient growth (also at `--dt`) a small
/// linear system.
fn limits_unused(a: &limits::LimitsArgs) -> anyhow::Result<()> {
    let (dt, tol) = (a.dt.is_some(), explicit("damping_tol"));
    if !(dt || tol) {
        return Ok(());
    }
    let eq = a.equation.resolve()?;
    let fe = Method::from_name("forward-euler", &MethodOptions::default())?;
    let an = crate::analysis::limits::Analyzer::new(&fe, &eq);
    let oscillates = an.modes().iter().any(|m| m.kind.oscillates());
    let why = format!(
        "by teq limits on equation '{}': it has no oscillating mode",
        eq.name()
    );
    if tol && !oscillates {
        return Err(unused("--damping-tol", a.damping_tol, &why).into());
    }
    if let Some(dt) = a.dt
        && !oscillates
        && !an.has_full_map()
    {
        return Err(unused("--dt", dt, &why).into());
    }
    Ok(())
}

/// `-m` and the options that shape a method.
#[derive(Debug, Args, Clone)]
pub struct MethodArgs {
    /// Methods: names or aliases separated by commas (any case), `all` (every built-in
    /// method), `notes` (the methods of the lecture notes), or `tableau:PATH` for a Butcher
    /// tableau file; parameters in the name, e.g. `newmark(beta=0.3025,gamma=0.6)`
    /// [default: the notes' methods that apply to the equation].
    #[arg(short = 'm', long = "methods", value_name = "METHODS")]
    pub methods: Option<String>,
    /// Newmark's beta (only with a plain newmark) [default: 0.25].
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// Newmark's gamma (only with a plain newmark) [default: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<f64>,
}

impl MethodArgs {
    /// The methods asked for; by default the notes' methods that apply to `eq` (every one when
    /// there is no equation). A method named explicitly that does not apply is an error saying
    /// which family does.
    pub fn resolve(&self, eq: Option<&AnyEquation>) -> crate::Result<Vec<Method>> {
        let opts = MethodOptions {
            beta: self.beta,
            gamma: self.gamma,
        };
        let methods = match &self.methods {
            Some(list) => {
                let mut methods = Method::parse_list(list, &opts)?;
                if let Some(e) = eq {
                    // `all` and `notes` stand for those of their methods that apply; a method
                    // named on its own must apply.
                    let named: Vec<String> = crate::methods::split_list(list)?
                        .into_iter()
                        .filter(|p| {
                            !p.eq_ignore_ascii_case("all") && !p.eq_ignore_ascii_case("notes")
                        })
                        .filter_map(|p| Method::from_name(p, &opts).ok())
                        .map(|m| m.name)
                        .collect();
                    for m in &methods {
                        if named.contains(&m.name) {
                            m.applies_to(e)?;
                        }
                    }
                    methods.retain(|m| m.applies_to(e).is_ok());
                }
                methods
            }
            None => Method::parse_list("notes", &opts)?
                .into_iter()
                .filter(|m| eq.is_none_or(|e| m.applies_to(e).is_ok()))
                .collect(),
        };
        // Each method once (`-m rk4,rk4,...` 2000 times ran 2000 identical analyses, past
        // any time limit under the budget): the first of each name from each source.
        let mut methods = methods;
        let mut kept: Vec<(String, Option<std::path::PathBuf>)> = Vec::new();
        methods.retain(|m| {
            let key = (m.name.clone(), m.source.clone());
            let new = !kept.contains(&key);
            if new {
                kept.push(key);
            }
            new
        });
        // Each warning once (`-m t.toml,t.toml`), shortened as errors are, and at most a few.
        let mut seen: Vec<&String> = Vec::new();
        for w in methods.iter().flat_map(|m| &m.warnings) {
            if !seen.contains(&w) {
                seen.push(w);
            }
        }
        for w in seen.iter().take(WARNINGS_MAX) {
            eprintln!("{} {}", ui::warning_prefix(), crate::text::message(w));
        }
        if seen.len() > WARNINGS_MAX {
            eprintln!(
                "{} ... and {} more warnings",
                ui::warning_prefix(),
                seen.len() - WARNINGS_MAX
            );
        }
        Ok(methods)
    }
}

/// The most warnings about the methods a command prints.
const WARNINGS_MAX: usize = 5;

/// `-e` and the equation's parameters (each only where the equation takes it). The flags are
/// those of the registry of equations ([`crate::equations::EQUATIONS`]), in its order, with its
/// help; they are added to each command by the [`clap::Args`] impl below.
#[derive(Debug, Clone)]
pub struct EquationArgs {
    /// `-e`: the equation's name.
    pub equation: String,
    /// The parameters given, in the registry's order of flags.
    pub given: Vec<(&'static Flag, ArgValue)>,
}

/// A parameter's value as clap parsed it: numbers parsed, states, matrices and pairs as text
/// (read by [`EquationArgs::resolve`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ArgValue {
    Real(f64),
    Complex(crate::equations::Complex<f64>),
    Text(String),
}

impl std::fmt::Display for ArgValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArgValue::Real(v) => write!(f, "{v}"),
            ArgValue::Complex(z) => write!(f, "{z}"),
            ArgValue::Text(s) => f.write_str(s),
        }
    }
}

const EQUATION_ID: &str = "equation";

impl EquationArgs {
    /// The value given for the flag named `name`.
    pub fn get(&self, name: &str) -> Option<&ArgValue> {
        self.given
            .iter()
            .find(|(f, _)| f.name == name)
            .map(|(_, v)| v)
    }

    /// Give (or, with None, withdraw) the flag `flag`, keeping the registry's order.
    pub fn set(&mut self, flag: &'static Flag, v: Option<ArgValue>) {
        self.given.retain(|(f, _)| !std::ptr::eq(*f, flag));
        if let Some(v) = v {
            self.given.push((flag, v));
            let order = equations::flags();
            self.given.sort_by_key(|(f, _)| {
                order
                    .iter()
                    .position(|g| std::ptr::eq(*g, *f))
                    .unwrap_or(usize::MAX)
            });
        }
    }

    /// The argument ids of `-e` and of every equation flag.
    pub fn ids() -> Vec<&'static str> {
        std::iter::once(EQUATION_ID)
            .chain(equations::flags().into_iter().map(|f| f.name))
            .collect()
    }
}

impl clap::FromArgMatches for EquationArgs {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        Self::from_arg_matches_mut(&mut m.clone())
    }
    fn from_arg_matches_mut(m: &mut clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut e = EquationArgs {
            equation: String::new(),
            given: Vec::new(),
        };
        e.update_from_arg_matches_mut(m)?;
        Ok(e)
    }
    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        self.update_from_arg_matches_mut(&mut m.clone())
    }
    fn update_from_arg_matches_mut(&mut self, m: &mut clap::ArgMatches) -> Result<(), clap::Error> {
        if let Some(name) = m.remove_one::<String>(EQUATION_ID) {
            self.equation = name;
        }
        for f in equations::flags() {
            let v = match f.kind {
                Kind::Real => m.remove_one::<f64>(f.name).map(ArgValue::Real),
                Kind::Complex => m.remove_one(f.name).map(ArgValue::Complex),
                _ => m.remove_one::<String>(f.name).map(ArgValue::Text),
            };
            if v.is_some() {
                self.set(f, v);
            }
        }
        Ok(())
    }
}

impl clap::Args for EquationArgs {
    fn group_id() -> Option<clap::Id> {
        Some(clap::Id::from("EquationArgs"))
    }
    fn augment_args(cmd: clap::Command) -> clap::Command {
        use clap::{Arg, ArgAction, value_parser};
        let names = equations::names().join(", ");
        let mut cmd = cmd
            .group(
                clap::ArgGroup::new("EquationArgs")
                    .multiple(true)
                    .args(Self::ids()),
            )
            .arg(
                Arg::new(EQUATION_ID)
                    .value_name("EQUATION")
                    .value_parser(value_parser!(String))
                    .action(ArgAction::Set)
                    .help(format!("Test equation: {names}"))
                    .short('e')
                    .long("equation")
                    .default_value(equations::DEFAULT_EQUATION),
            );
        for f in equations::flags() {
            let arg = Arg::new(f.name)
                .value_name(f.value_name)
                .action(ArgAction::Set)
                .help(f.help_text())
                .long(f.name);
            let arg = match f.kind {
                Kind::Real => arg.value_parser(value_parser!(f64)),
                Kind::Complex => arg.value_parser(scalar_parse_complex_arg),
                _ => arg.value_parser(value_parser!(String)),
            };
            // Matrices are paths or inline text, never negative numbers.
            let arg = match f.kind {
                Kind::Matrix => arg,
                _ => arg.allow_hyphen_values(true),
            };
            cmd = cmd.arg(arg);
        }
        cmd
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

/// A number (`0.5`) or a vector (inline, .csv, .mtx).
fn parse_state(arg: &str, s: &str) -> crate::Result<Value> {
    match s.trim().parse::<f64>() {
        Ok(v) => Ok(Value::Number(v)),
        Err(_) => crate::input::parse_vector(arg, s)
            .map(Value::Vector)
            .map_err(|e| crate::Error::Input(e.to_string())),
    }
}

fn parse_pair(arg: &str, s: &str) -> crate::Result<(f64, f64)> {
    let bad = || crate::Error::invalid(arg, s, "two numbers ALPHA,BETA, e.g. 0.1,0.01");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

fn scalar_parse_complex_arg(s: &str) -> Result<crate::equations::Complex<f64>, String> {
    scalar_parse_complex(s).map_err(|e| e.to_string())
}

impl EquationArgs {
    pub fn resolve(&self) -> crate::Result<AnyEquation> {
        let mut p = Params::default();
        // The states first, then the matrices and pairs: the order their text is read in.
        let text = |f: &Flag| match self.get(f.name) {
            Some(ArgValue::Text(s)) => Some(s.clone()),
            _ => None,
        };
        for f in equations::flags() {
            let arg = f.long();
            let v = match (f.kind, self.get(f.name)) {
                (_, None) => continue,
                (Kind::Real, Some(ArgValue::Real(v))) => Value::Real(*v),
                (Kind::Complex, Some(ArgValue::Complex(z))) => Value::Complex(*z),
                (Kind::State, _) => parse_state(&arg, &text(f).unwrap_or_default())?,
                (Kind::Matrix, _) => Value::Matrix(
                    crate::input::parse_matrix(&arg, &text(f).unwrap_or_default())
                        .map_err(|e| crate::Error::Input(e.to_string()))?,
                ),
                (Kind::Pair, _) => {
                    let (a, b) = parse_pair(&arg, &text(f).unwrap_or_default())?;
                    Value::Pair(a, b)
                }
                (_, Some(other)) => {
                    return Err(crate::Error::invalid(&arg, other, "a number"));
                }
            };
            p.set(f.name, v);
        }
        AnyEquation::from_name(&self.equation, &p)
    }
}

/// `-f` and `-o`.
#[derive(Debug, Args, Clone)]
pub struct OutputArgs {
    /// Output format (default: from the extension of -o, else a table).
    #[arg(short = 'f', long = "format", value_enum)]
    pub format: Option<Format>,
    /// Output file, or `-` for standard output (the default).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
}

impl OutputArgs {
    /// The format asked for (or named by the extension of `-o`).
    pub fn format(&self) -> Format {
        Format::resolve(self.format, self.output.as_deref())
    }

    /// Open the destination now, before any work, so that a bad `-o` fails fast.
    pub fn open(&self) -> anyhow::Result<report::Sink> {
        report::Sink::create(self.output.as_deref())
    }

    /// How a table is drawn on this destination: fitted and coloured on standard output only.
    pub fn style(&self, sink: &report::Sink) -> report::Style {
        if sink.is_stdout() {
            ui::stdout_style()
        } else {
            report::Style::PLAIN
        }
    }

    /// Render a whole report into `sink` and make it final.
    pub fn write_to<R: Report>(&self, mut sink: report::Sink, r: &R) -> anyhow::Result<()> {
        use std::io::Write;
        let text = report::render(r, self.format(), &self.style(&sink))?;
        sink.write_all(text.as_bytes())
            .map_err(|e| anyhow::Error::new(e).context(sink.describe()))?;
        sink.finish()
    }

    /// Open, render and write a whole report.
    pub fn write<R: Report>(&self, r: &R) -> anyhow::Result<()> {
        let sink = self.open()?;
        self.write_to(sink, r)
    }
}

/// `--max-steps`: the budget of work a command may take.
#[derive(Debug, Args, Clone)]
pub struct BudgetArgs {
    /// Budget of work in step-evaluations (time steps x force evaluations per step x size of
    /// the equation, summed over the runs); a command estimated over it is refused before it
    /// starts. `inf` lifts the limit.
    #[arg(long = "max-steps", value_name = "N", default_value_t = crate::analysis::budget::DEFAULT_MAX_STEPS)]
    pub max_steps: f64,
}

impl BudgetArgs {
    pub fn resolve(&self) -> crate::Result<crate::analysis::budget::Budget> {
        crate::analysis::budget::Budget::new(self.max_steps)
    }
}

/// `--dt MIN:MAX`, `--points`, `--spacing`.
#[derive(Debug, Args, Clone)]
pub struct GridArgs {
    /// Step sizes `MIN:MAX` (or one step) [default: 0.01:2.5 for sweep; for work, scaled dt
    /// 1e-3:0.5 divided by the rate].
    #[arg(long = "dt", value_name = "MIN:MAX", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Number of step sizes in the grid [default: 6 for sweep, 12 for work].
    #[arg(long)]
    pub points: Option<usize>,
    /// Grid spacing.
    #[arg(long, value_enum, default_value_t = SpacingArg::Log)]
    pub spacing: SpacingArg,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SpacingArg {
    Log,
    Lin,
}

impl GridArgs {
    pub fn resolve(&self, default: &str, default_points: usize) -> crate::Result<Grid> {
        let (min, max) = parse_range(self.dt.as_deref().unwrap_or(default))?;
        let spacing = match self.spacing {
            SpacingArg::Log => Spacing::Log,
            SpacingArg::Lin => Spacing::Lin,
        };
        Grid::new(min, max, self.points.unwrap_or(default_points), spacing)
    }
}

/// `--t-end` or `--periods`.
#[derive(Debug, Args, Clone)]
pub struct TimeArgs {
    /// End time T (default: 10 / rate, or 10 when the equation has no rate).
    #[arg(long = "t-end", value_name = "T", conflicts_with = "periods")]
    pub t_end: Option<f64>,
    /// End time as a number of periods of the true oscillation.
    #[arg(long, value_name = "P")]
    pub periods: Option<f64>,
}

/// The default end time, 10 / rate, refused when the rate makes it infinite or zero.
pub fn default_t_end(eq: &AnyEquation) -> crate::Result<f64> {
    let t = eq.default_t_end();
    if !(t.is_finite() && t > 0.0) {
        return Err(crate::Error::Input(format!(
            "the default end time T = 10 / rate is {} for this equation (rate = {}): give --t-end",
            crate::num::Num(t),
            crate::num::Num(eq.rate().unwrap_or(1.0))
        )));
    }
    Ok(t)
}

/// The default step range `lo / rate : hi / rate` (scaled steps `lo` to `hi`), refused when
/// the rate makes it infinite or zero.
pub fn default_dt_range(eq: &AnyEquation, lo: f64, hi: f64) -> crate::Result<(f64, f64)> {
    let r = eq.rate().unwrap_or(1.0);
    let (min, max) = (lo / r, hi / r);
    if !(min.is_finite() && max.is_finite() && min > 0.0) {
        return Err(crate::Error::Input(format!(
            "the default steps dt = {lo} / rate to {hi} / rate are {}:{} for this equation \
             (rate = {}): give --dt",
            crate::num::Num(min),
            crate::num::Num(max),
            crate::num::Num(r)
        )));
    }
    Ok((min, max))
}

impl TimeArgs {
    pub fn resolve(&self, eq: &AnyEquation) -> crate::Result<f64> {
        use crate::Error;
        if let Some(t) = self.t_end {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::invalid("--t-end", t, "a finite time > 0"));
            }
            return Ok(t);
        }
        if let Some(p) = self.periods {
            if !(p.is_finite() && p > 0.0) {
                return Err(Error::invalid(
                    "--periods",
                    p,
                    "a finite number of periods > 0",
                ));
            }
            let period = eq.period().ok_or_else(|| {
                Error::invalid(
                    "--periods",
                    p,
                    format!("equation '{}' does not oscillate; use --t-end", eq.name()),
                )
            })?;
            let t = p * period;
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::invalid(
                    "--periods",
                    p,
                    format!(
                        "{} periods of {} make T = {}, not a finite time > 0",
                        crate::num::Num(p),
                        crate::num::Num(period),
                        crate::num::Num(t)
                    ),
                ));
            }
            return Ok(t);
        }
        default_t_end(eq)
    }
}
