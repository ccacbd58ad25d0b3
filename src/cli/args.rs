//! Command-line arguments.

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::{Args, Parser, Subcommand};
use mps_kernels::{Precision, SolverKind, FORMAT_NAMES};

use crate::neighbours::SearchMethod;
use crate::scene::SCENE_NAMES;

#[derive(Debug, Parser)]
#[command(
    name = "mps",
    version,
    about = "Moving Particle Semi-implicit (MPS) solver"
)]
pub struct Cli {
    /// SIMD backend: auto, scalar, avx2 or avx512 (overrides the MPS_SIMD environment variable).
    #[arg(long, global = true, value_name = "BACKEND")]
    pub simd: Option<String>,

    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a simulation.
    Run(Box<RunArgs>),
    /// Show the CPU features, the SIMD backend chosen, and the precisions and formats built in.
    Info,
    /// Benchmarks: the paper's configurations side by side, and particle-count scaling.
    Bench(crate::bench::BenchArgs),
}

#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Built-in scene.
    #[arg(long, default_value = SCENE_NAMES[0], value_parser = PossibleValuesParser::new(SCENE_NAMES))]
    pub scene: String,

    /// Particle spacing l0 in metres (default: the 30,976-particle preset, 0.075 / 4).
    #[arg(long, conflicts_with = "particles")]
    pub l0: Option<f64>,

    /// Particle-count preset: 2680, 30976 or 357120.
    #[arg(long)]
    pub particles: Option<usize>,

    /// Number of time steps (default: until --end-time).
    #[arg(long)]
    pub steps: Option<usize>,

    /// Simulated end time in seconds.
    #[arg(long, default_value_t = 2.0)]
    pub end_time: f64,

    #[arg(long, default_value = "f64", value_parser = PossibleValuesParser::new(Precision::NAMES))]
    pub precision: String,

    /// Matrix storage format.
    #[arg(long, default_value = "ext-ell", value_parser = PossibleValuesParser::new(FORMAT_NAMES))]
    pub format: String,

    #[arg(long, default_value = "cg", value_parser = PossibleValuesParser::new(SolverKind::NAMES))]
    pub solver: String,

    /// Relative residual tolerance of the pressure solve.
    #[arg(long, default_value_t = 1e-8)]
    pub tol: f64,

    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,

    /// Directory for VTU / PVD / CSV frames and log.csv.
    #[arg(long, default_value = "out")]
    pub output: PathBuf,

    /// Write a frame every K steps (and at the first and last step).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..))]
    pub output_every: u64,

    /// Write no frames and no log (the summary is still written if asked for).
    #[arg(long)]
    pub no_output: bool,

    /// Also write each frame as CSV (id,type,x,y,z,u,v,w,p,n).
    #[arg(long)]
    pub particles_csv: bool,

    /// Neighbour search: the O(N) cell grid, or the paper's O(N^2) all-pairs baseline.
    #[arg(long, default_value = "cell-grid", hide = true, value_parser = PossibleValuesParser::new(SearchMethod::NAMES))]
    pub search: String,

    /// Write a JSON summary of the run to this file.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
}
