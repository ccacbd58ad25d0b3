//! Step 6: the pressure-gradient acceleration of the fluid, `a_i = -(1/rho) <grad p>_i` over
//! the neighbours within the gradient radius that carry a pressure:
//!
//! - textbook: `(d/n0) sum_j (p_j - p_hat_i) r_ij w / r^2`, `p_hat_i` the minimum of `p` over
//!   `i` and those `j` (stabilising: every pair pushes apart);
//! - CMPS (Khayyer & Gotoh 2008): `(d/n0) sum_j (p_i + p_j - p_hat_i - p_hat_j) r_ij w / r^2`,
//!   antisymmetric in `i, j`, so the pair forces conserve momentum;
//! - corrected: `C_i (d/n0) sum_j (p_j - p_i) r_ij w / r^2`, exact for linear pressure fields
//!   (it balances hydrostatic pressure exactly, which the other two do only on the lattice).

use mps_kernels::Real;
use rayon::prelude::*;

use super::corrective::Corrections;
use super::pairs::Pairs;
use super::{fluid_acceleration, norm2, sub, Coefficients, MIN_PARTICLES_PER_TASK};
use crate::particles::{ParticleType, Particles};
use crate::scheme::{Gradient, Scheme, WallPressure};

/// Whether a neighbour of this kind carries a pressure the gradient reads: with solved
/// walls, fluid and walls (dummies have none); with hydrostatic walls, every particle.
pub fn carries_pressure(scheme: &Scheme, kind: ParticleType) -> bool {
    match scheme.walls {
        WallPressure::Solved | WallPressure::SolvedMirroredDummies => kind.has_pressure(),
        WallPressure::MirroredFromFluid => kind != ParticleType::Escaped,
    }
}

/// `p_hat_i`: the minimum pressure over `i` and its gradient neighbours, for every particle
/// with neighbours (the CMPS form needs it of the neighbours too, so over several ranks the
/// halo particles take their owners' values before [`pressure_gradient`] reads them).
pub fn minimum_pressures<R: Real>(
    particles: &Particles<R>,
    pairs: &Pairs<R>,
    scheme: &Scheme,
    out: &mut Vec<R>,
) {
    let p = &particles.pressure;
    out.clear();
    out.par_extend(
        (0..particles.len())
            .into_par_iter()
            .with_min_len(MIN_PARTICLES_PER_TASK)
            .map(|i| {
                pairs
                    .density(i)
                    .iter()
                    .filter(|pair| carries_pressure(scheme, particles.kind[pair.j as usize]))
                    .fold(p[i], |m, pair| m.min(p[pair.j as usize]))
            }),
    );
}

/// The pressure acceleration of every fluid particle into `acceleration`; `minimum` holds
/// [`minimum_pressures`] for the CMPS form (unread by the others).
pub fn pressure_gradient<R: Real>(
    particles: &Particles<R>,
    pairs: &Pairs<R>,
    c: &Coefficients<R>,
    scheme: &Scheme,
    corrections: &Corrections<R>,
    minimum: &[R],
    acceleration: &mut Vec<[R; 3]>,
) {
    let pos = &particles.position;
    let p = &particles.pressure;
    let scale = -c.gradient / c.density;
    fluid_acceleration(particles, acceleration, |i| {
        let neighbours = pairs
            .density(i)
            .iter()
            .filter(|pair| carries_pressure(scheme, particles.kind[pair.j as usize]));
        // Every form is `sum_j (difference) r_ij w / r^2` with its own difference.
        let sum = |difference: &dyn Fn(usize) -> R| {
            let mut a = [R::zero(); 3];
            for pair in neighbours.clone() {
                let j = pair.j as usize;
                let d = sub(&pos[j], &pos[i]);
                let f = difference(j) * pair.w / norm2(&d);
                for k in 0..3 {
                    a[k] += f * d[k];
                }
            }
            a
        };
        // Geometry walls mirror `p_i + rho g . r` (as hydrostatic walls do): with `p_hat`
        // for `p_hat_i` (and the walls' own), they add `k (p_i - p_hat) D + rho T g`, `k` the
        // number of `p_i` in the form's difference.
        let wall = |k: R, p_hat: R, mut a: [R; 3]| {
            if let Some(wall) = pairs.wall(i) {
                let t_g = wall.moment_times(&c.gravity);
                for d in 0..3 {
                    a[d] += k * (p[i] - p_hat) * wall.gradient[d] + c.density * t_g[d];
                }
            }
            a
        };
        let a = match scheme.gradient {
            Gradient::Textbook => {
                let p_hat = neighbours
                    .clone()
                    .fold(p[i], |m, pair| m.min(p[pair.j as usize]));
                wall(R::one(), p_hat, sum(&|j| p[j] - p_hat))
            }
            Gradient::Cmps => wall(
                R::one() + R::one(),
                minimum[i],
                sum(&|j| p[i] + p[j] - minimum[i] - minimum[j]),
            ),
            Gradient::Corrected => {
                let a = wall(R::zero(), p[i], sum(&|j| p[j] - p[i]));
                match corrections.matrix(i) {
                    Some(m) => {
                        std::array::from_fn(|r| m[r][0] * a[0] + m[r][1] * a[1] + m[r][2] * a[2])
                    }
                    None => a,
                }
            }
        };
        a.map(|ak| ak * scale)
    });
}
