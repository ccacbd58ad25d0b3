//! Step 5a: the particle number density `n_i = sum_j w(r_ij)` over every particle within the
//! number-density radius, dummies included, plus the geometry walls' `N(x_i)`. Dummies
//! themselves never need one.

use mps_kernels::Real;
use rayon::prelude::*;

use super::pairs::Pairs;
use super::MIN_PARTICLES_PER_TASK;
use crate::particles::Particles;

pub fn number_density<R: Real>(particles: &mut Particles<R>, pairs: &Pairs<R>) {
    let Particles {
        kind,
        number_density,
        ..
    } = particles;
    number_density
        .par_iter_mut()
        .with_min_len(MIN_PARTICLES_PER_TASK)
        .enumerate()
        .for_each(|(i, n)| {
            *n = R::zero();
            if kind[i].has_pressure() {
                for pair in pairs.density(i) {
                    *n += pair.w;
                }
                if let Some(wall) = pairs.wall(i) {
                    *n += wall.number_density;
                }
            }
        });
}
