//! [`Runner`]: the time loop of one run — step size, stop condition, outputs, checkpoints,
//! cancel and progress hooks — around a simulation chosen by [`Settings`], returning the
//! typed [`Summary`] that the command line writes and every experiment reads.

mod outputs;
mod plan;
mod totals;

pub use plan::{End, Event, Frames, Hooks, RunPlan};
pub use totals::Totals;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::checkpoint::Checkpoint;
use crate::decomposition::Transport;
use crate::error::{Cause, Error, SimulationError};
use crate::output::summary::{peak_rss_bytes, Summary};
use crate::particles::{ParticleType, Particles};
use crate::probes::{Acquisition, Sample};
use crate::scene::courant::{courant_number, fall_speed};
use crate::scene::Scene;
use crate::settings::Settings;
use crate::simulation::StepReport;
use crate::stepper::Stepper;
use outputs::Outputs;

/// A run that did not complete: why, and the summary of what it did.
#[derive(Debug)]
pub struct Failure {
    pub error: Error,
    pub summary: Summary,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for Failure {}

/// What a checkpoint holds besides the particles: the runner's progress.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Progress {
    totals: Totals,
    frames: Vec<(f64, String)>,
    /// The probes' interval in progress, with an acquisition rate.
    #[serde(default)]
    acquisition: Option<Acquisition>,
}

pub struct Runner {
    scene: Scene,
    settings: Settings,
    stepper: Box<dyn Stepper>,
    pool: rayon::ThreadPool,
    totals: Totals,
    /// Frames an earlier part of a resumed run wrote.
    resumed_frames: Option<Vec<(f64, String)>>,
    resumed_from: Option<usize>,
    rebuilds_at_start: usize,
    /// Above this fluid speed the run has diverged (m/s).
    diverged_speed: f64,
    /// The probes' values after the last step, in scene order.
    probe_values: Vec<f64>,
    /// With an acquisition rate, the probes' sampling (`None`: a row per step).
    acquisition: Option<Acquisition>,
    /// The probe rows the last step completed: its own, or the samples at the rate.
    probe_rows: Vec<Sample>,
}

impl Runner {
    /// A run of `scene` as `settings` say, at its initial state.
    pub fn new(scene: Scene, settings: Settings) -> Result<Self, Error> {
        settings.check()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(settings.threads)
            .build()
            .map_err(|e| {
                Error::Config(format!("cannot start {} threads: {e}", settings.threads))
            })?;
        let stepper = pool.install(|| settings.simulation(&scene))?;
        let diverged_speed = diverged_speed(&scene);
        Ok(Runner {
            settings,
            stepper,
            pool,
            totals: Totals::default(),
            resumed_frames: None,
            resumed_from: None,
            rebuilds_at_start: 0,
            diverged_speed,
            probe_values: Vec::new(),
            acquisition: (scene.probe_rate).map(|rate| Acquisition::new(rate, scene.probes.len())),
            probe_rows: Vec::new(),
            scene,
        })
    }

    /// Makes this run one rank's share of a run over the ranks of `transport` (call before
    /// [`Runner::run`]; every rank runs the same scene and settings). Rank 0 writes the
    /// log, the probes and the frames' collection; every rank writes its piece of each
    /// frame.
    pub fn distribute(&mut self, transport: Box<dyn Transport>) -> Result<(), Error> {
        let stepper = &mut self.stepper;
        self.pool
            .install(|| stepper.distribute(transport))
            .map_err(Error::Config)
    }

    /// Whether `local` holds on any rank of this run (`local` itself in one process); every
    /// rank calls it together.
    pub fn any(&self, local: bool) -> bool {
        self.stepper.any(local)
    }

    /// `(rank, ranks)` of this run: `(0, 1)` in one process.
    pub fn ranks(&self) -> (usize, usize) {
        self.stepper.ranks()
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// Steps done, in all parts of the run.
    pub fn steps(&self) -> usize {
        self.stepper.steps()
    }

    /// The particles now, every field in f64, in storage (cell) order.
    pub fn particles(&self) -> Particles<f64> {
        self.stepper.particles()
    }

    /// The fluid particles now: `(id, position, pressure)`.
    pub fn fluid(&self) -> Vec<(u32, [f64; 3], f64)> {
        let p = self.particles();
        p.indices_of(ParticleType::Fluid)
            .map(|i| (p.id[i], p.position[i], p.pressure[i]))
            .collect()
    }

    /// The probes' values after the last step, in the order of the scene's `[[probe]]`s.
    pub fn probe_values(&self) -> &[f64] {
        &self.probe_values
    }

    /// The rows of `probes.csv` the last step completed: one, the step's own values, or
    /// with an acquisition rate the samples whose intervals it closed (maybe none).
    pub fn probe_rows(&self) -> &[Sample] {
        &self.probe_rows
    }

    pub fn totals(&self) -> &Totals {
        &self.totals
    }

    /// The step size the next step will take: the scene's, or its adaptive one.
    pub fn next_dt(&self) -> f64 {
        let t = &self.scene.time;
        if t.adaptive {
            t.next_dt(
                self.totals.last.diagnostics.max_speed,
                self.scene.parameters.l0,
            )
        } else {
            t.dt_max
        }
    }

    /// One time step, in the run's thread pool.
    pub fn step(&mut self) -> Result<StepReport, Error> {
        let dt = self.next_dt();
        self.stepper.set_dt(dt);
        let (start, from) = (Instant::now(), self.time());
        let stepper = &mut self.stepper;
        let report = self.pool.install(|| stepper.step())?;
        if !self.scene.probes.is_empty() {
            let (probes, geometry) = (&self.scene.probes, &self.scene.probe_geometry);
            stepper.sample_probes(probes, geometry, &mut self.probe_values);
            self.probe_rows.clear();
            match &mut self.acquisition {
                None => self.probe_rows.push(Sample {
                    time: report.time,
                    values: self.probe_values.clone(),
                }),
                Some(a) => a.record(from, report.time, &self.probe_values, &mut self.probe_rows),
            }
        }
        let wall = start.elapsed().as_secs_f64();
        let courant = courant_number(report.diagnostics.max_speed, dt, self.scene.parameters.l0);
        self.totals
            .add(&report, courant, self.scene.time.courant, wall);
        let speed = report.diagnostics.max_speed;
        if speed > self.diverged_speed && self.settings.keep_going {
            self.totals.diverged_at_step.get_or_insert(report.step);
        } else if speed > self.diverged_speed {
            return Err(Error::Simulation(SimulationError {
                step: report.step,
                phase: "divergence check",
                cause: Cause::Diverged {
                    speed,
                    bound: self.diverged_speed,
                },
            }));
        }
        Ok(report)
    }

    /// Whether the run has reached `end`.
    pub fn reached(&self, end: End) -> bool {
        match end {
            End::Steps(steps) => self.stepper.steps() >= steps,
            End::Time(time) => self.stepper.time() >= time,
        }
    }

    /// Steps to `plan.end`, writing what the plan asks for. A failure still returns the
    /// summary of what was done, and files already written stay.
    pub fn run(&mut self, plan: &RunPlan, mut hooks: Hooks<'_>) -> Result<Summary, Box<Failure>> {
        let result = self.drive(plan, &mut hooks);
        let summary = self.summary(result.as_ref().err());
        match result {
            Ok(()) => Ok(summary),
            Err(error) => Err(Box::new(Failure { error, summary })),
        }
    }

    fn drive(&mut self, plan: &RunPlan, hooks: &mut Hooks<'_>) -> Result<(), Error> {
        let mut outputs = Outputs::open(
            plan,
            self.stepper.as_ref(),
            &self.scene.probes,
            self.resumed_frames.take(),
        )?;
        hooks.emit(Event::Started {
            expected_steps: self.expected_steps(plan.end),
        });
        if let Some(warning) = self.courant_warning() {
            hooks.emit(Event::Warning(&warning));
        }
        let result = self.time_loop(plan, hooks, &mut outputs);
        result.and(outputs.finish())
    }

    fn time_loop(
        &mut self,
        plan: &RunPlan,
        hooks: &mut Hooks<'_>,
        outputs: &mut Outputs,
    ) -> Result<(), Error> {
        let (rank, ranks) = self.ranks();
        while !self.reached(plan.end) {
            // Every rank stops at the same step, or one would wait for the others forever.
            if self.stepper.any(hooks.cancelled()) {
                let checkpoint = match (&plan.dir, plan.checkpoint_on_cancel) {
                    (Some(dir), true) => {
                        std::fs::create_dir_all(dir)
                            .map_err(Error::io(format!("creating {}", dir.display())))?;
                        let path = rank_checkpoint_file(dir, rank, ranks);
                        self.write_checkpoint(&path, &plan.caller, outputs.frames())?;
                        Some(path)
                    }
                    _ => None,
                };
                return Err(Error::Cancelled {
                    step: self.steps(),
                    checkpoint,
                });
            }
            let violations = self.totals.courant_violations;
            let report = self.step()?;
            if violations == 0 && self.totals.courant_violations > 0 {
                let warning = format!(
                    "warning: step {}: max|u| dt / l0 = {:.3} exceeds the Courant limit {} \
                     (max|u| = {:.3} m/s, dt = {} s); counted in the summary",
                    report.step,
                    self.totals.courant_max,
                    self.scene.time.courant.unwrap_or_default(),
                    report.diagnostics.max_speed,
                    report.dt
                );
                hooks.emit(Event::Warning(&warning));
            }
            hooks.emit(Event::Step(&report));
            let written = Instant::now();
            let last = self.reached(plan.end);
            let io =
                outputs.after_step_agreed(self.stepper.as_ref(), &report, &self.probe_rows, last);
            let seconds = written.elapsed().as_secs_f64();
            self.totals.output_seconds += seconds;
            self.totals.wall_seconds += seconds;
            io?;
            if let (Some(dir), Some(every)) = (&plan.dir, plan.checkpoint_every) {
                if report.step % every.max(1) == 0 {
                    let path = rank_checkpoint_file(dir, rank, ranks);
                    let written = self.write_checkpoint(&path, &plan.caller, outputs.frames());
                    if self.stepper.any(written.is_err()) {
                        written?;
                        return Err(Error::Simulation(SimulationError {
                            step: self.steps(),
                            phase: "writing the checkpoint",
                            cause: Cause::OtherRank { rank: None },
                        }));
                    }
                }
            }
        }
        Ok(())
    }

    /// Steps of `time += dt` until `time >= end` at the largest step (the textbook's loop:
    /// 667 for 2 s at 3 ms).
    fn expected_steps(&self, end: End) -> usize {
        match end {
            End::Steps(steps) => steps,
            End::Time(end) => {
                let (mut time, mut steps) = (self.time(), self.steps());
                while time < end {
                    time += self.scene.time.dt_max;
                    steps += 1;
                }
                steps
            }
        }
    }

    /// The warning for a fixed step that a free fall from the fluid's top would push past the
    /// Courant limit (the run goes on: the limit is advice, the NaN checks are the guard).
    fn courant_warning(&self) -> Option<String> {
        let (t, l0) = (&self.scene.time, self.scene.parameters.l0);
        let limit = t.courant.filter(|_| !t.adaptive)?;
        let speed = fall_speed(&self.scene.description);
        let c = courant_number(speed, t.dt_max, l0);
        (c > limit).then(|| {
            format!(
                "warning: dt = {} s breaks the Courant condition at l0 = {l0} m: a fall from \
                 the fluid's top reaches {speed:.2} m/s, so max|u| dt / l0 = {c:.2} > {limit}; \
                 the limit is dt <= {:.3e} s (or set time.adaptive = true in the scene)",
                t.dt_max,
                limit * l0 / speed
            )
        })
    }

    /// Writes a checkpoint that [`Runner::restore`] continues bit-identically.
    pub fn write_checkpoint(
        &self,
        path: &Path,
        caller: &serde_json::Value,
        frames: &[(f64, String)],
    ) -> Result<(), Error> {
        let mut totals = self.totals.clone();
        totals.earlier_escaped = self.escaped();
        totals.earlier_rebuilds = self.neighbour_rebuilds();
        let progress = Progress {
            totals,
            frames: frames.to_vec(),
            acquisition: self.acquisition.clone(),
        };
        let run = serde_json::json!({ "caller": caller, "progress": progress });
        self.stepper
            .write_checkpoint(path, run)
            .map_err(Error::io(format!("writing {}", path.display())))
    }

    /// Continues from `checkpoint` (written by a run of the same scene and settings): the
    /// particles, the step and time, the totals and the frames written so far.
    pub fn restore(&mut self, checkpoint: &Checkpoint) -> Result<(), Error> {
        let progress: Progress = serde_json::from_value(checkpoint.header.run["progress"].clone())
            .map_err(|e| Error::Data(format!("not a checkpoint of an mps run: {e}")))?;
        let stepper = &mut self.stepper;
        self.pool
            .install(|| stepper.restore(&checkpoint.header, &checkpoint.arrays))
            .map_err(Error::io("reading the checkpoint"))?;
        self.totals = progress.totals;
        self.resumed_frames = Some(progress.frames);
        if progress.acquisition.is_some() {
            self.acquisition = progress.acquisition;
        }
        self.resumed_from = Some(checkpoint.header.step);
        self.rebuilds_at_start = self.stepper.neighbour_rebuilds();
        Ok(())
    }

    fn escaped(&self) -> usize {
        self.totals.earlier_escaped + self.stepper.escaped()
    }

    fn neighbour_rebuilds(&self) -> usize {
        self.totals.earlier_rebuilds + self.stepper.neighbour_rebuilds() - self.rebuilds_at_start
    }

    /// The summary of the run so far; `error` is why it stopped, if it did not complete.
    pub fn summary(&self, error: Option<&Error>) -> Summary {
        let status = match error {
            None => "completed",
            Some(Error::Cancelled { .. }) => "interrupted",
            Some(_) => "failed",
        };
        let scene = &self.scene;
        let t = &self.totals;
        Summary {
            status: status.to_string(),
            error: error.map(|e| e.to_string()),
            scene: scene.name.clone(),
            l0: scene.parameters.l0,
            dt: scene.parameters.dt,
            particles: scene.particles.len(),
            fluid_particles: scene.count(ParticleType::Fluid),
            wall_particles: scene.count(ParticleType::Wall),
            dummy_particles: scene.count(ParticleType::Dummy),
            wall_model: scene.wall_model().name().to_string(),
            virtual_wall_points: (scene.walls.as_ref()).map_or(0, |w| {
                w.points.len() + w.bodies.iter().map(|b| b.points.len()).sum::<usize>()
            }),
            escaped: self.escaped(),
            ghosts: self.escaped(),
            steps: t.steps,
            simulated_time: self.time(),
            wall_seconds: t.wall_seconds,
            phase_seconds: t.times,
            output_seconds: t.output_seconds,
            cg_iterations_total: t.cg_total,
            preconditioner_setup_seconds: t.preconditioner_setup,
            cg_iterations_mean: t.cg_total as f64 / t.steps.max(1) as f64,
            cg_iterations_max: t.cg_max,
            neighbour_rebuilds: self.neighbour_rebuilds(),
            skin: self.settings.skin,
            isolated_max: t.isolated_max,
            unknowns_last: t.last.pressure.unknowns,
            unknowns_per_fluid: t.last.pressure.unknowns as f64
                / t.last.pressure.fluid.max(1) as f64,
            pairs_per_fluid: t.last.pressure.pairs as f64 / t.last.pressure.fluid.max(1) as f64,
            matrix_nnz_last: t.last.pressure.matrix_nnz,
            matrix_bytes_last: t.last.pressure.matrix_bytes,
            peak_rss_bytes: peak_rss_bytes(),
            backend: self.settings.backend.name().to_string(),
            precision: self.settings.precision.name().to_string(),
            format: self.stepper.format().to_string(),
            solver: self.settings.solver.name().to_string(),
            tolerance: self.settings.tolerance,
            threads: self.pool.current_num_threads(),
            max_speed: t.max_speed,
            courant_max: t.courant_max,
            courant_violations: t.courant_violations,
            diverged_at_step: t.diverged_at_step,
            resumed_from_step: self.resumed_from,
            ranks: self.ranks().1,
            traffic: self.stepper.rank_traffic(t.steps),
        }
    }
}

/// Ten times the speed of a free fall through the whole domain's height (at least 1 m/s):
/// energy bounds every speed of a gravity-driven flow well below it.
fn diverged_speed(scene: &Scene) -> f64 {
    let g = scene.time.gravity;
    let height = scene.domain.max[1] - scene.domain.min[1];
    10.0 * (2.0 * g * height).sqrt().max(1.0)
}

/// `dir/checkpoint.mps`, where runs write their checkpoints.
pub fn checkpoint_file(dir: &Path) -> PathBuf {
    dir.join(crate::checkpoint::FILE_NAME)
}

/// Rank `rank`'s checkpoint of a run over `ranks`: [`checkpoint_file`] in one process,
/// `dir/checkpoint.R.mps` over several.
pub fn rank_checkpoint_file(dir: &Path, rank: usize, ranks: usize) -> PathBuf {
    match ranks {
        1 => checkpoint_file(dir),
        _ => dir.join(format!("checkpoint.{rank}.mps")),
    }
}
