//! The terminal: colour (`--color`, `NO_COLOR`), width (`COLUMNS`, else the terminal's), and
//! progress bars on standard error (only when it is a terminal; results never pass through
//! them).

use std::io::IsTerminal;
use std::sync::OnceLock;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::report::Style;

/// When to colour output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorChoice {
    /// Colour when writing to a terminal and `NO_COLOR` is unset (or empty).
    #[default]
    Auto,
    Always,
    Never,
}

static COLOR: OnceLock<ColorChoice> = OnceLock::new();

/// Record `--color` for the rest of the process.
pub fn set_color(c: ColorChoice) {
    let _ = COLOR.set(c);
}

fn no_color_env() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty())
        || std::env::var_os("TERM").is_some_and(|t| t == "dumb")
}

fn colour_for(is_terminal: bool) -> bool {
    match COLOR.get().copied().unwrap_or_default() {
        ColorChoice::Always => true,
        ColorChoice::Never => false,
        ColorChoice::Auto => is_terminal && !no_color_env(),
    }
}

/// The width to fit standard output to: `COLUMNS` when set to a number, else the terminal's
/// width when standard output is one, else none (every column).
pub fn stdout_width() -> Option<usize> {
    if let Some(c) = std::env::var("COLUMNS")
        .ok()
        .and_then(|c| c.trim().parse::<usize>().ok())
        .filter(|&c| c > 0)
    {
        return Some(c);
    }
    let out = std::io::stdout();
    if !out.is_terminal() {
        return None;
    }
    terminal_size::terminal_size_of(&out).map(|(w, _)| w.0 as usize)
}

/// How tables on standard output are drawn.
pub fn stdout_style() -> Style {
    Style {
        width: stdout_width(),
        color: colour_for(std::io::stdout().is_terminal()),
    }
}

/// Whether messages on standard error are coloured.
pub fn stderr_color() -> bool {
    colour_for(std::io::stderr().is_terminal())
}

/// `error:` in clap's style (bold red on a terminal), so that every error looks alike.
pub fn error_prefix() -> &'static str {
    if stderr_color() {
        "\x1b[1;31merror:\x1b[0m"
    } else {
        "error:"
    }
}

/// `warning:` in the same style (bold yellow).
pub fn warning_prefix() -> &'static str {
    if stderr_color() {
        "\x1b[1;33mwarning:\x1b[0m"
    } else {
        "warning:"
    }
}

/// A progress bar on standard error, hidden unless standard error is a terminal. Rows written
/// to standard output while it shows go through [`Progress::suspend`].
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    fn target() -> ProgressDrawTarget {
        if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        }
    }

    /// A bar counting `total` items of `what` (shown after it has run for a moment).
    pub fn bar(total: u64, what: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(total), Self::target());
        bar.set_style(
            ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} [{elapsed}, eta {eta}]")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(what.to_string());
        bar.enable_steady_tick(Duration::from_millis(200));
        Progress { bar }
    }

    /// A spinner for work of unknown length.
    pub fn spinner(what: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(None, Self::target());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message(what.to_string());
        bar.enable_steady_tick(Duration::from_millis(120));
        Progress { bar }
    }

    pub fn set(&self, done: u64) {
        self.bar.set_position(done);
    }

    pub fn inc(&self) {
        self.bar.inc(1);
    }

    /// Run `f` with the bar cleared from the terminal (for output that must not mix with it).
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        self.bar.suspend(f)
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
