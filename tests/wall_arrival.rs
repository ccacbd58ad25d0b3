//! `[mps] wall_arrival = "crossing-time"` (docs/schemes.md, "Arriving water stopped over its
//! crossing time"): only water arriving at a wall faster than `0.1 sqrt(|g| l0)` is treated
//! differently, so still water, whose wall-adjacent motions are slower, runs bit for bit as
//! under `step` with either wall model. The option's effect on arriving water is tested on
//! the stages (`src/stages/tests/arrival.rs`) and measured by `mps validate --impact-spread
//! --set wall_arrival=crossing-time`.

mod common;

use common::still_water_run;

use mps::prelude::*;
use mps::scene::SceneDescription;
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
