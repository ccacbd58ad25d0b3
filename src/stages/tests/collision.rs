//! The collision stage on isolated pairs of fluid particles: which pairs collide, how much
//! normal approach speed each model removes, and that momentum is kept.

use crate::neighbours::{Neighbourhood, Rows, SearchMethod};
use crate::particles::{InitialParticle, ParticleType, Particles};
use crate::scene::Aabb;
use crate::scheme::CollisionModel;
use crate::stages::collision::{collision, reach};
use approx::assert_relative_eq;

const L0: f64 = 0.01;
const DT: f64 = 0.001;

/// Two fluid particles `distance` apart along x, moving towards each other at `speed` each,
/// with a tangential speed the collision must not touch; returns their velocities after the
/// stage.
fn collide(model: CollisionModel, distance: f64, speed: f64) -> [[f64; 3]; 2] {
    let initial = [0.0, distance].map(|x| InitialParticle {
        position: [x, 0.0, 0.0],
        kind: ParticleType::Fluid,
    });
    let mut particles = Particles::<f64>::from_initial(&initial);
    particles.velocity[0] = [speed, 0.3, 0.0];
    particles.velocity[1] = [-speed, -0.1, 0.2];
    // The built-in dam break's collision: distance 0.5 l0, restitution 0.2.
    let (parameters, c) = super::coefficients("dam-break-3d", L0, DT);
    let mut hood = Neighbourhood::new(
        Aabb {
            min: [-L0; 3],
            max: [2.0 * L0; 3],
        },
        1.5 * L0,
        SearchMethod::CellGrid,
        Rows::PressureParticles,
    );
    hood.rebuild(&mut particles);
    let reach = reach(model, &parameters).expect("the dam break has collisions");
    collision(
        &mut particles,
        hood.list(),
        &c,
        model,
        reach,
        None,
        &mut Vec::new(),
    );
    [particles.velocity[0], particles.velocity[1]]
}

/// The normal speed at which the pair still approaches.
fn approach(u: &[[f64; 3]; 2]) -> f64 {
    u[0][0] - u[1][0]
}

fn assert_momentum_and_tangents_kept(u: &[[f64; 3]; 2]) {
    assert_relative_eq!(u[0][0] + u[1][0], 0.0, epsilon = 1e-15);
    assert_eq!([u[0][1], u[0][2], u[1][1], u[1][2]], [0.3, 0.0, -0.1, 0.2]);
}

#[test]
fn the_dynamic_model_removes_the_approach_below_half_a_spacing() {
    let u = collide(CollisionModel::Dynamic, 0.4 * L0, 1.0);
    assert_relative_eq!(approach(&u), 0.0, epsilon = 1e-15);
    assert_momentum_and_tangents_kept(&u);
}

#[test]
fn the_dynamic_model_fades_out_towards_one_spacing() {
    // k = sqrt(l0 / r - 1): each particle loses k / 2 of the approach, the pair keeps 1 - k.
    for ratio in [0.6, 0.75, 0.9] {
        let u = collide(CollisionModel::Dynamic, ratio * L0, 1.0);
        let k = (1.0 / ratio - 1.0_f64).sqrt();
        assert_relative_eq!(approach(&u), 2.0 * (1.0 - k), max_relative = 1e-12);
        assert_momentum_and_tangents_kept(&u);
    }
    let apart = collide(CollisionModel::Dynamic, 1.02 * L0, 1.0);
    assert_eq!(approach(&apart), 2.0);
}

#[test]
fn receding_pairs_do_not_collide() {
    for model in [CollisionModel::Textbook, CollisionModel::Dynamic] {
        let u = collide(model, 0.4 * L0, -1.0);
        assert_eq!(approach(&u), -2.0, "{model}");
    }
}

#[test]
fn the_textbook_model_reads_the_scene_distance_and_restitution() {
    // Within 0.5 l0 each particle loses (1 + e) / 2 of the approach: the pair rebounds at e.
    let u = collide(CollisionModel::Textbook, 0.4 * L0, 1.0);
    assert_relative_eq!(approach(&u), -0.2 * 2.0, max_relative = 1e-12);
    assert_momentum_and_tangents_kept(&u);
    let outside = collide(CollisionModel::Textbook, 0.6 * L0, 1.0);
    assert_eq!(approach(&outside), 2.0);
}
