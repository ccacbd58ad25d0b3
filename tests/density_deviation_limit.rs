//! The bound on the mixed source's density deviation (`[mps] density_deviation_limit`,
//! docs/schemes.md): `|n* - n0| <= limit n0` in the term `gamma_m (n* - n0) / (n0 dt^2)`.
//! Still water only ever needs small deviations, so a bound it never reaches changes
//! nothing at all, and a tight one leaves it as still.

mod common;

use common::{relative_l2, still_water_run};

use mps::prelude::*;
use mps::scene::SceneDescription;
use mps::scheme::Preset;
use mps::walls::WallModel;

/// The hydrostatic tank (0.2 m of water) at l0 = 0.025, improved, geometry walls.
fn still_water(limit: Option<f64>) -> SceneDescription {
    let mut d = SceneDescription::load("hydrostatic-tank").expect("a built-in scene");
    d.mps.scheme = Some(Preset::Improved);
    d.mps.wall_model = Some(WallModel::Geometry);
    d.mps.density_deviation_limit = limit;
    d
}

fn run(d: SceneDescription, steps: usize) -> (f64, Vec<f64>) {
    still_water_run(Scene::new(d).expect("a valid scene"), steps)
}

#[test]
fn a_bound_no_deviation_reaches_is_the_unbounded_source_exactly() {
    const STEPS: usize = 100;
    let (_, unbounded) = run(still_water(None), STEPS);
    // n* never strays by n0 (a particle would have twice or no neighbours).
    let (_, bounded) = run(still_water(Some(1.0)), STEPS);
    assert_eq!(bounded, unbounded);
}

#[test]
fn still_water_stays_still_under_a_tight_bound() {
    const STEPS: usize = 300;
    let (_, unbounded) = run(still_water(None), STEPS);
    let (speed, bounded) = run(still_water(Some(0.01)), STEPS);
    let error = relative_l2(&bounded, &unbounded);
    // The still-water targets: 1 % pressure, 0.02 m/s.
    assert!(
        error < 0.01,
        "pressure {:.3} % off the unbounded",
        100.0 * error
    );
    assert!(speed < 0.02, "still water moves at {speed} m/s");
}

#[test]
fn a_bound_that_is_not_a_positive_fraction_is_a_clear_error() {
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let e = Scene::new(still_water(Some(bad))).expect_err("an impossible bound");
        assert!(
            e.to_string().contains("density_deviation_limit"),
            "{bad}: {e}"
        );
    }
}
