//! Physical and numerical parameters of a run (Koshizuka, Shibata & Murotani 2014, 3D case).

use serde::Serialize;

use super::description::{Collision, SceneDescription, MIXED_RELAXATION, SHIFTING_COEFFICIENT};

/// Spatial dimension: the `2d` factors of the Laplacian and the `d` of the gradient.
pub const DIM: usize = 3;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Parameters {
    /// Initial particle spacing l0 (m).
    pub l0: f64,
    /// Time step (s).
    pub dt: f64,
    /// Kinematic viscosity nu (m2/s); 0 skips the viscosity stage.
    pub kinematic_viscosity: f64,
    /// Fluid density rho (kg/m3).
    pub density: f64,
    pub gravity: [f64; 3],
    /// Compressibility kappa (1/Pa), the `kappa / dt^2` added to the diagonal.
    pub compressibility: f64,
    /// The artificial sound speed of the rate-form compressibility (m/s); `None`, none.
    pub sound_speed: Option<f64>,
    /// Relaxation gamma of the source term.
    pub relaxation: f64,
    /// Collision distance as a multiple of l0; 0 skips the collision stage.
    pub collision_ratio: f64,
    pub restitution: f64,
    /// Surface threshold beta: `n_i < beta n0` makes a particle a free surface.
    pub surface_threshold: f64,
    /// Number-density and gradient radius as a multiple of l0.
    pub density_radius_ratio: f64,
    /// Laplacian radius as a multiple of l0.
    pub laplacian_radius_ratio: f64,
    /// gamma of the density-deviation part of the mixed source.
    pub mixed_relaxation: f64,
    /// The bound on `|n* - n0| / n0` in the mixed source; `None`: unbounded.
    pub density_deviation_limit: Option<f64>,
    /// A of the shifting diffusion: a step of dt shifts with `D = A l0^2 dt / t_g`
    /// ([`Parameters::shift_per_step`]).
    pub shifting_coefficient: f64,
}

/// `|v|`.
pub(crate) fn magnitude(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl Parameters {
    /// The values a scene description gives, at spacing `l0` and (first) time step `dt`.
    pub fn from_description(d: &SceneDescription, l0: f64, dt: f64) -> Self {
        let collision = d.mps.collision.unwrap_or(Collision {
            distance: 0.0,
            restitution: 0.0,
        });
        Parameters {
            l0,
            dt,
            kinematic_viscosity: d.fluid.viscosity.unwrap_or(0.0),
            density: d.fluid.density,
            gravity: d.fluid.gravity,
            compressibility: d.mps.compressibility.unwrap_or(0.0),
            sound_speed: d.mps.sound_speed,
            relaxation: d.mps.relaxation,
            collision_ratio: collision.distance,
            restitution: collision.restitution,
            surface_threshold: d.mps.surface_threshold,
            density_radius_ratio: d.mps.density_radius,
            laplacian_radius_ratio: d.mps.laplacian_radius(),
            mixed_relaxation: d.mps.mixed_relaxation.unwrap_or(MIXED_RELAXATION),
            density_deviation_limit: d.mps.density_deviation_limit,
            shifting_coefficient: d.mps.shifting_coefficient.unwrap_or(SHIFTING_COEFFICIENT),
        }
    }

    pub fn density_radius(&self) -> f64 {
        self.density_radius_ratio * self.l0
    }

    pub fn laplacian_radius(&self) -> f64 {
        self.laplacian_radius_ratio * self.l0
    }

    /// `rho |g| l0`: the hydrostatic pressure of one particle layer.
    pub fn layer_pressure(&self) -> f64 {
        self.density * magnitude(self.gravity) * self.l0
    }

    /// The shifting diffusion of one step, `D = A l0^2 dt / t_g` with the gravity time
    /// `t_g = sqrt(l0 / |g|)` (the time a free fall from rest takes over l0 / 2): a rate per
    /// unit time, so that halving the step halves each shift and the shifting of a second of
    /// flow does not depend on the step. Without gravity, `D = A l0^2` per step.
    pub fn shift_per_step(&self) -> f64 {
        let g = magnitude(self.gravity);
        let steps_per_gravity_time = if g > 0.0 {
            self.dt / (self.l0 / g).sqrt()
        } else {
            1.0
        };
        self.shifting_coefficient * self.l0 * self.l0 * steps_per_gravity_time
    }

    pub fn collision_distance(&self) -> f64 {
        self.collision_ratio * self.l0
    }

    /// Geometry tolerance EPS of the textbook.
    pub fn eps(&self) -> f64 {
        0.01 * self.l0
    }
}
