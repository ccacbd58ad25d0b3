//! Still water in a closed tank: the pressure of every fluid particle against rho g (H - y)
//! after the start-up transient, the largest spurious speed and the drift of the surface.

use std::path::Path;

use serde::Serialize;

use super::dam_break::frames_run_args;
use super::metrics::relative_norms;
use super::records::{read_fluid, read_log, FluidParticle};
use crate::child::run_child;
use crate::cli::CliError;

/// Density and gravity of the built-in `hydrostatic-tank` scene.
const RHO: f64 = 1000.0;
const G: f64 = 9.8;

#[derive(Clone, Debug, Serialize)]
pub struct HydrostaticRun {
    pub l0: f64,
    pub particles: usize,
    pub end_time: f64,
    pub wall_seconds: f64,
    /// Water depth H: the top edge of the top layer above the floor face.
    pub depth: f64,
    pub pressure_l2: f64,
    pub pressure_linf: f64,
    /// Largest fluid speed over the last third of the run (m/s).
    pub max_spurious_speed: f64,
    /// Highest fluid particle at the end minus at the start (m).
    pub surface_drift: f64,
    /// (depth below the surface, pressure) of every fluid particle at the end.
    #[serde(skip)]
    pub profile: Vec<(f64, f64)>,
}

fn extent(fluid: &[FluidParticle]) -> (f64, f64) {
    fluid
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.position[1]), hi.max(p.position[1]))
        })
}

pub fn run_hydrostatic(l0: f64, end_time: f64, scratch: &Path) -> Result<HydrostaticRun, CliError> {
    let dir = scratch.join(format!("hydrostatic-l0-{l0}"));
    let scene = ["--scene".to_string(), "hydrostatic-tank".to_string()];
    let args = frames_run_args(&scene, l0, end_time, &dir);
    let measured = run_child(&args, scratch, &format!("hydrostatic-{l0}"))?;
    let read = |name: String| -> Result<Vec<FluidParticle>, CliError> {
        let path = dir.join(&name);
        Ok(read_fluid(&path)
            .map_err(CliError::io(format!("reading {}", path.display())))?
            .into_values()
            .collect())
    };
    let start = read("particles_000000.csv".into())?;
    let end = read(format!("particles_{:06}.csv", measured.steps))?;
    let (floor, top) = extent(&start);
    let surface = top + 0.5 * l0;
    let depth = surface - (floor - 0.5 * l0);
    let profile: Vec<(f64, f64)> = end
        .iter()
        .map(|p| (surface - p.position[1], p.pressure))
        .collect();
    let exact: Vec<f64> = profile.iter().map(|&(d, _)| RHO * G * d).collect();
    let values: Vec<f64> = profile.iter().map(|&(_, p)| p).collect();
    let (pressure_l2, pressure_linf) = relative_norms(&values, &exact);
    let log =
        read_log(&dir.join("log.csv")).map_err(CliError::io("reading the hydrostatic log"))?;
    let max_spurious_speed = log[log.len() * 2 / 3..]
        .iter()
        .map(|r| r.max_speed)
        .fold(0.0, f64::max);
    Ok(HydrostaticRun {
        l0,
        particles: measured.particles,
        end_time,
        wall_seconds: measured.wall_seconds,
        depth,
        pressure_l2,
        pressure_linf,
        max_spurious_speed,
        surface_drift: extent(&end).1 - top,
        profile,
    })
}
