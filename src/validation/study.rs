//! `mps study`: speed against error. Sweeps precision x tolerance x solver x format on the
//! dam break, measures each against an f64 tol-1e-12 reference run (pressure field, particle
//! positions, front over time) and against Martin & Moyce, and marks the Pareto front of
//! solve time against error. Writes docs/results/accuracy.md, a JSON file and a PNG plot.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use serde::Serialize;
use serde_json::json;

use super::dam_break::{measure_column, ColumnCase};
use super::records::{read_fluid, read_log, FluidParticle};
use crate::child::run_child;
use crate::cli::CliError;
use crate::plot::{xy_plot, Mark, Series};
use crate::results::{scratch_dir, write_text, Machine};

#[derive(Debug, Clone, Args)]
pub struct StudyArgs {
    /// 2,680 particles and a smaller sweep, in about a minute (the CI size).
    #[arg(long)]
    pub quick: bool,
    /// Where the result files go.
    #[arg(long, default_value = "docs/results")]
    pub out_dir: PathBuf,
}

/// Simulated time of every study run: the errors are taken at its end (t = 0.3 s).
const END_TIME: f64 = 0.3;
/// Frames every this many steps (t = 0.15 s and 0.3 s at dt = 3 ms).
const FRAME_EVERY: usize = 50;

/// One configuration of the sweep.
#[derive(Clone, Debug, Serialize)]
struct Point {
    precision: &'static str,
    tolerance: f64,
    solver: &'static str,
    format: &'static str,
    /// None when the run completed; else its error message.
    failure: Option<String>,
    wall_seconds: f64,
    solve_seconds: f64,
    cg_iterations_per_step: f64,
    /// Relative L2 of the fluid pressure field against the reference, at t = 0.15 s and 0.3 s.
    pressure_error: [f64; 2],
    /// RMS particle-position difference from the reference at t = 0.3 s, in units of l0.
    position_rms_l0: f64,
    /// RMS relative difference of the front position from the reference over the run.
    front_rms: f64,
    /// RMS relative error of the front against Martin & Moyce Table 2 (unshifted).
    experiment_error: f64,
    pareto: bool,
}

struct Outputs {
    frames: Vec<HashMap<u64, FluidParticle>>,
    front: Vec<f64>,
}

fn read_outputs(dir: &Path, steps: usize) -> Result<Outputs, CliError> {
    let frames = [FRAME_EVERY, steps]
        .iter()
        .map(|s| {
            let path = dir.join(format!("particles_{s:06}.csv"));
            read_fluid(&path).map_err(CliError::io(format!("reading {}", path.display())))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let front = read_log(&dir.join("log.csv"))
        .map_err(CliError::io("reading a study log"))?
        .iter()
        .map(|r| r.front_x)
        .collect();
    Ok(Outputs { frames, front })
}

fn pressure_error(a: &HashMap<u64, FluidParticle>, reference: &HashMap<u64, FluidParticle>) -> f64 {
    let (mut diff, mut norm) = (0.0, 0.0);
    for (id, r) in reference {
        if let Some(p) = a.get(id) {
            diff += (p.pressure - r.pressure).powi(2);
            norm += r.pressure.powi(2);
        }
    }
    (diff / norm.max(f64::MIN_POSITIVE)).sqrt()
}

fn position_rms(a: &HashMap<u64, FluidParticle>, reference: &HashMap<u64, FluidParticle>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (id, r) in reference {
        if let Some(p) = a.get(id) {
            sum += (0..3)
                .map(|k| (p.position[k] - r.position[k]).powi(2))
                .sum::<f64>();
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

fn front_rms(a: &[f64], reference: &[f64]) -> f64 {
    let n = a.len().min(reference.len()).max(1);
    let sum: f64 = a
        .iter()
        .zip(reference)
        .map(|(x, r)| ((x - r) / r).powi(2))
        .sum();
    (sum / n as f64).sqrt()
}

pub fn study(args: &StudyArgs) -> Result<(), CliError> {
    let scratch = scratch_dir()?;
    let particles = if args.quick { 2680 } else { 30976 };
    let l0 = if args.quick { 0.075 } else { 0.01875 };
    let precisions: &[&'static str] = &["f64", "f32", "mixed"];
    let tolerances: &[f64] = if args.quick {
        &[1e-2, 1e-4, 1e-6, 1e-8]
    } else {
        &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10]
    };
    let formats: &[&'static str] = if args.quick {
        &["ext-ell"]
    } else {
        &["ext-ell", "sell"]
    };
    let run = |name: &str, precision: &str, tol: f64, solver: &str, format: &str| {
        let dir = scratch.join(name);
        let a: Vec<String> = [
            "run",
            "--particles",
            &particles.to_string(),
            "--end-time",
            &END_TIME.to_string(),
            "--precision",
            precision,
            "--tol",
            &tol.to_string(),
            "--solver",
            solver,
            "--format",
            format,
            "--output-every",
            &FRAME_EVERY.to_string(),
            "--particles-csv",
            "--output",
            &dir.display().to_string(),
        ]
        .map(String::from)
        .to_vec();
        (run_child(&a, &scratch, name), dir)
    };
    let total = precisions.len() * tolerances.len() * 2 * formats.len() + 1;
    eprintln!(
        "mps study: {particles} particles to t = {END_TIME} s, {total} runs{}",
        if args.quick {
            ""
        } else {
            " (about 10 minutes on 2 cores)"
        }
    );
    let (reference_run, reference_dir) = run("reference", "f64", 1e-12, "cg", "ext-ell");
    let reference_run = reference_run?;
    let reference = read_outputs(&reference_dir, reference_run.steps)?;
    let case = ColumnCase::textbook();
    let experiment = |dir: &Path| -> Result<f64, CliError> {
        Ok(measure_column(&case, dir, l0, f64::INFINITY)?
            .front_error
            .rms_relative)
    };
    let reference_experiment = experiment(&reference_dir)?;

    let mut points = Vec::new();
    for &format in formats {
        for solver in ["cg", "pcg"] {
            for &precision in precisions {
                for &tolerance in tolerances {
                    let name = format!("{format}-{solver}-{precision}-{tolerance:e}");
                    let (measured, dir) = run(&name, precision, tolerance, solver, format);
                    let mut point = Point {
                        precision,
                        tolerance,
                        solver,
                        format,
                        failure: None,
                        wall_seconds: f64::NAN,
                        solve_seconds: f64::NAN,
                        cg_iterations_per_step: f64::NAN,
                        pressure_error: [f64::NAN; 2],
                        position_rms_l0: f64::NAN,
                        front_rms: f64::NAN,
                        experiment_error: f64::NAN,
                        pareto: false,
                    };
                    match measured {
                        Ok(m) => {
                            let out = read_outputs(&dir, m.steps)?;
                            point.wall_seconds = m.wall_seconds;
                            point.solve_seconds = m.solve;
                            point.cg_iterations_per_step =
                                m.cg_iterations_total as f64 / m.steps.max(1) as f64;
                            for k in 0..2 {
                                point.pressure_error[k] =
                                    pressure_error(&out.frames[k], &reference.frames[k]);
                            }
                            point.position_rms_l0 =
                                position_rms(&out.frames[1], &reference.frames[1]) / l0;
                            point.front_rms = front_rms(&out.front, &reference.front);
                            point.experiment_error = experiment(&dir)?;
                        }
                        Err(e) => point.failure = Some(e.to_string()),
                    }
                    eprintln!(
                        "  {name}: {}",
                        match &point.failure {
                            None => format!(
                                "solve {:.2} s, pressure error {:.1e}",
                                point.solve_seconds, point.pressure_error[1]
                            ),
                            Some(_) => "failed".into(),
                        }
                    );
                    points.push(point);
                }
            }
        }
    }
    mark_pareto(&mut points);
    report(
        args,
        particles,
        reference_run.solve,
        reference_experiment,
        &points,
    )
}

/// A completed point is on the Pareto front when no other completed point is at least as
/// fast and at least as accurate (pressure field at t = 0.3 s), and strictly better in one.
fn mark_pareto(points: &mut [Point]) {
    let done: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.failure.is_none())
        .map(|p| (p.solve_seconds, p.pressure_error[1]))
        .collect();
    for p in points.iter_mut().filter(|p| p.failure.is_none()) {
        let (t, e) = (p.solve_seconds, p.pressure_error[1]);
        p.pareto = !done
            .iter()
            .any(|&(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e));
    }
}

fn report(
    args: &StudyArgs,
    particles: usize,
    reference_solve: f64,
    reference_experiment: f64,
    points: &[Point],
) -> Result<(), CliError> {
    let machine = Machine::describe(&mps_kernels::Backend::detect().to_string());
    let name = if args.quick {
        "accuracy-quick"
    } else {
        "accuracy"
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Speed against error\n\nProduced by `mps study{}`. {}\n\nThe dam break with \
         {particles} particles to t = {END_TIME} s. Reference: f64, ext-ELL, CG, tol 1e-12 \
         (solve {reference_solve:.2} s; its front against Martin & Moyce Table 2: {:.1} %). \
         Errors against the reference: relative L2 of the fluid pressure field at t = 0.15 s \
         and 0.3 s, RMS particle-position difference at 0.3 s (in l0), RMS relative difference \
         of the front over the run; against experiment: the front's RMS relative error \
         (unshifted). Pareto: no other run is both faster in the solve and more accurate in \
         the pressure at 0.3 s.\n",
        if args.quick { " --quick" } else { "" },
        machine.markdown(),
        100.0 * reference_experiment
    );
    let _ = writeln!(
        md,
        "| format | solver | precision | tol | solve s | wall s | CG it / step | pressure err \
         0.15 s | pressure err 0.3 s | position RMS (l0) | front RMS | vs M&M | Pareto |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for p in points {
        match &p.failure {
            None => {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {:.0e} | {:.2} | {:.2} | {:.1} | {:.1e} | {:.1e} | {:.1e} | \
                     {:.1e} | {:.1} % | {} |",
                    p.format,
                    p.solver,
                    p.precision,
                    p.tolerance,
                    p.solve_seconds,
                    p.wall_seconds,
                    p.cg_iterations_per_step,
                    p.pressure_error[0],
                    p.pressure_error[1],
                    p.position_rms_l0,
                    p.front_rms,
                    100.0 * p.experiment_error,
                    if p.pareto { "yes" } else { "" }
                );
            }
            Some(e) => {
                let reason = e.rsplit(": ").next().unwrap_or(e);
                let reason = reason.split(';').next().unwrap_or(reason);
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {:.0e} | failed: {} | | | | | | | | |",
                    p.format,
                    p.solver,
                    p.precision,
                    p.tolerance,
                    reason.replace('|', "/")
                );
            }
        }
    }
    let _ = writeln!(md, "\n{}", recommendation(points));
    let _ = writeln!(md, "\n![speed against error]({name}.png)");

    let dir = &args.out_dir;
    write_text(
        &dir.join(format!("{name}.json")),
        &serde_json::to_string_pretty(&json!({
            "machine": machine, "particles": particles, "end_time": END_TIME,
            "reference_solve_seconds": reference_solve,
            "reference_experiment_error": reference_experiment, "points": points,
        }))
        .unwrap_or_default(),
    )?;
    write_text(&dir.join(format!("{name}.md")), &md)?;
    let series: Vec<Series> = ["f64", "f32", "mixed"]
        .iter()
        .map(|&precision| Series {
            name: precision.into(),
            points: points
                .iter()
                .filter(|p| p.precision == precision && p.failure.is_none())
                .map(|p| (p.solve_seconds, p.pressure_error[1].max(1e-16).log10()))
                .collect(),
            mark: Mark::Points,
        })
        .chain(std::iter::once(Series {
            name: "Pareto front".into(),
            points: {
                let mut front: Vec<(f64, f64)> = points
                    .iter()
                    .filter(|p| p.pareto)
                    .map(|p| (p.solve_seconds, p.pressure_error[1].max(1e-16).log10()))
                    .collect();
                front.sort_by(|a, b| a.0.total_cmp(&b.0));
                front
            },
            mark: Mark::Line,
        }))
        .collect();
    xy_plot(
        &dir.join(format!("{name}.png")),
        "Solve time against pressure error (t = 0.3 s)",
        "solve seconds",
        "log10 relative L2 pressure error",
        &series,
    )
    .map_err(CliError::io("drawing the study plot"))?;
    eprintln!("wrote {}", dir.join(format!("{name}.md")).display());
    print!("{md}");
    Ok(())
}

/// The recommendation, derived from the sweep: the fastest completed run whose pressure error
/// is below 1e-3 and whose experimental error is within 0.5 points of the reference's, and
/// the precision floor each precision reached.
fn recommendation(points: &[Point]) -> String {
    let done = || points.iter().filter(|p| p.failure.is_none());
    let best_experiment = done()
        .map(|p| p.experiment_error)
        .fold(f64::INFINITY, f64::min);
    let mut text = String::from("## Recommendation and precision floor\n\n");
    match done()
        .filter(|p| p.pressure_error[1] < 1e-3 && p.experiment_error <= best_experiment + 0.005)
        .min_by(|a, b| a.solve_seconds.total_cmp(&b.solve_seconds))
    {
        Some(p) => {
            let _ = writeln!(
                text,
                "Recommended: `--format {} --solver {} --precision {} --tol {:.0e}`: the fastest \
                 solve ({:.2} s) whose pressure field stays within 0.1 % of the reference \
                 ({:.1e}) and whose front is as close to the experiment as the best run.\n",
                p.format, p.solver, p.precision, p.tolerance, p.solve_seconds, p.pressure_error[1]
            );
        }
        None => text.push_str("No run met the 0.1 % pressure-error bar.\n\n"),
    }
    for precision in ["f64", "f32", "mixed"] {
        let reached = done()
            .filter(|p| p.precision == precision)
            .map(|p| p.tolerance)
            .fold(f64::INFINITY, f64::min);
        let failed = points
            .iter()
            .filter(|p| p.precision == precision && p.failure.is_some())
            .map(|p| p.tolerance)
            .fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            text,
            "- {precision}: smallest tolerance reached {}{}.",
            if reached.is_finite() {
                format!("{reached:.0e}")
            } else {
                "none".into()
            },
            if failed.is_finite() {
                format!(", smallest failing {failed:.0e} (the solver stops and reports it)")
            } else {
                String::new()
            }
        );
    }
    text
}
