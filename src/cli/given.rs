//! Context at the edge: an error is told in the terms of the command line the user typed.
//!
//! The library's typed errors carry the value it checked (a number re-rendered as `NaN`, a
//! complex `-1+0i`, a matrix described as `a 1 x 2 matrix`). When the flag an error names is
//! on the command line, the message quotes the text typed for it instead; an unknown method or
//! equation names the flag (`-m/--methods`, `-e/--equation`) it came from.

use crate::Error;

/// The command line after the program name, with the short forms of its long flags.
pub struct Given {
    args: Vec<String>,
    shorts: Vec<(String, char)>,
    /// Long flags that take no value (`--velocity`, `--no-timings`): the word after one is
    /// the next argument, not its value.
    switches: Vec<String>,
}

impl Given {
    /// The process's command line.
    pub fn from_env() -> Given {
        Given::new(super::process_args())
    }

    pub fn new(args: Vec<String>) -> Given {
        fn collect(cmd: &clap::Command, out: &mut Vec<(String, char)>, sw: &mut Vec<String>) {
            for a in cmd.get_arguments() {
                if let (Some(l), Some(s)) = (a.get_long(), a.get_short())
                    && !out.iter().any(|(x, _)| x == l)
                {
                    out.push((l.to_string(), s));
                }
                if let Some(l) = a.get_long()
                    && !a.get_action().takes_values()
                    && !sw.iter().any(|x| x == l)
                {
                    sw.push(l.to_string());
                }
            }
            for c in cmd.get_subcommands() {
                collect(c, out, sw);
            }
        }
        let (mut shorts, mut switches) = (Vec::new(), Vec::new());
        collect(&super::Cli::command_line(), &mut shorts, &mut switches);
        Given {
            args,
            shorts,
            switches,
        }
    }

    /// The text typed for `--long` (`--long V`, `--long=V`, `-s V`, `-sV`): the last one.
    /// A switch has no typed value.
    pub fn value(&self, long: &str) -> Option<String> {
        if self.switches.iter().any(|x| x == long) {
            return None;
        }
        let short = self.shorts.iter().find(|(l, _)| l == long).map(|(_, s)| *s);
        let long_flag = format!("--{long}");
        let mut found = None;
        let mut i = 0;
        while i < self.args.len() {
            let a = &self.args[i];
            if a == "--" {
                break;
            }
            let next = || self.args.get(i + 1).cloned();
            if *a == long_flag {
                found = next();
                i += 1;
            } else if let Some(v) = a.strip_prefix(&format!("{long_flag}=")) {
                found = Some(v.to_string());
            } else if let Some(s) = short
                && let Some(rest) = a.strip_prefix(&format!("-{s}"))
                && !a.starts_with("--")
            {
                if rest.is_empty() {
                    found = next();
                    i += 1;
                } else {
                    found = Some(rest.strip_prefix('=').unwrap_or(rest).to_string());
                }
            }
            i += 1;
        }
        found
    }

    /// Whether `--long` (or its short form) is on the command line.
    pub fn has(&self, long: &str) -> bool {
        self.value(long).is_some()
    }

    /// The flag as a message names it: `-m/--methods`, or `--k`.
    pub fn flag(&self, long: &str) -> String {
        match self.shorts.iter().find(|(l, _)| l == long) {
            Some((_, s)) => format!("-{s}/--{long}"),
            None => format!("--{long}"),
        }
    }

    /// Restate `e` in the terms of this command line.
    pub fn restate(&self, mut e: anyhow::Error) -> anyhow::Error {
        let Some(err) = e.downcast_mut::<Error>() else {
            return e;
        };
        let context = match err {
            Error::InvalidArgument {
                arg,
                value,
                allowed,
            } => {
                // `--k`, or `-m/--methods`: the long name.
                let long = arg
                    .split('/')
                    .find_map(|p| p.strip_prefix("--"))
                    .map(str::to_string);
                if let Some(long) = long
                    && let Some(raw) = self.value(&long)
                    && !raw.contains(value.as_str())
                {
                    // A description (`a 1 x 2 matrix`, `entry (1, 2) = NaN`) stays beside it.
                    if value.contains(' ') {
                        *allowed = format!("{value}: {allowed}");
                    }
                    *value = crate::text::value(&crate::num::shorten(raw));
                }
                None
            }
            Error::UnknownMethod { .. } if self.has("methods") => Some(self.flag("methods")),
            Error::UnknownEquation { .. } if self.has("equation") => Some(self.flag("equation")),
            Error::Tableau { .. } if self.has("methods") => Some(self.flag("methods")),
            _ => None,
        };
        match context {
            Some(c) => e.context(c),
            None => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn given(args: &[&str]) -> Given {
        Given::new(args.iter().map(|s| s.to_string()).collect())
    }

    #[test]
    fn finds_the_typed_value_in_every_form() {
        assert_eq!(
            given(&["sweep", "--k", "nan"]).value("k").as_deref(),
            Some("nan")
        );
        assert_eq!(
            given(&["sweep", "--k=nan"]).value("k").as_deref(),
            Some("nan")
        );
        assert_eq!(
            given(&["sweep", "-m", "x"]).value("methods").as_deref(),
            Some("x")
        );
        assert_eq!(
            given(&["sweep", "-mx"]).value("methods").as_deref(),
            Some("x")
        );
        assert_eq!(given(&["sweep", "--kk", "1"]).value("k"), None);
        assert_eq!(given(&["sweep", "--", "--k", "1"]).value("k"), None);
    }

    #[test]
    fn quotes_the_value_as_typed() {
        let g = given(&["sweep", "--lambda", "-1"]);
        let e = g.restate(Error::invalid("--lambda", "-1+0i", "no").into());
        assert!(e.to_string().contains("'-1'"), "{e}");
        // A part of what was typed (one entry of a vector) stays as specific as it is.
        let g = given(&["sweep", "--v0", "[nan,1]"]);
        let e = g.restate(Error::invalid("--v0", "nan", "no").into());
        assert!(e.to_string().contains("'nan'"), "{e}");
        // A flag that is not on the command line is left alone.
        let e = g.restate(Error::invalid("--k", "NaN", "no").into());
        assert!(e.to_string().contains("'NaN'"), "{e}");
    }

    #[test]
    fn a_switch_has_no_typed_value() {
        // `--velocity` takes no value: the word after it is the next flag, which an error on
        // --velocity quoted ("invalid value '-o' for --velocity").
        let g = given(&["plot", "trajectory", "--velocity", "-o", "x.svg"]);
        assert_eq!(g.value("velocity"), None);
        let e = g.restate(Error::invalid("--velocity", "true", "first order").into());
        assert!(e.to_string().contains("'true'"), "{e}");
    }

    #[test]
    fn names_the_flag_of_an_unknown_name() {
        let g = given(&["sweep", "-m", "rk5"]);
        let e = g.restate(
            Error::UnknownMethod {
                name: "rk5".into(),
                suggestion: Some("rk4".into()),
            }
            .into(),
        );
        let s = format!("{e:#}");
        assert!(s.contains("-m/--methods") && s.contains("'rk4'"), "{s}");
    }
}
