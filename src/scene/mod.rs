//! What is simulated: a scene description (TOML), checked, turned into parameters, the
//! reference constants and the initial particles.

mod builtin;
pub mod courant;
pub mod dam_break_3d;
pub mod description;
mod geometry;
mod lattice;
mod parameters;
mod validate;

pub use builtin::{builtin, SCENE_NAMES};
pub use courant::TimeStepping;
pub use description::SceneDescription;
pub use lattice::LatticeConstants;
pub use parameters::{Parameters, DIM};
pub use validate::{available_memory, validate, BYTES_PER_PARTICLE};

use crate::error::SceneError;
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
    pub name: String,
    /// What it was built from, at the spacing used (written into checkpoints).
    pub description: SceneDescription,
    pub parameters: Parameters,
    pub time: TimeStepping,
    pub constants: LatticeConstants,
    pub particles: Vec<InitialParticle>,
    pub domain: Aabb,
}

impl Scene {
    /// Checks the description (its size against this machine's memory first), then builds it.
    pub fn new(description: SceneDescription) -> Result<Self, SceneError> {
        validate(&description, available_memory())?;
        let l0 = description.particles.spacing;
        let time = TimeStepping::new(&description, l0)?;
        let parameters = Parameters::from_description(&description, l0, time.dt_max);
        let constants = LatticeConstants::new(
            l0,
            parameters.density_radius(),
            parameters.laplacian_radius(),
        );
        Ok(Scene {
            name: description.name.clone(),
            particles: geometry::particles(&description, l0),
            domain: geometry::domain(&description, l0),
            description,
            parameters,
            time,
            constants,
        })
    }

    /// From TOML text.
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        Scene::new(SceneDescription::from_toml(text)?)
    }

    pub fn count(&self, kind: ParticleType) -> usize {
        self.particles.iter().filter(|p| p.kind == kind).count()
    }
}
