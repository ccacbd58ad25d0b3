//! `[mps] wall_arrival = "crossing-time"` (docs/schemes.md, "Arriving water stopped over its
//! crossing time"): only water arriving at a wall faster than `0.1 sqrt(|g| l0)` is treated
//! differently, so still water, whose wall-adjacent motions are slower, runs bit for bit as
//! under `step` with either wall model. The option's effect on arriving water is tested on
//! the stages (`src/stages/tests/arrival.rs`) and measured by `mps validate --impact-spread
//! --set wall_arrival=crossing-time`.

mod common;

use common::still_water_run;

use mps::prelude::*;
use mps::scene::{dam_break_3d, SceneDescription};
use mps::scheme::{Preset, WallArrival};
use mps::walls::WallModel;

/// The hydrostatic tank (0.2 m of water) at l0 = 0.025, improved.
fn still_water(walls: WallModel, arrival: WallArrival) -> SceneDescription {
    let mut d = SceneDescription::load("hydrostatic-tank").expect("a built-in scene");
    d.mps.scheme = Some(Preset::Improved);
    d.mps.wall_model = Some(walls);
    d.mps.wall_arrival = Some(arrival);
    d
}

#[test]
fn still_water_runs_as_under_step_with_either_wall_model() {
    const STEPS: usize = 100;
    for walls in [WallModel::Geometry, WallModel::Particles] {
        let run = |arrival| {
            still_water_run(
                Scene::new(still_water(walls, arrival)).expect("a valid scene"),
                STEPS,
            )
        };
        let (speed, step) = run(WallArrival::Step);
        assert!(speed < 0.02, "{walls:?}: still water moves at {speed} m/s");
        assert_eq!(run(WallArrival::CrossingTime).1, step, "{walls:?}");
    }
}

/// The 2,680-particle dam break (the textbook case, improved) under `crossing-time`: the
/// largest number of fluid particles under tension at any of its first 30 steps.
fn most_under_tension(walls: WallModel, arrival: WallArrival) -> (usize, usize) {
    let mut d = SceneDescription::load(dam_break_3d::NAME).expect("a built-in scene");
    d.particles.spacing = dam_break_3d::L0;
    d.set_time_step(Some(dam_break_3d::TEXTBOOK_DT), None);
    d.mps.scheme = Some(Preset::Improved);
    d.mps.wall_model = Some(walls);
    d.mps.wall_arrival = Some(arrival);
    let mut run = common::runner(
        Scene::new(d).expect("a valid scene"),
        common::default_settings(),
    );
    let mut most = 0;
    while !run.reached(End::Steps(30)) {
        run.step().expect("the run goes on");
        most = most.max(run.fluid().iter().filter(|(_, _, p)| *p < 0.0).count());
    }
    (most, run.fluid().len())
}

/// An arriving particle below `beta n0` is an unknown so that the wall can push it: its
/// deficit of neighbours is the free surface's, and a stretching one stays free surface.
/// Before both rules, two such rows at the collapsing column's front pulled 36-70 of its 72
/// fluid particles to the tension floor within 30 steps, where `step` has at most 10 under
/// any tension. The bound, a tenth of the fluid over `step`'s count, is a guard against that
/// defect, not a measurement.
#[test]
fn arriving_rows_do_not_pull_the_column_into_tension() {
    for walls in [WallModel::Geometry, WallModel::Particles] {
        let (most, fluid) = most_under_tension(walls, WallArrival::CrossingTime);
        let (step, _) = most_under_tension(walls, WallArrival::Step);
        assert!(
            most <= step + fluid / 10,
            "{walls:?}: {most} of {fluid} under tension (step: {step})"
        );
    }
}
