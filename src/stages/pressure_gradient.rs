//! Step 6: the pressure-gradient acceleration of the fluid, with the textbook's stabilised
//! gradient (pressure differences taken from the local minimum `p_hat_i`).

use super::{fluid_acceleration, norm2, sub, Coefficients};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::weight::weight;
use mps_kernels::Real;

/// `a_i = -(1/rho) (d/n0) sum_j (p_j - p_hat_i) r_ij w_ij / |r_ij|^2` over non-dummy `j`
/// within the gradient radius, where `p_hat_i` is the minimum of `p` over `i` and those `j`.
pub fn pressure_gradient<R: Real>(
    particles: &Particles<R>,
    list: &NeighbourList,
    c: &Coefficients<R>,
    acceleration: &mut Vec<[R; 3]>,
) {
    let pos = &particles.position;
    let p = &particles.pressure;
    let scale = -c.gradient / c.density;
    fluid_acceleration(particles, acceleration, |i| {
        let within = |j: usize| {
            particles.kind[j].has_pressure() && norm2(&sub(&pos[j], &pos[i])) < c.density_radius2
        };
        let p_hat = list
            .neighbours(i)
            .iter()
            .map(|&j| j as usize)
            .filter(|&j| within(j))
            .fold(p[i], |m, j| m.min(p[j]));
        let mut a = [R::zero(); 3];
        for &j in list.neighbours(i) {
            let j = j as usize;
            if !particles.kind[j].has_pressure() {
                continue;
            }
            let d = sub(&pos[j], &pos[i]);
            let r2 = norm2(&d);
            if r2 < c.density_radius2 {
                let f = (p[j] - p_hat) * weight(r2.sqrt(), c.density_radius) / r2;
                for k in 0..3 {
                    a[k] += f * d[k];
                }
            }
        }
        a.map(|ak| ak * scale)
    });
}
