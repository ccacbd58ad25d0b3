//! Step 5e: the part of a step that depends on the matrix format and its value type —
//! writing the Laplacian rows into the format and solving with the kernel layer's CG —
//! behind one object-safe trait, so every other stage is compiled once per precision only.
//! The solve is warm-started from the previous step's pressure, which travels with the
//! particles through every reorder.

use mps_kernels::grow::Grow;
use std::marker::PhantomData;

use mps_kernels::formats::visit_named;
use mps_kernels::{
    Backend, BuildOptions, Distribution, Format, FormatError, FormatVisitor, Real, Setup,
    SolveError, SolveOptions, SolveStats, SolverKind, SolverWorkspace, SparseMatrix, Stored,
};
use rayon::prelude::*;

use super::boundary::{Unknowns, NO_ROW};
use super::pressure_system::{assemble, reassemble, LaplacianRows};
use crate::particles::Particles;

/// How the pressure system is solved.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    pub kind: SolverKind,
    pub options: SolveOptions,
}

/// What a solve did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Solved {
    pub stats: SolveStats,
    /// Seconds of the preconditioner's setup (within the solve).
    pub setup_seconds: f64,
}

/// Size of the matrix last assembled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MatrixSize {
    pub nnz: usize,
    pub bytes: usize,
}

/// The format-dependent half of the pressure step: matrix storage and solver.
pub trait PressureSolver<R: Real>: Send {
    /// Writes `rows` into the matrix (its isolated rows with their diagonal doubled), reusing
    /// the storage of the matrix last assembled.
    fn assemble(&mut self, rows: &LaplacianRows<R>) -> Result<MatrixSize, FormatError>;

    /// Solves `A x = b` with the matrix last assembled, from the `x` given; `aggregates`
    /// groups the rows for the multigrid's first level (one id per row, see
    /// [`mps_kernels::Multigrid::setup`]), the other solvers ignore it. `distribution` says
    /// which rows are this process's ([`mps_kernels::WholeSystem`]: all of them).
    fn solve(
        &mut self,
        b: &[R],
        x: &mut [R],
        aggregates: &[u32],
        distribution: &dyn Distribution,
    ) -> Result<Solved, SolveError>;

    fn solver(&self) -> SolverKind;

    /// `--format` name of the storage.
    fn format(&self) -> &'static str;

    /// The SIMD backend its kernels run on (the run's other kernels share it).
    fn backend(&self) -> Backend;
}

/// [`PressureSolver`] for format `F` with values `T`; preconditioner hierarchies in f32.
struct FormatSolver<R, T: Real, F: Format> {
    backend: Backend,
    solver: SolverSettings,
    build_options: BuildOptions,
    matrix: Option<F::Matrix<T>>,
    /// CG vectors and preconditioner state, kept between steps.
    workspace: SolverWorkspace<R, f32>,
}

impl<R, T, F> PressureSolver<R> for FormatSolver<R, T, F>
where
    R: Real,
    T: Stored<R>,
    F: Format,
{
    fn assemble(&mut self, rows: &LaplacianRows<R>) -> Result<MatrixSize, FormatError> {
        let matrix = match &mut self.matrix {
            Some(matrix) => {
                reassemble::<R, T, _>(rows, &self.build_options, matrix)?;
                matrix
            }
            None => self
                .matrix
                .insert(assemble::<R, T, F::Matrix<T>>(rows, &self.build_options)?),
        };
        Ok(MatrixSize {
            nnz: matrix.nnz(),
            bytes: matrix.memory().total(),
        })
    }

    fn solve(
        &mut self,
        b: &[R],
        x: &mut [R],
        aggregates: &[u32],
        distribution: &dyn Distribution,
    ) -> Result<Solved, SolveError> {
        let Some(matrix) = &self.matrix else {
            return Err(SolveError::DimensionMismatch {
                rows: 0,
                b: b.len(),
                x: x.len(),
            });
        };
        let setup = if aggregates.len() == matrix.rows() {
            Setup::Aggregates(aggregates)
        } else {
            Setup::Full
        };
        let (kind, options) = (self.solver.kind, &self.solver.options);
        let start = std::time::Instant::now();
        let prepared = self.workspace.prepare(kind, setup, matrix, distribution);
        // Every process enters CG's collectives, or none does.
        if !distribution.is_whole() {
            let failed = distribution.sum(if prepared.is_err() { 1.0 } else { 0.0 });
            if failed > 0.0 && prepared.is_ok() {
                return Err(SolveError::OtherProcess);
            }
        }
        prepared?;
        let setup_seconds = start.elapsed().as_secs_f64();
        let stats =
            self.workspace
                .solve(kind, self.backend, matrix, b, x, distribution, options)?;
        Ok(Solved {
            stats,
            setup_seconds,
        })
    }

    fn solver(&self) -> SolverKind {
        self.solver.kind
    }

    fn format(&self) -> &'static str {
        F::NAME
    }

    fn backend(&self) -> Backend {
        self.backend
    }
}

/// Builds the [`PressureSolver`] for the format called `name`, with values `T`.
struct Build<R, T> {
    backend: Backend,
    solver: SolverSettings,
    types: PhantomData<fn() -> (R, T)>,
}

impl<R: Real, T: Stored<R>> FormatVisitor for Build<R, T> {
    type Output = Box<dyn PressureSolver<R>>;

    fn visit<F: Format>(&mut self) -> Self::Output {
        Box::new(FormatSolver::<R, T, F> {
            backend: self.backend,
            solver: self.solver.clone(),
            build_options: BuildOptions::for_backend::<R>(self.backend),
            matrix: None,
            workspace: SolverWorkspace::default(),
        })
    }
}

/// The pressure solver for `--format name` with matrix values `T` and vectors `R`.
pub fn pressure_solver<R: Real, T: Stored<R>>(
    format: &str,
    backend: Backend,
    solver: SolverSettings,
) -> Result<Box<dyn PressureSolver<R>>, FormatError> {
    visit_named(
        format,
        &mut Build::<R, T> {
            backend,
            solver,
            types: PhantomData,
        },
    )
}

/// The unknowns' pressures from the particles: the warm start of the solve.
pub fn initial_guess<R: Real>(particles: &Particles<R>, unknowns: &Unknowns, x: &mut Vec<R>) {
    x.clear();
    x.reserve_for(unknowns.rows());
    x.par_extend(
        unknowns
            .particle_of_row
            .par_iter()
            .map(|&i| particles.pressure[i as usize]),
    );
}

/// Stores the solution on the particles: unknowns get `max(p, floor)` (the textbook's floor
/// is 0: negative pressures are set to zero), surface particles their given pressure,
/// everyone else 0.
pub fn store_pressure<R: Real>(
    particles: &mut Particles<R>,
    unknowns: &Unknowns,
    dirichlet: &[R],
    x: &[R],
    floor: R,
) {
    particles
        .pressure
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, p)| {
            *p = match unknowns.row_of[i] {
                NO_ROW if unknowns.surface[i] => dirichlet[i],
                NO_ROW => R::zero(),
                row => x[row as usize].max(floor),
            };
        });
}
