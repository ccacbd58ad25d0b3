//! Steps 1-2: gravity and the explicit viscosity term, as the fluid acceleration.

use super::{fluid_acceleration, norm2, sub, Coefficients};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::walls::WallGeometry;
use crate::weight::weight;
use mps_kernels::Real;

/// `a_i = g + nu 2d/(lambda n0) sum_j (u_j - u_i) w_ij` for fluid, 0 for everything else.
/// Walls and dummies are neighbours with their velocity; geometry `walls` add
/// `sum_b u_b L_b - u_i L(x_i)` (`u_b` a moving wall's velocity).
pub fn gravity_viscosity<R: Real>(
    particles: &Particles<R>,
    list: &NeighbourList,
    c: &Coefficients<R>,
    walls: Option<&WallGeometry>,
    acceleration: &mut Vec<[R; 3]>,
) {
    let pos = &particles.position;
    let vel = &particles.velocity;
    fluid_acceleration(particles, acceleration, |i| {
        let mut a = c.gravity;
        let Some(nu) = c.viscosity else {
            return a;
        };
        let mut sum = [R::zero(); 3];
        for &j in list.neighbours(i) {
            let j = j as usize;
            let r2 = norm2(&sub(&pos[j], &pos[i]));
            // Branch-free: a candidate beyond the radius adds `du * 0`, which leaves the
            // sum as it is (a third of the list's candidates, in no learnable pattern).
            let inside = r2 < c.laplacian.radius2;
            let w = weight(r2.sqrt(), c.laplacian.radius);
            let w = if inside { w } else { R::zero() };
            let du = sub(&vel[j], &vel[i]);
            for k in 0..3 {
                sum[k] += du[k] * w;
            }
        }
        if let Some(walls) = walls {
            let (l, moving) = walls.viscous(i, &pos[i]);
            for k in 0..3 {
                sum[k] += moving[k] - vel[i][k] * l;
            }
        }
        for k in 0..3 {
            a[k] += nu * sum[k];
        }
        a
    });
}
