//! `teq sweep`.

use std::process::ExitCode;

use clap::Args;

use super::{EquationArgs, GridArgs, MethodArgs, OutputArgs, TimeArgs};
use crate::analysis::sweep::sweep;

/// With no arguments: the methods of the notes on the spring K = 1, dt from 0.01 to 2.5.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub equation: EquationArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub time: TimeArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: SweepArgs) -> anyhow::Result<ExitCode> {
    let methods = a.methods.resolve()?;
    let equation = a.equation.resolve()?;
    let grid = a.grid.resolve("0.01:2.5")?;
    let t_end = a.time.resolve(&equation)?;
    let report = sweep(&methods, &equation, &grid, t_end)?;
    a.output.write(&report)?;
    Ok(ExitCode::SUCCESS)
}
