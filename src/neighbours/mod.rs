//! Neighbour search: a cell grid with counting-sort renumbering (O(N)), the all-pairs
//! baseline (O(N^2)), and the list type both produce.
//!
//! The list is built at the largest radius plus a skin. Stages recompute distances from the
//! current positions, so one list serves every stage of several steps as long as no particle
//! has moved more than half the skin since it was built (Verlet's rule);
//! [`Neighbourhood::covers`] checks exactly that, which keeps the result identical to a
//! fresh search.

mod all_pairs;
mod cell_grid;
mod list;

pub use all_pairs::{all_pairs, all_pairs_into};
pub(crate) use cell_grid::{f32_limit2, slab_gap, PRUNE_SLACK};
pub use cell_grid::{CellGrid, LIST_TOLERANCE};
pub use list::{distance2, NeighbourList};

use mps_kernels::Real;
use rayon::prelude::*;

use crate::particles::{ParticleType, Particles};
use crate::scene::Aabb;

/// Cells per list radius: half-radius cells scan 5^3 cells of (r/2)^3 instead of 3^3 cells
/// of r^3, about 40 % fewer candidate pairs.
pub const CELLS_PER_RADIUS: f64 = 2.0;

/// Which particles get a row of neighbours (every particle is a neighbour of the rows).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rows {
    /// Fluid and wall particles (the textbook: every wall particle is an unknown).
    PressureParticles,
    /// Fluid particles, and wall and dummy particles with fluid within this radius: only what
    /// can touch the water costs anything.
    NearFluid(f64),
}

/// How the neighbour list is built: the O(N) cell grid, or the paper's O(N^2) all-pairs loop
/// (kept to reproduce its baseline in benchmarks; both list the same pairs within the
/// radius, the grid's f32 test a few more up to [`LIST_TOLERANCE`] beyond it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SearchMethod {
    #[default]
    CellGrid,
    AllPairs,
}

impl SearchMethod {
    pub const NAMES: [&'static str; 2] = ["cell-grid", "all-pairs"];

    pub fn name(self) -> &'static str {
        match self {
            SearchMethod::CellGrid => Self::NAMES[0],
            SearchMethod::AllPairs => Self::NAMES[1],
        }
    }
}

impl std::str::FromStr for SearchMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "cell-grid" => Ok(SearchMethod::CellGrid),
            "all-pairs" => Ok(SearchMethod::AllPairs),
            _ => Err(format!(
                "unknown search '{s}': expected cell-grid or all-pairs"
            )),
        }
    }
}

/// A rebuild of the neighbourhood: escaped particles dropped, particles renumbered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rebuild {
    /// Particles found outside the domain and removed.
    pub escaped: usize,
}

/// The neighbour grid and list of one particle set, with the positions the list was built at.
#[derive(Clone, Debug)]
pub struct Neighbourhood<R> {
    domain: Aabb,
    grid: CellGrid,
    list: NeighbourList,
    /// Per particle: whether it has a row in the list.
    has_row: Vec<bool>,
    built_at: Vec<[R; 3]>,
    rebuilds: usize,
    search: SearchMethod,
    rows: Rows,
    /// The buffers a reorder gathers into.
    scratch: Particles<R>,
}

impl<R: Real> Neighbourhood<R> {
    /// A grid over `domain` for lists of radius `list_radius` (not built yet).
    pub fn new(domain: Aabb, list_radius: f64, search: SearchMethod, rows: Rows) -> Self {
        Neighbourhood {
            domain,
            grid: CellGrid::new(&domain, list_radius / CELLS_PER_RADIUS),
            list: NeighbourList::new(list_radius),
            has_row: Vec::new(),
            built_at: Vec::new(),
            rebuilds: 0,
            search,
            rows,
            scratch: Particles::default(),
        }
    }

    /// The neighbourhood with its list's candidate test on `backend` (the widest this CPU
    /// has by default).
    pub fn with_backend(self, backend: mps_kernels::Backend) -> Self {
        Neighbourhood {
            grid: self.grid.with_backend(backend),
            ..self
        }
    }

    /// The list (its pairs hold every pair within [`NeighbourList::radius`] at the positions
    /// of the last rebuild).
    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// Whether particle `i` has a row in the list.
    #[inline(always)]
    pub fn has_row(&self, i: usize) -> bool {
        self.has_row[i]
    }

    /// Particles with a row in the list.
    pub fn rows(&self) -> usize {
        self.has_row.iter().filter(|&&r| r).count()
    }

    /// How many times the grid was re-sorted and the list rebuilt.
    pub fn rebuilds(&self) -> usize {
        self.rebuilds
    }

    /// The positions the list was built at (saved in checkpoints).
    pub fn built_at(&self) -> &[[R; 3]] {
        &self.built_at
    }

    /// The last rebuild's renumbering: particle `i` was particle `previous_index()[i]` before
    /// it.
    pub fn previous_index(&self) -> &[u32] {
        self.grid.order()
    }

    /// Whether the list still holds every pair within `radius` at the current positions.
    pub fn covers(&self, particles: &Particles<R>, radius: f64) -> bool {
        if self.built_at.len() != particles.len() {
            return false;
        }
        let max_move2 = particles
            .position
            .par_iter()
            .zip(&self.built_at)
            .map(|(p, q)| distance2(p, q).as_f64())
            .reduce(|| 0.0, f64::max);
        2.0 * max_move2.sqrt() + radius <= self.list.radius()
    }

    /// Turns particles outside the domain into escaped ones, drops them, renumbers the rest by
    /// cell (every field travels) and rebuilds the list.
    pub fn rebuild(&mut self, particles: &mut Particles<R>) -> Rebuild {
        let domain = self.domain;
        particles
            .kind
            .par_iter_mut()
            .zip(&particles.position)
            .filter(|(_, p)| !domain.contains(p.map(Real::as_f64)))
            .for_each(|(kind, _)| *kind = ParticleType::Escaped);
        let before = particles.len();
        let kinds = &particles.kind;
        let order = self
            .grid
            .sort(&particles.position, |i| kinds[i] != ParticleType::Escaped);
        particles.reorder(order, &mut self.scratch);
        let kinds = &particles.kind;
        match self.rows {
            Rows::PressureParticles => {
                self.has_row.clear();
                self.has_row
                    .par_extend(kinds.par_iter().map(|k| k.has_pressure()));
            }
            Rows::NearFluid(radius) => {
                let fluid = |i: usize| kinds[i] == ParticleType::Fluid;
                self.grid
                    .near(&particles.position, radius, fluid, &mut self.has_row);
                self.has_row
                    .par_iter_mut()
                    .zip(kinds)
                    .for_each(|(row, &k)| *row |= k == ParticleType::Fluid);
            }
        }
        let has_row = &self.has_row;
        let row = |i: usize| has_row[i];
        match self.search {
            SearchMethod::CellGrid => self
                .grid
                .fill_list(&particles.position, row, &mut self.list),
            SearchMethod::AllPairs => all_pairs_into(&particles.position, row, &mut self.list),
        }
        self.built_at.clone_from(&particles.position);
        self.rebuilds += 1;
        Rebuild {
            escaped: before - particles.len(),
        }
    }

    /// Calls `f` with every particle within `radius` of `point` now (and some further away):
    /// the particles have moved less than the list radius since the grid was sorted, so the
    /// cells within `radius` plus that radius hold them all.
    pub fn for_each_near(&self, point: [f64; 3], radius: f64, f: impl FnMut(usize)) {
        if !self.built_at.is_empty() {
            self.grid
                .for_each_near(point, radius + self.list.radius(), f);
        }
    }

    /// Rebuilds only if the list no longer covers `radius`.
    pub fn refresh(&mut self, particles: &mut Particles<R>, radius: f64) -> Option<Rebuild> {
        (!self.covers(particles, radius)).then(|| self.rebuild(particles))
    }
}
