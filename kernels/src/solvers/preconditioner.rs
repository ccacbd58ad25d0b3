//! Preconditioners behind one trait, so IC(0), SSOR or multigrid can be added later without
//! touching the solver or its callers.

use crate::backend::Backend;
use crate::formats::SparseMatrix;
use crate::real::{Real, Stored};
use crate::vector;

pub trait Preconditioner<V: Real>: Sync {
    /// `z = M^-1 r`, returning `r . z` (fused: the solver needs both).
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V;

    /// The identity lets the solver use `r` itself and skip `z` entirely.
    fn is_identity(&self) -> bool {
        false
    }

    fn name(&self) -> &'static str;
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
pub struct Jacobi<V> {
    inverse_diagonal: Vec<V>,
}

impl<V: Real> Jacobi<V> {
    /// A zero or non-finite diagonal entry is kept as 1 so that the preconditioner stays
    /// positive definite; such a row makes CG report a breakdown rather than NaN.
    pub fn new<T: Stored<V>, M: SparseMatrix<T>>(matrix: &M) -> Self {
        let inverse_diagonal = matrix
            .diagonal()
            .into_iter()
            .map(|d| {
                let d = d.widen();
                if d > V::zero() && d.is_finite() {
                    V::one() / d
                } else {
                    V::one()
                }
            })
            .collect();
        Jacobi { inverse_diagonal }
    }
}

impl<V: Real> Preconditioner<V> for Jacobi<V> {
    fn apply(&self, backend: Backend, r: &[V], z: &mut [V]) -> V {
        vector::mul_dot(backend, &self.inverse_diagonal, r, z)
    }

    fn name(&self) -> &'static str {
        "jacobi"
    }
}
