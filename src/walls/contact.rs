//! No fluid particle inside a geometry wall: after every move, a fluid particle that the move
//! left inside a wall is put back on its surface along the normal, and loses its velocity into
//! the wall (relative to the wall's, where it moves). (Particles approaching a wall are slowed
//! before they reach it by the collision stage, which sees each one's mirror image behind the
//! wall.)

use mps_kernels::Real;

use super::WallGeometry;
use crate::particles::Particles;
use crate::stages::movement::for_each_fluid_state;

/// Puts every fluid particle inside a wall back on the wall's surface.
pub fn keep_out<R: Real>(particles: &mut Particles<R>, walls: &WallGeometry) {
    for_each_fluid_state(particles, |_, x, u| {
        if walls.is_farther_than(x, 0.0) {
            return;
        }
        // In a corner the surface of the nearest wall may lie inside the other one: up to
        // one projection per wall meeting there.
        for _ in 0..3 {
            let (distance, normal, wall) = walls.surface(x);
            if distance >= R::zero() {
                break;
            }
            for k in 0..3 {
                x[k] -= distance * normal[k];
            }
            let into = (0..3).fold(R::zero(), |s, k| s + (u[k] - wall[k]) * normal[k]);
            if into < R::zero() {
                for k in 0..3 {
                    u[k] -= into * normal[k];
                }
            }
        }
    });
}
