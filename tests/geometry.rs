//! The dam-break geometry and the lattice constants against the textbook's figures.

use approx::assert_abs_diff_eq;
use mps::particles::ParticleType;
use mps::scene::{dam_break_3d, LatticeConstants};

fn counts(l0: f64) -> [usize; 4] {
    let scene = dam_break_3d::scene(l0);
    [
        scene.particles.len(),
        scene.count(ParticleType::Fluid),
        scene.count(ParticleType::Wall),
        scene.count(ParticleType::Dummy),
    ]
}

#[test]
fn textbook_resolution_has_2680_particles() {
    let [total, fluid, wall, dummy] = counts(0.075);
    assert_eq!((total, fluid), (2_680, 72));
    assert_eq!(wall + dummy + fluid, total);
}

#[test]
fn four_times_finer_has_30976_particles() {
    assert_eq!(counts(0.075 / 4.0), [30_976, 5_408, 12_272, 13_296]);
}

#[test]
fn twelve_times_finer_has_357120_particles() {
    let [total, fluid, _, _] = counts(0.075 / 12.0);
    assert_eq!((total, fluid), (357_120, 153_600));
}

#[test]
fn the_literal_spacing_truncates_the_lattice() {
    // 0.3 / 0.00625 rounds below 48, so int() drops a lattice plane.
    assert_eq!(counts(0.00625)[0], 340_320);
}

#[test]
fn presets_match_their_particle_counts() {
    for (particles, l0) in dam_break_3d::presets() {
        assert_eq!(
            dam_break_3d::scene(l0).particles.len(),
            particles,
            "l0 = {l0}"
        );
    }
}

#[test]
fn lattice_constants_match_the_textbook() {
    let l0 = 0.075;
    let k = LatticeConstants::new(l0, 2.1 * l0, 3.1 * l0);
    assert_abs_diff_eq!(k.n0_density, 14.4186, epsilon = 5e-5);
    assert_abs_diff_eq!(k.n0_laplacian, 54.3212, epsilon = 5e-5);
    assert_abs_diff_eq!(k.lambda / (l0 * l0), 3.2434, epsilon = 5e-5);
}

#[test]
fn particles_do_not_overlap_and_fluid_is_inside_the_tank() {
    let scene = dam_break_3d::scene(0.075);
    let mut keys: Vec<[i64; 3]> = scene
        .particles
        .iter()
        .map(|p| p.position.map(|x| (x / 0.075).round() as i64))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), scene.particles.len());
    for p in scene
        .particles
        .iter()
        .filter(|p| p.kind == ParticleType::Fluid)
    {
        let [x, y, z] = p.position;
        assert!(x > 0.0 && x <= 0.25 && y > 0.0 && y < 0.5 + 1e-9 && z > 0.0 && z <= 0.3 + 1e-9);
    }
}
