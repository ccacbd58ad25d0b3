//! `mps run`: resolve the configuration, pick the monomorphised simulation for the
//! (precision, format) pair through the format registry, run it, write the outputs.

use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use mps_kernels::formats::visit_named;
use mps_kernels::{Backend, Format, FormatVisitor, Precision, Real, SolveOptions, Stored};

use super::{CliError, RunArgs};
use crate::neighbours::SearchMethod;
use crate::output::log::StepLog;
use crate::output::summary::{peak_rss_bytes, write_summary, Summary};
use crate::output::FrameSeries;
use crate::particles::ParticleType;
use crate::scene::{dam_break_3d, Scene};
use crate::simulation::{Simulation, SolverSettings, StepReport};
use crate::timers::PhaseTimes;

/// Where frames and the log go.
#[derive(Clone, Debug)]
struct OutputSettings {
    dir: PathBuf,
    every: usize,
    csv: bool,
}

/// Everything a run needs, checked before any work starts.
struct RunConfig {
    scene: Scene,
    steps: usize,
    precision: Precision,
    format: String,
    solver: SolverSettings,
    backend: Backend,
    search: SearchMethod,
    output: Option<OutputSettings>,
    summary: Option<PathBuf>,
}

impl RunConfig {
    fn new(args: &RunArgs, backend: Backend) -> Result<Self, CliError> {
        let l0 = spacing(args)?;
        let scene = dam_break_3d::scene(l0);
        let dt = scene.parameters.dt;
        let steps = match args.steps {
            Some(steps) => steps,
            None if args.end_time.is_finite() && args.end_time >= 0.0 => {
                steps_until(args.end_time, dt)
            }
            None => {
                return Err(CliError::Usage(format!(
                    "--end-time {} is not a time",
                    args.end_time
                )))
            }
        };
        if !(args.tol > 0.0 && args.tol < 1.0) {
            return Err(CliError::Usage(format!(
                "--tol {} must lie in (0, 1)",
                args.tol
            )));
        }
        Ok(RunConfig {
            scene,
            steps,
            precision: args.precision.parse().map_err(CliError::Usage)?,
            format: args.format.clone(),
            solver: SolverSettings {
                kind: args.solver.parse().map_err(CliError::Usage)?,
                options: SolveOptions {
                    tolerance: args.tol,
                    ..SolveOptions::default()
                },
            },
            backend,
            search: args.search.parse().map_err(CliError::Usage)?,
            output: (!args.no_output).then(|| OutputSettings {
                dir: args.output.clone(),
                every: args.output_every as usize,
                csv: args.particles_csv,
            }),
            summary: args.summary.clone(),
        })
    }
}

/// l0 from `--l0`, a `--particles` preset, or the default 30,976-particle preset.
fn spacing(args: &RunArgs) -> Result<f64, CliError> {
    let presets = dam_break_3d::presets();
    match (args.l0, args.particles) {
        (Some(l0), _) if l0.is_finite() && l0 > 0.0 => Ok(l0),
        (Some(l0), _) => Err(CliError::Usage(format!(
            "--l0 {l0} must be a positive length"
        ))),
        (None, Some(n)) => presets
            .iter()
            .find(|p| p.0 == n)
            .map(|p| p.1)
            .ok_or_else(|| {
                let list: Vec<String> = presets
                    .iter()
                    .map(|(n, l0)| format!("{n} (l0 = {l0})"))
                    .collect();
                CliError::Usage(format!(
                    "no preset with {n} particles; presets: {}, or give --l0",
                    list.join(", ")
                ))
            }),
        (None, None) => Ok(presets[1].1),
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
    let config = RunConfig::new(args, backend)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .map_err(|e| CliError::Usage(format!("cannot start {} threads: {e}", args.threads)))?;
    pool.install(|| {
        let mut visitor = RunVisitor { config: &config };
        visit_named(&config.format, &mut visitor).map_err(|e| CliError::Usage(e.to_string()))?
    })
}

/// Turns the run-time (precision, format) pair into one monomorphised simulation.
struct RunVisitor<'a> {
    config: &'a RunConfig,
}

impl FormatVisitor for RunVisitor<'_> {
    type Output = Result<(), CliError>;

    fn visit<F: Format>(&mut self) -> Self::Output {
        match self.config.precision {
            Precision::F64 => drive::<f64, f64, F>(self.config),
            Precision::F32 => drive::<f32, f32, F>(self.config),
            Precision::Mixed => drive::<f64, f32, F>(self.config),
        }
    }
}

/// Sums over the steps of a run.
#[derive(Default)]
struct Totals {
    steps: usize,
    times: PhaseTimes,
    output_seconds: f64,
    cg_total: usize,
    cg_max: usize,
    isolated_max: usize,
    last: StepReport,
}

impl Totals {
    fn add(&mut self, report: &StepReport) {
        self.steps += 1;
        self.times.add(&report.times);
        self.cg_total += report.cg_iterations;
        self.cg_max = self.cg_max.max(report.cg_iterations);
        self.isolated_max = self.isolated_max.max(report.isolated);
        self.last = report.clone();
    }
}

/// Frames and log of a run that writes them.
struct RunOutput {
    frames: FrameSeries,
    log: StepLog,
    every: usize,
}

fn drive<R: Real, T: Stored<R>, F: Format>(config: &RunConfig) -> Result<(), CliError> {
    let scene = &config.scene;
    let mut sim = Simulation::<R, T, F>::with_search(
        scene,
        config.backend,
        config.solver.clone(),
        config.search,
    );
    let mut output = match &config.output {
        Some(o) => {
            let mut frames = FrameSeries::create(&o.dir, o.csv)
                .map_err(CliError::io(format!("cannot create {}", o.dir.display())))?;
            frames
                .write(0, 0.0, sim.particles())
                .map_err(CliError::io("writing frame 0"))?;
            let log = StepLog::create(&o.dir.join("log.csv"))
                .map_err(CliError::io("creating log.csv"))?;
            Some(RunOutput {
                frames,
                log,
                every: o.every,
            })
        }
        None => None,
    };
    let threads = rayon::current_num_threads();
    println!(
        "{}: {} particles ({} fluid), l0 = {} m, {} steps; {} / {} / {}, {} backend, {} threads",
        scene.name,
        scene.particles.len(),
        scene.count(ParticleType::Fluid),
        scene.parameters.l0,
        config.steps,
        config.precision,
        F::NAME,
        config.solver.kind.name(),
        config.backend,
        threads
    );

    let progress = ProgressBar::new(config.steps as u64).with_style(
        ProgressStyle::with_template(
            "[{elapsed_precise}] {bar:30} step {pos}/{len} {msg} ETA {eta}",
        )
        .expect("the progress template is valid"),
    );
    let mut totals = Totals::default();
    let start = Instant::now();
    let mut result = Ok(());
    for _ in 0..config.steps {
        let report = match sim.step() {
            Ok(report) => report,
            Err(e) => {
                result = Err(CliError::Simulation(e));
                break;
            }
        };
        totals.add(&report);
        progress.set_position(report.step as u64);
        progress.set_message(format!(
            "t = {:.3} s, CG {} its, {} unknowns",
            report.time, report.cg_iterations, report.unknowns
        ));
        if let Some(out) = output.as_mut() {
            let written = Instant::now();
            let last = report.step == config.steps;
            let io = out.log.write(&report).and_then(|()| {
                if report.step % out.every == 0 || last {
                    out.frames.write(report.step, report.time, sim.particles())
                } else {
                    Ok(())
                }
            });
            totals.output_seconds += written.elapsed().as_secs_f64();
            if let Err(e) = io {
                result = Err(CliError::io(format!("writing step {}", report.step))(e));
                break;
            }
        }
    }
    let wall_seconds = start.elapsed().as_secs_f64();
    progress.finish_and_clear();

    if let Some(out) = output {
        let finished = out.log.finish().map_err(CliError::io("finishing log.csv"));
        result = result.and(finished);
    }
    let summary = Summary {
        status: if result.is_ok() {
            "completed"
        } else {
            "failed"
        }
        .to_string(),
        error: result.as_ref().err().map(|e| e.to_string()),
        scene: scene.name.to_string(),
        l0: scene.parameters.l0,
        dt: scene.parameters.dt,
        particles: scene.particles.len(),
        fluid_particles: scene.count(ParticleType::Fluid),
        wall_particles: scene.count(ParticleType::Wall),
        dummy_particles: scene.count(ParticleType::Dummy),
        ghosts: sim.particle_set().ghosts(),
        steps: totals.steps,
        simulated_time: sim.time(),
        wall_seconds,
        phase_seconds: totals.times,
        output_seconds: totals.output_seconds,
        cg_iterations_total: totals.cg_total,
        cg_iterations_mean: totals.cg_total as f64 / totals.steps.max(1) as f64,
        cg_iterations_max: totals.cg_max,
        neighbour_rebuilds: sim.particle_set().neighbourhood.rebuilds(),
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
    };
    print_summary(&summary);
    if let Some(path) = &config.summary {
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
