//! Typed errors of the library. Each names the argument, the value and what is allowed, so the
//! command line can print it once and exit with code 2.

use std::path::PathBuf;

/// Everything that can go wrong before or while an analysis runs.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A command-line or file value outside its allowed range.
    #[error("invalid value '{value}' for {arg}: {allowed}")]
    InvalidArgument {
        arg: String,
        value: String,
        allowed: String,
    },

    /// A method name that the catalogue does not know.
    #[error("unknown method '{}'{}; run 'teq methods' for the list", crate::text::value(name), suggestion.as_ref().map(|s| format!(" (did you mean '{s}'?)")).unwrap_or_default())]
    UnknownMethod {
        name: String,
        suggestion: Option<String>,
    },

    /// An equation name that the catalogue does not know.
    #[error("unknown equation '{}'{}; run 'teq equations' for the list", crate::text::value(name), suggestion.as_ref().map(|s| format!(" (did you mean '{s}'?)")).unwrap_or_default())]
    UnknownEquation {
        name: String,
        suggestion: Option<String>,
    },

    /// A Butcher tableau file that cannot be read or is malformed.
    #[error("tableau file '{}': {field}: {message}", crate::text::shown_path(path))]
    Tableau {
        path: PathBuf,
        field: String,
        message: String,
    },

    /// A method that cannot integrate the given equation (a partitioned second-order scheme on
    /// a first-order equation, say).
    #[error("method '{method}' cannot integrate equation '{equation}': {reason}")]
    NotApplicable {
        method: String,
        equation: String,
        reason: String,
    },

    /// A matrix or vector argument that cannot be read (the message names the flag, the file
    /// and line, and what is allowed).
    #[error("{0}")]
    Input(String),

    /// A malformed case file: the file, the line and the field.
    #[error("{file}, line {line}: {field}: {message}")]
    CaseFile {
        file: String,
        line: usize,
        field: String,
        message: String,
    },

    /// A command whose estimated work exceeds the budget (`--max-steps`).
    #[error("{what} would take about {estimate:.1e} step-evaluations ({runs} run{}; a step-evaluation is one force evaluation of a one-degree-of-freedom equation), over the budget of {budget:.1e}: raise it with --max-steps {:.1e}, or ask for fewer, larger or shorter steps", if *runs == 1 { "" } else { "s" }, estimate * 1.01)]
    Budget {
        what: String,
        estimate: f64,
        runs: usize,
        budget: f64,
    },

    /// A command whose estimated memory exceeds what the machine has (checked whatever
    /// `--max-steps` says: the work budget is not a memory budget).
    #[error("{what} would need about {} of memory ({why}), more than the {} this machine has available: ask for fewer stages or degrees of freedom", crate::num::bytes(*need), crate::num::bytes(*have))]
    Memory {
        what: String,
        why: String,
        need: f64,
        have: f64,
    },

    /// Writing the output failed, which stopped the computation (the write error itself is
    /// reported by the caller).
    #[error("the output could not be written")]
    OutputFailed,

    /// The user asked to stop (Ctrl-C, SIGTERM).
    #[error("interrupted")]
    Interrupted,

    /// A numerical kernel that failed on finite input (an eigenvalue iteration that did not
    /// converge even after a similarity transform).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(arg: &str, value: impl ToString, allowed: impl Into<String>) -> Self {
        Error::InvalidArgument {
            arg: arg.to_string(),
            value: crate::text::value(&crate::num::shorten(value.to_string())),
            allowed: allowed.into(),
        }
    }

    /// [`Error::invalid`] for a file argument: the path is quoted by [`crate::text::path`]
    /// (whole unless absurdly long), so the file name is never cut off.
    pub fn invalid_path(arg: &str, path: &std::path::Path, allowed: impl Into<String>) -> Self {
        Error::InvalidArgument {
            arg: arg.to_string(),
            value: crate::text::shown_path(path),
            allowed: allowed.into(),
        }
    }
}

/// The closest name to `name` among `candidates`, if it is close enough to be a likely typo.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(name, c), c))
        .filter(|(score, _)| *score > 0.75)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c.to_string())
}

/// Why a step could not be taken. These are results of the run, not program errors: the
/// steppers return them and the equations that factor their own Newton matrices raise them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepError {
    /// The Newton matrix is singular at this step size.
    Singular,
    /// Newton's iteration did not reach its tolerance.
    NoConvergence { iterations: u32 },
}

/// Memory this machine has available for a command: `MemAvailable` of /proc/meminfo (without
/// it, no limit), or less when the environment variable `TEQ_MAX_MEMORY` (bytes, e.g. `4e9`)
/// says so.
pub fn available_memory() -> f64 {
    let cap = std::env::var("TEQ_MAX_MEMORY")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| *v > 0.0)
        .unwrap_or(f64::INFINITY);
    cap.min(machine_memory())
}

fn machine_memory() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(f64::INFINITY, |kb| kb * 1024.0)
}

/// `Err` when `need` bytes (for `why`) are more than the machine has available. Kept here, below
/// the equations, so that an equation can refuse a system too large to build before building it.
pub fn check_bytes(what: &str, need: f64, why: String) -> Result<()> {
    let have = available_memory();
    if need <= have {
        return Ok(());
    }
    Err(Error::Memory {
        what: what.into(),
        why,
        need,
        have,
    })
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
