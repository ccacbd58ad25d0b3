//! Physical and numerical parameters of a run (Koshizuka, Shibata & Murotani 2014, 3D case).

use serde::Serialize;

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
    /// Relaxation gamma of the source term.
    pub relaxation: f64,
    /// Collision distance as a multiple of l0.
    pub collision_ratio: f64,
    pub restitution: f64,
    /// Surface threshold beta: `n_i < beta n0` makes a particle a free surface.
    pub surface_threshold: f64,
    /// Number-density and gradient radius as a multiple of l0.
    pub density_radius_ratio: f64,
    /// Laplacian radius as a multiple of l0.
    pub laplacian_radius_ratio: f64,
}

impl Parameters {
    /// The textbook values at spacing `l0`.
    pub fn textbook(l0: f64) -> Self {
        Parameters {
            l0,
            dt: 0.003,
            kinematic_viscosity: 1.0e-6,
            density: 1000.0,
            gravity: [0.0, -9.8, 0.0],
            compressibility: 0.45e-9,
            relaxation: 0.2,
            collision_ratio: 0.5,
            restitution: 0.2,
            surface_threshold: 0.97,
            density_radius_ratio: 2.1,
            laplacian_radius_ratio: 3.1,
        }
    }

    pub fn density_radius(&self) -> f64 {
        self.density_radius_ratio * self.l0
    }

    pub fn laplacian_radius(&self) -> f64 {
        self.laplacian_radius_ratio * self.l0
    }

    pub fn collision_distance(&self) -> f64 {
        self.collision_ratio * self.l0
    }

    /// Geometry tolerance EPS of the textbook.
    pub fn eps(&self) -> f64 {
        0.01 * self.l0
    }
}
