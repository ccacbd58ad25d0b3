//! Geometry walls at rest on the lattice give every fluid particle what hydrostatic wall
//! particles give it: the same number density, free surface, Laplacian row (its couplings
//! and its Neumann part) and corrective moment, to rounding (the sums run in another order).

use std::collections::HashMap;

use approx::assert_relative_eq;

use super::build_pressure_system;
use crate::particles::{ParticleType, Particles};
use crate::scene::{Scene, SceneDescription, TEXTBOOK_LAPLACIAN_RADIUS};
use crate::scheme::{Preset, Scheme};
use crate::stages::corrective::moment;
use crate::stages::Coefficients;
use crate::walls::{WallGeometry, WallModel};

/// Per fluid particle (by its lattice point; ids differ between the models): number density,
/// surface flag, row boundary term, coupling count, and the corrective moment.
type Fingerprint = HashMap<[i64; 3], (f64, bool, f64, usize, [[f64; 3]; 3])>;

fn fingerprint(model: WallModel, laplacian_radius: f64) -> Fingerprint {
    let mut d = SceneDescription::load("dam-break-obstacle").expect("a built-in scene");
    d.particles.spacing = 0.05;
    d.mps.laplacian_radius = Some(laplacian_radius);
    d.mps.scheme = Some(Preset::Improved);
    d.mps.wall_model = Some(model);
    let scene = Scene::new(d).expect("a valid scene");
    let scheme = Scheme::IMPROVED;
    let p = &scene.parameters;
    let radius = p.laplacian_radius() + 0.5 * p.l0;
    let mut walls = (scene.walls.as_ref())
        .map(|shape| WallGeometry::new(shape, p, radius, mps_kernels::Backend::detect()));
    let mut particles = Particles::<f64>::from_initial(&scene.particles);
    let system = build_pressure_system(&scene, &mut particles, radius, &scheme, walls.as_mut());
    let (pairs, unknowns, rows) = (&system.pairs, &system.unknowns, &system.rows);
    let c = Coefficients::new(p, &scene.constants);
    particles
        .indices_of(ParticleType::Fluid)
        .map(|i| {
            let (boundary, couplings) = match unknowns.row_of[i] {
                super::super::boundary::NO_ROW => (0.0, 0),
                row => (rows.boundary(row as usize), rows.row(row as usize).len()),
            };
            let (m, _) = moment(&particles, pairs, &c, i, |k| k != ParticleType::Escaped);
            let entry = (
                particles.number_density[i],
                unknowns.surface[i],
                boundary,
                couplings,
                m,
            );
            (
                particles.position[i].map(|x| (x / p.l0).round() as i64),
                entry,
            )
        })
        .collect()
}

#[test]
fn at_rest_geometry_walls_give_the_fluid_what_wall_particles_give_it() {
    // At the textbook's Laplacian radius and at the scene's number-density radius, 2.1 l0,
    // which the improved operators under geometry walls default to.
    for radius in [TEXTBOOK_LAPLACIAN_RADIUS, 2.1] {
        same_at_radius(radius);
    }
}

fn same_at_radius(radius: f64) {
    let (particles, geometry) = (
        fingerprint(WallModel::Particles, radius),
        fingerprint(WallModel::Geometry, radius),
    );
    assert_eq!(particles.len(), geometry.len());
    let boundary_scale = particles.values().fold(0.0_f64, |m, e| m.max(e.2.abs()));
    assert!(boundary_scale > 0.0, "the walls add a Neumann term");
    for (id, a) in &particles {
        let b = &geometry[id];
        assert_relative_eq!(a.0, b.0, max_relative = 1e-6);
        assert_eq!(
            (a.1, a.3),
            (b.1, b.3),
            "particle at {id:?}: surface, couplings"
        );
        assert!(
            (a.2 - b.2).abs() <= 1e-6 * boundary_scale,
            "particle at {id:?}: boundary {} against {}",
            a.2,
            b.2
        );
        for r in 0..3 {
            for k in 0..3 {
                assert!(
                    (a.4[r][k] - b.4[r][k]).abs() <= 1e-6,
                    "particle at {id:?}: moment"
                );
            }
        }
    }
}
