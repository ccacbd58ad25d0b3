//! Conjugate gradients, optionally preconditioned, from a given initial guess.
//!
//! Convergence is declared on the true residual: when the recursively updated residual meets
//! the tolerance, `b - A x` is recomputed (one extra SpMV). If the true residual is still
//! above the tolerance, CG restarts from it (residual replacement); if that no longer helps,
//! the working precision's floor has been reached and the solve says so instead of
//! reporting a residual it does not have.
//!
//! [`conjugate_gradient`] is the one entry point, in faer's style: the output first, then
//! the preconditioner, the operator, the right-hand side, the options, how the rows lie over
//! the processes (`&WholeSystem` in one process) and the reused vectors.
//!
//! Over several processes every vector operation runs over the
//! own rows, every dot product is summed over the processes, and every decision is taken on
//! those global values, so all processes iterate alike; the preconditioner acts on each
//! process's rows alone (a block preconditioner) unless it spans the processes itself. The
//! product of the interior rows runs while the halo of `p` travels.

use crate::backend::Backend;
use crate::formats::SparseMatrix;
use crate::grow::Grow;
use crate::real::{Real, Stored};
use crate::solvers::distributed::{refresh_halo, refresh_halo_around, Distribution};
use crate::solvers::{Preconditioner, SolveError};
use crate::vector;

#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// Stop when `||b - A x|| / ||b|| <= tolerance`.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Keep the relative residual of every iteration in [`SolveStats::history`].
    pub record_history: bool,
    /// Iterations without a new smallest residual after which the solve is declared stagnant.
    pub stagnation_window: usize,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            tolerance: 1e-8,
            max_iterations: 10_000,
            record_history: false,
            stagnation_window: 200,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolveStats {
    pub iterations: usize,
    /// The true relative residual `||b - A x|| / ||b||` at exit.
    pub relative_residual: f64,
    /// Recursive relative residual per iteration (index 0: the initial guess), on request.
    pub history: Vec<f64>,
    /// How often the recursive residual was replaced by the true one.
    pub residual_replacements: usize,
}

/// The own rows of a distributed system, and its global sums.
struct Rows<'a> {
    owned: usize,
    distribution: &'a dyn Distribution,
}

impl Rows<'_> {
    fn sum<V: Real>(&self, local: V) -> V {
        if self.distribution.is_whole() {
            local
        } else {
            V::from_f64(self.distribution.sum(local.as_f64()))
        }
    }

    /// `x . y` over every process's own rows.
    fn dot<V: Real>(&self, backend: Backend, x: &[V], y: &[V]) -> V {
        let o = self.owned;
        self.sum(vector::dot(backend, &x[..o], &y[..o]))
    }

    /// `r . z` with `z = M^-1 r` on this process's rows (see [`Preconditioner::apply_over`]).
    fn precondition<V: Real, P: Preconditioner<V> + ?Sized>(
        &self,
        backend: Backend,
        preconditioner: &P,
        r: &mut [V],
        z: &mut [V],
    ) -> V {
        if self.distribution.is_whole() {
            return preconditioner.apply(backend, r, z);
        }
        preconditioner.apply_over(backend, r, z, self.distribution);
        self.dot(backend, r, z)
    }
}

/// `r = b - A x` (the halo of `x` refreshed first, that of `r` left zero), returning `||r||`.
fn true_residual<T, V, M>(
    backend: Backend,
    rows: &Rows<'_>,
    a: &M,
    b: &[V],
    x: &mut [V],
    r: &mut [V],
) -> V
where
    T: Stored<V>,
    V: Real,
    M: SparseMatrix<T>,
{
    let o = rows.owned;
    refresh_halo(rows.distribution, x);
    a.spmv(backend, x, r);
    vector::xpay(backend, &b[..o], -V::one(), &mut r[..o]);
    r[o..].fill(V::zero());
    rows.dot(backend, r, r).sqrt()
}

/// `q = A p` with the halo of `p` refreshed: the interior rows' product runs while the halo
/// travels, the edge rows' once it has arrived; each row's sum is the one of a single product.
fn product<T, V, M>(
    backend: Backend,
    a: &M,
    distribution: &dyn Distribution,
    p: &mut [V],
    q: &mut [V],
) where
    T: Stored<V>,
    V: Real,
    M: SparseMatrix<T>,
{
    if distribution.is_whole() {
        a.spmv(backend, p, q);
        return;
    }
    let split = a.range_start(distribution.interior_rows());
    refresh_halo_around(distribution, p, &mut |p| {
        a.spmv_range(backend, p, q, 0..split)
    });
    a.spmv_range(backend, p, q, split..a.rows());
}

/// The four CG vectors, kept between solves so that a time loop allocates them once.
#[derive(Clone, Debug, Default)]
pub struct CgVectors<V> {
    r: Vec<V>,
    q: Vec<V>,
    z: Vec<V>,
    p: Vec<V>,
}

/// Solves `A x = b` by preconditioned CG (`&Identity`: plain CG), starting from the `x`
/// given (warm start), in `vectors` kept from earlier solves (no allocation once they have
/// grown to the largest size seen, and none at all without `record_history`).
///
/// Over several processes, for this process's rows under `distribution`: `b`, `x` and the
/// matrix hold the own rows first, then the halo rows; on return `x` holds the solution on the
/// own rows and its halo refreshed. Every process calls it together. In one process
/// `distribution` is `&WholeSystem`.
#[allow(clippy::too_many_arguments)]
pub fn conjugate_gradient<T, V, M, P>(
    x: &mut [V],
    preconditioner: &P,
    a: &M,
    b: &[V],
    options: &SolveOptions,
    distribution: &dyn Distribution,
    backend: Backend,
    vectors: &mut CgVectors<V>,
) -> Result<SolveStats, SolveError>
where
    T: Stored<V>,
    V: Real,
    M: SparseMatrix<T>,
    P: Preconditioner<V> + ?Sized,
{
    let n = a.rows();
    if b.len() != n || x.len() != n {
        return Err(SolveError::DimensionMismatch {
            rows: n,
            b: b.len(),
            x: x.len(),
        });
    }
    if let Some(rows) = preconditioner.rows().filter(|&rows| rows != n) {
        return Err(SolveError::PreconditionerMismatch {
            rows: n,
            preconditioner: rows,
        });
    }
    let rows = Rows {
        owned: distribution.owned_rows(n).min(n),
        distribution,
    };
    let o = rows.owned;
    let mut stats = SolveStats::default();
    let b_norm = rows.dot(backend, b, b).sqrt().as_f64();
    if !b_norm.is_finite() {
        return Err(SolveError::NonFinite {
            iteration: 0,
            quantity: "the right-hand side b",
        });
    }
    if !rows.dot(backend, x, x).is_finite() {
        return Err(SolveError::NonFinite {
            iteration: 0,
            quantity: "the initial guess x",
        });
    }
    if b_norm == 0.0 {
        x.fill(V::zero());
        stats.history.extend(options.record_history.then_some(0.0));
        return Ok(stats);
    }

    let identity = preconditioner.is_identity();
    let flexible = preconditioner.is_flexible();
    let CgVectors { r, q, z, p } = vectors;
    for v in [&mut *r, &mut *q, &mut *p] {
        v.grow_to(n, V::zero());
    }
    z.grow_to(if identity { 0 } else { n }, V::zero());
    let (r, q, z, p) = (&mut r[..n], &mut q[..n], &mut z[..], &mut p[..n]);

    let mut rel = true_residual(backend, &rows, a, b, x, r).as_f64() / b_norm;
    let mut best_true = rel;
    let mut best = rel;
    let mut best_iteration = 0;
    if options.record_history {
        stats.history.push(rel);
    }
    if rel <= options.tolerance {
        stats.relative_residual = rel;
        return Ok(stats);
    }
    let mut rz = restart(backend, &rows, preconditioner, r, z, identity);
    p.copy_from_slice(if identity { r } else { z });

    for iteration in 1..=options.max_iterations {
        stats.iterations = iteration;
        product(backend, a, distribution, p, q);
        let curvature = rows.dot(backend, p, q);
        if !curvature.is_finite() {
            return Err(SolveError::NonFinite {
                iteration,
                quantity: "p^T A p",
            });
        }
        if curvature <= V::zero() {
            return Err(SolveError::Breakdown {
                iteration,
                curvature: curvature.as_f64(),
            });
        }
        let alpha = rz / curvature;
        let rr = rows.sum(vector::cg_update(
            backend,
            alpha,
            &p[..o],
            &q[..o],
            &mut x[..o],
            &mut r[..o],
        ));
        rel = rr.sqrt().as_f64() / b_norm;
        if !rel.is_finite() {
            return Err(SolveError::NonFinite {
                iteration,
                quantity: "the residual",
            });
        }
        if options.record_history {
            stats.history.push(rel);
        }

        if rel <= options.tolerance {
            let true_rel = true_residual(backend, &rows, a, b, x, r).as_f64() / b_norm;
            if true_rel <= options.tolerance {
                stats.relative_residual = true_rel;
                return Ok(stats);
            }
            // The recursive residual drifted below what this precision can represent.
            if true_rel >= 0.5 * best_true {
                return Err(stagnated::<V>(iteration, true_rel, None, options));
            }
            best_true = true_rel;
            best = true_rel;
            best_iteration = iteration;
            stats.residual_replacements += 1;
            rz = restart(backend, &rows, preconditioner, r, z, identity);
            p.copy_from_slice(if identity { r } else { z });
            continue;
        }

        if rel < best {
            best = rel;
            best_iteration = iteration;
        } else if iteration - best_iteration >= options.stagnation_window {
            let window = Some(options.stagnation_window);
            return Err(stagnated::<V>(iteration, rel, window, options));
        }

        let rz_new = if identity {
            rr
        } else {
            rows.precondition(backend, preconditioner, r, z)
        };
        // Flexible: A-orthogonalise z against the last direction (q = A p).
        let beta = if flexible {
            -rows.dot(backend, z, q) / curvature
        } else {
            rz_new / rz
        };
        rz = rz_new;
        let direction = if identity { &r[..o] } else { &z[..o] };
        vector::xpay(backend, direction, beta, &mut p[..o]);
    }
    Err(SolveError::NotConverged {
        iterations: options.max_iterations,
        relative_residual: rel,
        tolerance: options.tolerance,
    })
}

/// `r . z` for a fresh residual, with `z = M^-1 r` unless the preconditioner is the identity.
fn restart<V: Real, P: Preconditioner<V> + ?Sized>(
    backend: Backend,
    rows: &Rows<'_>,
    preconditioner: &P,
    r: &mut [V],
    z: &mut [V],
    identity: bool,
) -> V {
    if identity {
        rows.dot(backend, r, r)
    } else {
        rows.precondition(backend, preconditioner, r, z)
    }
}

fn stagnated<V: Real>(
    iteration: usize,
    relative_residual: f64,
    window: Option<usize>,
    options: &SolveOptions,
) -> SolveError {
    SolveError::Stagnated {
        iteration,
        relative_residual,
        tolerance: options.tolerance,
        window,
        precision: V::NAME,
    }
}
