//! Structure-of-arrays particle storage. Every field is reordered together, and each particle
//! carries a stable id so that outputs can be matched across reorders.

use mps_kernels::Real;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum ParticleType {
    Fluid = 0,
    /// Wall particles take part in the pressure solve but never move.
    Wall = 1,
    /// Dummy particles only complete the number density of the walls.
    Dummy = 2,
    /// A particle that left the domain: dropped at the next reorder.
    Escaped = 3,
}

impl ParticleType {
    pub const ALL: [ParticleType; 4] = [
        ParticleType::Fluid,
        ParticleType::Wall,
        ParticleType::Dummy,
        ParticleType::Escaped,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ParticleType::Fluid => "fluid",
            ParticleType::Wall => "wall",
            ParticleType::Dummy => "dummy",
            ParticleType::Escaped => "escaped",
        }
    }

    /// Fluid and wall particles are pressure particles; dummies and escaped particles are not.
    pub fn has_pressure(self) -> bool {
        matches!(self, ParticleType::Fluid | ParticleType::Wall)
    }

    /// Wall and dummy particles: the walls, under the particle wall model.
    pub fn is_wall(self) -> bool {
        matches!(self, ParticleType::Wall | ParticleType::Dummy)
    }
}

/// One particle of the initial state, in f64 whatever precision the run uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialParticle {
    pub position: [f64; 3],
    pub kind: ParticleType,
}

/// The particles of one rank, in the order of the neighbour grid.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles<R> {
    pub id: Vec<u32>,
    pub kind: Vec<ParticleType>,
    pub position: Vec<[R; 3]>,
    pub velocity: Vec<[R; 3]>,
    pub pressure: Vec<R>,
    /// The last computed number density (0 for dummies, which never need one).
    pub number_density: Vec<R>,
    /// `[n, Dn/Dt]` of the last step, for the error-compensating source; empty when the
    /// scheme does not use it.
    pub history: Vec<[R; 2]>,
}

impl<R: Real> Particles<R> {
    /// Particles at rest, with ids in input order.
    pub fn from_initial(initial: &[InitialParticle]) -> Self {
        let n = initial.len();
        Particles {
            id: (0..n as u32).collect(),
            kind: initial.iter().map(|p| p.kind).collect(),
            position: initial
                .iter()
                .map(|p| p.position.map(<R as Real>::from_f64))
                .collect(),
            velocity: vec![[R::zero(); 3]; n],
            pressure: vec![R::zero(); n],
            number_density: vec![R::zero(); n],
            history: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// The same particles with every real field in f64 (exact).
    pub fn to_f64(&self) -> Particles<f64> {
        let widen = |v: &[R; 3]| v.map(Real::as_f64);
        Particles {
            id: self.id.clone(),
            kind: self.kind.clone(),
            position: self.position.iter().map(widen).collect(),
            velocity: self.velocity.iter().map(widen).collect(),
            pressure: self.pressure.iter().map(|p| p.as_f64()).collect(),
            number_density: self.number_density.iter().map(|n| n.as_f64()).collect(),
            history: self.history.iter().map(|h| h.map(Real::as_f64)).collect(),
        }
    }

    /// Indices of the particles of `kind`, in storage order.
    pub fn indices_of(&self, kind: ParticleType) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(move |&i| self.kind[i] == kind)
    }

    /// Keeps the particles `order` names, in that order (`new[k] = old[order[k]]`).
    /// `scratch` holds the buffers the fields are gathered into (they swap with the old
    /// ones, so a reorder allocates nothing once the scratch has grown).
    pub fn reorder(&mut self, order: &[u32], scratch: &mut Particles<R>) {
        fn gather<T: Copy + Send + Sync>(field: &mut Vec<T>, order: &[u32], into: &mut Vec<T>) {
            into.clear();
            into.par_extend(order.par_iter().map(|&i| field[i as usize]));
            std::mem::swap(field, into);
        }
        gather(&mut self.id, order, &mut scratch.id);
        gather(&mut self.kind, order, &mut scratch.kind);
        gather(&mut self.position, order, &mut scratch.position);
        gather(&mut self.velocity, order, &mut scratch.velocity);
        gather(&mut self.pressure, order, &mut scratch.pressure);
        gather(&mut self.number_density, order, &mut scratch.number_density);
        if !self.history.is_empty() {
            gather(&mut self.history, order, &mut scratch.history);
        }
    }
}
