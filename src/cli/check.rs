//! `teq check FILE...`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::OutputArgs;
use crate::analysis::check::check;

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Case files (TOML with [[case]] tables).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Exit 0 when every case passes, 1 when any fails.
pub fn run(a: CheckArgs) -> anyhow::Result<ExitCode> {
    let files: Vec<&std::path::Path> = a.files.iter().map(|p| p.as_path()).collect();
    let report = check(&files)?;
    a.output.write(&report)?;
    Ok(if report.failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
