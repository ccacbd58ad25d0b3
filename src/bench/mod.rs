//! `mps bench`: the paper's measurements reproduced side by side (`paper`) and the particle
//! count scaling of its Table 2 (`scale`). Each configuration runs as a child `mps run`, and
//! the results go to docs/results/ as Markdown, JSON and PNG charts.

mod paper;
mod scale;

use std::path::PathBuf;

use clap::{Args, Subcommand};
use mps_kernels::Backend;

use crate::cli::CliError;

/// The paper's run length: 2 s at dt = 3 ms.
pub const FULL_STEPS: usize = 667;

/// Phase names in the order of `Measured::phases_scaled`.
pub const PHASES: [&str; 4] = [
    "neighbour search",
    "assembly (SetMatrix)",
    "solve (CG)",
    "other",
];

#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub which: BenchKind,
}

#[derive(Debug, Clone, Subcommand)]
pub enum BenchKind {
    /// The paper's Fig. 4 / Fig. 5 configurations, every format x backend for the solve, and
    /// our best configuration (30,976 particles; --quick: 2,680).
    Paper(PaperArgs),
    /// 30,976 and 357,120 particles with 1 and 2 threads, with memory peaks (Table 2).
    Scale(ScaleArgs),
}

#[derive(Debug, Clone, Args)]
pub struct PaperArgs {
    /// Run the same configurations at l0 = 0.075 (2,680 particles) in about a minute.
    #[arg(long)]
    pub quick: bool,
    /// Steps of the dense-matrix runs (scaled to 667; default 3, quick 20).
    #[arg(long)]
    pub dense_steps: Option<usize>,
    /// Steps of the all-pairs baseline runs (default 10, quick 50).
    #[arg(long)]
    pub baseline_steps: Option<usize>,
    /// Steps of the per-format solve runs (default 20, quick 50).
    #[arg(long)]
    pub solve_steps: Option<usize>,
    /// Where the result files go.
    #[arg(long, default_value = "docs/results")]
    pub out_dir: PathBuf,
}

#[derive(Debug, Clone, Args)]
pub struct ScaleArgs {
    /// 2,680 and 30,976 particles for 20 steps instead.
    #[arg(long)]
    pub quick: bool,
    /// Steps per run (default 667; fewer are scaled to 667 and marked extrapolated).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Matrix format of the runs.
    #[arg(long, default_value = "sell")]
    pub format: String,
    /// Solver of the runs.
    #[arg(long, default_value = "pcg")]
    pub solver: String,
    /// Where the result files go.
    #[arg(long, default_value = "docs/results")]
    pub out_dir: PathBuf,
}

/// Run lengths of the paper benchmark.
#[derive(Clone, Copy, Debug)]
pub struct Steps {
    pub dense: usize,
    pub baseline: usize,
    pub solve: usize,
}

/// What `paper` needs, resolved from the arguments.
pub struct BenchSettings {
    pub quick: bool,
    pub particles: usize,
    pub steps: Steps,
    pub out_dir: PathBuf,
}

pub fn bench(args: &BenchArgs, backend: Backend) -> Result<(), CliError> {
    match &args.which {
        BenchKind::Paper(a) => {
            let (dense, baseline, solve) = if a.quick { (20, 50, 50) } else { (3, 10, 20) };
            let steps = Steps {
                dense: a.dense_steps.unwrap_or(dense),
                baseline: a.baseline_steps.unwrap_or(baseline),
                solve: a.solve_steps.unwrap_or(solve),
            };
            if [steps.dense, steps.baseline, steps.solve].contains(&0) {
                return Err(CliError::Usage(
                    "benchmark step counts must be at least 1".into(),
                ));
            }
            let settings = BenchSettings {
                quick: a.quick,
                particles: if a.quick { 2680 } else { 30976 },
                steps,
                out_dir: a.out_dir.clone(),
            };
            paper::paper(&settings, backend)
        }
        BenchKind::Scale(a) => scale::scale(a, backend),
    }
}
