//! The JSON summary of a run: sizes, configuration, timings, solver totals.

use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::atomic::write_atomic;
use crate::timers::PhaseTimes;

/// The one record of a run: what `mps run --summary` writes and every experiment reads.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// "completed", "failed" or "interrupted".
    pub status: String,
    pub error: Option<String>,
    pub scene: String,
    pub l0: f64,
    pub dt: f64,
    /// Particles at the start: fluid + wall + dummy.
    pub particles: usize,
    pub fluid_particles: usize,
    pub wall_particles: usize,
    pub dummy_particles: usize,
    /// "particles" or "geometry" (`[mps] wall_model`).
    #[serde(default = "particle_walls")]
    pub wall_model: String,
    /// Virtual wall points the geometry walls' sums run over (0 with wall particles).
    #[serde(default)]
    pub virtual_wall_points: usize,
    /// Particles removed for leaving the domain.
    #[serde(default)]
    pub escaped: usize,
    /// `escaped` under its earlier name, kept for scripts that read it.
    pub ghosts: usize,
    pub steps: usize,
    pub simulated_time: f64,
    /// Wall time of the time loop (outputs included).
    pub wall_seconds: f64,
    pub phase_seconds: PhaseTimes,
    /// Writing VTU / CSV / PVD frames.
    pub output_seconds: f64,
    pub cg_iterations_total: usize,
    /// Seconds of preconditioner setups, part of `phase_seconds.solve`.
    #[serde(default)]
    pub preconditioner_setup_seconds: f64,
    pub cg_iterations_mean: f64,
    pub cg_iterations_max: usize,
    pub neighbour_rebuilds: usize,
    /// The neighbour lists' spare radius beyond the Laplacian radius, in l0 (`--skin`; 0 in
    /// a summary written before it was recorded).
    #[serde(default)]
    pub skin: f64,
    /// Largest number of unknowns without a path to the surface in one step.
    pub isolated_max: usize,
    pub unknowns_last: usize,
    /// Unknowns of the pressure solve per fluid particle, last step: what the solve costs
    /// relative to the water it moves.
    #[serde(default)]
    pub unknowns_per_fluid: f64,
    /// Neighbour pairs (within the Laplacian radius, over every particle with neighbours)
    /// per fluid particle, last step.
    #[serde(default)]
    pub pairs_per_fluid: f64,
    pub matrix_nnz_last: usize,
    pub matrix_bytes_last: usize,
    /// Peak resident memory of the process (Linux `VmHWM`), when available.
    pub peak_rss_bytes: Option<u64>,
    pub backend: String,
    pub precision: String,
    pub format: String,
    pub solver: String,
    pub tolerance: f64,
    pub threads: usize,
    /// Largest fluid speed of any step (m/s).
    #[serde(default)]
    pub max_speed: f64,
    /// Largest Courant number `max|u| dt / l0` of any step.
    pub courant_max: f64,
    /// Steps whose Courant number exceeded the scene's limit.
    pub courant_violations: usize,
    /// The first step whose fluid speed passed the divergence check's bound, in a run told
    /// to keep going (`--keep-going`); a run that stops there reports the error instead.
    #[serde(default)]
    pub diverged_at_step: Option<usize>,
    /// The checkpoint step this run continued from, if it was resumed.
    pub resumed_from_step: Option<usize>,
    /// Processes (MPI ranks) that shared the run; 1 in one process.
    #[serde(default = "one")]
    pub ranks: usize,
    /// What the ranks sent each other; absent in one process.
    #[serde(default)]
    pub traffic: Option<RankTraffic>,
}

fn one() -> usize {
    1
}

fn particle_walls() -> String {
    "particles".into()
}

/// Halo and reduction traffic of a distributed run, per rank and step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RankTraffic {
    /// Messages with at least one byte, mean over the ranks.
    pub messages_per_step: f64,
    pub bytes_per_step: f64,
    /// The busiest rank's bytes.
    pub max_bytes_per_step: f64,
    /// Global sums and maxima (every rank takes part in each).
    pub reductions_per_step: f64,
    /// The largest rank's particles over the mean at the last rebalance (1: even).
    pub imbalance: f64,
}

impl Summary {
    /// Reads a summary that [`write_summary`] wrote.
    pub fn read(path: &Path) -> io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        serde_json::from_str(&text).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))
    }
}

pub fn write_summary(path: &Path, summary: &Summary) -> io::Result<()> {
    write_atomic(path, |out| {
        serde_json::to_writer_pretty(&mut *out, summary)?;
        writeln!(out)
    })
}

/// Peak resident set size from `/proc/self/status`.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Resets the peak resident set size to the current one (Linux `clear_refs`), so that the
/// next [`peak_rss_bytes`] measures what follows; false where the system does not allow it.
pub fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}
