//! `teq completions SHELL` and `teq man`: generated from the same clap definitions as the
//! parser, so they cannot drift from it.

use std::process::ExitCode;

use clap::Args;

use super::Cli;

#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Write a completion script for `shell` to standard output. Install, e.g. for bash:
/// `teq completions bash > ~/.local/share/bash-completion/completions/teq`.
pub fn completions(a: CompletionsArgs) -> anyhow::Result<ExitCode> {
    let mut cmd = Cli::command_line();
    let mut out = Vec::new();
    clap_complete::generate(a.shell, &mut cmd, "teq", &mut out);
    crate::report::write_output(None, &out)?;
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Args)]
pub struct ManArgs {
    /// A subcommand whose page to print (`teq man sweep`) [default: the page of teq itself].
    pub command: Option<String>,
}

/// Write a man page (roff) to standard output: `teq man > teq.1; man ./teq.1`, and one per
/// subcommand (`teq man sweep > teq-sweep.1`).
pub fn man(a: ManArgs) -> anyhow::Result<ExitCode> {
    let root = Cli::command_line();
    let cmd = match &a.command {
        None => root,
        Some(name) => {
            let names: Vec<String> = root
                .get_subcommands()
                .map(|s| s.get_name().to_string())
                .collect();
            let sub = root.find_subcommand(name).cloned().ok_or_else(|| {
                crate::Error::invalid("COMMAND", name, format!("one of {}", names.join(", ")))
            })?;
            let full: &'static str = Box::leak(format!("teq-{}", sub.get_name()).into_boxed_str());
            sub.name(full)
        }
    };
    let mut out = Vec::new();
    clap_mangen::Man::new(cmd).render(&mut out)?;
    crate::report::write_output(None, &out)?;
    Ok(ExitCode::SUCCESS)
}
