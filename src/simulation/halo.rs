//! A step's exchanges with the other ranks, each a call that does nothing in one process (as
//! `mps_kernels::WholeSystem` is the solver's one-process row distribution), so that every
//! stage reads the same in one process and over MPI ranks.

use bytemuck::Pod;
use mps_kernels::{Distribution, Real, WholeSystem};

use crate::decomposition::{transport, Decomposition, RowDistribution};
use crate::error::{Cause, SimulationError};
use crate::particles::Particles;
use crate::stages::boundary::Unknowns;
use crate::stages::diagnostics::Diagnostics;
use crate::stages::pressure_system::LaplacianRows;
use crate::timers::{Phase, PhaseTimes};

/// This rank's halo: its copies of other ranks' particles (none in one process).
#[derive(Clone, Copy)]
pub(super) struct Halo<'a>(Option<&'a Decomposition>);

impl<'a> Halo<'a> {
    pub fn new(decomposition: Option<&'a Decomposition>) -> Self {
        Halo(decomposition)
    }

    /// Per particle, whether it is a halo particle (empty in one process).
    pub fn in_halo(&self) -> &'a [bool] {
        self.0.map_or(&[], |d| d.in_halo())
    }

    /// Overwrites the halo particles with their owners' particles, timed as exchange.
    pub fn refresh_particles<R: Real>(&self, particles: &mut Particles<R>, times: &mut PhaseTimes) {
        if let Some(d) = self.0 {
            times.measure(Phase::Exchange, || d.refresh_particles(particles));
        }
    }

    /// Overwrites each halo particle's value with its owner's, timed as exchange.
    pub fn refresh<T: Pod>(&self, ids: &[u32], values: &mut [T], times: &mut PhaseTimes) {
        if let Some(d) = self.0 {
            times.measure(Phase::Exchange, || d.refresh(ids, values));
        }
    }

    /// Gives every halo particle its owner's surface and arrival flags and surface pressure,
    /// which depend on neighbours a halo particle at the halo's edge lacks.
    pub fn share_surface<R: Real>(
        &self,
        ids: &[u32],
        unknowns: &mut Unknowns,
        dirichlet: &mut [R],
    ) {
        let Some(d) = self.0 else {
            return;
        };
        let (surface, arriving) = (&mut unknowns.surface, &mut unknowns.arriving);
        // One value for both flags (a particle is never both): 1 surface, 2 arriving.
        let two = R::one() + R::one();
        let state = |i: usize| match (surface[i], arriving[i]) {
            (true, _) => R::one(),
            (false, true) => two,
            (false, false) => R::zero(),
        };
        let incoming = d.send_values(ids, |i| Some([state(i), dirichlet[i]]));
        d.receive_values(&incoming, |k, [state, value]: [R; 2]| {
            surface[k] = state == R::one();
            arriving[k] = state == two;
            dirichlet[k] = value;
        });
    }

    /// Completes the halo particles' rows with what only their owners see: whether a row reaches the
    /// free surface through other ranks' rows, and the owner's diagonal.
    pub fn share_rows<R: Real>(
        &self,
        ids: &[u32],
        unknowns: &Unknowns,
        rows: &mut LaplacianRows<R>,
    ) {
        let Some(d) = self.0 else {
            return;
        };
        let row_of = &unknowns.row_of;
        rows.reach_across(|reached| share_reach(d, ids, row_of, reached));
        let mut diagonal: Vec<R> = (0..rows.len()).map(|r| rows.diagonal(r)).collect();
        d.refresh_rows(ids, row_of, &mut diagonal, |local, owner| *local = owner);
        rows.adopt_diagonals(unknowns.owned_rows..rows.len(), &diagonal);
    }

    /// Runs `solve` with the solver's view of how the rows lie over the ranks.
    pub fn with_rows<T>(
        &self,
        ids: &[u32],
        unknowns: &Unknowns,
        solve: impl FnOnce(&dyn Distribution) -> T,
    ) -> T {
        match self.0 {
            None => solve(&WholeSystem),
            Some(d) => solve(&RowDistribution {
                decomposition: d,
                ids,
                row_of: &unknowns.row_of,
                owned_rows: unknowns.owned_rows,
                interior_rows: unknowns.interior_rows,
            }),
        }
    }

    /// `local` on this rank, agreed among the ranks: if any rank failed, every rank fails
    /// here (the first failing rank named on the others), so none waits for a rank that
    /// has stopped. One process: `local` itself.
    pub fn agree<T>(
        &self,
        phase: &'static str,
        step: usize,
        local: Result<T, SimulationError>,
    ) -> Result<T, SimulationError> {
        let Some(d) = self.0 else {
            return local;
        };
        let t = d.transport();
        // The lowest failing rank, as the largest of `size - rank`.
        let mine = if local.is_err() {
            (d.size() - d.rank()) as f64
        } else {
            0.0
        };
        let failed = t.max(mine);
        match local {
            Err(e) => Err(e),
            Ok(_) if failed > 0.0 => Err(SimulationError {
                step,
                phase,
                cause: Cause::OtherRank {
                    rank: Some(d.size() - failed as usize),
                },
            }),
            ok => ok,
        }
    }

    /// The figures of the whole flow from each rank's (whose energy leaves its halo out):
    /// maxima and the energy's sum over the ranks. One process: `local` itself.
    pub fn combine(&self, local: Diagnostics) -> Diagnostics {
        let Some(d) = self.0 else {
            return local;
        };
        let t = d.transport();
        Diagnostics {
            max_speed: t.max(local.max_speed),
            front_x: t.max(local.front_x),
            back_height: t.max(local.back_height),
            kinetic_energy: transport::sum(t, local.kinetic_energy),
            max_pressure: t.max(local.max_pressure),
        }
    }
}

/// One round of [`LaplacianRows::reach_across`]: the owners' reached flags merged into the
/// halo particles' rows; whether any rank reached a new row.
fn share_reach(d: &Decomposition, ids: &[u32], row_of: &[u32], reached: &mut [bool]) -> bool {
    let mut flags: Vec<u8> = reached.iter().map(|&r| u8::from(r)).collect();
    d.refresh_rows(ids, row_of, &mut flags, |local, owner| *local |= owner);
    let mut changed = false;
    for (r, &f) in reached.iter_mut().zip(&flags) {
        if f != 0 && !*r {
            *r = true;
            changed = true;
        }
    }
    transport::any(d.transport(), changed)
}
