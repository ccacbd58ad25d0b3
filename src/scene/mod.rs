//! What is simulated: parameters, the reference constants and the initial particles.

pub mod dam_break_3d;
mod lattice;
mod parameters;

pub use lattice::LatticeConstants;
pub use parameters::{Parameters, DIM};

use crate::particles::ParticleType;

/// An axis-aligned box; particles outside the scene's domain become ghosts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] <= self.max[k])
    }
}

/// One particle of the initial state, in f64 whatever precision the run uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialParticle {
    pub position: [f64; 3],
    pub kind: ParticleType,
}

/// A complete initial condition.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: &'static str,
    pub parameters: Parameters,
    pub constants: LatticeConstants,
    pub particles: Vec<InitialParticle>,
    pub domain: Aabb,
}

impl Scene {
    pub fn new(
        name: &'static str,
        parameters: Parameters,
        particles: Vec<InitialParticle>,
        domain: Aabb,
    ) -> Self {
        let constants = LatticeConstants::new(
            parameters.l0,
            parameters.density_radius(),
            parameters.laplacian_radius(),
        );
        Scene {
            name,
            parameters,
            constants,
            particles,
            domain,
        }
    }

    pub fn count(&self, kind: ParticleType) -> usize {
        self.particles.iter().filter(|p| p.kind == kind).count()
    }
}

/// The built-in scenes, by `--scene` name.
pub const SCENE_NAMES: [&str; 1] = [dam_break_3d::NAME];
