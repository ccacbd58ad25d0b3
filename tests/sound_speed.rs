//! The rate-form artificial compressibility (`[mps] sound_speed`, docs/schemes.md): the
//! continuity equation gains `(1 / (rho c^2)) dp/dt`, so a steady pressure needs no
//! compression. Still water therefore stays as still, and at the same hydrostatic pressure, as
//! without it, even at a sound speed whose absolute form (`compressibility = 1 / (rho c^2)`)
//! would squeeze it by `g h / c^2`; and a very large sound speed is the incompressible solve.

mod common;

use common::{relative_l2, still_water_run as run};

use mps::prelude::*;
use mps::scene::SceneDescription;
use mps::scheme::Preset;
use mps::walls::WallModel;

/// The hydrostatic tank (0.2 m of water) at l0 = 0.025, improved, geometry walls, with
/// `sound_speed` and the absolute `compressibility`.
fn still_water(sound_speed: Option<f64>, compressibility: Option<f64>) -> Scene {
    let mut d = SceneDescription::load("hydrostatic-tank").expect("a built-in scene");
    d.mps.scheme = Some(Preset::Improved);
    d.mps.wall_model = Some(WallModel::Geometry);
    d.mps.sound_speed = sound_speed;
    d.mps.compressibility = compressibility;
    Scene::new(d).expect("a valid scene")
}

#[test]
fn still_water_keeps_its_pressure_and_stays_still_at_a_low_sound_speed() {
    // 20 m/s: the absolute form's `1 / (rho c^2)` needs `g h / c^2` = 0.5 % compression to
    // hold the floor's pressure, which moves still water; the rate form needs none. (Softer
    // still, the tank's own acoustic mode, excited by the start from p = 0, outlasts the run:
    // 10 m/s leaves 0.24 m/s after 300 steps.)
    const STEPS: usize = 300;
    const SOUND_SPEED: f64 = 20.0;
    let (_, p0) = run(still_water(None, None), STEPS);
    let (speed, p) = run(still_water(Some(SOUND_SPEED), None), STEPS);
    let kappa = 1.0 / (1000.0 * SOUND_SPEED * SOUND_SPEED);
    let (_, p_absolute) = run(still_water(None, Some(kappa)), STEPS);
    let (error, error_absolute) = (relative_l2(&p, &p0), relative_l2(&p_absolute, &p0));
    // The still-water targets: 1 % pressure, 0.02 m/s.
    assert!(
        error < 0.01,
        "pressure {:.3} % off the incompressible",
        100.0 * error
    );
    assert!(speed < 0.02, "still water moves at {speed} m/s");
    assert!(
        error < error_absolute,
        "the rate form is {error}, the absolute form {error_absolute} off the incompressible"
    );
}

#[test]
fn a_very_large_sound_speed_is_the_incompressible_solve() {
    // One step: from the same particles the two solves differ by the term alone. Over more
    // steps the particles part, and not through the term: the lattice's corner particles are
    // as far from two walls, so which wall is the nearest, whose normal the collision's
    // mirror and the shift along the walls take, is decided by the last bits of a position,
    // and a flip moves the particle by about 1e-8 m (measured: after 40 steps the pressures
    // differ by 1e-14 to 5e-5 relative, by backend and shift). From p = 0 the first step
    // has no `p^n` part; the test above holds that part (without it the rate form is the
    // absolute one it must beat).
    let (_, p0) = run(still_water(None, None), 1);
    let (_, p) = run(still_water(Some(1e7), None), 1);
    // `1 / (rho c^2 dt^2)` is 1e-11 of the Laplacian's diagonal here; the difference is
    // bounded by the solve's accuracy, its tolerance (1e-8) times the Laplacian's condition
    // number (of order 1e2 for these 1,008 unknowns, 7 layers under the surface).
    approx::assert_relative_eq!(
        p.as_slice(),
        p0.as_slice(),
        max_relative = 1e-5,
        epsilon = 1e-6
    );
}
