//! `mps bench scale`: the paper's Table 2 (30,976 and 357,120 particles) with 1 and 2 threads,
//! each run in its own process so that its memory peak is its own.

use std::fmt::Write as _;

use mps_kernels::Backend;
use serde_json::json;

use super::{ScaleArgs, FULL_STEPS};
use crate::child::run_child;
use crate::cli::CliError;
use crate::results::{scratch_dir, write_text, Machine};

/// Table 2 of the paper: 32 threads, AVX-512, whole run of 667 steps.
fn paper_seconds(particles: usize) -> Option<f64> {
    match particles {
        30976 => Some(179.0),
        357120 => Some(31_551.0),
        _ => None,
    }
}

pub fn scale(args: &ScaleArgs, best: Backend) -> Result<(), CliError> {
    let (sizes, default_steps) = if args.quick {
        ([2680, 30976], 20)
    } else {
        ([30976, 357120], FULL_STEPS)
    };
    let steps = args.steps.unwrap_or(default_steps);
    if steps == 0 {
        return Err(CliError::Usage("--steps must be at least 1".into()));
    }
    eprintln!(
        "mps bench scale: {:?} particles x threads 1, 2, {steps} steps each{}",
        sizes,
        if !args.quick && steps == FULL_STEPS {
            "; the 357,120-particle runs take about half an hour each on 2 cores"
        } else {
            ""
        }
    );
    let scratch = scratch_dir()?;
    let mut rows = Vec::new();
    for particles in sizes {
        for threads in [1, 2] {
            let run_args: Vec<String> = [
                "run",
                "--no-output",
                "--particles",
                &particles.to_string(),
                "--steps",
                &steps.to_string(),
                "--threads",
                &threads.to_string(),
                "--simd",
                best.name(),
                "--format",
                &args.format,
                "--solver",
                &args.solver,
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            let m = run_child(&run_args, &scratch, &format!("scale-{particles}-{threads}"))?;
            eprintln!(
                "{particles} particles, {threads} threads: {:.1} s for {steps} steps",
                m.wall_seconds
            );
            rows.push((particles, threads, m));
        }
    }

    let machine = Machine::describe(best.name());
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Scaling with the particle count (the paper's Table 2)\n\nProduced by `mps bench \
         scale{}{}`. {} Runs: {} + {}, f64, tol 1e-8, cell-grid search. Seconds for 667 steps; \
         runs shorter than that are scaled per step. Paper: 32 threads of a Xeon Platinum 8358, \
         AVX-512, all-pairs search.\n",
        if args.quick { " --quick" } else { "" },
        args.steps
            .map_or(String::new(), |s| format!(" --steps {s}")),
        machine.markdown(),
        args.format,
        args.solver
    );
    let _ = writeln!(
        md,
        "| particles | threads | steps | total s (667 steps) | paper s | paper / ours | \
         neighbours | assembly | solve | other | CG iterations / step | unknowns | peak RSS MB |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut json_rows = Vec::new();
    for (particles, threads, m) in &rows {
        let p = m.phases_scaled(FULL_STEPS);
        let total = m.total_scaled(FULL_STEPS);
        let paper = paper_seconds(*particles);
        let _ =
            writeln!(
            md,
            "| {particles} | {threads} | {}{} | {total:.1} | {} | {} | {:.1} | {:.1} | {:.1} | \
             {:.1} | {:.1} | {} | {} |",
            m.steps,
            if m.steps == FULL_STEPS { "" } else { " (extrapolated)" },
            paper.map_or("-".into(), |v| format!("{v:.0}")),
            paper.map_or("-".into(), |v| format!("{:.1} x", v / total)),
            p[0],
            p[1],
            p[2],
            p[3],
            m.cg_iterations_total as f64 / m.steps.max(1) as f64,
            m.unknowns_last,
            m.peak_rss_bytes
                .map_or("-".into(), |b| format!("{:.0}", b as f64 / 1e6))
        );
        json_rows.push(json!({
            "particles": particles, "threads": threads, "steps_run": m.steps,
            "extrapolated": m.steps != FULL_STEPS, "seconds_667_steps": total,
            "phases_667_steps": {"neighbours": p[0], "assembly": p[1], "solve": p[2], "other": p[3]},
            "paper_seconds": paper, "cg_iterations_total": m.cg_iterations_total,
            "unknowns_last": m.unknowns_last, "peak_rss_bytes": m.peak_rss_bytes,
        }));
    }
    let name = if args.quick { "scale-quick" } else { "scale" };
    write_text(&args.out_dir.join(format!("{name}.md")), &md)?;
    write_text(
        &args.out_dir.join(format!("{name}.json")),
        &serde_json::to_string_pretty(&json!({"machine": machine, "format": args.format,
            "solver": args.solver, "results": json_rows}))
        .unwrap_or_default(),
    )?;
    print!("{md}");
    Ok(())
}
