//! Walls as geometry against the targets that wall particles meet (issue "Walls as geometry",
//! docs/walls.md): still water, and the 30,976-particle dam break's front against Martin &
//! Moyce after one fitted time shift, with no fluid through a wall. Slow group.

mod common;

use mps::scheme::Preset;
use mps::walls::WallModel;
use mps_lab::validation::dam_break::{run_column, ColumnCase, Stepping};
use mps_lab::validation::record::settings;
use mps_lab::validation::still_water::{self, run_still_water, TARGET};

#[test]
#[ignore = "slow group (`-- --ignored`): 2 s of still water, about 40 s"]
fn still_water_with_geometry_walls_meets_the_still_water_target() {
    // The target's own spacing and end (0.5 m deep, l0 = 0.02, 2 s): pressure L2 <= 1 %,
    // largest speed over the second second <= 0.02 m/s.
    let mut d = still_water::description();
    d.mps.wall_model = Some(WallModel::Geometry);
    let run = run_still_water(&d, Preset::Improved, TARGET.l0, TARGET.end_time, settings())
        .expect("the run is recorded");
    eprintln!(
        "geometry walls, still water: pressure L2 {:.5}, speed {:.5} m/s",
        run.pressure_l2, run.max_speed_second_half
    );
    assert!(
        run.meets(&TARGET),
        "pressure L2 {}, speed {} m/s, failure {:?}",
        run.pressure_l2,
        run.max_speed_second_half,
        run.failure
    );
}

#[test]
#[ignore = "slow group (`-- --ignored`): the 30,976-particle dam break to 1.2 s, about 60 s"]
fn the_dam_break_front_with_geometry_walls_is_as_close_to_martin_and_moyce() {
    // The targets wall particles meet (`mps validate`'s 30,976-particle run at the default
    // adaptive step, fronts up to T = 3): RMS <= 3.3 % after one fitted time shift, the
    // shift within 0.3 T; and no fluid particle through a wall or the floor.
    let mut case = ColumnCase::textbook().expect("the built-in case");
    case.scene.mps.wall_model = Some(WallModel::Geometry);
    let l0 = mps::scene::dam_break_3d::presets()[1].1;
    let run = run_column(
        &case,
        Preset::Improved,
        l0,
        Stepping::SceneDefault,
        1.2,
        3.0,
        settings(),
    )
    .expect("the run is recorded");
    assert!(run.failure.is_none(), "{:?}", run.failure);
    assert_eq!(run.through_walls, 0);
    let fit = run.front_error.expect("a completed run has its errors");
    eprintln!(
        "geometry walls, dam break: front RMS {:.4} raw, {:.4} after a shift of {:.3} T; {:.0} s",
        fit.rms_relative, fit.shifted_rms_relative, fit.shift, run.wall_seconds
    );
    assert!(
        fit.shifted_rms_relative <= 0.033 && fit.shift.abs() <= 0.3,
        "front RMS {} after a shift of {} T (raw {})",
        fit.shifted_rms_relative,
        fit.shift,
        fit.rms_relative
    );
}
