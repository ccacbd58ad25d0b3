//! The `mps` command line: argument parsing, backend selection, and the commands, each a thin
//! layer over the core (`mps::runner`) and the experiments (`mps_lab`).

mod args;
mod experiments;
mod info;
mod interrupt;
mod run;
mod scene;

use args::{Cli, Command};

use std::process::ExitCode;

use clap::Parser;
use mps_kernels::{Backend, SimdRequest};

use mps::error::Error;

/// Configuration mistakes exit with 2, run failures with 1, Ctrl-C with 130 (SIGINT).
fn exit_code(error: &Error) -> u8 {
    match error {
        Error::Cancelled { .. } => 130,
        e if e.is_configuration() => 2,
        _ => 1,
    }
}

/// `--simd` if given, else `MPS_SIMD`, else auto.
fn select_backend(flag: Option<&str>) -> Result<Backend, Error> {
    let request = match flag {
        Some(name) => name.parse::<SimdRequest>(),
        None => SimdRequest::from_env(),
    }?;
    Ok(Backend::select(request)?)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    interrupt::install();
    let result = select_backend(cli.simd.as_deref()).and_then(|backend| match &cli.command {
        Command::Run(args) => run::run(args, backend),
        Command::Resume(args) => run::resume(args, backend),
        Command::Bench(args) => experiments::bench(args, backend),
        Command::Validate(args) => experiments::validate(args),
        Command::Study(args) => experiments::study(args),
        Command::HardCases(args) => experiments::hard_cases(args, backend),
        Command::Results(args) => experiments::results(args, backend),
        Command::Scene(args) => scene::scene(args),
        Command::Info => {
            info::info(backend);
            Ok(())
        }
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(exit_code(&e))
        }
    }
}
