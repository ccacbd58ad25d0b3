//! Aggregation multigrid: the preconditioner that keeps CG iterations flat as N grows.
//!
//! Unsmoothed aggregation (piecewise-constant prolongation `P`, Galerkin `A_c = P^T A P`)
//! with pairwise-matching aggregates (`aggregation.rs`) or the caller's own first-level
//! aggregates, an l1-Jacobi smoother (`smoother.rs`), a K-cycle below the first coarse level
//! (`cycle.rs`) and dense Cholesky on the coarsest (`coarse.rs`). `P` has one entry a row, so
//! the coarse matrices are sums of fine entries: setup costs a few passes over the matrix,
//! and a coarse row has fewer entries than a fine one even for MPS's 125-entry stencils.
//!
//! [`Multigrid`] owns every level (its matrix, row sums, smoother weights, aggregates), the
//! cycle vectors and the setup scratch, and keeps them all between setups: a new setup of a
//! matrix no larger than the largest seen allocates nothing. [`Multigrid::refresh`] keeps
//! the aggregates of every level and recomputes the rest (the caller says the rows are the
//! same unknowns as at the last setup; their entries may change).
//!
//! The hierarchy is held in `H` (f32 halves its memory traffic) whatever the CG vectors' `V`
//! is; every loop runs over fixed blocks and reductions use `vector`'s fixed trees, so results
//! are bit-identical for any thread count.

mod aggregation;
mod coarse;
mod cycle;
mod distributed;
mod galerkin;
pub(crate) mod level;
mod scratch;
mod smoother;

use std::sync::Mutex;

pub use aggregation::NO_AGGREGATE;
pub use distributed::DistributedMultigrid;

use crate::backend::Backend;
use crate::formats::SparseMatrix;
use crate::real::{Native, Real};
use crate::solvers::{Preconditioner, SetupError};
use crate::vector;
use aggregation::Aggregates;
use coarse::DenseCholesky;
use cycle::Work;
use galerkin::{galerkin, Marker};
use level::LevelMatrix;
use scratch::PerThread;

/// How coarse levels are solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cycle {
    /// Each coarse level once per cycle: a fixed linear preconditioner.
    V,
    /// Two flexible-CG steps on every coarse level but the coarsest (nonlinear: the outer
    /// CG runs its flexible form).
    K,
}

#[derive(Clone, Debug, PartialEq)]
pub struct MultigridOptions {
    /// Pairwise matchings per level: algebraic aggregates of up to `2^passes` rows.
    pub passes: usize,
    /// A level of at most this many rows is solved directly (dense Cholesky).
    pub coarsest_rows: usize,
    pub max_levels: usize,
    /// theta of the l1-Jacobi smoother, above 1/2 (see `smoother.rs`).
    pub smoother_weight: f64,
    pub cycle: Cycle,
}

impl Default for MultigridOptions {
    fn default() -> Self {
        MultigridOptions {
            passes: 3,
            coarsest_rows: 256,
            max_levels: 12,
            smoother_weight: 0.75,
            cycle: Cycle::K,
        }
    }
}

/// A coarse level that keeps more than this fraction of the rows ends the coarsening.
const STALLED: f64 = 0.8;

#[derive(Debug, Default)]
struct Level<H> {
    a: LevelMatrix<H>,
    /// `sum_j |a_ij|` per row.
    sums: Vec<H>,
    /// `1 / M_ii` of the smoother.
    smoother: Vec<H>,
    /// Rows -> unknowns of the next level (unused on the last level).
    aggregates: Aggregates,
}

#[derive(Debug, Default)]
struct SetupScratch<H> {
    markers: PerThread<Marker>,
    /// Galerkin matrices between matching passes.
    between: [LevelMatrix<H>; 2],
    pass: Aggregates,
    block_counts: Vec<u32>,
    renumber: Vec<u32>,
}

/// Size of one level after a setup.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LevelSize {
    pub rows: usize,
    pub nnz: usize,
}

/// The aggregation-multigrid preconditioner; keep it between solves (see the module docs).
#[derive(Debug)]
pub struct Multigrid<H> {
    options: MultigridOptions,
    /// Allocated levels; the first `depth` are in use.
    levels: Vec<Level<H>>,
    depth: usize,
    /// Whether the last level is solved by `cholesky` (else coarsening stalled above
    /// `coarsest_rows`, and it is smoothed only).
    direct: bool,
    cholesky: DenseCholesky,
    work: Mutex<Vec<Work<H>>>,
    scratch: SetupScratch<H>,
    /// Level 0 is the coarse problem of a distributed fine level, solved by a K-cycle like
    /// any coarse level ([`Multigrid::solve_coarse`]), so it keeps Krylov vectors.
    below_distributed: bool,
}

impl<H: Native> Default for Multigrid<H> {
    fn default() -> Self {
        Self::new(MultigridOptions::default())
    }
}

impl<H: Native> Multigrid<H> {
    /// An empty hierarchy: solving with it before a setup is a `PreconditionerMismatch`.
    pub fn new(options: MultigridOptions) -> Self {
        Multigrid {
            options,
            levels: Vec::new(),
            depth: 0,
            direct: false,
            cholesky: DenseCholesky::default(),
            work: Mutex::new(Vec::new()),
            scratch: SetupScratch::default(),
            below_distributed: false,
        }
    }

    /// The hierarchy below a distributed fine level (see `distributed.rs`).
    pub(crate) fn below_distributed(options: MultigridOptions) -> Self {
        Multigrid {
            below_distributed: true,
            ..Self::new(options)
        }
    }

    /// Levels in use (0 before a setup).
    pub(crate) fn depth(&self) -> usize {
        self.depth
    }

    /// `x ~ A_0^-1 b` as the level above would solve it: a K-cycle, or one cycle for a V
    /// cycle or a single (directly solved) level.
    pub(crate) fn solve_coarse(&self, backend: Backend, b: &[H], x: &mut [H]) {
        let mut work = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let (top, below) = work.split_at_mut(1);
        let top = &mut top[0];
        top.b.copy_from_slice(b);
        if self.depth == 1 || self.options.cycle == Cycle::V {
            let (b, x, r) = top.top();
            self.cycle(backend, 0, b, x, r, below);
        } else {
            self.k_cycle(backend, 0, top, below);
        }
        x.copy_from_slice(&top.x);
    }

    pub fn options(&self) -> &MultigridOptions {
        &self.options
    }

    /// Builds the hierarchy for `matrix`. `aggregates` optionally gives the first level's
    /// aggregates, one id per row (any ids below the row count, or [`NO_AGGREGATE`] for rows
    /// left to the smoother), e.g. the particles' cells; coarser levels are always algebraic.
    /// After an error the hierarchy is empty (solving with it is a `PreconditionerMismatch`).
    pub fn setup<T: Real, M: SparseMatrix<T>>(
        &mut self,
        matrix: &M,
        aggregates: Option<&[u32]>,
    ) -> Result<(), SetupError> {
        let result = self.build(matrix, aggregates);
        self.reset_on_error(result)
    }

    fn build<T: Real, M: SparseMatrix<T>>(
        &mut self,
        matrix: &M,
        aggregates: Option<&[u32]>,
    ) -> Result<(), SetupError> {
        let n = matrix.rows();
        self.check_options()?;
        if let Some(ids) = aggregates.filter(|ids| ids.len() != n) {
            return Err(SetupError::AggregatesLength {
                rows: n,
                aggregates: ids.len(),
            });
        }
        self.depth = 0;
        self.fine_level(matrix)?;
        self.coarsen_levels(aggregates)
    }

    /// Level 0 filled by `fill` (the Galerkin matrix of a distributed fine level, the same on
    /// every process), then algebraic levels below it, as [`Multigrid::setup`] builds them.
    pub(crate) fn setup_from(
        &mut self,
        fill: impl FnOnce(&mut LevelMatrix<H>),
    ) -> Result<(), SetupError> {
        let result = self.check_options().and_then(|()| {
            if self.levels.is_empty() {
                self.levels.push(Level::default());
            }
            let top = &mut self.levels[0];
            fill(&mut top.a);
            top.a.row_sums(0, &mut top.sums)?;
            self.depth = 1;
            self.coarsen_levels(None)
        });
        self.reset_on_error(result)
    }

    /// The levels below the first, down to `coarsest_rows` (or until coarsening stalls).
    fn coarsen_levels(&mut self, aggregates: Option<&[u32]>) -> Result<(), SetupError> {
        loop {
            let l = self.depth - 1;
            let rows = self.levels[l].a.rows();
            if rows <= self.options.coarsest_rows || self.depth == self.options.max_levels {
                break;
            }
            if self.levels.len() == self.depth {
                self.levels.push(Level::default());
            }
            match aggregates.filter(|_| l == 0) {
                Some(ids) => self.given_aggregates(ids)?,
                None => self.coarsen(l),
            }
            let coarse_rows = self.levels[l + 1].a.rows();
            if coarse_rows == 0 || coarse_rows as f64 > STALLED * rows as f64 {
                break;
            }
            let next = &mut self.levels[l + 1];
            next.a.row_sums(l + 1, &mut next.sums)?;
            self.depth += 1;
        }
        self.finish()
    }

    /// Recomputes every level for a matrix with the same rows as at the last setup (same
    /// unknowns, same order; entries may differ), keeping all aggregates: the cheap path
    /// when the rows are unchanged but their values (or a few couplings) are not.
    pub fn refresh<T: Real, M: SparseMatrix<T>>(&mut self, matrix: &M) -> Result<(), SetupError> {
        let setup = self.rows().unwrap_or(0);
        if self.depth == 0 || matrix.rows() != setup {
            return Err(SetupError::RowsChanged {
                setup,
                now: matrix.rows(),
            });
        }
        let result = self.rebuild(matrix);
        self.reset_on_error(result)
    }

    fn reset_on_error(&mut self, result: Result<(), SetupError>) -> Result<(), SetupError> {
        if result.is_err() {
            self.depth = 0;
        }
        result
    }

    fn rebuild<T: Real, M: SparseMatrix<T>>(&mut self, matrix: &M) -> Result<(), SetupError> {
        let depth = self.depth;
        self.depth = 0;
        self.fine_level(matrix)?;
        for l in 0..depth - 1 {
            let (fine, coarse) = self.levels.split_at_mut(l + 1);
            let (fine, next) = (&fine[l], &mut coarse[0]);
            galerkin(
                &fine.a,
                &fine.aggregates,
                &mut next.a,
                &mut self.scratch.markers,
            );
            next.a.row_sums(l + 1, &mut next.sums)?;
        }
        self.depth = depth;
        self.finish()
    }

    /// Rows and nonzeros of each level, finest first.
    pub fn level_sizes(&self) -> impl Iterator<Item = LevelSize> + '_ {
        self.levels[..self.depth].iter().map(|l| LevelSize {
            rows: l.a.rows(),
            nnz: l.a.nnz(),
        })
    }

    /// Nonzeros of all levels over those of the finest (work of a V-cycle relative to the
    /// fine level's).
    pub fn operator_complexity(&self) -> f64 {
        let total: usize = self.level_sizes().map(|s| s.nnz).sum();
        total as f64 / self.levels.first().map_or(1, |l| l.a.nnz().max(1)) as f64
    }

    fn rows(&self) -> Option<usize> {
        (self.depth > 0).then(|| self.levels[0].a.rows())
    }

    /// Below a distributed fine level `max_levels` may be 0: no coarse level at all.
    fn check_options(&self) -> Result<(), SetupError> {
        let o = &self.options;
        let problem = if o.passes == 0 {
            Some("passes must be at least 1")
        } else if o.max_levels == 0 && !self.below_distributed {
            Some("max_levels must be at least 1")
        } else if !(o.smoother_weight > 0.5 && o.smoother_weight.is_finite()) {
            Some("smoother_weight must be above 1/2")
        } else {
            None
        };
        problem.map_or(Ok(()), |p| Err(SetupError::InvalidOption(p)))
    }

    /// Level 0: the caller's matrix copied in `H`, with its row sums.
    fn fine_level<T: Real, M: SparseMatrix<T>>(&mut self, matrix: &M) -> Result<(), SetupError> {
        if self.levels.is_empty() {
            self.levels.push(Level::default());
        }
        let fine = &mut self.levels[0];
        fine.a.copy_from(matrix);
        fine.a.row_sums(0, &mut fine.sums)?;
        self.depth = 1;
        Ok(())
    }

    fn given_aggregates(&mut self, ids: &[u32]) -> Result<(), SetupError> {
        let (fine, coarse) = self.levels.split_at_mut(1);
        let fine = &mut fine[0];
        fine.aggregates.set_ids(ids, &mut self.scratch.renumber)?;
        galerkin(
            &fine.a,
            &fine.aggregates,
            &mut coarse[0].a,
            &mut self.scratch.markers,
        );
        Ok(())
    }

    /// Aggregates of level `l` by `passes` matchings, each on the Galerkin matrix of the
    /// last, and the next level's matrix from the last of them.
    fn coarsen(&mut self, l: usize) {
        let (fine, coarse) = self.levels.split_at_mut(l + 1);
        let (fine, next) = (&mut fine[l], &mut coarse[0]);
        let s = &mut self.scratch;
        fine.aggregates
            .pair(&fine.a, Some(&fine.sums), &mut s.block_counts);
        if self.options.passes == 1 {
            galerkin(&fine.a, &fine.aggregates, &mut next.a, &mut s.markers);
            return;
        }
        // Pass p reads between[p % 2] and writes between[(p + 1) % 2]: fixed roles, so each
        // buffer keeps the capacity its pass needs from one setup to the next.
        galerkin(&fine.a, &fine.aggregates, &mut s.between[0], &mut s.markers);
        for pass in 2..=self.options.passes {
            let [even, odd] = &mut s.between;
            let (current, spare) = if pass % 2 == 0 {
                (even, odd)
            } else {
                (odd, even)
            };
            s.pass.pair(current, None, &mut s.block_counts);
            fine.aggregates.compose(&s.pass);
            let target = if pass == self.options.passes {
                &mut next.a
            } else {
                spare
            };
            galerkin(current, &s.pass, target, &mut s.markers);
        }
    }

    /// Smoother weights, the coarsest factorisation and the cycle vectors.
    fn finish(&mut self) -> Result<(), SetupError> {
        let last = self.depth - 1;
        for level in &mut self.levels[..self.depth] {
            smoother::l1_jacobi(
                &level.a,
                &level.sums,
                self.options.smoother_weight,
                &mut level.smoother,
            );
        }
        let coarsest = &self.levels[last].a;
        self.direct = coarsest.rows() <= self.options.coarsest_rows;
        if self.direct {
            self.cholesky
                .factor(coarsest, last, self.options.coarsest_rows)?;
        }
        let work = self.work.get_mut().unwrap_or_else(|e| e.into_inner());
        if work.len() < self.depth {
            work.resize_with(self.depth, Work::default);
        }
        let krylov = self.options.cycle == Cycle::K;
        for (l, w) in work[..self.depth].iter_mut().enumerate() {
            w.resize(
                self.levels[l].a.rows(),
                krylov && (l > 0 || self.below_distributed) && l < last,
            );
        }
        Ok(())
    }
}

impl<V: Real, H: Native> Preconditioner<V> for Multigrid<H> {
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V {
        if self.depth == 0 {
            z.copy_from_slice(r);
            return vector::dot(backend, r, z);
        }
        let mut work = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let (top, below) = work.split_at_mut(1);
        let (b, x, scratch) = top[0].top();
        vector::convert(backend, r, b);
        self.cycle(backend, 0, b, x, scratch, below);
        vector::convert(backend, x, z);
        vector::dot(backend, r, z)
    }

    fn is_flexible(&self) -> bool {
        self.options.cycle == Cycle::K && self.depth > 2
    }

    /// 0 until set up, so that solving with it first is an error, not a silent identity.
    fn rows(&self) -> Option<usize> {
        Some(Multigrid::rows(self).unwrap_or(0))
    }

    fn name(&self) -> &'static str {
        "multigrid"
    }
}
