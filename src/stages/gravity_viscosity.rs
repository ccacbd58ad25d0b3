//! Steps 1-2: gravity and the explicit viscosity term, as the fluid acceleration.

use mps_kernels::Real;
use rayon::prelude::*;

use super::{norm2, sub, Coefficients, MIN_PARTICLES_PER_TASK};
use crate::neighbours::NeighbourList;
use crate::particles::{ParticleType, Particles};
use crate::weight::weight;

/// `a_i = g + nu 2d/(lambda n0) sum_j (u_j - u_i) w_ij` for fluid, 0 for everything else.
/// Walls and dummies are neighbours with `u = 0`.
pub fn gravity_viscosity<R: Real>(
    particles: &Particles<R>,
    list: &NeighbourList,
    c: &Coefficients<R>,
    acceleration: &mut Vec<[R; 3]>,
) {
    acceleration.resize(particles.len(), [R::zero(); 3]);
    let pos = &particles.position;
    let vel = &particles.velocity;
    acceleration
        .par_iter_mut()
        .with_min_len(MIN_PARTICLES_PER_TASK)
        .enumerate()
        .for_each(|(i, a)| {
            if particles.kind[i] != ParticleType::Fluid {
                *a = [R::zero(); 3];
                return;
            }
            *a = c.gravity;
            let Some(nu) = c.viscosity else {
                return;
            };
            let mut sum = [R::zero(); 3];
            for &j in list.neighbours(i) {
                let j = j as usize;
                let r2 = norm2(&sub(&pos[j], &pos[i]));
                if r2 < c.laplacian_radius2 {
                    let w = weight(r2.sqrt(), c.laplacian_radius);
                    let du = sub(&vel[j], &vel[i]);
                    for k in 0..3 {
                        sum[k] += du[k] * w;
                    }
                }
            }
            for k in 0..3 {
                a[k] += nu * sum[k];
            }
        });
}
