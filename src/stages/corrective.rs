//! The corrective matrix `C_i = [(d/n0) sum_j w_ij r_ij (x) r_ij / r^2]^-1` over a particle's
//! neighbours within the number-density radius (Khayyer & Gotoh 2011; Duan et al. 2017):
//! with it the MPS gradient `C_i (d/n0) sum_j phi_ij r_ij w / r^2` is exact for linear fields
//! on any particle arrangement. On the initial lattice `C_i` is the identity.

use mps_kernels::Real;
use rayon::prelude::*;

use super::pairs::Pairs;
use super::{norm2, sub, Coefficients, MIN_PARTICLES_PER_TASK};
use crate::particles::{ParticleType, Particles};

/// Below this determinant (the lattice's matrix has 1) the neighbours do not span the space
/// well enough to invert: the uncorrected gradient is used. Near the free surface and in
/// wall corners the moment is that ill-conditioned; 0.3 keeps still water quiet where 0.01
/// lets it diverge (docs/schemes.md).
const MIN_DETERMINANT: f64 = 0.3;

/// `[[R; 3]; 3]`, row-major.
pub type Matrix3<R> = [[R; 3]; 3];

/// The inverse of `m`, if its determinant is at least `min_det`.
pub fn inverse<R: Real>(m: &Matrix3<R>, min_det: R) -> Option<Matrix3<R>> {
    let c = |a: usize, b: usize| {
        let (a1, a2, b1, b2) = ((a + 1) % 3, (a + 2) % 3, (b + 1) % 3, (b + 2) % 3);
        m[a1][b1] * m[a2][b2] - m[a1][b2] * m[a2][b1]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    // NaN fails the comparison as well.
    (det >= min_det).then(|| std::array::from_fn(|a| std::array::from_fn(|b| c(b, a) / det)))
}

/// `(d/n0) sum_j w r_ij (x) r_ij / r^2` over the density neighbours `include` accepts, and
/// their count; geometry walls (their `T`, counted as one neighbour) where it accepts walls.
pub fn moment<R: Real>(
    particles: &Particles<R>,
    pairs: &Pairs<R>,
    c: &Coefficients<R>,
    i: usize,
    include: impl Fn(ParticleType) -> bool,
) -> (Matrix3<R>, usize) {
    let pos = &particles.position;
    let mut m = [[R::zero(); 3]; 3];
    let mut count = 0;
    for pair in pairs.density(i) {
        let j = pair.j as usize;
        if !include(particles.kind[j]) {
            continue;
        }
        let d = sub(&pos[j], &pos[i]);
        let f = c.gradient * pair.w / norm2(&d);
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] += f * d[a] * d[b];
            }
        }
        count += 1;
    }
    // Geometry walls stand for wall particles.
    if let Some(wall) = pairs.wall(i).filter(|_| include(ParticleType::Wall)) {
        let t = wall.moment_matrix();
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] += c.gradient * t[a][b];
            }
        }
        count += usize::from(wall.number_density > R::zero());
    }
    (m, count)
}

/// `C_i` of the neighbours `include` accepts; `None` where it cannot be inverted (fewer than
/// four neighbours, or a near-singular moment).
pub fn correction<R: Real>(
    particles: &Particles<R>,
    pairs: &Pairs<R>,
    c: &Coefficients<R>,
    i: usize,
    include: impl Fn(ParticleType) -> bool,
) -> Option<Matrix3<R>> {
    let (m, count) = moment(particles, pairs, c, i, include);
    (count >= 4)
        .then(|| inverse(&m, <R as Real>::from_f64(MIN_DETERMINANT)))
        .flatten()
}

/// `C_i` of every fluid particle over the neighbours that carry a pressure.
#[derive(Clone, Debug, Default)]
pub struct Corrections<R> {
    matrices: Vec<Option<Matrix3<R>>>,
}

impl<R: Real> Corrections<R> {
    pub fn rebuild(
        &mut self,
        particles: &Particles<R>,
        pairs: &Pairs<R>,
        c: &Coefficients<R>,
        include: impl Fn(ParticleType) -> bool + Sync,
    ) {
        self.matrices.clear();
        self.matrices.par_extend(
            (0..particles.len())
                .into_par_iter()
                .with_min_len(MIN_PARTICLES_PER_TASK)
                .map(|i| {
                    (particles.kind[i] == ParticleType::Fluid)
                        .then(|| correction(particles, pairs, c, i, &include))
                        .flatten()
                }),
        );
    }

    pub fn matrix(&self, i: usize) -> Option<&Matrix3<R>> {
        self.matrices.get(i).and_then(Option::as_ref)
    }
}
