//! The `mps` command line: argument parsing, backend selection, and the commands.

mod args;
mod info;
mod run;

pub use args::{Cli, Command, RunArgs};
pub use run::run;

use std::fmt;
use std::process::ExitCode;

use clap::Parser;
use mps_kernels::{Backend, BackendError, SimdRequest};

use crate::error::SimulationError;

/// Why a command failed; configuration mistakes exit with 2, run failures with 1.
#[derive(Debug)]
pub enum CliError {
    Usage(String),
    Backend(BackendError),
    Simulation(SimulationError),
    Io { what: String, error: std::io::Error },
}

impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) | CliError::Backend(_) => 2,
            CliError::Simulation(_) | CliError::Io { .. } => 1,
        }
    }

    pub fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> CliError {
        let what = what.into();
        move |error| CliError::Io { what, error }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(message) => f.write_str(message),
            CliError::Backend(e) => write!(f, "{e}"),
            CliError::Simulation(e) => write!(f, "{e}"),
            CliError::Io { what, error } => write!(f, "{what}: {error}"),
        }
    }
}

impl std::error::Error for CliError {}

/// `--simd` if given, else `MPS_SIMD`, else auto.
pub fn select_backend(flag: Option<&str>) -> Result<Backend, CliError> {
    let request = match flag {
        Some(name) => name.parse::<SimdRequest>(),
        None => SimdRequest::from_env(),
    }
    .map_err(CliError::Backend)?;
    Backend::select(request).map_err(CliError::Backend)
}

/// Runs the command line; the binary's `main`.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = select_backend(cli.simd.as_deref()).and_then(|backend| match &cli.command {
        Command::Run(args) => run(args, backend),
        Command::Bench(args) => crate::bench::bench(args, backend),
        Command::Info => {
            info::info(backend);
            Ok(())
        }
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
