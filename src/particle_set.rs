//! The particles of one rank together with the neighbour grid they own.

use mps_kernels::{Backend, Real};

use crate::decomposition::{transport, Decomposition, Transport};
use crate::neighbours::{Neighbourhood, Rows, SearchMethod, CELLS_PER_RADIUS};
use crate::particles::{ParticleType, Particles};
use crate::scene::Scene;
use crate::scheme::WallPressure;

/// The default spare radius of the neighbour list beyond the Laplacian radius, in l0: the
/// list lasts until some particle has moved half of it, so a larger skin trades rebuilds for
/// longer rows.
pub const DEFAULT_SKIN: f64 = 0.5;

pub struct ParticleSet<R> {
    pub particles: Particles<R>,
    pub neighbourhood: Neighbourhood<R>,
    escaped: usize,
    /// This rank's share of a run over several processes; `None` in one process.
    pub decomposition: Option<Decomposition>,
}

impl<R: Real> ParticleSet<R> {
    /// The scene's particles with a grid over its domain (the list is built on first use),
    /// for lists of the Laplacian radius plus `skin` l0. With solved walls every wall particle
    /// needs its neighbours; with hydrostatic walls only those near the fluid do. The list's
    /// candidate test runs on `backend`.
    pub fn new(scene: &Scene, search: SearchMethod, skin: f64, backend: Backend) -> Self {
        let p = &scene.parameters;
        let list_radius = p.laplacian_radius() + skin * p.l0;
        // Without wall particles (geometry walls) every particle is fluid and has a row: no
        // scan for the fluid's surroundings, which costs as much as the list.
        let walls = scene
            .particles
            .iter()
            .any(|p| p.kind != ParticleType::Fluid);
        let rows = match scene.scheme.walls {
            WallPressure::MirroredFromFluid if walls => Rows::NearFluid(list_radius),
            _ => Rows::PressureParticles,
        };
        ParticleSet {
            particles: Particles::from_initial(&scene.particles),
            neighbourhood: Neighbourhood::new(scene.domain, list_radius, search, rows)
                .with_backend(backend),
            escaped: 0,
            decomposition: None,
        }
    }

    /// Makes this set one rank's share of the scene: slabs along the domain's longest axis
    /// on the grid's cell boundaries, halo particles within the list radius of the slab (a particle
    /// can come that close to an own one before the list, and with it the halo particles, is
    /// rebuilt).
    pub fn distribute(
        &mut self,
        domain: &crate::scene::Aabb,
        transport: Box<dyn Transport>,
    ) -> Result<(), String> {
        let radius = self.neighbourhood.list().radius();
        let mut decomposition =
            Decomposition::new(transport, domain, radius / CELLS_PER_RADIUS, radius)?;
        decomposition.start(&mut self.particles);
        self.decomposition = Some(decomposition);
        Ok(())
    }

    /// Makes the list cover `radius` at the current positions, re-sorting if needed.
    /// Returns the particles removed for leaving the domain by a rebuild.
    /// Over several ranks the decision is global: when the list expires on any rank, every
    /// rank redistributes its particles and rebuilds; the escaped are those of every rank.
    pub fn refresh(&mut self, radius: f64) -> usize {
        let escaped = match &mut self.decomposition {
            None => self
                .neighbourhood
                .refresh(&mut self.particles, radius)
                .map_or(0, |r| r.escaped),
            Some(d) => {
                let stale = !self.neighbourhood.covers(&self.particles, radius);
                if !transport::any(d.transport(), stale) {
                    return 0;
                }
                d.redistribute(&mut self.particles);
                let owned = d.owned();
                self.neighbourhood.rebuild(&mut self.particles);
                d.bind(&self.particles);
                transport::sum(d.transport(), (owned - d.owned()) as f64) as usize
            }
        };
        self.escaped += escaped;
        escaped
    }

    /// Particles removed since the start for having left the domain.
    pub fn escaped(&self) -> usize {
        self.escaped
    }
}
