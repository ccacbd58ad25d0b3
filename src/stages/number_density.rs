//! Step 5a: the particle number density `n_i = sum_j w(r_ij)` over every particle within the
//! number-density radius, dummies included. Dummies themselves never need one.

use mps_kernels::Real;
use rayon::prelude::*;

use super::{norm2, sub, Coefficients, MIN_PARTICLES_PER_TASK};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::weight::weight;

pub fn number_density<R: Real>(
    particles: &mut Particles<R>,
    list: &NeighbourList,
    c: &Coefficients<R>,
) {
    let Particles {
        kind,
        position,
        number_density,
        ..
    } = particles;
    let pos = &*position;
    number_density
        .par_iter_mut()
        .with_min_len(MIN_PARTICLES_PER_TASK)
        .enumerate()
        .for_each(|(i, n)| {
            *n = R::zero();
            if !kind[i].has_pressure() {
                return;
            }
            for &j in list.neighbours(i) {
                let r2 = norm2(&sub(&pos[j as usize], &pos[i]));
                if r2 < c.density_radius2 {
                    *n += weight(r2.sqrt(), c.density_radius);
                }
            }
        });
}
