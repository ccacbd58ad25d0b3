//! `mps bench paper`: the configurations of Saito & Yoshida's Fig. 4 / Fig. 5 run side by side
//! on this machine, then every format x backend x thread count for the solve phase, then our
//! best configuration for the whole 667 steps.

use std::fmt::Write as _;
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use mps_kernels::{Backend, FORMAT_NAMES};
use serde_json::json;

use super::{BenchSettings, FULL_STEPS, PHASES};
use crate::child::{run_child, Measured};
use crate::cli::CliError;
use crate::plot::{stacked_bars, StackedBar};
use crate::results::{scratch_dir, write_text, Machine};

/// The paper's figures (Xeon Platinum 8358, 30,976 particles, 667 steps), in seconds.
struct PaperFigure {
    assembly: Option<f64>,
    solve: f64,
    total: f64,
}

/// Fig. 4 left bar: sequential, dense matrix.
const PAPER_DENSE: PaperFigure = PaperFigure {
    assembly: Some(672.2),
    solve: 9358.3,
    total: 12_703.0,
};
/// Fig. 4 right bar: sequential, extended ELL (whole run 4.12 x faster than dense).
const PAPER_ELL: PaperFigure = PaperFigure {
    assembly: Some(305.6),
    solve: 25.6,
    total: 12_703.0 / 4.12,
};
/// Fig. 5: extended ELL, OpenMP + AVX-512, 32 threads.
const PAPER_PARALLEL: PaperFigure = PaperFigure {
    assembly: None,
    solve: 2.46,
    total: 179.0,
};

/// The paper's sequential baseline: one thread, no SIMD, all-pairs neighbour loops.
const SEQUENTIAL_ALL_PAIRS: [&str; 6] = [
    "--simd",
    "scalar",
    "--threads",
    "1",
    "--search",
    "all-pairs",
];

/// One configuration: what to run and what the paper measured for it.
struct Config {
    key: &'static str,
    label: String,
    args: Vec<String>,
    steps: usize,
    paper: Option<&'static PaperFigure>,
}

impl Config {
    /// The value given to `flag`, or `default` (what `mps run` uses when it is absent).
    fn arg(&self, flag: &str, default: &str) -> String {
        self.args
            .iter()
            .position(|a| a == flag)
            .and_then(|i| self.args.get(i + 1))
            .cloned()
            .unwrap_or_else(|| default.to_string())
    }
}

/// A configuration with its measurement.
struct Result {
    config: Config,
    measured: Measured,
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// `mps run` arguments shared by every configuration of this benchmark.
fn base_args(settings: &BenchSettings, steps: usize) -> Vec<String> {
    let mut a = args(&["run", "--no-output", "--particles"]);
    a.push(settings.particles.to_string());
    a.push("--steps".into());
    a.push(steps.to_string());
    a
}

fn config(
    settings: &BenchSettings,
    key: &'static str,
    label: String,
    steps: usize,
    extra: &[&str],
    paper: Option<&'static PaperFigure>,
) -> Config {
    let mut a = base_args(settings, steps);
    a.extend(args(extra));
    Config {
        key,
        label,
        args: a,
        steps,
        paper,
    }
}

pub fn paper(settings: &BenchSettings, best: Backend) -> std::result::Result<(), CliError> {
    let full = !settings.quick;
    let paper_or_none = |p: &'static PaperFigure| full.then_some(p);
    let s = &settings.steps;
    let best_name = best.name();
    let mut configs = vec![
        config(
            settings,
            "1",
            "1: sequential scalar, all-pairs, dense + CG".into(),
            s.dense,
            &[&SEQUENTIAL_ALL_PAIRS[..], &["--format", "dense"]].concat(),
            paper_or_none(&PAPER_DENSE),
        ),
        config(
            settings,
            "2",
            "2: sequential scalar, all-pairs, ext-ELL + CG".into(),
            s.baseline,
            &[&SEQUENTIAL_ALL_PAIRS[..], &["--format", "ext-ell"]].concat(),
            paper_or_none(&PAPER_ELL),
        ),
        config(
            settings,
            "3",
            format!("3: all threads {best_name}, all-pairs, ext-ELL + CG"),
            s.baseline,
            &[
                "--simd",
                best_name,
                "--search",
                "all-pairs",
                "--format",
                "ext-ell",
            ],
            paper_or_none(&PAPER_PARALLEL),
        ),
    ];
    // Config 5: every format x backend x {1, all} threads with CG, then PCG per format.
    for format in FORMAT_NAMES {
        let steps = if *format == "dense" { s.dense } else { s.solve };
        for backend in Backend::available() {
            for threads in ["1", "0"] {
                configs.push(config(
                    settings,
                    "5",
                    format!("5: {format} {} threads={threads} cg", backend.name()),
                    steps,
                    &[
                        "--simd",
                        backend.name(),
                        "--threads",
                        threads,
                        "--format",
                        format,
                    ],
                    None,
                ));
            }
        }
        configs.push(config(
            settings,
            "5",
            format!("5: {format} {best_name} threads=0 pcg"),
            steps,
            &["--simd", best_name, "--format", format, "--solver", "pcg"],
            None,
        ));
    }

    eprintln!(
        "mps bench paper: {} particles, {} configurations{}; each prints when done.",
        settings.particles,
        configs.len() + 1,
        if full {
            " (the dense and all-pairs runs are slow: expect 5 to 15 minutes on 2 cores)"
        } else {
            " (quick: about a minute)"
        }
    );
    let bar = ProgressBar::new(configs.len() as u64 + 1).with_style(
        ProgressStyle::with_template("[{elapsed_precise}] {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let scratch = scratch_dir()?;
    let mut results = Vec::new();
    for (i, config) in configs.into_iter().enumerate() {
        bar.set_message(config.label.clone());
        let measured = run_child(&config.args, &scratch, &format!("paper-{i}"))?;
        let done = format!(
            "{}: {:.2} s for {} steps",
            config.label, measured.wall_seconds, config.steps
        );
        if bar.is_hidden() {
            eprintln!("{done}");
        } else {
            bar.println(done);
        }
        bar.inc(1);
        results.push(Result { config, measured });
    }

    // Config 4: the fastest solve per step among the all-thread, best-backend runs.
    let all_threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (best_format, best_solver) = results
        .iter()
        .filter(|r| r.config.key == "5" && r.measured.backend == best_name)
        .filter(|r| r.measured.threads == all_threads)
        .min_by(|a, b| {
            let per_step = |r: &Result| r.measured.solve / r.measured.steps.max(1) as f64;
            per_step(a).total_cmp(&per_step(b))
        })
        .map(|r| {
            (
                r.config.arg("--format", "ext-ell"),
                r.config.arg("--solver", "cg"),
            )
        })
        .unwrap_or(("ext-ell".into(), "cg".into()));
    let label =
        format!("4: ours, all threads {best_name}, cell grid, {best_format} + {best_solver}");
    bar.set_message(label.clone());
    let c4 = config(
        settings,
        "4",
        label,
        FULL_STEPS,
        &[
            "--simd",
            best_name,
            "--format",
            &best_format,
            "--solver",
            &best_solver,
        ],
        None,
    );
    let measured = run_child(&c4.args, &scratch, "paper-4")?;
    bar.finish_and_clear();
    results.insert(
        3,
        Result {
            config: c4,
            measured,
        },
    );

    report(settings, best, &results)
}

fn extrapolation(steps: usize) -> String {
    if steps == FULL_STEPS {
        "measured".into()
    } else {
        format!("extrapolated from {steps} steps")
    }
}

fn ratio(paper: f64, ours: f64) -> String {
    if ours > 0.0 {
        format!("{:.1} x", paper / ours)
    } else {
        "-".into()
    }
}

fn report(
    settings: &BenchSettings,
    best: Backend,
    results: &[Result],
) -> std::result::Result<(), CliError> {
    let machine = Machine::describe(best.name());
    let mut md = String::new();
    let _ = writeln!(md, "# The paper's measurements, side by side\n");
    let _ = writeln!(
        md,
        "Produced by `mps bench paper{}`. {} Paper: Saito & Yoshida, Intel Xeon Platinum 8358 \
         (32 cores, 2.6 GHz, AVX-512, icc -O2), 30,976 particles, 667 steps, all-pairs \
         neighbour loops. All our figures are seconds for 667 steps of the dam break with {} \
         particles, f64, tol 1e-8; a run shorter than 667 steps is scaled per step and marked \
         extrapolated.\n",
        if settings.quick { " --quick" } else { "" },
        machine.markdown(),
        settings.particles
    );
    if settings.quick {
        let _ = writeln!(
            md,
            "Quick mode runs the coarse 2,680-particle case, so the paper's 30,976-particle \
             figures are not compared.\n"
        );
    }
    let _ = writeln!(
        md,
        "## Phases of configurations 1-4\n\n| configuration | steps | neighbours | assembly \
         (SetMatrix) | solve (CG) | other | total | CG iterations / step | peak RSS MB |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    let paper_configs: Vec<&Result> = results.iter().filter(|r| r.config.key != "5").collect();
    for r in &paper_configs {
        let p = r.measured.phases_scaled(FULL_STEPS);
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} | {} |",
            r.config.label,
            extrapolation(r.config.steps),
            p[0],
            p[1],
            p[2],
            p[3],
            r.measured.total_scaled(FULL_STEPS),
            r.measured.cg_iterations_total as f64 / r.measured.steps.max(1) as f64,
            r.measured
                .peak_rss_bytes
                .map_or("-".into(), |b| format!("{:.0}", b as f64 / 1e6))
        );
    }
    if !settings.quick {
        let _ = writeln!(
            md,
            "\n## Against the paper (seconds for 667 steps; ratio = paper / ours)\n\n\
             | configuration | phase | paper | ours | ratio |\n|---|---|---|---|---|"
        );
        for r in &paper_configs {
            let Some(paper) = r.config.paper else {
                continue;
            };
            let p = r.measured.phases_scaled(FULL_STEPS);
            let total = r.measured.total_scaled(FULL_STEPS);
            let mut line = |phase: &str, paper: Option<f64>, ours: f64| {
                let _ = writeln!(
                    md,
                    "| {} | {phase} | {} | {ours:.2} | {} |",
                    r.config.label,
                    paper.map_or("not reported".into(), |v| format!("{v:.2}")),
                    paper.map_or("-".into(), |v| ratio(v, ours))
                );
            };
            line("SetMatrix / assembly", paper.assembly, p[1]);
            line("CG / solve", Some(paper.solve), p[2]);
            line("whole run", Some(paper.total), total);
        }
        if let Some(ours4) = paper_configs.iter().find(|r| r.config.key == "4") {
            let total = ours4.measured.total_scaled(FULL_STEPS);
            let _ = writeln!(
                md,
                "| {} | whole run vs the paper's best (Fig. 5) | {:.2} | {total:.2} | {} |",
                ours4.config.label,
                PAPER_PARALLEL.total,
                ratio(PAPER_PARALLEL.total, total)
            );
        }
        let find = |key: &str| paper_configs.iter().find(|r| r.config.key == key);
        if let (Some(c1), Some(c2), Some(c3)) = (find("1"), find("2"), find("3")) {
            let (p1, p2, p3) = (
                c1.measured.phases_scaled(FULL_STEPS),
                c2.measured.phases_scaled(FULL_STEPS),
                c3.measured.phases_scaled(FULL_STEPS),
            );
            let _ = writeln!(
                md,
                "\n## The paper's speed-ups, reproduced\n\n| speed-up | paper | ours |\n|---|---|---|\n\
                 | dense -> ext-ELL, CG (sequential) | 365.6 x | {:.1} x |\n\
                 | dense -> ext-ELL, SetMatrix (sequential) | 2.20 x | {:.2} x |\n\
                 | dense -> ext-ELL, whole run (sequential) | 4.12 x | {:.2} x |\n\
                 | sequential dense -> parallel ext-ELL, whole run | 70.9 x | {:.1} x |\n\
                 | sequential dense CG -> parallel ext-ELL CG | 3,804.4 x | {:.1} x |",
                p1[2] / p2[2],
                p1[1] / p2[1],
                c1.measured.total_scaled(FULL_STEPS) / c2.measured.total_scaled(FULL_STEPS),
                c1.measured.total_scaled(FULL_STEPS) / c3.measured.total_scaled(FULL_STEPS),
                p1[2] / p3[2]
            );
        }
    }
    let _ = writeln!(
        md,
        "\n## Configuration 5: the solve phase of every format x backend x threads\n\n\
         Cell-grid search; threads as run (all cores, or 1). Seconds per step, so runs of different \
         lengths compare.\n\n| format | backend | threads | solver | steps | solve s / step | \
         CG iterations / step | ms / iteration | matrix MB (last step) |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for r in results.iter().filter(|r| r.config.key == "5") {
        let m = &r.measured;
        let steps = m.steps.max(1) as f64;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.4} | {:.1} | {:.3} | {:.2} |",
            r.config.arg("--format", "ext-ell"),
            m.backend,
            m.threads,
            r.config.arg("--solver", "cg"),
            m.steps,
            m.solve / steps,
            m.cg_iterations_total as f64 / steps,
            1e3 * m.solve / m.cg_iterations_total.max(1) as f64,
            m.matrix_bytes_last as f64 / 1e6
        );
    }
    let _ = writeln!(
        md,
        "\n![phases, sequential](paper_fig4.png)\n![phases, parallel](paper_fig5.png)"
    );

    let json_results: Vec<_> = results
        .iter()
        .map(|r| {
            let m = &r.measured;
            json!({
                "configuration": r.config.key,
                "label": r.config.label,
                "args": r.config.args,
                "steps_run": m.steps,
                "extrapolated": r.config.steps != FULL_STEPS,
                "seconds_667_steps": {
                    "neighbours": m.phases_scaled(FULL_STEPS)[0],
                    "assembly": m.phases_scaled(FULL_STEPS)[1],
                    "solve": m.phases_scaled(FULL_STEPS)[2],
                    "other": m.phases_scaled(FULL_STEPS)[3],
                    "total": m.total_scaled(FULL_STEPS),
                },
                "cg_iterations_total": m.cg_iterations_total,
                "unknowns_last": m.unknowns_last,
                "matrix_nnz_last": m.matrix_nnz_last,
                "matrix_bytes_last": m.matrix_bytes_last,
                "peak_rss_bytes": m.peak_rss_bytes,
                "backend": m.backend,
                "threads": m.threads,
                "particles": m.particles,
            })
        })
        .collect();
    let name = if settings.quick {
        "paper-quick"
    } else {
        "paper"
    };
    let dir = &settings.out_dir;
    write_text(
        &dir.join(format!("{name}.json")),
        &serde_json::to_string_pretty(&json!({ "machine": machine, "results": json_results }))
            .unwrap_or_default(),
    )?;
    let md = md.replace("paper_fig", &format!("{name}_fig"));
    write_text(&dir.join(format!("{name}.md")), &md)?;
    charts(dir, name, &paper_configs, settings.quick)?;
    eprintln!("wrote {}", dir.join(format!("{name}.md")).display());
    print!("{md}");
    Ok(())
}

fn charts(
    dir: &Path,
    name: &str,
    configs: &[&Result],
    quick: bool,
) -> std::result::Result<(), CliError> {
    let ours = |key: &str| {
        configs
            .iter()
            .find(|r| r.config.key == key)
            .map(|r| StackedBar {
                label: format!("ours: config {key}"),
                segments: r.measured.phases_scaled(FULL_STEPS).to_vec(),
            })
    };
    let paper = |label: &str, p: &PaperFigure| StackedBar {
        label: label.into(),
        segments: vec![
            0.0,
            p.assembly.unwrap_or(0.0),
            p.solve,
            p.total - p.solve - p.assembly.unwrap_or(0.0),
        ],
    };
    let mut fig4: Vec<StackedBar> = ["1", "2"].iter().filter_map(|k| ours(k)).collect();
    let mut fig5: Vec<StackedBar> = ["3", "4"].iter().filter_map(|k| ours(k)).collect();
    if !quick {
        fig4.insert(0, paper("paper: dense", &PAPER_DENSE));
        fig4.insert(1, paper("paper: ext-ELL", &PAPER_ELL));
        fig5.insert(0, paper("paper: 32 threads", &PAPER_PARALLEL));
    }
    for (file, title, bars) in [
        (
            format!("{name}_fig4.png"),
            "Sequential: dense vs extended ELL (s, 667 steps)",
            fig4,
        ),
        (
            format!("{name}_fig5.png"),
            "Parallel + SIMD (s, 667 steps)",
            fig5,
        ),
    ] {
        stacked_bars(&dir.join(&file), title, "seconds", &PHASES, &bars)
            .map_err(CliError::io(format!("drawing {file}")))?;
    }
    Ok(())
}
