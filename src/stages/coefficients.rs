//! The scene's constants in the working precision, combined once per scene (and again when
//! the step changes), grouped by the operator that uses them.

use mps_kernels::Real;

use crate::scene::{LatticeConstants, Parameters, DIM};

#[derive(Clone, Copy, Debug)]
pub struct Coefficients<R> {
    pub dt: R,
    /// `1 / dt`.
    pub inverse_dt: R,
    pub l0: R,
    /// rho.
    pub density: R,
    pub gravity: [R; 3],
    pub number_density: NumberDensity<R>,
    /// `d / n0` of the pressure gradient, n0 at the number-density radius.
    pub gradient: R,
    pub laplacian: Laplacian<R>,
    pub source: Source<R>,
    /// `nu 2d / (lambda n0_lap)`; `None` when nu = 0, which skips the viscosity loop.
    pub viscosity: Option<R>,
    /// Of the textbook collision model.
    pub restitution: R,
    /// `D = A l0^2`: the shift is `-D <grad C>`.
    pub shifting: R,
}

/// The number density, its kernel and the free-surface test.
#[derive(Clone, Copy, Debug)]
pub struct NumberDensity<R> {
    pub radius: R,
    pub radius2: R,
    pub n0: R,
    /// `beta n0`: below it a particle is on the free surface.
    pub surface: R,
}

/// The pressure Laplacian of the Poisson matrix.
#[derive(Clone, Copy, Debug)]
pub struct Laplacian<R> {
    pub radius: R,
    pub radius2: R,
    /// `2d / (lambda n0_lap) / rho`: the textbook coefficient of a pair is this times `w`.
    pub textbook: R,
    /// `(c3 / n0_lap) / rho / re_lap^2`: the higher-order coefficient of a pair is this times
    /// `(w + 1)^3` (`re / r^3 = (w + 1)^3 / re^2`).
    pub higher_order: R,
    /// `kappa / dt^2`, added to every diagonal.
    pub compressibility: R,
    /// `1 / (rho c^2 dt^2)` of the rate-form compressibility, added to every diagonal and,
    /// times the row's last pressure, to the source (0 without a sound speed).
    pub pressure_rate: R,
}

/// The density-deviation terms of the source.
#[derive(Clone, Copy, Debug)]
pub struct Source<R> {
    /// `gamma / dt^2 / n0`: the textbook source is this times `n - n0`.
    pub density: R,
    /// `gamma_m / dt^2 / n0`: the density-deviation part of the mixed source.
    pub mixed: R,
    /// The largest `|n* - n0|` the mixed source takes (`None`: unbounded).
    pub mixed_deviation: Option<R>,
}

impl<R: Real> Coefficients<R> {
    pub fn new(p: &Parameters, k: &LatticeConstants) -> Self {
        let r = <R as Real>::from_f64;
        let dim = DIM as f64;
        let laplacian = 2.0 * dim / (k.lambda * k.n0_laplacian);
        Coefficients {
            dt: r(p.dt),
            inverse_dt: r(1.0 / p.dt),
            l0: r(p.l0),
            density: r(p.density),
            gravity: p.gravity.map(r),
            number_density: NumberDensity {
                radius: r(p.density_radius()),
                radius2: r(p.density_radius().powi(2)),
                n0: r(k.n0_density),
                surface: r(p.surface_threshold * k.n0_density),
            },
            gradient: r(dim / k.n0_density),
            laplacian: Laplacian {
                radius: r(p.laplacian_radius()),
                radius2: r(p.laplacian_radius().powi(2)),
                textbook: r(laplacian / p.density),
                higher_order: r(k.higher_order_laplacian
                    / k.n0_laplacian
                    / p.density
                    / p.laplacian_radius().powi(2)),
                compressibility: r(p.compressibility / (p.dt * p.dt)),
                pressure_rate: r(p
                    .sound_speed
                    .map_or(0.0, |c| 1.0 / (p.density * c * c * p.dt * p.dt))),
            },
            source: Source {
                density: r(p.relaxation / (p.dt * p.dt) / k.n0_density),
                mixed: r(p.mixed_relaxation / (p.dt * p.dt) / k.n0_density),
                mixed_deviation: p
                    .density_deviation_limit
                    .map(|limit| r(limit * k.n0_density)),
            },
            viscosity: (p.kinematic_viscosity != 0.0).then(|| r(p.kinematic_viscosity * laplacian)),
            restitution: r(p.restitution),
            shifting: r(p.shift_per_step()),
        }
    }
}
