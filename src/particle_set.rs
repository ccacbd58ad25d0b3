//! The particles of one rank together with the neighbour grid they own.

use mps_kernels::Real;

use crate::neighbours::{Neighbourhood, SearchMethod};
use crate::particles::Particles;
use crate::scene::Scene;

/// Spare radius of the neighbour list beyond the Laplacian radius, in l0: large enough that
/// the small pressure-correction move rarely forces an extra rebuild, small enough to keep
/// the list short.
pub const SKIN_RATIO: f64 = 0.25;

pub struct ParticleSet<R> {
    pub particles: Particles<R>,
    pub neighbourhood: Neighbourhood<R>,
    ghosts: usize,
}

impl<R: Real> ParticleSet<R> {
    /// The scene's particles with a grid over its domain (the list is built on first use).
    pub fn new(scene: &Scene, search: SearchMethod) -> Self {
        let p = &scene.parameters;
        let list_radius = p.laplacian_radius() + SKIN_RATIO * p.l0;
        ParticleSet {
            particles: Particles::from_initial(&scene.particles),
            neighbourhood: Neighbourhood::new(scene.domain, list_radius, search)
                .with_inner_radius(p.density_radius()),
            ghosts: 0,
        }
    }

    /// Makes the list cover `radius` at the current positions, re-sorting if needed.
    /// Returns the ghosts removed by a rebuild.
    pub fn refresh(&mut self, radius: f64) -> usize {
        let ghosts = self
            .neighbourhood
            .refresh(&mut self.particles, radius)
            .map_or(0, |r| r.ghosts);
        self.ghosts += ghosts;
        ghosts
    }

    /// Particles removed since the start for having left the domain.
    pub fn ghosts(&self) -> usize {
        self.ghosts
    }
}
