//! The multigrid over processes: the fine level distributed by rows, every coarser level
//! gathered on every process.
//!
//! Each process aggregates only its own rows, so an aggregate never spans two processes,
//! and numbers its aggregates after those of the processes before it. Its copies (halo
//! rows) learn their owners' aggregate ids and smoother weights once per setup. Then one
//! cycle needs the halo of its input alone: the smoothed `x = W b` and the prolonged
//! correction are computed on the copies from exactly the owners' values, so the residual
//! `b - A x` of every own row is what one process would compute. The coarse right-hand
//! side is gathered from every process's own aggregates, and each process solves the
//! coarse problem alike (the same matrix and the same vector give the same bits), as
//! [`Multigrid`] does below its first level.
//!
//! So the preconditioner is the one-process multigrid with aggregates cut at the process
//! boundaries, not a block (Schwarz) approximation of it, and CG's iterations stay close to
//! one process's. The price is a coarse problem of the whole system on every process: an
//! eighth of the unknowns, fine for a few processes on one node, not for a thousand (there
//! its levels would be distributed too).

use std::ops::Range;
use std::sync::Mutex;

use super::cycle::{prolong, restrict};
use super::galerkin::{galerkin, Marker};
use super::level::LevelMatrix;
use super::scratch::PerThread;
use super::{smoother, Level, Multigrid, MultigridOptions, NO_AGGREGATE};
use crate::backend::Backend;
use crate::formats::SparseMatrix;
use crate::grow::Grow;
use crate::real::{Native, Real};
use crate::solvers::distributed::{refresh_halo, Distribution, WholeSystem};
use crate::solvers::{Preconditioner, SetupError};
use crate::vector;

/// The distributed multigrid preconditioner (see the module docs).
#[derive(Debug)]
pub struct DistributedMultigrid<H> {
    fine: Level<H>,
    /// Rows of this process: the first `owned` of the fine level.
    owned: usize,
    /// This process's aggregates, in the numbering of the gathered coarse level.
    own_coarse: Range<usize>,
    /// The gathered levels, the same on every process; empty when no row has an aggregate.
    coarse: Multigrid<H>,
    /// Set up for `fine.a.rows()` rows (solving before a setup is a mismatch).
    ready: bool,
    work: Mutex<CycleVectors<H>>,
    scratch: Scratch<H>,
}

#[derive(Debug, Default)]
struct CycleVectors<H> {
    b: Vec<H>,
    x: Vec<H>,
    r: Vec<H>,
    own_coarse: Vec<H>,
    coarse_b: Vec<H>,
    coarse_x: Vec<H>,
}

#[derive(Debug, Default)]
struct Scratch<H> {
    renumber: Vec<u32>,
    own_ids: Vec<u32>,
    markers: PerThread<Marker>,
    /// This process's rows of the coarse level (the others' rows empty).
    galerkin: LevelMatrix<H>,
}

impl<H: Native> DistributedMultigrid<H> {
    /// `options` as for [`Multigrid`]; `max_levels` counts the fine level.
    pub fn new(options: MultigridOptions) -> Self {
        DistributedMultigrid {
            fine: Level::default(),
            owned: 0,
            own_coarse: 0..0,
            coarse: Multigrid::below_distributed(MultigridOptions {
                max_levels: options.max_levels.saturating_sub(1),
                ..options
            }),
            ready: false,
            work: Mutex::new(CycleVectors::default()),
            scratch: Scratch::default(),
        }
    }

    /// Builds the hierarchy for this process's rows of `matrix` (own rows first, then the
    /// copies) with the first-level `aggregates`, one id per row as for
    /// [`Multigrid::setup`] (the copies' ids are ignored). Every process calls it together;
    /// a failure on any process fails it on all ([`SetupError::OtherProcess`] on the others).
    pub fn setup<T: Real, M: SparseMatrix<T>>(
        &mut self,
        matrix: &M,
        aggregates: &[u32],
        distribution: &dyn Distribution,
    ) -> Result<(), SetupError> {
        self.ready = false;
        let local = self.fine_level(matrix, aggregates, distribution);
        let failed = distribution.sum(if local.is_err() { 1.0 } else { 0.0 });
        local?;
        if failed > 0.0 {
            return Err(SetupError::OtherProcess);
        }
        self.number_aggregates(distribution);
        self.gather_coarse(distribution)?;
        let mut work = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let coarse_rows = self.coarse_rows();
        work.b.grow_to(self.fine.a.rows(), H::zero());
        work.x.grow_to(self.fine.a.rows(), H::zero());
        work.r.grow_to(self.fine.a.rows(), H::zero());
        work.own_coarse.grow_to(self.own_coarse.len(), H::zero());
        work.coarse_b.grow_to(coarse_rows, H::zero());
        work.coarse_x.grow_to(coarse_rows, H::zero());
        drop(work);
        self.ready = true;
        Ok(())
    }

    /// Rows of the gathered coarse level (0: none).
    fn coarse_rows(&self) -> usize {
        self.coarse.level_sizes().next().map_or(0, |s| s.rows)
    }

    /// The local part of the setup, before any exchange: the fine matrix, its smoother and
    /// this process's aggregates.
    fn fine_level<T: Real, M: SparseMatrix<T>>(
        &mut self,
        matrix: &M,
        aggregates: &[u32],
        distribution: &dyn Distribution,
    ) -> Result<(), SetupError> {
        let n = matrix.rows();
        self.coarse.check_options()?;
        if aggregates.len() != n {
            return Err(SetupError::AggregatesLength {
                rows: n,
                aggregates: aggregates.len(),
            });
        }
        self.owned = distribution.owned_rows(n).min(n);
        let fine = &mut self.fine;
        fine.a.copy_from(matrix);
        fine.a.row_sums(0, &mut fine.sums)?;
        let weight = self.coarse.options().smoother_weight;
        smoother::l1_jacobi(&fine.a, &fine.sums, weight, &mut fine.smoother);
        let ids = &mut self.scratch.own_ids;
        ids.clear();
        ids.extend_from_slice(&aggregates[..self.owned]);
        ids.resize(n, NO_AGGREGATE);
        fine.aggregates.set_ids(ids, &mut self.scratch.renumber)
    }

    /// Global aggregate ids (this process's after those of the processes before it) on the
    /// own rows and, from their owners, on the copies, with the copies' smoother weights.
    fn number_aggregates(&mut self, distribution: &dyn Distribution) {
        let own = self.fine.aggregates.count() as u64;
        let counts: Vec<u64> =
            bytemuck::pod_collect_to_vec(&distribution.all_gather(bytemuck::bytes_of(&own)));
        let first = counts[..distribution.process()].iter().sum::<u64>() as usize;
        let total = counts.iter().sum::<u64>() as usize;
        self.own_coarse = first..first + own as usize;
        let ids = &mut self.scratch.own_ids;
        ids.clear();
        ids.extend(self.fine.aggregates.of_row().iter().map(|&a| {
            if a == NO_AGGREGATE {
                a
            } else {
                a + first as u32
            }
        }));
        refresh_halo(distribution, ids);
        refresh_halo(distribution, &mut self.fine.smoother);
        self.fine.aggregates.set_global(ids, self.owned, total);
    }

    /// The coarse matrix `P^T A P`: each process computes the rows of its own aggregates,
    /// every process receives all of them (in process order, so in coarse-row order) and
    /// builds the levels below alike.
    fn gather_coarse(&mut self, distribution: &dyn Distribution) -> Result<(), SetupError> {
        let total = self.fine.aggregates.count();
        if total == 0 || self.coarse.options().max_levels == 0 {
            self.coarse = Multigrid::below_distributed(self.coarse.options().clone());
            return Ok(());
        }
        let s = &mut self.scratch;
        galerkin(
            &self.fine.a,
            &self.fine.aggregates,
            &mut s.galerkin,
            &mut s.markers,
        );
        let own = self.own_coarse.clone();
        let mut lengths = Vec::with_capacity(own.len());
        let (mut cols, mut vals) = (Vec::new(), Vec::new());
        for row in own.clone() {
            let (c, v) = s.galerkin.entries(row);
            lengths.push(c.len() as u32);
            cols.extend_from_slice(c);
            vals.extend_from_slice(v);
        }
        let mut message = Vec::new();
        for part in [
            bytemuck::bytes_of(&(own.len() as u64)),
            bytemuck::bytes_of(&(cols.len() as u64)),
            bytemuck::cast_slice(&lengths),
            bytemuck::cast_slice(&cols),
            bytemuck::cast_slice(&vals),
        ] {
            message.extend_from_slice(part);
        }
        let gathered = distribution.all_gather(&message);
        let (lengths, cols, vals) = unpack::<H>(&gathered, total)?;
        let mut offsets = Vec::with_capacity(total + 1);
        offsets.push(0);
        for &len in &lengths {
            offsets.push(offsets[offsets.len() - 1] + len as usize);
        }
        self.coarse.setup_from(|a| {
            a.shape(total, &|row| lengths[row] as usize);
            a.fill(&|row, c, v| {
                let range = offsets[row]..offsets[row + 1];
                c.copy_from_slice(&cols[range.clone()]);
                v.copy_from_slice(&vals[range]);
            });
        })
    }

    /// One cycle on this process's rows; `b`'s halo must hold the owners' values.
    fn cycle(&self, backend: Backend, distribution: &dyn Distribution, w: &mut CycleVectors<H>) {
        let CycleVectors {
            b,
            x,
            r,
            own_coarse,
            coarse_b,
            coarse_x,
        } = w;
        let fine = &self.fine;
        vector::mul_dot(backend, &fine.smoother, b, x);
        if !coarse_b.is_empty() {
            fine.a.spmv(backend, x, r);
            vector::xpay(backend, b, -H::one(), r);
            restrict(&fine.aggregates, self.own_coarse.start, r, own_coarse);
            let gathered = distribution.all_gather(bytemuck::cast_slice(own_coarse));
            bytemuck::cast_slice_mut::<H, u8>(coarse_b).copy_from_slice(&gathered);
            self.coarse.solve_coarse(backend, coarse_b, coarse_x);
            prolong(&fine.aggregates, coarse_x, x);
        }
        fine.a.spmv(backend, x, r);
        vector::jacobi_correct(backend, &fine.smoother, b, r, x);
    }
}

/// Every process's coarse rows from the gathered messages: row lengths, columns, values.
#[allow(clippy::type_complexity)]
fn unpack<H: Native>(
    bytes: &[u8],
    rows: usize,
) -> Result<(Vec<u32>, Vec<u32>, Vec<H>), SetupError> {
    let broken = SetupError::InvalidOption("the gathered coarse rows are inconsistent");
    let mut rest = bytes;
    let mut take = |n: usize| -> Result<&[u8], SetupError> {
        let (head, tail) = rest.split_at_checked(n).ok_or(broken.clone())?;
        rest = tail;
        Ok(head)
    };
    let (mut lengths, mut cols, mut vals) = (Vec::with_capacity(rows), Vec::new(), Vec::new());
    while lengths.len() < rows {
        let count: u64 = bytemuck::pod_read_unaligned(take(8)?);
        let nnz: u64 = bytemuck::pod_read_unaligned(take(8)?);
        let (count, nnz) = (count as usize, nnz as usize);
        lengths.extend(bytemuck::pod_collect_to_vec::<u8, u32>(take(4 * count)?));
        cols.extend(bytemuck::pod_collect_to_vec::<u8, u32>(take(4 * nnz)?));
        vals.extend(bytemuck::pod_collect_to_vec::<u8, H>(take(
            std::mem::size_of::<H>() * nnz,
        )?));
    }
    let entries: usize = lengths.iter().map(|&l| l as usize).sum();
    if lengths.len() != rows || entries != cols.len() || cols.iter().any(|&c| c as usize >= rows) {
        return Err(broken);
    }
    Ok((lengths, cols, vals))
}

impl<V: Real, H: Native> Preconditioner<V> for DistributedMultigrid<H> {
    /// A hierarchy set up on one process (every row its own); one set up over several,
    /// applied without them, has no coarse problem to gather and only smooths.
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V {
        let mut w = self.work.lock().unwrap_or_else(|e| e.into_inner());
        vector::convert(backend, r, &mut w.b);
        if self.own_coarse.len() == w.coarse_b.len() {
            self.cycle(backend, &WholeSystem, &mut w);
        } else {
            let CycleVectors { b, x, .. } = &mut *w;
            vector::mul_dot(backend, &self.fine.smoother, b, x);
        }
        vector::convert(backend, &w.x, z);
        vector::dot(backend, r, z)
    }

    fn apply_over(
        &self,
        backend: Backend,
        r: &mut [V],
        z: &mut [V],
        distribution: &dyn Distribution,
    ) {
        refresh_halo(distribution, r);
        let mut w = self.work.lock().unwrap_or_else(|e| e.into_inner());
        vector::convert(backend, r, &mut w.b);
        self.cycle(backend, distribution, &mut w);
        vector::convert(backend, &w.x, z);
        r[self.owned..].fill(V::zero());
    }

    fn is_flexible(&self) -> bool {
        self.coarse.options().cycle == super::Cycle::K && self.coarse.depth() > 1
    }

    fn rows(&self) -> Option<usize> {
        Some(if self.ready { self.fine.a.rows() } else { 0 })
    }

    fn name(&self) -> &'static str {
        "distributed multigrid"
    }
}
