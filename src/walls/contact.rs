//! No fluid particle inside a geometry wall: after every move, a fluid particle that the move
//! left inside a wall is put back on its surface along the normal, and loses its velocity into
//! the wall. (Particles approaching a wall are slowed before they reach it by the collision
//! stage, which sees each one's mirror image behind the wall.)

use mps_kernels::Real;
use rayon::prelude::*;

use super::WallGeometry;
use crate::particles::{ParticleType, Particles};
use crate::stages::MIN_PARTICLES_PER_TASK;

/// Puts every fluid particle inside a wall back on the wall's surface; returns how many were.
pub fn keep_out<R: Real>(particles: &mut Particles<R>, walls: &WallGeometry) -> usize {
    let Particles {
        kind,
        position,
        velocity,
        ..
    } = particles;
    position
        .par_iter_mut()
        .zip(velocity.par_iter_mut())
        .zip(kind.par_iter())
        .with_min_len(MIN_PARTICLES_PER_TASK)
        .filter(|(_, &kind)| kind == ParticleType::Fluid)
        .map(|((x, u), _)| {
            // In a corner the surface of the nearest wall may lie inside the other one: up to
            // one projection per wall meeting there.
            let mut moved = 0;
            for _ in 0..3 {
                let (distance, normal) = walls.distance(x);
                if distance >= R::zero() {
                    break;
                }
                moved = 1;
                for k in 0..3 {
                    x[k] -= distance * normal[k];
                }
                let into = u[0] * normal[0] + u[1] * normal[1] + u[2] * normal[2];
                if into < R::zero() {
                    for k in 0..3 {
                        u[k] -= into * normal[k];
                    }
                }
            }
            moved
        })
        .sum()
}
