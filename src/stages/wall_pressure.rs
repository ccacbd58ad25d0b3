//! Step 5f (hydrostatic walls): the pressure of wall and dummy particles, extrapolated from
//! the fluid around them, `p_w = sum_j w_wj (p_j + rho g . (r_w - r_j)) / sum_j w_wj` over the
//! fluid within the number-density radius (Adami, Hu & Adams 2012, without the wall's
//! acceleration: the walls are fixed). A wall with no fluid in reach has p = 0. The gradient
//! near a wall then sees the pressure a hydrostatic fluid would have there, and pressure
//! probes read it.

use mps_kernels::Real;
use rayon::prelude::*;

use super::pairs::Pairs;
use super::{dot, sub, Coefficients, MIN_PARTICLES_PER_TASK};
use crate::particles::{ParticleType, Particles};

/// Sets the pressure of every wall and dummy particle; `scratch` is kept between steps.
pub fn extrapolate_wall_pressure<R: Real>(
    particles: &mut Particles<R>,
    pairs: &Pairs<R>,
    c: &Coefficients<R>,
    floor: R,
    scratch: &mut Vec<R>,
) {
    let Particles {
        kind,
        position,
        pressure,
        ..
    } = particles;
    let (kind, pos) = (&*kind, &*position);
    scratch.clear();
    scratch.extend_from_slice(pressure);
    let fluid: &[R] = pressure;
    scratch
        .par_iter_mut()
        .with_min_len(MIN_PARTICLES_PER_TASK)
        .enumerate()
        .filter(|&(w, _)| kind[w].is_wall())
        .for_each(|(w, p)| {
            let (mut sum, mut weight) = (R::zero(), R::zero());
            for pair in pairs.density(w) {
                let j = pair.j as usize;
                if kind[j] == ParticleType::Fluid {
                    let hydrostatic = c.density * dot(&c.gravity, &sub(&pos[w], &pos[j]));
                    sum += pair.w * (fluid[j] + hydrostatic);
                    weight += pair.w;
                }
            }
            *p = if weight > R::zero() {
                (sum / weight).max(floor)
            } else {
                R::zero()
            };
        });
    pressure.copy_from_slice(scratch);
}
