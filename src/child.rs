//! Runs one configuration as a child `mps run` process and reads back its JSON summary, so
//! every configuration of a benchmark or study gets a fresh process: its own thread pool,
//! heap and memory peak, and the outputs a user would get.

use std::path::Path;
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::cli::CliError;

/// What a benchmark needs from one run's summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measured {
    pub steps: usize,
    pub wall_seconds: f64,
    pub neighbours: f64,
    pub assembly: f64,
    pub solve: f64,
    pub other: f64,
    pub cg_iterations_total: usize,
    pub unknowns_last: usize,
    pub matrix_nnz_last: usize,
    pub matrix_bytes_last: usize,
    pub peak_rss_bytes: Option<u64>,
    pub backend: String,
    pub threads: usize,
    pub particles: usize,
}

impl Measured {
    /// Seconds per phase `[neighbours, assembly, solve, other]`, scaled to `steps` steps.
    pub fn phases_scaled(&self, steps: usize) -> [f64; 4] {
        let k = self.scale(steps);
        [
            self.neighbours * k,
            self.assembly * k,
            self.solve * k,
            self.other * k,
        ]
    }

    /// Whole-run seconds scaled to `steps` steps.
    pub fn total_scaled(&self, steps: usize) -> f64 {
        self.wall_seconds * self.scale(steps)
    }

    fn scale(&self, steps: usize) -> f64 {
        steps as f64 / self.steps.max(1) as f64
    }

    fn from_summary(v: &Value) -> Option<Self> {
        let phases = &v["phase_seconds"];
        let f = |x: &Value| x.as_f64();
        let u = |x: &Value| x.as_u64().map(|n| n as usize);
        Some(Measured {
            steps: u(&v["steps"])?,
            wall_seconds: f(&v["wall_seconds"])?,
            neighbours: f(&phases["neighbours"])?,
            assembly: f(&phases["assembly"])?,
            solve: f(&phases["solve"])?,
            other: f(&phases["other"])?,
            cg_iterations_total: u(&v["cg_iterations_total"])?,
            unknowns_last: u(&v["unknowns_last"])?,
            matrix_nnz_last: u(&v["matrix_nnz_last"])?,
            matrix_bytes_last: u(&v["matrix_bytes_last"])?,
            peak_rss_bytes: v["peak_rss_bytes"].as_u64(),
            backend: v["backend"].as_str()?.to_string(),
            threads: u(&v["threads"])?,
            particles: u(&v["particles"])?,
        })
    }
}

/// Runs `mps <args> --summary <scratch>/<name>.json` and parses the summary. A failed run is
/// an error carrying the child's own message.
pub fn run_child(args: &[String], scratch: &Path, name: &str) -> Result<Measured, CliError> {
    let exe = std::env::current_exe().map_err(CliError::io("locating the mps executable"))?;
    let summary = scratch.join(format!("{name}.json"));
    let output = Command::new(exe)
        .args(args)
        .arg("--summary")
        .arg(&summary)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(CliError::io(format!("starting the {name} run")))?;
    if !output.status.success() {
        return Err(CliError::Usage(format!(
            "benchmark run '{name}' (mps {}) failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    let text = std::fs::read_to_string(&summary)
        .map_err(CliError::io(format!("reading {}", summary.display())))?;
    let value: Value = serde_json::from_str(&text)
        .map_err(|e| CliError::Usage(format!("summary of '{name}' is not JSON: {e}")))?;
    Measured::from_summary(&value)
        .ok_or_else(|| CliError::Usage(format!("summary of '{name}' lacks a field")))
}
