//! `mps bench scale`: the paper's Table 2 (30,976 and 357,120 particles) with 1 and 2 threads.
//! Peak memory is a target here, so each configuration runs in a fresh `mps` process when the
//! caller names the binary (the command line names itself); otherwise in-process, from a
//! reset peak.

use std::fmt::Write as _;
use std::path::PathBuf;

use mps_kernels::{Backend, SolverKind};
use serde_json::json;

use super::wall_models::{wall_model_steps, wall_models, WallRuns};
use super::{bench_settings, cell, dam_break, run_args, scaled, FULL_STEPS};
use crate::fresh_process::run_summary;
use crate::pages::{render, scratch_dir, write_json, write_text, Machine, Slots};
use crate::template;
use mps::error::Error;
use mps::neighbours::SearchMethod;
use mps::output::summary::{reset_peak_rss, Summary};
use mps::runner::{End, Hooks, RunPlan, Runner};

#[derive(Clone, Debug)]
pub struct ScaleOptions {
    /// 2,680 and 30,976 particles for 20 steps instead.
    pub quick: bool,
    /// Steps of every Table 2 run (default: 667, except the one-thread run at 357,120
    /// particles, which runs [`LONG_RUN_STEPS`] steps; fewer are scaled to 667 and say so).
    pub steps: Option<usize>,
    pub format: String,
    pub solver: SolverKind,
    pub out_dir: PathBuf,
    pub backend: Backend,
    /// The `mps` binary that runs each configuration in a fresh process; `None`: in-process.
    pub process: Option<PathBuf>,
}

/// Steps of the one-thread run at 357,120 particles (a full run would take hours here).
pub const LONG_RUN_STEPS: usize = 40;

/// Steps of each preconditioner run (quick: a quarter).
const SOLVER_STEPS: usize = 20;

/// Table 2 of the paper: 32 threads, AVX-512, whole run of 667 steps.
fn paper_seconds(particles: usize) -> Option<f64> {
    match particles {
        30976 => Some(179.0),
        357120 => Some(31_551.0),
        _ => None,
    }
}

pub fn scale(options: &ScaleOptions) -> Result<(), Error> {
    let (sizes, default_steps) = if options.quick {
        ([2680, 30976], 20)
    } else {
        ([30976, 357120], FULL_STEPS)
    };
    if options.steps == Some(0) {
        return Err(Error::Config("--steps must be at least 1".into()));
    }
    let steps_of = |particles: usize, threads: usize| {
        options
            .steps
            .unwrap_or(if particles == 357_120 && threads == 1 {
                LONG_RUN_STEPS
            } else {
                default_steps
            })
    };
    eprintln!(
        "mps bench scale: {sizes:?} particles x threads 1, 2, then every preconditioner, then \
         both wall models{}",
        if options.quick {
            ""
        } else {
            "; the 357,120-particle run takes about half an hour on 2 cores"
        }
    );
    let scratch = scratch_dir("scale")?;
    let mut rows: Vec<Summary> = Vec::new();
    for particles in sizes {
        for threads in [1, 2] {
            let steps = steps_of(particles, threads);
            let settings = bench_settings(
                options.backend,
                threads,
                &options.format,
                options.solver,
                SearchMethod::CellGrid,
            );
            let summary = match &options.process {
                Some(mps) => run_summary(
                    mps,
                    &run_args(&settings, particles, steps),
                    &scratch,
                    &format!("scale-{particles}-{threads}"),
                )?,
                None => {
                    reset_peak_rss();
                    Runner::new(dam_break(particles)?, settings)?
                        .run(&RunPlan::new(End::Steps(steps)), Hooks::default())
                        .map_err(|f| Error::Data(format!("scale run failed: {f}")))?
                }
            };
            eprintln!(
                "{particles} particles, {threads} threads: {:.1} s for {steps} steps",
                summary.wall_seconds
            );
            rows.push(summary);
        }
    }

    let solver_rows = preconditioners(options, &sizes)?;
    let runs = WallRuns {
        backend: options.backend,
        format: &options.format,
        process: options.process.as_deref(),
    };
    let wall_steps = |particles| {
        options
            .steps
            .unwrap_or(wall_model_steps(options.quick, particles))
    };
    let (wall_rows, json_walls) = wall_models(&runs, &sizes, wall_steps)?;

    let machine = Machine::describe(options.backend.name());
    let command = format!(
        "mps bench scale{}{}",
        if options.quick { " --quick" } else { "" },
        options
            .steps
            .map_or(String::new(), |s| format!(" --steps {s}"))
    );
    let mut rows_md = String::new();
    let mut json_rows = Vec::new();
    for s in &rows {
        let p = s.phase_seconds.seconds();
        let total = scaled(s.wall_seconds, s.steps);
        let paper = paper_seconds(s.particles);
        let _ = writeln!(
            rows_md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} |",
            s.particles,
            s.threads,
            s.steps,
            cell(s.wall_seconds, s.steps, 1),
            paper.map_or("-".into(), |v| format!("{v:.0}")),
            match (paper, s.diverged_at_step) {
                (Some(v), None) => format!("{:.1} x", v / total),
                (Some(_), Some(_)) => "not comparable (diverged)".into(),
                (None, _) => "-".into(),
            },
            cell(p[0], s.steps, 1),
            cell(p[1], s.steps, 1),
            cell(p[2], s.steps, 1),
            cell(p[3], s.steps, 1),
            s.cg_iterations_mean,
            s.unknowns_last,
            s.peak_rss_bytes
                .map_or("-".into(), |b| format!("{:.0}", b as f64 / 1e6)),
            s.diverged_at_step
                .map_or("-".into(), |step| step.to_string()),
            s.escaped
        );
        json_rows.push(json!({
            "particles": s.particles, "threads": s.threads, "steps_run": s.steps,
            "extrapolated": s.steps != FULL_STEPS, "seconds_667_steps": total,
            "phases_667_steps": {"neighbours": scaled(p[0], s.steps),
                "assembly": scaled(p[1], s.steps), "solve": scaled(p[2], s.steps),
                "other": scaled(p[3], s.steps)},
            "paper_seconds": paper, "cg_iterations_total": s.cg_iterations_total,
            "unknowns_last": s.unknowns_last, "peak_rss_bytes": s.peak_rss_bytes,
            "summary": s,
        }));
    }
    let mut solver_rows_md = String::new();
    let mut json_solvers = Vec::new();
    for s in &solver_rows {
        let steps = s.steps.max(1) as f64;
        let setup = s.preconditioner_setup_seconds / steps;
        let solve = s.phase_seconds.solve / steps - setup;
        let _ = writeln!(
            solver_rows_md,
            "| {} | {} | {:.1} | {:.4} | {:.4} | {} |",
            s.particles, s.solver, s.cg_iterations_mean, setup, solve, s.unknowns_last
        );
        json_solvers.push(json!({"particles": s.particles, "solver": s.solver,
            "cg_iterations_per_step": s.cg_iterations_mean, "setup_seconds_per_step": setup,
            "solve_seconds_per_step": solve, "summary": s}));
    }
    let iterations = |particles: usize, solver: &str| {
        solver_rows
            .iter()
            .find(|s| s.particles == particles && s.solver == solver)
            .map(|s| s.cg_iterations_mean)
    };
    let (small, large) = (sizes[0], sizes[1]);
    let (name, template) = template!("scale.md");
    let mut slots = Slots::new()
        .set("stamp", machine.stamp(&command))
        .set("format", &options.format)
        .set("solver", options.solver.name())
        .set(
            "process",
            if options.process.is_some() {
                "each configuration in a fresh process (its own peak memory)"
            } else {
                "in-process (peak memory from a reset peak)"
            },
        )
        .set("rows", rows_md)
        .set("solver_steps", solver_steps(options))
        .set("solver_rows", solver_rows_md)
        .set("wall_rows", wall_rows)
        .set("small", small)
        .set("large", large);
    // One sentence per solver, its slot named after it: the growth of its iteration count.
    for solver in SolverKind::NAMES {
        let growth = match (iterations(small, solver), iterations(large, solver)) {
            (Some(a), Some(b)) => format!("{:.2}", b / a),
            _ => "-".into(),
        };
        slots = slots.set(solver, growth);
    }
    let md = render(name, template, &slots)?;
    let name = if options.quick {
        "scale-quick"
    } else {
        "scale"
    };
    write_text(&options.out_dir.join(format!("{name}.md")), &md)?;
    write_json(
        &options.out_dir.join(format!("{name}.json")),
        &json!({"machine": machine, "command": command, "format": options.format,
            "solver": options.solver.name(), "results": json_rows,
            "preconditioners": json_solvers, "wall_models": json_walls}),
    )?;
    print!("{md}");
    Ok(())
}

/// Steps of each preconditioner run.
fn solver_steps(options: &ScaleOptions) -> usize {
    if options.quick {
        SOLVER_STEPS / 4
    } else {
        SOLVER_STEPS
    }
}

/// Every solver at every size for a few steps, in-process.
fn preconditioners(options: &ScaleOptions, sizes: &[usize]) -> Result<Vec<Summary>, Error> {
    let steps = solver_steps(options);
    let mut rows = Vec::new();
    for &particles in sizes {
        for solver in SolverKind::ALL {
            let settings = bench_settings(
                options.backend,
                2,
                &options.format,
                solver,
                SearchMethod::CellGrid,
            );
            let summary = Runner::new(dam_break(particles)?, settings)?
                .run(&RunPlan::new(End::Steps(steps)), Hooks::default())
                .map_err(|f| Error::Data(format!("{} run failed: {f}", solver.name())))?;
            eprintln!(
                "{particles} particles, {}: {:.1} iterations per step",
                solver.name(),
                summary.cg_iterations_mean
            );
            rows.push(summary);
        }
    }
    Ok(rows)
}
