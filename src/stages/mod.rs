//! The stages of one MPS time step, each a function of the particles and their neighbour
//! list, with no global state: the same stages run in one process and per MPI rank with its
//! halo (`simulation::halo`). Each file's first line gives its place in the step (1-7, the
//! pressure stage 5a-5f in the order `simulation::pressure` calls them).

pub mod aggregates;
pub mod boundary;
pub mod collision;
pub mod corrective;
pub mod diagnostics;
pub mod gravity_viscosity;
pub mod movement;
pub mod number_density;
pub mod pairs;
pub mod pressure_gradient;
pub mod pressure_solve;
pub mod pressure_system;
pub mod shifting;
pub mod source;
pub mod wall_pressure;

use mps_kernels::Real;
use rayon::prelude::*;

use crate::particles::{ParticleType, Particles};
use crate::scene::{LatticeConstants, Parameters, DIM};

/// Particles per parallel task in the per-particle loops.
pub(crate) const MIN_PARTICLES_PER_TASK: usize = 256;

/// The scene's constants in the working precision, combined once.
#[derive(Clone, Copy, Debug)]
pub struct Coefficients<R> {
    pub dt: R,
    pub density: R,
    pub gravity: [R; 3],
    pub density_radius: R,
    pub density_radius2: R,
    pub laplacian_radius: R,
    pub laplacian_radius2: R,
    pub restitution: R,
    /// `nu 2d / (lambda n0_lap)`; `None` when nu = 0, which skips the viscosity loop.
    pub viscosity: Option<R>,
    /// `2d / (lambda n0_lap) / rho`: the Laplacian coefficient of the pressure matrix.
    pub laplacian: R,
    /// `kappa / dt^2`, added to every diagonal.
    pub compressibility: R,
    /// `d / n0`, n0 at the gradient radius.
    pub gradient: R,
    pub n0: R,
    /// `beta n0`: below it a particle is on the free surface.
    pub surface_density: R,
    /// `gamma / dt^2 / n0`: the source term is this times `n - n0`.
    pub source: R,
    /// `1 / dt`.
    pub inverse_dt: R,
    /// `(c3 / n0_lap) / rho / re_lap^2`: the higher-order Laplacian coefficient of a pair is
    /// this times `(w + 1)^3` (`re / r^3 = (w + 1)^3 / re^2`).
    pub higher_order_laplacian: R,
    /// `gamma_m / dt^2 / n0`: the density-deviation part of the mixed source.
    pub mixed_source: R,
    /// `D = A l0^2`: the shift is `-D <grad C>`.
    pub shifting: R,
    pub l0: R,
}

impl<R: Real> Coefficients<R> {
    pub fn new(p: &Parameters, k: &LatticeConstants) -> Self {
        let r = <R as Real>::from_f64;
        let dim = DIM as f64;
        let laplacian = 2.0 * dim / (k.lambda * k.n0_laplacian);
        Coefficients {
            dt: r(p.dt),
            density: r(p.density),
            gravity: p.gravity.map(r),
            density_radius: r(p.density_radius()),
            density_radius2: r(p.density_radius().powi(2)),
            laplacian_radius: r(p.laplacian_radius()),
            laplacian_radius2: r(p.laplacian_radius().powi(2)),
            restitution: r(p.restitution),
            viscosity: (p.kinematic_viscosity != 0.0).then(|| r(p.kinematic_viscosity * laplacian)),
            laplacian: r(laplacian / p.density),
            compressibility: r(p.compressibility / (p.dt * p.dt)),
            gradient: r(dim / k.n0_density),
            n0: r(k.n0_density),
            surface_density: r(p.surface_threshold * k.n0_density),
            source: r(p.relaxation / (p.dt * p.dt) / k.n0_density),
            inverse_dt: r(1.0 / p.dt),
            higher_order_laplacian: r(k.higher_order_laplacian
                / k.n0_laplacian
                / p.density
                / p.laplacian_radius().powi(2)),
            mixed_source: r(p.mixed_relaxation / (p.dt * p.dt) / k.n0_density),
            shifting: r(p.shift_per_step()),
            l0: r(p.l0),
        }
    }
}

/// Sets `acceleration[i] = fluid(i)` for fluid particles and zero for all others, in parallel
/// (the acceleration stages differ only in `fluid`).
pub(crate) fn fluid_acceleration<R, F>(
    particles: &Particles<R>,
    acceleration: &mut Vec<[R; 3]>,
    fluid: F,
) where
    R: Real,
    F: Fn(usize) -> [R; 3] + Sync,
{
    acceleration.resize(particles.len(), [R::zero(); 3]);
    acceleration
        .par_iter_mut()
        .with_min_len(MIN_PARTICLES_PER_TASK)
        .enumerate()
        .for_each(|(i, a)| {
            *a = if particles.kind[i] == ParticleType::Fluid {
                fluid(i)
            } else {
                [R::zero(); 3]
            };
        });
}

/// `b - a`.
#[inline(always)]
pub(crate) fn sub<R: Real>(b: &[R; 3], a: &[R; 3]) -> [R; 3] {
    [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
}

#[inline(always)]
pub(crate) fn norm2<R: Real>(v: &[R; 3]) -> R {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

#[inline(always)]
pub(crate) fn dot<R: Real>(a: &[R; 3], b: &[R; 3]) -> R {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
