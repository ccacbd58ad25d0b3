//! `mps run` and `mps resume`: resolve the configuration, pick the monomorphised simulation
//! for the (precision, format) pair through the format registry, run it, write the outputs
//! and checkpoints.

use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use mps_kernels::formats::visit_named;
use mps_kernels::{Backend, Format, FormatVisitor, Precision, Real, SolveOptions, Stored};
use serde::{Deserialize, Serialize};

use super::{interrupt, CliError, ResumeArgs, RunArgs};
use crate::checkpoint::{self, State};
use crate::neighbours::SearchMethod;
use crate::output::atomic::probe_writable;
use crate::output::log::StepLog;
use crate::output::summary::{peak_rss_bytes, write_summary, Summary};
use crate::output::FrameSeries;
use crate::particles::ParticleType;
use crate::scene::courant::{courant_number, fall_speed};
use crate::scene::{builtin, Scene, SceneDescription};
use crate::simulation::{Simulation, SolverSettings, StepReport};
use crate::timers::PhaseTimes;

/// The settings of a run as given, saved in its checkpoints so that `mps resume` rebuilds
/// exactly the same configuration.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunRecord {
    /// The scene description at the spacing used, as TOML.
    scene: String,
    steps: Option<usize>,
    end_time: f64,
    precision: String,
    format: String,
    solver: String,
    tolerance: f64,
    max_iterations: usize,
    search: String,
    /// Frames, log and checkpoints go here.
    output: PathBuf,
    no_output: bool,
    output_every: usize,
    particles_csv: bool,
    summary: Option<PathBuf>,
    checkpoint_every: Option<usize>,
}

/// What a checkpoint carries besides the particles: the run and its progress so far.
#[derive(Clone, Serialize, Deserialize)]
struct Saved {
    run: RunRecord,
    totals: Totals,
    frames: Vec<(f64, String)>,
}

/// Where frames and the log go.
#[derive(Clone, Debug)]
struct OutputSettings {
    dir: PathBuf,
    every: usize,
    csv: bool,
}

/// Everything a run needs, checked before any work starts.
struct RunConfig {
    record: RunRecord,
    scene: Scene,
    precision: Precision,
    solver: SolverSettings,
    backend: Backend,
    search: SearchMethod,
    output: Option<OutputSettings>,
}

impl RunRecord {
    fn new(args: &RunArgs) -> Result<Self, CliError> {
        let mut description = read_scene(&args.scene)?;
        description.particles.spacing = spacing(args, &description)?;
        let end_time = args.end_time.unwrap_or(description.time.end);
        if !(end_time.is_finite() && end_time >= 0.0) {
            return Err(CliError::Usage(format!(
                "--end-time {end_time} is not a time"
            )));
        }
        let solver = &description.solver;
        Ok(RunRecord {
            steps: args.steps,
            end_time,
            precision: args.precision.clone(),
            format: args.format.clone(),
            solver: args.solver.clone().unwrap_or_else(|| solver.kind.clone()),
            tolerance: args.tol.unwrap_or(solver.tolerance),
            max_iterations: solver.max_iterations,
            search: args.search.clone(),
            output: args.output.clone(),
            no_output: args.no_output,
            output_every: args.output_every.unwrap_or(description.output.every) as usize,
            particles_csv: args.particles_csv,
            summary: args.summary.clone(),
            checkpoint_every: args.checkpoint_every.map(|k| k as usize),
            scene: description.to_toml(),
        })
    }
}

impl RunConfig {
    fn new(record: RunRecord, backend: Backend) -> Result<Self, CliError> {
        if !(record.tolerance > 0.0 && record.tolerance < 1.0) {
            return Err(CliError::Usage(format!(
                "--tol {} must lie in (0, 1)",
                record.tolerance
            )));
        }
        let scene = SceneDescription::from_toml(&record.scene)
            .and_then(Scene::new)
            .map_err(|error| CliError::Scene {
                origin: "scene".into(),
                error,
            })?;
        // Fail before any work if a result could not be written at the end.
        if let Some(path) = &record.summary {
            probe_writable(path).map_err(CliError::io(format!(
                "cannot write the summary {}",
                path.display()
            )))?;
        }
        if !record.no_output || record.checkpoint_every.is_some() {
            std::fs::create_dir_all(&record.output)
                .and_then(|()| probe_writable(&record.output.join("probe")))
                .map_err(CliError::io(format!(
                    "cannot write to {}",
                    record.output.display()
                )))?;
        }
        Ok(RunConfig {
            scene,
            precision: record.precision.parse().map_err(CliError::Usage)?,
            solver: SolverSettings {
                kind: record.solver.parse().map_err(CliError::Usage)?,
                options: SolveOptions {
                    tolerance: record.tolerance,
                    max_iterations: record.max_iterations,
                    ..SolveOptions::default()
                },
            },
            backend,
            search: record.search.parse().map_err(CliError::Usage)?,
            output: (!record.no_output).then(|| OutputSettings {
                dir: record.output.clone(),
                every: record.output_every,
                csv: record.particles_csv,
            }),
            record,
        })
    }

    fn checkpoint_path(&self) -> PathBuf {
        self.record.output.join(checkpoint::FILE_NAME)
    }
}

/// A built-in scene by name, else a TOML file.
fn read_scene(name: &str) -> Result<SceneDescription, CliError> {
    let text = match builtin(name) {
        Some(text) => text.to_string(),
        None => std::fs::read_to_string(name).map_err(CliError::io(format!(
            "cannot read the scene file {name} (built-in scenes: {})",
            crate::scene::SCENE_NAMES.join(", ")
        )))?,
    };
    SceneDescription::from_toml(&text).map_err(|error| CliError::Scene {
        origin: name.to_string(),
        error,
    })
}

/// l0 from `--l0`, a `--particles` preset of the scene, or the scene's own spacing.
fn spacing(args: &RunArgs, scene: &SceneDescription) -> Result<f64, CliError> {
    let presets = &scene.particles.presets;
    match (args.l0, args.particles) {
        (Some(l0), _) if l0.is_finite() && l0 > 0.0 => Ok(l0),
        (Some(l0), _) => Err(CliError::Usage(format!(
            "--l0 {l0} must be a positive length"
        ))),
        (None, Some(n)) => presets
            .iter()
            .find(|p| p.count == n)
            .map(|p| p.spacing)
            .ok_or_else(|| {
                let list: Vec<String> = presets
                    .iter()
                    .map(|p| format!("{} (l0 = {})", p.count, p.spacing))
                    .collect();
                CliError::Usage(format!(
                    "no preset with {n} particles; presets: {}, or give --l0",
                    if list.is_empty() {
                        "none in this scene".to_string()
                    } else {
                        list.join(", ")
                    }
                ))
            }),
        (None, None) => Ok(scene.particles.spacing),
    }
}

/// Steps of `time += dt` until `time >= end` (the textbook's loop: 667 for 2 s at 3 ms).
fn steps_until(end: f64, dt: f64) -> usize {
    let (mut time, mut steps) = (0.0, 0);
    while time < end {
        time += dt;
        steps += 1;
    }
    steps
}

pub fn run(args: &RunArgs, backend: Backend) -> Result<(), CliError> {
    let config = RunConfig::new(RunRecord::new(args)?, backend)?;
    dispatch(&config, args.threads, None)
}

/// `mps resume DIR`: the checkpoint's configuration, state and progress.
pub fn resume(args: &ResumeArgs, backend: Backend) -> Result<(), CliError> {
    let path = args.dir.join(checkpoint::FILE_NAME);
    let (header, arrays) =
        checkpoint::read(&path).map_err(CliError::io(format!("reading {}", path.display())))?;
    let saved: Saved = serde_json::from_value(header.run.clone()).map_err(|e| {
        CliError::Usage(format!(
            "{}: not a checkpoint of mps run: {e}",
            path.display()
        ))
    })?;
    let config = RunConfig::new(saved.run.clone(), backend)?;
    let resume = Resume {
        header,
        arrays,
        saved,
    };
    dispatch(&config, args.threads, Some(resume))
}

/// A checkpoint read back, not yet typed by precision.
struct Resume {
    header: checkpoint::Header,
    arrays: Vec<u8>,
    saved: Saved,
}

fn dispatch(config: &RunConfig, threads: usize, resume: Option<Resume>) -> Result<(), CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Usage(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| {
        let mut visitor = RunVisitor {
            config,
            resume: resume.as_ref(),
        };
        visit_named(&config.record.format, &mut visitor)
            .map_err(|e| CliError::Usage(e.to_string()))?
    })
}

/// Turns the run-time (precision, format) pair into one monomorphised simulation.
struct RunVisitor<'a> {
    config: &'a RunConfig,
    resume: Option<&'a Resume>,
}

impl FormatVisitor for RunVisitor<'_> {
    type Output = Result<(), CliError>;

    fn visit<F: Format>(&mut self) -> Self::Output {
        match self.config.precision {
            Precision::F64 => drive::<f64, f64, F>(self.config, self.resume),
            Precision::F32 => drive::<f32, f32, F>(self.config, self.resume),
            Precision::Mixed => drive::<f64, f32, F>(self.config, self.resume),
        }
    }
}

/// Sums over the steps of a run (of all its parts, when resumed; timings cover this part).
#[derive(Clone, Default, Serialize, Deserialize)]
struct Totals {
    steps: usize,
    #[serde(skip)]
    times: PhaseTimes,
    output_seconds: f64,
    cg_total: usize,
    cg_max: usize,
    isolated_max: usize,
    courant_max: f64,
    courant_violations: usize,
    /// Ghosts and neighbour rebuilds of the earlier parts of a resumed run.
    ghosts: usize,
    rebuilds: usize,
    /// The largest speed of the last step: the adaptive step of the next one follows it.
    last_max_speed: f64,
    #[serde(skip)]
    last: StepReport,
}

impl Totals {
    fn add(&mut self, report: &StepReport, courant: f64, limit: Option<f64>) {
        self.steps += 1;
        self.times.add(&report.times);
        self.cg_total += report.cg_iterations;
        self.cg_max = self.cg_max.max(report.cg_iterations);
        self.isolated_max = self.isolated_max.max(report.isolated);
        self.courant_max = self.courant_max.max(courant);
        self.courant_violations += usize::from(limit.is_some_and(|c| courant > c));
        self.last_max_speed = report.diagnostics.max_speed;
        self.last = report.clone();
    }
}

/// Frames and log of a run that writes them.
struct RunOutput {
    frames: FrameSeries,
    log: StepLog,
    every: usize,
}

/// How the time loop ended.
enum Stop {
    Done,
    Failed(CliError),
    Interrupted,
}

/// The warning for a fixed step that a free fall from the fluid's top would push past the
/// Courant limit (the run goes on: the limit is advice, the NaN checks are the guard).
fn courant_warning(scene: &Scene) -> Option<String> {
    let (t, l0) = (&scene.time, scene.parameters.l0);
    let limit = t.courant.filter(|_| !t.adaptive)?;
    let speed = fall_speed(&scene.description);
    let c = courant_number(speed, t.dt_max, l0);
    (c > limit).then(|| {
        format!(
            "warning: dt = {} s breaks the Courant condition at l0 = {l0} m: a fall from the \
             fluid's top reaches {speed:.2} m/s, so max|u| dt / l0 = {c:.2} > {limit}; the \
             limit is dt <= {:.3e} s (or set time.adaptive = true in the scene)",
            t.dt_max,
            limit * l0 / speed
        )
    })
}

fn drive<R: Real, T: Stored<R>, F: Format>(
    config: &RunConfig,
    resume: Option<&Resume>,
) -> Result<(), CliError> {
    let scene = &config.scene;
    let l0 = scene.parameters.l0;
    let mut sim = Simulation::<R, T, F>::with_search(
        scene,
        config.backend,
        config.solver.clone(),
        config.search,
    );
    let mut totals = Totals::default();
    let mut frames_so_far = Vec::new();
    if let Some(r) = resume {
        checkpoint::state::<R>(&r.header, &r.arrays)
            .map_err(CliError::io("reading the checkpoint"))?
            .restore(&mut sim);
        totals = r.saved.totals.clone();
        frames_so_far = r.saved.frames.clone();
    }
    let resumed_from = resume.map(|r| r.header.step);
    let rebuilds_at_start = sim.particle_set().neighbourhood.rebuilds();
    let mut output = match &config.output {
        Some(o) => {
            let log_path = o.dir.join("log.csv");
            let (frames, log) = if resumed_from.is_some() {
                let frames = FrameSeries::resume(&o.dir, o.csv, frames_so_far)
                    .map_err(CliError::io(format!("cannot open {}", o.dir.display())))?;
                let log = StepLog::resume(&log_path, sim.steps())
                    .map_err(CliError::io("continuing log.csv"))?;
                (frames, log)
            } else {
                let mut frames = FrameSeries::create(&o.dir, o.csv)
                    .map_err(CliError::io(format!("cannot create {}", o.dir.display())))?;
                frames
                    .write(0, 0.0, sim.particles())
                    .map_err(CliError::io("writing frame 0"))?;
                let log = StepLog::create(&log_path).map_err(CliError::io("creating log.csv"))?;
                (frames, log)
            };
            Some(RunOutput {
                frames,
                log,
                every: o.every,
            })
        }
        None => None,
    };
    let record = &config.record;
    let expected_steps = record
        .steps
        .unwrap_or_else(|| steps_until(record.end_time, scene.parameters.dt));
    let threads = rayon::current_num_threads();
    println!(
        "{}: {} particles ({} fluid), l0 = {} m, {} steps; {} / {} / {}, {} backend, {} threads",
        scene.name,
        scene.particles.len(),
        scene.count(ParticleType::Fluid),
        l0,
        expected_steps,
        config.precision,
        F::NAME,
        config.solver.kind.name(),
        config.backend,
        threads
    );
    if let Some(step) = resumed_from {
        println!("resumed from the checkpoint of step {step}");
    }
    if let Some(warning) = courant_warning(scene) {
        eprintln!("{warning}");
    }

    let progress = ProgressBar::new(expected_steps as u64).with_style(
        ProgressStyle::with_template(
            "[{elapsed_precise}] {bar:30} step {pos}/{len} {msg} ETA {eta}",
        )
        .expect("the progress template is valid"),
    );
    let done = |sim: &Simulation<R, T, F>| match record.steps {
        Some(steps) => sim.steps() >= steps,
        None => sim.time() >= record.end_time,
    };
    let save = |sim: &Simulation<R, T, F>, totals: &Totals, frames: &[(f64, String)]| {
        let mut saved = serde_json::json!({
            "run": record,
            "totals": totals,
            "frames": frames,
        });
        let set = sim.particle_set();
        saved["totals"]["ghosts"] = (totals.ghosts + set.ghosts()).into();
        saved["totals"]["rebuilds"] =
            (totals.rebuilds + set.neighbourhood.rebuilds() - rebuilds_at_start).into();
        checkpoint::write(&config.checkpoint_path(), saved, &State::of(sim)).map_err(CliError::io(
            format!("writing {}", config.checkpoint_path().display()),
        ))
    };
    let start = Instant::now();
    let mut stop = Stop::Done;
    while !done(&sim) {
        if interrupt::requested() {
            stop = Stop::Interrupted;
            break;
        }
        if scene.time.adaptive {
            sim.set_dt(scene.time.next_dt(totals.last_max_speed, l0));
        }
        let report = match sim.step() {
            Ok(report) => report,
            Err(e) => {
                stop = Stop::Failed(CliError::Simulation(e));
                break;
            }
        };
        let courant = courant_number(report.diagnostics.max_speed, sim.dt(), l0);
        let limit = scene.time.courant;
        if limit.is_some_and(|c| courant > c) && totals.courant_violations == 0 {
            progress.suspend(|| {
                eprintln!(
                    "warning: step {}: max|u| dt / l0 = {courant:.3} exceeds the Courant \
                     limit {} (max|u| = {:.3} m/s, dt = {} s); counted in the summary",
                    report.step,
                    limit.unwrap_or_default(),
                    report.diagnostics.max_speed,
                    sim.dt()
                )
            });
        }
        totals.add(&report, courant, limit);
        progress.set_position(report.step as u64);
        progress.set_message(format!(
            "t = {:.3} s, CG {} its, {} unknowns",
            report.time, report.cg_iterations, report.unknowns
        ));
        if let Some(out) = output.as_mut() {
            let written = Instant::now();
            let last = done(&sim);
            let io = out.log.write(&report).and_then(|()| {
                if report.step % out.every == 0 || last {
                    out.frames.write(report.step, report.time, sim.particles())
                } else {
                    Ok(())
                }
            });
            totals.output_seconds += written.elapsed().as_secs_f64();
            if let Err(e) = io {
                stop = Stop::Failed(CliError::io(format!("writing step {}", report.step))(e));
                break;
            }
        }
        if record
            .checkpoint_every
            .is_some_and(|k| report.step % k == 0)
        {
            let frames = output.as_ref().map_or(&[][..], |o| o.frames.frames());
            if let Err(e) = save(&sim, &totals, frames) {
                stop = Stop::Failed(e);
                break;
            }
        }
    }
    let wall_seconds = start.elapsed().as_secs_f64();
    progress.finish_and_clear();

    let mut result = match stop {
        Stop::Done => Ok(()),
        Stop::Failed(e) => Err(e),
        Stop::Interrupted => {
            let frames = output.as_ref().map_or(&[][..], |o| o.frames.frames());
            save(&sim, &totals, frames).and(Err(CliError::Interrupted {
                step: sim.steps(),
                dir: record.output.clone(),
            }))
        }
    };
    if let Some(out) = output {
        let finished = out.log.finish().map_err(CliError::io("finishing log.csv"));
        result = result.and(finished);
    }
    let status = match &result {
        Ok(()) => "completed",
        Err(CliError::Interrupted { .. }) => "interrupted",
        Err(_) => "failed",
    };
    let summary = Summary {
        status: status.to_string(),
        error: result.as_ref().err().map(|e| e.to_string()),
        scene: scene.name.to_string(),
        l0,
        dt: scene.parameters.dt,
        particles: scene.particles.len(),
        fluid_particles: scene.count(ParticleType::Fluid),
        wall_particles: scene.count(ParticleType::Wall),
        dummy_particles: scene.count(ParticleType::Dummy),
        ghosts: totals.ghosts + sim.particle_set().ghosts(),
        steps: totals.steps,
        simulated_time: sim.time(),
        wall_seconds,
        phase_seconds: totals.times,
        output_seconds: totals.output_seconds,
        cg_iterations_total: totals.cg_total,
        cg_iterations_mean: totals.cg_total as f64 / totals.steps.max(1) as f64,
        cg_iterations_max: totals.cg_max,
        neighbour_rebuilds: totals.rebuilds + sim.particle_set().neighbourhood.rebuilds()
            - rebuilds_at_start,
        isolated_max: totals.isolated_max,
        unknowns_last: totals.last.unknowns,
        matrix_nnz_last: totals.last.matrix_nnz,
        matrix_bytes_last: totals.last.matrix_bytes,
        peak_rss_bytes: peak_rss_bytes(),
        backend: config.backend.name().to_string(),
        precision: config.precision.name().to_string(),
        format: F::NAME.to_string(),
        solver: config.solver.kind.name().to_string(),
        tolerance: config.solver.options.tolerance,
        threads,
        courant_max: totals.courant_max,
        courant_violations: totals.courant_violations,
        resumed_from_step: resumed_from,
    };
    print_summary(&summary);
    if let Some(path) = &record.summary {
        let written = write_summary(path, &summary)
            .map_err(CliError::io(format!("writing {}", path.display())));
        result = result.and(written);
    }
    result
}

/// The phase breakdown, as in the paper's Fig. 4.
fn print_summary(s: &Summary) {
    println!(
        "{} steps to t = {:.3} s in {:.2} s wall",
        s.steps, s.simulated_time, s.wall_seconds
    );
    let total = s.phase_seconds.total().max(f64::MIN_POSITIVE);
    println!("  {:<18} {:>10} {:>7}", "phase", "seconds", "share");
    for (label, seconds) in s.phase_seconds.rows() {
        println!(
            "  {label:<18} {seconds:>10.3} {:>6.1}%",
            100.0 * seconds / total
        );
    }
    println!("  {:<18} {:>10.3}", "output", s.output_seconds);
    println!(
        "CG iterations: {} total, {:.1} per step, {} max; last step {} unknowns, {} nonzeros",
        s.cg_iterations_total,
        s.cg_iterations_mean,
        s.cg_iterations_max,
        s.unknowns_last,
        s.matrix_nnz_last
    );
    println!(
        "ghosts removed: {}; unknowns without a path to the surface (max per step): {}",
        s.ghosts, s.isolated_max
    );
    if let Some(rss) = s.peak_rss_bytes {
        println!("peak resident memory: {:.1} MB", rss as f64 / 1e6);
    }
}
