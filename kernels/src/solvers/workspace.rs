//! What a time loop keeps between pressure solves: the CG vectors and the state of every
//! preconditioner, so that solving every step allocates nothing after the first (or after
//! the largest matrix so far). Two calls, each with the distributed form behind the same
//! signature (`&WholeSystem` in one process): [`SolverWorkspace::prepare`] sets up the
//! preconditioner for a new matrix, [`SolverWorkspace::solve`] runs CG with it.
//!
//! ```
//! use mps_kernels::formats::SellMatrix;
//! use mps_kernels::solvers::{MultigridOptions, Setup, SolveOptions, SolverWorkspace, WholeSystem};
//! use mps_kernels::synthetic::SyntheticMatrix;
//! use mps_kernels::{Backend, BuildOptions, SolverKind, SparseMatrix};
//!
//! let backend = Backend::detect();
//! let mut workspace = SolverWorkspace::<f64>::new(MultigridOptions::default());
//! let mut x = vec![0.0; 500];
//! for seed in 0..3 {
//!     // A new matrix every step, as the particles move; the workspace keeps its buffers.
//!     let a: SellMatrix<f64> = SyntheticMatrix::random_spd(500, 12, seed)
//!         .assemble(&BuildOptions::for_backend::<f64>(backend))?;
//!     let b = vec![1.0; a.rows()];
//!     let kind = SolverKind::Mgcg;
//!     workspace.prepare(kind, Setup::Full, &a, &WholeSystem)?;
//!     let stats =
//!         workspace.solve(kind, backend, &a, &b, &mut x, &WholeSystem, &SolveOptions::default())?;
//!     assert!(stats.relative_residual <= 1e-8);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::cg::{conjugate_gradient, CgVectors};
use super::distributed::Distribution;
use super::multigrid::{DistributedMultigrid, Multigrid, MultigridOptions};
use super::sgs::SymmetricGaussSeidel;
use super::{
    Identity, Jacobi, Preconditioner, SetupError, SolveError, SolveOptions, SolveStats, SolverKind,
};
use crate::backend::Backend;
use crate::formats::SparseMatrix;
use crate::real::{Native, Real, Stored};

/// How the preconditioner is prepared for a new matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setup<'a> {
    /// Everything from the matrix: algebraic aggregates (mgcg), a new colouring (sgs-pcg).
    Full,
    /// A full setup with the caller's first-level aggregates for mgcg, one id per row (see
    /// [`Multigrid::setup`]); the other kinds ignore them.
    Aggregates(&'a [u32]),
    /// The rows are the same unknowns, in the same order, as at the last setup: mgcg keeps
    /// its aggregates and recomputes the rest ([`Multigrid::refresh`]); the other kinds do a
    /// full setup.
    Refresh,
}

/// CG vectors plus Jacobi, SGS and multigrid state; the hierarchies are held in `H`.
#[derive(Debug)]
pub struct SolverWorkspace<V, H = f32> {
    vectors: CgVectors<V>,
    jacobi: Jacobi<V>,
    sgs: SymmetricGaussSeidel<H>,
    multigrid: Multigrid<H>,
    /// mgcg's hierarchy over several processes.
    distributed: DistributedMultigrid<H>,
}

impl<V: Real, H: Native> Default for SolverWorkspace<V, H> {
    fn default() -> Self {
        Self::new(MultigridOptions::default())
    }
}

impl<V: Real, H: Native> SolverWorkspace<V, H> {
    pub fn new(multigrid: MultigridOptions) -> Self {
        SolverWorkspace {
            vectors: CgVectors::default(),
            jacobi: Jacobi::default(),
            sgs: SymmetricGaussSeidel::default(),
            distributed: DistributedMultigrid::new(multigrid.clone()),
            multigrid: Multigrid::new(multigrid),
        }
    }

    /// Sets up `kind`'s preconditioner for `a` (to time it, or to solve several right-hand
    /// sides with one setup). Over several processes, for this process's rows under
    /// `distribution` (every process calls it together): mgcg then builds a
    /// [`DistributedMultigrid`], which needs the first-level aggregates
    /// ([`Setup::Aggregates`]); the other kinds act on each process's rows alone.
    pub fn prepare<T: Stored<V>, M: SparseMatrix<T>>(
        &mut self,
        kind: SolverKind,
        setup: Setup<'_>,
        a: &M,
        distribution: &dyn Distribution,
    ) -> Result<(), SetupError> {
        match (kind, setup) {
            (SolverKind::Cg, _) => Ok(()),
            (SolverKind::Pcg, _) => {
                self.jacobi.refill(a);
                Ok(())
            }
            (SolverKind::SgsPcg, _) => self.sgs.setup(a),
            (SolverKind::Mgcg, Setup::Aggregates(ids)) if !distribution.is_whole() => {
                self.distributed.setup(a, ids, distribution)
            }
            (SolverKind::Mgcg, _) if !distribution.is_whole() => Err(SetupError::InvalidOption(
                "mgcg over several processes needs the first-level aggregates",
            )),
            (SolverKind::Mgcg, Setup::Full) => self.multigrid.setup(a, None),
            (SolverKind::Mgcg, Setup::Aggregates(ids)) => self.multigrid.setup(a, Some(ids)),
            (SolverKind::Mgcg, Setup::Refresh) => self.multigrid.refresh(a),
        }
    }

    /// Solves `A x = b` from the `x` given by CG with the preconditioner as the last
    /// [`Self::prepare`] left it, under the same `distribution` (see [`conjugate_gradient`]).
    #[allow(clippy::too_many_arguments)]
    pub fn solve<T: Stored<V>, M: SparseMatrix<T>>(
        &mut self,
        kind: SolverKind,
        backend: Backend,
        a: &M,
        b: &[V],
        x: &mut [V],
        distribution: &dyn Distribution,
        options: &SolveOptions,
    ) -> Result<SolveStats, SolveError> {
        // One CG loop per matrix type, whichever the preconditioner: it is applied once an
        // iteration, so a dynamic call costs nothing measurable and saves code.
        let preconditioner: &dyn Preconditioner<V> = match kind {
            SolverKind::Cg => &Identity,
            SolverKind::Pcg => &self.jacobi,
            SolverKind::SgsPcg => &self.sgs,
            SolverKind::Mgcg if !distribution.is_whole() => &self.distributed,
            SolverKind::Mgcg => &self.multigrid,
        };
        conjugate_gradient(
            x,
            preconditioner,
            a,
            b,
            options,
            distribution,
            backend,
            &mut self.vectors,
        )
    }

    pub fn multigrid(&self) -> &Multigrid<H> {
        &self.multigrid
    }

    pub fn sgs(&self) -> &SymmetricGaussSeidel<H> {
        &self.sgs
    }
}
