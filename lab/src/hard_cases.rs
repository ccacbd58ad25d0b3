//! The hard cases the solver must survive: still water (and still water for twice the
//! target's time, where a slow instability has time to grow, with either wall model), a fine lattice at the coarse step,
//! splashes, no fluid, particles leaving the tank, the pure Laplacian with no surface, and f32
//! asked for more than it can give, each under the textbook and the improved scheme; and
//! still water 0.5 m deep, where the improved scheme must meet its accuracy target.
//! `tests/hard_cases.rs` runs them small; `mps hard-cases` runs them at full size and writes a
//! Markdown report.
//!
//! Speed bounds come from energy: no particle of water released at rest can move faster than
//! a free fall from the highest fluid to the tank floor, `sqrt(2 |g| H)`. The still-water
//! target is the (`validation::still_water::TARGET`): 0.5 m deep, l0 = 0.02, 2 s,
//! pressure L2 <= 1 %, largest fluid speed over the second second <= 0.02 m/s. The quick
//! (test) size runs it at l0 = 0.04 against the same bounds.

use std::path::PathBuf;

use mps_kernels::{Backend, Precision, SolverKind};

use super::pages::{render, write_text, Machine, Slots};
use super::validation::record::{at_fixed_courant, COURANT, SCHEMES};
use super::validation::still_water::{self, hydrostatic_error, Target, TARGET};
use crate::template;
use mps::error::Error;
use mps::runner::{End, Runner};
use mps::scene::courant::fall_speed;
use mps::scene::description::Block;
use mps::scene::{dam_break_3d, Scene, SceneDescription};
use mps::scheme::{NegativePressure, Preset};
use mps::settings::Settings;
use mps::walls::WallModel;

#[derive(Clone, Debug)]
pub struct HardCasesOptions {
    /// The small sizes of the test suite instead of the full ones.
    pub quick: bool,
    /// Where the report goes.
    pub report: PathBuf,
    pub backend: Backend,
}

/// What a case must show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// Runs every step with `max|u|` never above the bound (m/s).
    Stable { max_speed: f64 },
    /// Like `Stable`, and reports unknowns without a path to the free surface (whose
    /// diagonal the textbook doubles to keep the matrix definite).
    Isolated { max_speed: f64 },
    /// Runs every step and removes particles that left the domain.
    Escapes,
    /// Stops with an error whose message contains this text.
    Stops(&'static str),
    /// Still water that runs to its end with the pressure at the end within the target's L2
    /// of `rho g (H - y)` and the largest speed over the second half within its speed.
    Hydrostatic(Target),
}

pub struct Case {
    pub name: &'static str,
    pub what: &'static str,
    /// The operator preset the scene runs (set in `scene`).
    pub scheme: Preset,
    pub scene: Scene,
    pub end: End,
    pub precision: Precision,
    pub tolerance: f64,
    pub expect: Expect,
}

/// What a case did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    pub particles: usize,
    pub steps: usize,
    /// Whether the run reached its end without an error.
    pub completed: bool,
    pub max_speed: f64,
    /// Largest fluid speed over the second half of the run's simulated time (m/s).
    pub late_speed: f64,
    /// Relative L2 of the fluid pressure at the end against `rho g (H - y)` (still water).
    pub pressure_l2: Option<f64>,
    pub escaped: usize,
    pub isolated_max: usize,
    pub cg_max: usize,
    pub error: Option<String>,
    pub seconds: f64,
}

fn builtin_scene(name: &str) -> SceneDescription {
    SceneDescription::load(name).expect("built-in scenes parse")
}

fn block(min: [f64; 3], max: [f64; 3]) -> Block {
    Block { min, max }
}

/// The cases, small (`quick`, for the tests) or full size: every case under the textbook
/// and the improved scheme, then the still-water target under the improved one.
pub fn cases(quick: bool) -> Vec<Case> {
    let pick = |q: f64, full: f64| if quick { q } else { full };
    let steps = |q: usize, full: usize| End::Steps(if quick { q } else { full });
    let stable = |max_speed| Expect::Stable { max_speed };
    let mut still = builtin_scene("hydrostatic-tank");
    still.particles.spacing = pick(0.05, 0.025);
    let mut fine = builtin_scene("dam-break-3d");
    fine.particles.spacing = pick(0.075 / 4.0, 0.075 / 12.0);
    fine.set_time_step(Some(dam_break_3d::TEXTBOOK_DT), None);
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
    // Gravity upwards: the water leaves through the open top. Negative pressure is clamped
    // under both schemes: water that keeps tension (`keep` holds it down to cavitation, the
    // improved preset's `bounded` to one layer's pressure) clings to the tank's floor like
    // water in an inverted glass, held by the atmosphere.
    let mut leaving = builtin_scene("hydrostatic-tank");
    leaving.particles.spacing = 0.05;
    leaving.fluid.gravity = [0.0, 9.8, 0.0];
    leaving.tank.headroom = 0.1;
    leaving.mps.negative_pressure = Some(NegativePressure::Clamp);
    // kappa = 0 and a threshold no particle falls below: no Dirichlet row anywhere.
    let mut closed = builtin_scene("hydrostatic-tank");
    closed.mps.compressibility = None;
    closed.mps.surface_threshold = 0.01;
    closed.particles.spacing = 0.05;
    let mut floor = builtin_scene("hydrostatic-tank");
    floor.particles.spacing = 0.05;
    // The still-water target's tank and step for twice its time: quiet at 2 s is not
    // quiet for good.
    let long_still = at_fixed_courant(
        &still_water::description(),
        pick(2.0 * TARGET.l0, TARGET.l0),
        COURANT,
    );
    // The same under geometry walls, where the walls' share of every sum is precomputed
    // instead of summed over particles: a slow instability of their own would show here.
    let mut long_still_geometry = long_still.clone();
    long_still_geometry.mps.wall_model = Some(WallModel::Geometry);

    type Base = (
        &'static str,
        &'static str,
        SceneDescription,
        End,
        Precision,
        f64,
        fn(f64) -> Expect,
    );
    let f64_case = Precision::F64;
    let bases: Vec<Base> = vec![
        (
            "still water",
            "hydrostatic tank at rest",
            still,
            steps(150, 1000),
            f64_case,
            1e-8,
            stable,
        ),
        (
            "still water, long",
            if quick {
                "0.5 m deep, l0 = 0.04, 4 s"
            } else {
                "0.5 m deep, l0 = 0.02, 4 s (twice the target's time)"
            },
            long_still,
            End::Time(2.0 * TARGET.end_time),
            f64_case,
            1e-8,
            stable,
        ),
        (
            "still water, long, geometry walls",
            if quick {
                "0.5 m deep, l0 = 0.04, 4 s, walls as geometry"
            } else {
                "0.5 m deep, l0 = 0.02, 4 s, walls as geometry"
            },
            long_still_geometry,
            End::Time(2.0 * TARGET.end_time),
            f64_case,
            1e-8,
            stable,
        ),
        (
            "fine lattice, coarse dt",
            "dam break at dt = 0.003 s",
            fine,
            steps(10, 20),
            f64_case,
            1e-8,
            stable,
        ),
        (
            "splash",
            "an isolated particle and a one-particle row in the air",
            splash,
            steps(40, 200),
            f64_case,
            1e-8,
            stable,
        ),
        (
            "all surface",
            "a fluid sheet one layer thick",
            sheet,
            steps(40, 200),
            f64_case,
            1e-8,
            stable,
        ),
        (
            "no fluid",
            "walls only",
            empty,
            steps(5, 50),
            f64_case,
            1e-8,
            |_| Expect::Stable { max_speed: 0.0 },
        ),
        (
            "leaving the tank",
            "gravity upwards, fluid leaves through the top (negative pressure clamped)",
            leaving,
            steps(150, 300),
            f64_case,
            1e-8,
            |_| Expect::Escapes,
        ),
        (
            "kappa = 0, no surface",
            "pure Laplacian, no particle below beta n0",
            closed,
            steps(5, 50),
            f64_case,
            1e-8,
            |max_speed| Expect::Isolated { max_speed },
        ),
        (
            "f32 below its floor",
            "f32 with tolerance 1e-12",
            floor,
            End::Steps(5),
            Precision::F32,
            1e-12,
            |_| Expect::Stops("f32"),
        ),
    ];
    let mut out = Vec::new();
    for scheme in SCHEMES {
        for (name, what, d, end, precision, tolerance, expect) in &bases {
            let scene = build(d, scheme);
            out.push(Case {
                name,
                what,
                scheme,
                expect: expect(fall_speed(&scene.description)),
                scene,
                end: *end,
                precision: *precision,
                tolerance: *tolerance,
            });
        }
    }
    out.push(still_water_target(quick));
    out
}

/// Still water 0.5 m deep under the improved scheme for the target's time at a fixed Courant
/// number: at the target's spacing (full size) or at twice it (quick), against the target's
/// bounds either way.
pub fn still_water_target(quick: bool) -> Case {
    let l0 = if quick { 2.0 * TARGET.l0 } else { TARGET.l0 };
    let d = at_fixed_courant(&still_water::description(), l0, COURANT);
    Case {
        name: "still water, target",
        what: if quick {
            "0.5 m deep, l0 = 0.04, 2 s (the target's bounds, set for l0 = 0.02)"
        } else {
            "0.5 m deep, l0 = 0.02, 2 s"
        },
        scheme: Preset::Improved,
        scene: build(&d, Preset::Improved),
        end: End::Time(TARGET.end_time),
        precision: Precision::F64,
        tolerance: 1e-8,
        expect: Expect::Hydrostatic(TARGET),
    }
}

fn build(d: &SceneDescription, scheme: Preset) -> Scene {
    let mut d = d.clone();
    d.mps.scheme = Some(scheme);
    Scene::new(d).expect("the hard cases are valid scenes")
}

pub fn run_case(case: &Case, backend: Backend) -> Outcome {
    let settings = Settings {
        precision: case.precision,
        format: "ext-ell".into(),
        solver: SolverKind::Cg,
        tolerance: case.tolerance,
        backend,
        ..Settings::default()
    };
    let mut outcome = Outcome {
        particles: case.scene.particles.len(),
        ..Outcome::default()
    };
    let mut runner = match Runner::new(case.scene.clone(), settings) {
        Ok(runner) => runner,
        Err(e) => {
            outcome.error = Some(e.to_string());
            return outcome;
        }
    };
    let initial = runner.particles();
    let mut speeds = Vec::new();
    while !runner.reached(case.end) {
        match runner.step() {
            Ok(report) => speeds.push((report.time, report.diagnostics.max_speed)),
            Err(e) => {
                outcome.error = Some(e.to_string());
                break;
            }
        }
    }
    outcome.completed = outcome.error.is_none();
    let half = 0.5 * runner.time();
    outcome.late_speed = speeds
        .iter()
        .filter(|s| s.0 >= half)
        .map(|s| s.1)
        .fold(0.0, f64::max);
    if let Expect::Hydrostatic(_) = case.expect {
        let d = &case.scene.description;
        let error = hydrostatic_error(
            &initial,
            &runner.particles(),
            d.fluid.density,
            d.fluid.gravity[1].abs(),
            case.scene.parameters.l0,
        );
        outcome.pressure_l2 = Some(error.pressure_l2);
    }
    let summary = runner.summary(None);
    let t = runner.totals();
    outcome.steps = t.steps;
    outcome.max_speed = t.max_speed;
    outcome.isolated_max = t.isolated_max;
    outcome.cg_max = t.cg_max;
    outcome.escaped = summary.escaped;
    outcome.seconds = summary.wall_seconds;
    outcome
}

/// Whether the outcome shows what the case expects; the reason if not.
pub fn verdict(case: &Case, o: &Outcome) -> Result<(), String> {
    let all_steps = o.completed;
    let ok = match case.expect {
        Expect::Stable { max_speed } => all_steps && o.max_speed <= max_speed,
        Expect::Isolated { max_speed } => {
            all_steps && o.max_speed <= max_speed && o.isolated_max > 0
        }
        Expect::Escapes => all_steps && o.escaped > 0,
        Expect::Stops(text) => o.error.as_deref().is_some_and(|e| e.contains(text)),
        Expect::Hydrostatic(target) => {
            all_steps
                && o.late_speed <= target.max_speed
                && o.pressure_l2.is_some_and(|l2| l2 <= target.pressure_l2)
        }
    };
    // A finite speed is part of every expectation: NaN must have been caught as an error.
    if ok && o.max_speed.is_finite() {
        Ok(())
    } else {
        Err(format!(
            "{} ({}): expected {:?}, got {o:?}",
            case.name, case.scheme, case.expect
        ))
    }
}

fn end_text(end: End, steps: usize) -> String {
    match end {
        End::Steps(n) => format!("{steps}/{n}"),
        End::Time(t) => format!("{steps} (to {t} s)"),
    }
}

pub fn hard_cases(options: &HardCasesOptions) -> Result<(), Error> {
    let machine = Machine::describe(options.backend.name());
    let command = if options.quick {
        "mps hard-cases --quick"
    } else {
        "mps hard-cases"
    };
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for case in cases(options.quick) {
        eprintln!("{} ({}) ...", case.name, case.scheme);
        let o = run_case(&case, options.backend);
        let verdict = verdict(&case, &o);
        let result = match (&verdict, &o.error) {
            (Ok(()), Some(e)) => format!("ok: stopped with \"{e}\""),
            (Ok(()), None) => "ok".to_string(),
            (Err(_), _) => format!("FAILED {}", o.error.as_deref().unwrap_or("")),
        };
        let bound = match case.expect {
            Expect::Stable { max_speed } | Expect::Isolated { max_speed } => {
                format!("{max_speed:.3}")
            }
            Expect::Hydrostatic(t) => {
                format!(
                    "L2 {} %, 2nd half {} m/s",
                    100.0 * t.pressure_l2,
                    t.max_speed
                )
            }
            _ => "-".into(),
        };
        rows.push(format!(
            "| {} | {} | {} | {} | {} | {:.3} | {bound} | {:.3} | {} | {} | {} | {} | {:.1} | {} |",
            case.name,
            case.scheme,
            case.what,
            o.particles,
            end_text(case.end, o.steps),
            o.max_speed,
            o.late_speed,
            o.pressure_l2
                .map_or("-".into(), |l2| format!("{:.2} %", 100.0 * l2)),
            o.escaped,
            o.isolated_max,
            o.cg_max,
            o.seconds,
            result.replace('|', "/")
        ));
        if let Err(e) = verdict {
            failures.push(e);
        }
    }
    let (name, template) = template!("hard-cases.md");
    let report = render(
        name,
        template,
        &Slots::new()
            .set("stamp", machine.stamp(command))
            .set("target_l0", TARGET.l0)
            .set("target_end", TARGET.end_time)
            .set("target_pressure_l2", 100.0 * TARGET.pressure_l2)
            .set("target_speed", TARGET.max_speed)
            .set(
                "quick_note",
                if options.quick {
                    " (run here at l0 = 0.04, against the same bounds)"
                } else {
                    ""
                },
            )
            .set("rows", rows.join("\n")),
    )?;
    print!("{report}");
    write_text(&options.report, &report)?;
    if failures.is_empty() {
        Ok(())
    } else {
        Err(Error::Data(failures.join("\n")))
    }
}
