//! Step 5d: solving for the pressure with the kernel layer's CG, warm-started from the
//! previous step's pressure (which travels with the particles through every reorder).

use mps_kernels::{
    solvers, Backend, Identity, Jacobi, Real, SolveError, SolveOptions, SolveStats, SolverKind,
    SparseMatrix, Stored,
};
use rayon::prelude::*;

use super::boundary::{Unknowns, NO_ROW};
use crate::particles::Particles;

/// Solves `A p = b` and stores the pressure on the particles: unknowns get `max(p, 0)`
/// (negative pressures are set to zero), everyone else 0.
pub fn solve_pressure<R, T, M>(
    backend: Backend,
    matrix: &M,
    b: &[R],
    particles: &mut Particles<R>,
    unknowns: &Unknowns,
    solver: SolverKind,
    options: &SolveOptions,
) -> Result<SolveStats, SolveError>
where
    R: Real,
    T: Stored<R>,
    M: SparseMatrix<T>,
{
    let mut x: Vec<R> = unknowns
        .particle_of_row
        .par_iter()
        .map(|&i| particles.pressure[i as usize])
        .collect();
    let stats = match solver {
        SolverKind::Cg => solvers::solve(backend, matrix, b, &mut x, &Identity, options)?,
        SolverKind::Pcg => {
            let jacobi = Jacobi::new(matrix);
            solvers::solve(backend, matrix, b, &mut x, &jacobi, options)?
        }
    };
    particles
        .pressure
        .par_iter_mut()
        .zip(&unknowns.row_of)
        .for_each(|(p, &row)| {
            *p = if row == NO_ROW {
                R::zero()
            } else {
                x[row as usize].max(R::zero())
            };
        });
    Ok(stats)
}
