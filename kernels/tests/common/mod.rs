//! Test matrices, a dense reference and a small Cholesky solver shared by the kernel tests.
#![allow(dead_code)]

use mps_kernels::solvers::{
    conjugate_gradient, CgVectors, Preconditioner, Setup, SolveError, SolveOptions, SolveStats,
    SolverWorkspace, WholeSystem,
};
use mps_kernels::{Backend, BuildOptions, Native, Real, SolverKind, SparseMatrix, Stored};

pub use mps_kernels::synthetic::{Rng, SyntheticMatrix as TestMatrix};

/// Dense row-major copy with values rounded to `T` and back.
pub fn dense_rounded<T: Real>(m: &TestMatrix) -> Vec<f64> {
    let n = m.rows();
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        a[i * n + i] += T::from_f64(m.diagonal[i]).as_f64();
        for &(c, v) in m.row(i) {
            a[i * n + c as usize] += T::from_f64(v).as_f64();
        }
    }
    a
}

/// Reference `y = A x` in f64 on `T`-rounded values, and `sum_j |a_ij x_j|` per row (the
/// scale against which rounding error is judged).
pub fn reference_spmv<T: Real>(m: &TestMatrix, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    (0..m.rows())
        .map(|i| {
            let d = T::from_f64(m.diagonal[i]).as_f64();
            let mut y = d * x[i];
            let mut scale = (d * x[i]).abs();
            for &(c, v) in m.row(i) {
                let v = T::from_f64(v).as_f64();
                y += v * x[c as usize];
                scale += (v * x[c as usize]).abs();
            }
            (y, scale)
        })
        .unzip()
}

pub fn random_spd(n: usize, max_row: usize, seed: u64) -> TestMatrix {
    TestMatrix::random_spd(n, max_row, seed)
}

/// The MPS-like matrix of the tests: the upper part of the box is increasingly surface.
pub fn mps_poisson(nx: usize, ny: usize, nz: usize, seed: u64) -> TestMatrix {
    TestMatrix::mps_like(nx, ny, nz, seed, |h| {
        ((h - 0.6).max(0.0) * 2.5).powi(2) * 0.9
    })
}

/// Assembles a test matrix in `M` (test matrices are always well formed).
pub fn assemble<T: Real, M: SparseMatrix<T>>(m: &TestMatrix, options: &BuildOptions) -> M {
    m.assemble(options).expect("test matrices are well formed")
}

/// Cholesky factorisation and solve of a dense SPD matrix (row-major), for reference solutions.
pub fn cholesky_solve(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        assert!(d > 0.0, "matrix is not SPD");
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    let mut y = b.to_vec();
    for i in 0..n {
        for k in 0..i {
            y[i] -= l[i * n + k] * y[k];
        }
        y[i] /= l[i * n + i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            y[i] -= l[k * n + i] * y[k];
        }
        y[i] /= l[i * n + i];
    }
    y
}

/// Runs `f` inside a rayon pool of `threads` threads.
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

/// Plain or preconditioned CG in one process with fresh vectors (the tests' shorthand for
/// [`conjugate_gradient`]).
pub fn solve<T, V, M, P>(
    backend: Backend,
    a: &M,
    b: &[V],
    x: &mut [V],
    preconditioner: &P,
    options: &SolveOptions,
) -> Result<SolveStats, SolveError>
where
    T: Stored<V>,
    V: Real,
    M: SparseMatrix<T>,
    P: Preconditioner<V> + ?Sized,
{
    let vectors = &mut CgVectors::default();
    conjugate_gradient(
        x,
        preconditioner,
        a,
        b,
        options,
        &WholeSystem,
        backend,
        vectors,
    )
}

/// A workspace's setup and solve in one process, one call (the tests' shorthand).
pub trait SetupAndSolve<V: Real> {
    #[allow(clippy::too_many_arguments)]
    fn setup_and_solve<T: Stored<V>, M: SparseMatrix<T>>(
        &mut self,
        kind: SolverKind,
        setup: Setup<'_>,
        backend: Backend,
        a: &M,
        b: &[V],
        x: &mut [V],
        options: &SolveOptions,
    ) -> Result<SolveStats, SolveError>;
}

impl<V: Real, H: Native> SetupAndSolve<V> for SolverWorkspace<V, H> {
    fn setup_and_solve<T: Stored<V>, M: SparseMatrix<T>>(
        &mut self,
        kind: SolverKind,
        setup: Setup<'_>,
        backend: Backend,
        a: &M,
        b: &[V],
        x: &mut [V],
        options: &SolveOptions,
    ) -> Result<SolveStats, SolveError> {
        self.prepare(kind, setup, a, &WholeSystem)?;
        self.solve(kind, backend, a, b, x, &WholeSystem, options)
    }
}
