//! One configuration of an experiment, run in-process: every step's report, the summary, and
//! the particles at the start, at chosen steps and at the end.

use mps::error::Error;
use mps::output::summary::Summary;
use mps::particles::Particles;
use mps::runner::{End, Runner};
use mps::scene::Scene;
use mps::settings::Settings;
use mps::simulation::StepReport;

pub struct Trial {
    pub summary: Summary,
    pub reports: Vec<StepReport>,
    pub initial: Particles<f64>,
    /// The particles after each step of `snapshot_steps` that the run reached, in order.
    pub snapshots: Vec<(usize, Particles<f64>)>,
    pub last: Particles<f64>,
}

/// Runs `scene` with `settings` to `end`; a failed step is the error.
pub fn run_trial(
    scene: Scene,
    settings: Settings,
    end: End,
    snapshot_steps: &[usize],
) -> Result<Trial, Error> {
    let mut runner = Runner::new(scene, settings)?;
    let initial = runner.particles();
    let mut reports = Vec::new();
    let mut snapshots = Vec::new();
    while !runner.reached(end) {
        let report = runner.step()?;
        if snapshot_steps.contains(&report.step) {
            snapshots.push((report.step, runner.particles()));
        }
        reports.push(report);
    }
    Ok(Trial {
        summary: runner.summary(None),
        reports,
        initial,
        snapshots,
        last: runner.particles(),
    })
}
