//! Preconditioners behind one trait, so the solver never knows which one it runs: the identity
//! and Jacobi here, symmetric Gauss-Seidel in `sgs.rs`, multigrid in `multigrid/`.

use rayon::prelude::*;

use crate::backend::Backend;
use crate::formats::SparseMatrix;
use crate::real::{Real, Stored};
use crate::solvers::distributed::Distribution;
use crate::vector;

pub trait Preconditioner<V: Real>: Sync {
    /// `z = M^-1 r`, returning `r . z` (fused: the solver needs both).
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V;

    /// The identity lets the solver use `r` itself and skip `z` entirely.
    fn is_identity(&self) -> bool {
        false
    }

    /// A preconditioner that is not a fixed linear map (a K-cycle runs inner Krylov
    /// iterations): the solver then uses the flexible `beta = -z.q / p.q`, which keeps CG's
    /// convergence when `M^-1` changes between iterations and equals the usual `beta` otherwise.
    fn is_flexible(&self) -> bool {
        false
    }

    /// The row count it was set up for, checked against the matrix; `None`: any.
    fn rows(&self) -> Option<usize> {
        None
    }

    fn name(&self) -> &'static str;

    /// `z = M^-1 r` on this process's rows of a distributed system, `r`'s halo zero (and
    /// left zero on return). By default the preconditioner acts on the own rows alone: a
    /// block preconditioner over the processes, symmetric where `M^-1` is. One that spans
    /// the processes itself ([`crate::DistributedMultigrid`]) overrides this. Returns
    /// nothing: the caller sums `r . z` over the processes.
    fn apply_over(
        &self,
        backend: Backend,
        r: &mut [V],
        z: &mut [V],
        _distribution: &dyn Distribution,
    ) {
        self.apply(backend, r, z);
    }
}

/// No preconditioning: plain CG.
pub struct Identity;

impl<V: Real> Preconditioner<V> for Identity {
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V {
        z.copy_from_slice(r);
        vector::dot(backend, r, r)
    }

    fn is_identity(&self) -> bool {
        true
    }

    fn name(&self) -> &'static str {
        "none"
    }
}

/// Jacobi: `z = r / diag(A)`.
#[derive(Debug, Default)]
pub struct Jacobi<V> {
    inverse_diagonal: Vec<V>,
}

/// A zero or non-finite diagonal entry is kept as 1 so that the preconditioner stays
/// positive definite; such a row makes CG report a breakdown rather than NaN.
fn inverse<V: Real>(d: V) -> V {
    if d > V::zero() && d.is_finite() {
        V::one() / d
    } else {
        V::one()
    }
}

impl<V: Real> Jacobi<V> {
    pub fn new<T: Stored<V>, M: SparseMatrix<T>>(matrix: &M) -> Self {
        let inverse_diagonal = matrix
            .diagonal()
            .into_iter()
            .map(|d| inverse(d.widen()))
            .collect();
        Jacobi { inverse_diagonal }
    }

    /// The same for a new matrix, in the buffer of the last one: no allocation once it has
    /// grown. Reads the diagonal through `copy_row` (slot 0 of each row).
    pub fn refill<T: Stored<V>, M: SparseMatrix<T>>(&mut self, matrix: &M) {
        self.inverse_diagonal.resize(matrix.rows(), V::zero());
        self.inverse_diagonal
            .par_iter_mut()
            .with_min_len(256)
            .enumerate()
            .for_each(|(row, d)| *d = inverse(matrix.diagonal_entry(row).widen()));
    }
}

impl<V: Real> Preconditioner<V> for Jacobi<V> {
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V {
        vector::mul_dot(backend, &self.inverse_diagonal, r, z)
    }

    fn rows(&self) -> Option<usize> {
        Some(self.inverse_diagonal.len())
    }

    fn name(&self) -> &'static str {
        "jacobi"
    }
}
