//! The `mps` command line: argument parsing, backend selection, and the commands.

mod args;
pub mod hard_cases;
mod info;
mod interrupt;
mod run;
mod scene;

pub use args::{Cli, Command, HardCasesArgs, ResumeArgs, RunArgs, SceneArgs};
pub use run::{resume, run};

use std::fmt;
use std::process::ExitCode;

use clap::Parser;
use mps_kernels::{Backend, BackendError, SimdRequest};

use crate::error::{SceneError, SimulationError};

/// Why a command failed; configuration mistakes exit with 2, run failures with 1.
#[derive(Debug)]
pub enum CliError {
    Usage(String),
    Backend(BackendError),
    Simulation(SimulationError),
    Io {
        what: String,
        error: std::io::Error,
    },
    /// A scene file (or built-in) that was rejected; `origin` names it.
    Scene {
        origin: String,
        error: SceneError,
    },
    /// Ctrl-C: a checkpoint of `step` was written to `dir`.
    Interrupted {
        step: usize,
        dir: std::path::PathBuf,
    },
}

impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) | CliError::Backend(_) | CliError::Scene { .. } => 2,
            CliError::Simulation(_) | CliError::Io { .. } => 1,
            // The shell's code for SIGINT.
            CliError::Interrupted { .. } => 130,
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
            CliError::Scene { origin, error } => write!(f, "scene {origin}: {error}"),
            CliError::Interrupted { step, dir } => write!(
                f,
                "interrupted after step {step}; checkpoint written, continue with \
                 `mps resume {}`",
                dir.display()
            ),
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
    interrupt::install();
    let result = select_backend(cli.simd.as_deref()).and_then(|backend| match &cli.command {
        Command::Run(args) => run(args, backend),
        Command::Bench(args) => crate::bench::bench(args, backend),
        Command::Validate(args) => crate::validation::validate::validate(args),
        Command::Study(args) => crate::validation::study::study(args),
        Command::Scene(args) => scene::scene(args),
        Command::Resume(args) => resume(args, backend),
        Command::HardCases(args) => hard_cases::hard_cases(args, backend),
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
