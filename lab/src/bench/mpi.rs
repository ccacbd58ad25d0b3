//! `mps bench mpi`: runs over several MPI ranks (`mpirun -n R` of this binary, built with
//! the `mpi` feature) against one process: the traffic of each rank per step at R = 1..4,
//! the speed of two ranks of one thread against one process of two threads, the cost of
//! `mpirun -n 1`, and a weak-scaling model (marked as one) built on the counts measured.

use std::fmt::Write as _;
use std::path::PathBuf;

use mps_kernels::Backend;
use serde_json::json;

use crate::bench::median;
use crate::fresh_process::run_summary_under;
use crate::pages::{scratch_dir, write_json, write_text, Machine};
use mps::error::Error;
use mps::output::summary::Summary;

#[derive(Clone, Debug)]
pub struct MpiOptions {
    /// 2,680 particles for the traffic and 30,976 for the speed, instead of 30,976 and
    /// 357,120.
    pub quick: bool,
    /// Runs of each speed configuration, alternated; the page quotes medians.
    pub repeats: usize,
    pub out_dir: PathBuf,
    pub backend: Backend,
    /// The `mps` binary (built with `--features mpi`) that `mpirun` starts.
    pub process: Option<PathBuf>,
}

/// Steps of every traffic run.
const TRAFFIC_STEPS: usize = 20;
/// Steps of every speed run (quick: [`TRAFFIC_STEPS`]).
const SPEED_STEPS: usize = 10;

/// The model's interconnect: InfiniBand of about 1 us MPI latency and 100 Gb/s (D. K.
/// Panda, "The MVAPICH2 Project", SC'18), and a tree allreduce of `2 log2(P)` latencies.
const LATENCY_S: f64 = 1e-6;
const BANDWIDTH_B_PER_S: f64 = 12.5e9;

fn run_args(
    particles: usize,
    steps: usize,
    threads: usize,
    solver: &str,
    b: Backend,
) -> Vec<String> {
    [
        "run",
        "--no-output",
        "--particles",
        &particles.to_string(),
        "--steps",
        &steps.to_string(),
        "--threads",
        &threads.to_string(),
        "--solver",
        solver,
        "--simd",
        b.name(),
    ]
    .map(String::from)
    .to_vec()
}

fn mpirun(ranks: usize) -> Vec<String> {
    vec!["mpirun".into(), "-n".into(), ranks.to_string()]
}

pub fn mpi(options: &MpiOptions) -> Result<(), Error> {
    let mps = options
        .process
        .clone()
        .ok_or_else(|| Error::Config("mps bench mpi starts the mps binary under mpirun".into()))?;
    let (traffic_particles, speed_particles, speed_steps) = if options.quick {
        (2680, 30976, TRAFFIC_STEPS)
    } else {
        (30976, 357_120, SPEED_STEPS)
    };
    let b = options.backend;
    let scratch = scratch_dir("mpi")?;
    let probe = run_summary_under(
        &mpirun(2),
        &mps,
        &run_args(2680, 1, 1, "mgcg", b),
        &scratch,
        "probe",
    )?;
    if probe.ranks != 2 {
        return Err(Error::Config(
            "mpirun -n 2 ran one process twice: build mps with --features mpi".into(),
        ));
    }

    eprintln!("mps bench mpi: traffic at {traffic_particles} particles, R = 1..4");
    let mut traffic: Vec<Summary> = Vec::new();
    for ranks in 1..=4 {
        let args = run_args(traffic_particles, TRAFFIC_STEPS, 1, "mgcg", b);
        traffic.push(run_summary_under(
            &mpirun(ranks),
            &mps,
            &args,
            &scratch,
            &format!("traffic-{ranks}"),
        )?);
    }

    eprintln!("mps bench mpi: speed at {speed_particles} particles, {speed_steps} steps");
    let configurations: [(&str, Vec<String>, usize); 3] = [
        ("one process, 2 threads", Vec::new(), 2),
        ("mpirun -n 1, 2 threads", mpirun(1), 2),
        ("mpirun -n 2, 1 thread each", mpirun(2), 1),
    ];
    let mut speed = Vec::new();
    for solver in ["mgcg", "pcg"] {
        let mut seconds = vec![Vec::new(); configurations.len()];
        let mut last: Vec<Option<Summary>> = vec![None; configurations.len()];
        for repeat in 0..options.repeats.max(1) {
            for (k, (name, launcher, threads)) in configurations.iter().enumerate() {
                let args = run_args(speed_particles, speed_steps, *threads, solver, b);
                let tag = format!("speed-{solver}-{k}-{repeat}");
                let s = run_summary_under(launcher, &mps, &args, &scratch, &tag)?;
                eprintln!("{solver}, {name}: {:.2} s", s.wall_seconds);
                seconds[k].push(s.wall_seconds);
                last[k] = Some(s);
            }
        }
        let medians = seconds.into_iter().map(median).collect::<Vec<_>>();
        speed.push((
            solver,
            medians,
            last.into_iter().flatten().collect::<Vec<_>>(),
        ));
    }

    let machine = Machine::describe(b.name());
    let command = format!(
        "mps bench mpi{}",
        if options.quick { " --quick" } else { "" }
    );
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Runs over several MPI ranks\n\n{} `mpirun` is MPICH's; ranks beyond the 2 cores are \
         oversubscribed, so their seconds are no timings, only their counts are. The dam break \
         (textbook scheme, default adaptive step, f64, sell, tol 1e-8) at a `--particles` \
         preset; each run a fresh process.\n",
        machine.stamp(&command)
    );
    let _ = writeln!(
        md,
        "## Traffic per rank and step ({traffic_particles} particles, mgcg, {TRAFFIC_STEPS} \
         steps)\n\nMessages: point-to-point with at least one byte; bytes: what a rank sends \
         (halo copies of whole particles between stages, one value per copied row for each \
         vector refresh inside CG, migrations); reductions: global sums and maxima, every rank \
         taking part. R = 1 runs the one-process pipeline (no halo).\n\n| ranks | CG \
         iterations / step | messages / step | kB / step (mean) | kB / step (busiest) | \
         reductions / step | imbalance | wall s |\n|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for s in &traffic {
        let t = s.traffic.unwrap_or_default();
        let _ = writeln!(
            md,
            "| {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.3} | {:.2} |",
            s.ranks,
            s.cg_iterations_mean,
            t.messages_per_step,
            t.bytes_per_step / 1e3,
            t.max_bytes_per_step / 1e3,
            t.reductions_per_step,
            if s.ranks > 1 { t.imbalance } else { 1.0 },
            s.wall_seconds
        );
    }
    let _ = writeln!(
        md,
        "\n## Speed ({speed_particles} particles, {speed_steps} steps, median of {} runs \
         alternated)\n\n| solver | configuration | wall s | CG iterations | speed vs one \
         process |\n|---|---|---:|---:|---:|",
        options.repeats.max(1)
    );
    for (solver, seconds, runs) in &speed {
        for (k, (name, _, _)) in configurations.iter().enumerate() {
            let _ = writeln!(
                md,
                "| {solver} | {name} | {:.2} | {} | {:.2} x |",
                seconds[k],
                runs[k].cg_iterations_total,
                seconds[0] / seconds[k]
            );
        }
    }
    let _ = writeln!(
        md,
        "\nTargets: two ranks >= 0.8 x the speed of one process with two threads; `mpirun -n \
         1` <= 5 % over the build without the feature (one rank runs the one-process \
         pipeline, so the difference is MPI's start-up; the build without the feature runs the \
         same code). Over ranks, mgcg's multigrid is distributed (`DistributedMultigrid`: the \
         fine level by rows, aggregates cut at the ranks, the coarse levels gathered on every \
         rank), so it is the one-process multigrid up to those cuts; Jacobi-PCG is the same \
         preconditioner over any ranks.\n"
    );
    md.push_str(&model(&traffic, &speed, speed_particles, speed_steps));
    write_text(&options.out_dir.join("mpi.md"), &md)?;
    let speed_json: Vec<_> = speed
        .iter()
        .map(|(solver, seconds, runs)| {
            let names: Vec<&str> = configurations.iter().map(|c| c.0).collect();
            json!({ "solver": solver, "configurations": names, "median_seconds": seconds,
                    "last_runs": runs })
        })
        .collect();
    write_json(
        &options.out_dir.join("mpi.json"),
        &json!({ "command": command, "traffic": traffic, "speed": speed_json }),
    )
}

/// The weak-scaling model: the measured counts, per-particle costs and a published
/// interconnect, carried to 1e8 particles on 1,000 ranks of 1e5 particles each.
fn model(
    traffic: &[Summary],
    speed: &[(&str, Vec<f64>, Vec<Summary>)],
    speed_particles: usize,
    speed_steps: usize,
) -> String {
    let mut md = String::from("## Weak-scaling model (a model, not a measurement)\n\n");
    let two = traffic.iter().find(|s| s.ranks == 2);
    let (Some(two), Some((_, mg_seconds, mg_runs))) = (two, speed.first()) else {
        return md;
    };
    let mg_iterations: Vec<usize> = mg_runs.iter().map(|s| s.cg_iterations_total).collect();
    // Seconds of one unknown's CG iteration on one core (one process, two threads).
    let one = &mg_runs[0];
    let unknown_iteration = 2.0 * one.phase_seconds.solve
        / (one.cg_iterations_total.max(1) as f64 * one.unknowns_last.max(1) as f64);
    let t = two.traffic.unwrap_or_default();
    // Per CG iteration: the reductions and messages beyond those of the stages.
    let iterations = two.cg_iterations_mean.max(1.0);
    let reductions_per_iteration = traffic
        .windows(2)
        .filter(|w| w[0].ranks >= 2)
        .map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let (ta, tb) = (a.traffic.unwrap_or_default(), b.traffic.unwrap_or_default());
            (tb.reductions_per_step - ta.reductions_per_step)
                / (b.cg_iterations_mean - a.cg_iterations_mean)
        })
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold(f64::NAN, f64::min);
    let reductions_per_iteration = if reductions_per_iteration.is_finite() {
        reductions_per_iteration
    } else {
        t.reductions_per_step / iterations
    };
    // Seconds per particle-step of one core, from one process of two threads.
    let core_seconds = 2.0 * mg_seconds[0] / (speed_particles as f64 * speed_steps as f64);
    let per_rank = 1e5_f64;
    let ranks = 1000.0_f64;
    let side = per_rank.cbrt();
    // Copies within the list radius (3.1 + 0.5 l0) of a cube of own particles.
    let width = 3.6;
    let copies = (side + 2.0 * width).powi(3) - per_rank;
    let record = 69.0;
    let value = 12.0;
    let stage_refreshes = 6.0;
    let mg_growth = mg_iterations[2] as f64 / mg_iterations[0].max(1) as f64;
    let one_process_iterations = mg_iterations[0] as f64 / speed_steps as f64;
    // The distributed multigrid is the one-process one, whose iterations stay flat in N
    // (the traffic runs' one process against the speed runs'): held flat in R, at the
    // measured two-rank ratio.
    let small_iterations = traffic.first().map_or(f64::NAN, |s| s.cg_iterations_mean);
    let model_iterations = one_process_iterations * mg_growth;
    let allreduce = 2.0 * ranks.log2() * LATENCY_S;
    // The step outside the solve, and the solve at the model's iterations.
    let unknowns_per_particle = one.unknowns_last as f64 / speed_particles as f64;
    let own_unknowns = unknowns_per_particle * per_rank;
    let solve_now = unknown_iteration * unknowns_per_particle * one_process_iterations;
    let other = (core_seconds - solve_now).max(0.0) * per_rank;
    let solve = unknown_iteration * model_iterations * own_unknowns;
    let halo_bytes = stage_refreshes * copies * record + 2.0 * model_iterations * copies * value;
    let halo_messages = 26.0 * (stage_refreshes + 2.0 * model_iterations);
    let halo = halo_bytes / BANDWIDTH_B_PER_S + halo_messages * LATENCY_S;
    let reduce = reductions_per_iteration * model_iterations * allreduce;
    let crossover = reductions_per_iteration * allreduce / unknown_iteration;
    // As built, every cycle gathers the first coarse level (a row per 2 l0 cube of unknowns,
    // an eighth of them, in f32) on every rank, and every rank solves it whole.
    let coarse_rows = ranks * own_unknowns / 8.0;
    let cycles = model_iterations + 1.0;
    let gather_bytes = cycles * coarse_rows * 4.0;
    let gather = gather_bytes / BANDWIDTH_B_PER_S + cycles * ranks.log2() * LATENCY_S;
    let _ = writeln!(
        md,
        "Measured here: at two ranks, {:.1} messages, {:.0} kB and {:.1} reductions per rank \
         and step for {:.1} CG iterations; {reductions_per_iteration:.1} reductions per CG \
         iteration; one core takes {:.2} us per particle-step (one process, two threads, \
         {speed_particles} particles); mgcg over two ranks takes {mg_growth:.2} x the \
         iterations of one process; in one process mgcg takes {small_iterations:.1} \
         iterations per step at {} particles and {one_process_iterations:.1} at \
         {speed_particles}.\n\nAssumed: 1e8 particles on 1,000 ranks of 1e5 particles, each a \
         cube of own particles ({side:.0} spacings a side) with copies within 3.6 l0 \
         ({copies:.0} copies, {:.0} % of its own: cubes, i.e. recursive bisection, which this \
         code does not do yet: its slabs would need 1,000 columns and copy more than they \
         own), 26 neighbours, {record} bytes per copied particle and {value} per copied row, \
         {stage_refreshes} particle refreshes per step, 2 vector refreshes per CG iteration; \
         InfiniBand at {:.0} us and {:.1} GB/s, allreduce {:.0} us at 1,000 ranks; mgcg \
         iterations {model_iterations:.1} per step, flat in R (its multigrid is the \
         one-process one, whose iterations are flat in N).\n\n| per rank and step | seconds \
         |\n|---|---:|\n| the step outside the solve ({per_rank:.0} particles) | {other:.3} \
         |\n| the solve's own rows ({model_iterations:.1} iterations of {own_unknowns:.0} \
         unknowns) | {solve:.3} |\n| halo ({:.1} MB, {halo_messages:.0} messages) | \
         {halo:.3} |\n| global reductions | {reduce:.4} |\n| as built: gathering the first \
         coarse level, {coarse_rows:.2e} rows, every cycle ({:.0} MB) | {gather:.3} |\n",
        t.messages_per_step,
        t.bytes_per_step / 1e3,
        t.reductions_per_step,
        iterations,
        core_seconds * 1e6,
        traffic.first().map_or(0, |s| s.particles),
        100.0 * copies / per_rank,
        LATENCY_S * 1e6,
        BANDWIDTH_B_PER_S / 1e9,
        allreduce * 1e6,
        halo_bytes / 1e6,
        gather_bytes / 1e6,
    );
    let _ = writeln!(
        md,
        "So at 1e5 particles per rank the work dominates, and within it the solve: the copies \
         ({:.0} % on top of a cube's own particles), the halo traffic and the reductions cost \
         little beside it. CG's global reductions match one iteration's work at about \
         {crossover:.0} unknowns per rank (an allreduce against the {:.2} us an unknown's \
         iteration takes on one core): they dominate only when strong scaling leaves fewer \
         unknowns than that to a rank. The multigrid cuts the iterations, and with them the \
         reductions, about {:.0}-fold against Jacobi-PCG, and over ranks it keeps them \
         ({mg_growth:.2} x at two ranks). What does not scale as built is its coarse level, \
         gathered whole on every rank: at 1,000 ranks it has {:.0} times a rank's own rows, \
         so solving it would cost far more than the rank's own solve, and gathering it takes \
         the time in the table. Beyond a few nodes the coarse levels must be distributed like \
         the fine one (aggregates per rank at every level, the same halo refresh), gathering \
         only a coarsest level of a few thousand rows; then the model's solve, halo and \
         reductions are what remains. The slabs would also have to become cubes.",
        100.0 * copies / per_rank,
        unknown_iteration * 1e6,
        speed.get(1).map_or(f64::NAN, |(_, _, pcg)| {
            pcg[0].cg_iterations_total as f64 / mg_iterations[0].max(1) as f64
        }),
        ranks / 8.0,
    );
    md
}
