//! The hard cases the solver must survive: still water, a fine lattice at the coarse step,
//! splashes, no fluid, particles leaving the tank, the pure Laplacian with no surface, and f32
//! asked for more than it can give. `tests/hard_cases.rs` runs them small; `mps hard-cases`
//! runs them at full size and writes a Markdown report.

use std::fmt::Write as _;
use std::time::Instant;

use mps_kernels::formats::ExtEll;
use mps_kernels::{Backend, Real, SolveOptions, SolverKind, Stored};

use super::{CliError, HardCasesArgs};
use crate::output::atomic::write_atomic;
use crate::scene::description::Block;
use crate::scene::{builtin, Scene, SceneDescription};
use crate::simulation::{Simulation, SolverSettings};

/// What a case must show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// Runs every step with `max|u|` never above the bound (m/s).
    Stable { max_speed: f64 },
    /// Runs every step and removes particles that left the domain.
    Ghosts,
    /// Either runs every step or stops with an error (never a silent NaN).
    RunsOrExplains,
    /// Stops with an error whose message contains this text.
    Stops(&'static str),
}

pub struct Case {
    pub name: &'static str,
    pub what: &'static str,
    pub scene: Scene,
    pub steps: usize,
    pub f32: bool,
    pub tolerance: f64,
    pub expect: Expect,
}

/// What a case did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    pub particles: usize,
    pub steps: usize,
    pub max_speed: f64,
    pub ghosts: usize,
    pub isolated_max: usize,
    pub cg_max: usize,
    pub error: Option<String>,
    pub seconds: f64,
}

fn builtin_scene(name: &str) -> SceneDescription {
    SceneDescription::from_toml(builtin(name).expect("built in")).expect("built-in scenes parse")
}

fn build(d: SceneDescription) -> Scene {
    Scene::new(d).expect("the hard cases are valid scenes")
}

fn block(min: [f64; 3], max: [f64; 3]) -> Block {
    Block { min, max }
}

/// The cases, small (`quick`, for the tests) or full size.
pub fn cases(quick: bool) -> Vec<Case> {
    let pick = |q: f64, full: f64| if quick { q } else { full };
    let steps = |q: usize, full: usize| if quick { q } else { full };
    let case = |name, what, scene, steps, expect| Case {
        name,
        what,
        scene,
        steps,
        f32: false,
        tolerance: 1e-8,
        expect,
    };
    let mut still = builtin_scene("hydrostatic-tank");
    still.particles.spacing = pick(0.05, 0.025);
    let mut fine = builtin_scene("dam-break-3d");
    fine.particles.spacing = pick(0.075 / 4.0, 0.075 / 12.0);
    // A lone droplet and a one-particle-thick row of fluid in the air.
    let mut splash = builtin_scene("hydrostatic-tank");
    splash.particles.spacing = 0.05;
    splash.fluid_boxes = vec![
        block([0.1, 0.2, 0.1], [0.15, 0.25, 0.15]),
        block([0.0, 0.1, 0.1], [0.3, 0.15, 0.15]),
    ];
    // A sheet one layer thick on the floor: every fluid particle is on the surface.
    let mut sheet = builtin_scene("hydrostatic-tank");
    sheet.particles.spacing = 0.05;
    sheet.fluid_boxes = vec![block([0.0, 0.0, 0.0], [0.3, 0.05, 0.3])];
    let mut empty = builtin_scene("hydrostatic-tank");
    empty.particles.spacing = 0.05;
    empty.fluid_boxes.clear();
    // Gravity upwards: the water leaves through the open top.
    let mut leaving = builtin_scene("hydrostatic-tank");
    leaving.particles.spacing = 0.05;
    leaving.fluid.gravity = [0.0, 9.8, 0.0];
    leaving.tank.headroom = 0.1;
    // kappa = 0 and a threshold no particle falls below: no Dirichlet row anywhere.
    let mut closed = builtin_scene("hydrostatic-tank");
    closed.particles.spacing = 0.05;
    closed.mps.compressibility = None;
    closed.mps.surface_threshold = 0.01;
    let mut floor = builtin_scene("hydrostatic-tank");
    floor.particles.spacing = 0.05;

    let mut cases = vec![
        case(
            "still water",
            "hydrostatic tank at rest",
            build(still),
            steps(150, 1000),
            // Half the speed of a free fall from the water's top (1.98 m/s): the settling
            // transient of the textbook's pressure stays well below it.
            Expect::Stable { max_speed: 1.0 },
        ),
        case(
            "fine lattice, coarse dt",
            "dam break at dt = 0.003 s",
            build(fine),
            steps(10, 20),
            Expect::RunsOrExplains,
        ),
        case(
            "splash",
            "an isolated particle and a one-particle row in the air",
            build(splash),
            steps(40, 200),
            Expect::Stable { max_speed: 5.0 },
        ),
        case(
            "all surface",
            "a fluid sheet one layer thick",
            build(sheet),
            steps(40, 200),
            Expect::Stable { max_speed: 2.0 },
        ),
        case(
            "no fluid",
            "walls only",
            build(empty),
            steps(5, 50),
            Expect::Stable { max_speed: 0.0 },
        ),
        case(
            "leaving the tank",
            "gravity upwards, fluid leaves through the top",
            build(leaving),
            steps(150, 300),
            Expect::Ghosts,
        ),
        case(
            "kappa = 0, no surface",
            "pure Laplacian, no particle below beta n0",
            build(closed),
            steps(5, 50),
            Expect::RunsOrExplains,
        ),
    ];
    cases.push(Case {
        f32: true,
        tolerance: 1e-12,
        ..case(
            "f32 below its floor",
            "f32 with tolerance 1e-12",
            build(floor),
            5,
            Expect::Stops("f32"),
        )
    });
    cases
}

fn simulate<R: Real + Stored<R>>(case: &Case, backend: Backend) -> Outcome {
    let solver = SolverSettings {
        kind: SolverKind::Cg,
        options: SolveOptions {
            tolerance: case.tolerance,
            ..SolveOptions::default()
        },
    };
    let start = Instant::now();
    let mut sim = Simulation::<R, R, ExtEll>::new(&case.scene, backend, solver);
    let mut outcome = Outcome {
        particles: case.scene.particles.len(),
        ..Outcome::default()
    };
    for _ in 0..case.steps {
        match sim.step() {
            Ok(r) => {
                outcome.steps = r.step;
                outcome.max_speed = outcome.max_speed.max(r.diagnostics.max_speed);
                outcome.isolated_max = outcome.isolated_max.max(r.isolated);
                outcome.cg_max = outcome.cg_max.max(r.cg_iterations);
            }
            Err(e) => {
                outcome.error = Some(e.to_string());
                break;
            }
        }
    }
    outcome.ghosts = sim.particle_set().ghosts();
    outcome.seconds = start.elapsed().as_secs_f64();
    outcome
}

pub fn run_case(case: &Case, backend: Backend) -> Outcome {
    if case.f32 {
        simulate::<f32>(case, backend)
    } else {
        simulate::<f64>(case, backend)
    }
}

/// Whether the outcome shows what the case expects; the reason if not.
pub fn verdict(case: &Case, o: &Outcome) -> Result<(), String> {
    let all_steps = o.error.is_none() && o.steps == case.steps;
    let ok = match case.expect {
        Expect::Stable { max_speed } => all_steps && o.max_speed <= max_speed,
        Expect::Ghosts => all_steps && o.ghosts > 0,
        Expect::RunsOrExplains => all_steps || o.error.is_some(),
        Expect::Stops(text) => o.error.as_deref().is_some_and(|e| e.contains(text)),
    };
    // A finite speed is part of every expectation: NaN must have been caught as an error.
    if ok && o.max_speed.is_finite() {
        Ok(())
    } else {
        Err(format!(
            "{}: expected {:?}, got {o:?}",
            case.name, case.expect
        ))
    }
}

pub fn hard_cases(args: &HardCasesArgs, backend: Backend) -> Result<(), CliError> {
    let mut report = String::from(
        "# Hard cases\n\nWritten by `mps hard-cases`. Each case runs in f64 (f32 where \
         named), ext-ell, CG.\n\n| case | setup | particles | steps | max speed (m/s) | \
         ghosts | isolated (max) | CG (max) | seconds | result |\n|---|---|---|---|---|---|---|\
         ---|---|---|\n",
    );
    let mut failures = Vec::new();
    for case in cases(args.quick) {
        eprintln!("{} ...", case.name);
        let o = run_case(&case, backend);
        let verdict = verdict(&case, &o);
        let result = match (&verdict, &o.error) {
            (Ok(()), Some(e)) => format!("ok: stopped with \"{e}\""),
            (Ok(()), None) => "ok".to_string(),
            (Err(_), _) => format!("FAILED {}", o.error.as_deref().unwrap_or("")),
        };
        writeln!(
            report,
            "| {} | {} | {} | {}/{} | {:.3} | {} | {} | {} | {:.1} | {} |",
            case.name,
            case.what,
            o.particles,
            o.steps,
            case.steps,
            o.max_speed,
            o.ghosts,
            o.isolated_max,
            o.cg_max,
            o.seconds,
            result
        )
        .expect("writing to a String");
        if let Err(e) = verdict {
            failures.push(e);
        }
    }
    print!("{report}");
    if let Some(dir) = args.report.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(CliError::io(format!("creating {}", dir.display())))?;
    }
    write_atomic(&args.report, |out| out.write_all(report.as_bytes()))
        .map_err(CliError::io(format!("writing {}", args.report.display())))?;
    if failures.is_empty() {
        Ok(())
    } else {
        Err(CliError::Usage(failures.join("\n")))
    }
}
