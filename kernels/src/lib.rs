//! Hot numeric kernels of the MPS pressure solve, written once over a SIMD backend.
//!
//! - [`backend`]: scalar / AVX2 / AVX-512 chosen at start-up (or forced), never a crash.
//! - [`real`]: f32 / f64 element types and the mixed-precision value loads.
//! - [`vector`]: dot, norms, axpy-type updates and the fused CG updates, reproducible for any
//!   thread count.
//! - [`select`]: the neighbour search's candidate test, the kept indices compacted.
//! - [`formats`]: dense, CSR, ELL, extended ELL, SELL-C-sigma behind one trait and one row
//!   builder.
//! - [`solvers`]: CG preconditioned by Jacobi, multicolour symmetric Gauss-Seidel or
//!   aggregation multigrid, a reusable [`SolverWorkspace`], typed errors.

pub mod backend;
pub mod chunks;
pub mod formats;
pub mod grow;
pub mod memory;
pub mod precision;
pub mod real;
pub mod select;
pub mod solvers;
pub mod spmv_cases;
pub mod synthetic;
pub mod vector;

pub use backend::{Backend, BackendError, SimdRequest};
pub use formats::{
    BuildOptions, Format, FormatError, FormatVisitor, MemoryFootprint, RowLayout, RowWriter,
    SparseMatrix, FORMAT_NAMES,
};
pub use precision::Precision;
/// pulp's kernel traits, for the pipeline's own bodies compiled per backend ([`Backend::run`]).
pub use pulp::{Simd, WithSimd};
pub use real::{Native, Real, Stored};
pub use solvers::{
    DistributedMultigrid, Distribution, Identity, Jacobi, Multigrid, MultigridOptions,
    Preconditioner, Setup, SetupError, SolveError, SolveOptions, SolveStats, SolverKind,
    SolverWorkspace, SymmetricGaussSeidel, WholeSystem,
};
