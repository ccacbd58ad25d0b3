//! The SpMV benchmark's configurations, written once for both of its drivers: `cargo bench
//! -p mps-kernels --bench spmv` (criterion) and `mps bench spmv` (the results page). Every
//! registered format x available backend x precision on a matrix, the dense format left out
//! past [`MAX_DENSE_BYTES`]; and the STREAM triad that gives the machine's bandwidth beside
//! them. A new format or backend is picked up here, by both.

use std::hint::black_box;

use rayon::prelude::*;

use crate::backend::Backend;
use crate::formats::{
    visit_all, BuildOptions, Format, FormatVisitor, MemoryFootprint, SparseMatrix,
};
use crate::real::{Real, Stored};
use crate::synthetic::SyntheticMatrix;

/// Dense storage larger than this is not benchmarked (the dense 31 k x 31 k matrix is
/// 7.7 GB).
pub const MAX_DENSE_BYTES: u128 = 1 << 30;

/// One configuration, assembled: its names, its storage, and one SpMV `y = A x` to time.
pub struct SpmvCase<'a> {
    pub format: &'static str,
    pub backend: Backend,
    /// `f64`, `f32` or `mixed` (f32 values, f64 vectors).
    pub precision: &'static str,
    pub memory: MemoryFootprint,
    /// Bytes one SpMV must move at least: the matrix, x once and y once.
    pub traffic_bytes: usize,
    pub spmv: &'a mut (dyn FnMut() + Send),
}

/// Calls `measure` with every configuration of `matrix`, one at a time.
pub fn for_each_spmv_case(matrix: &SyntheticMatrix, measure: &mut dyn FnMut(SpmvCase<'_>)) {
    visit_all(&mut Cases { matrix, measure });
}

struct Cases<'a> {
    matrix: &'a SyntheticMatrix,
    measure: &'a mut dyn FnMut(SpmvCase<'_>),
}

impl Cases<'_> {
    fn run<F: Format, T: Stored<V>, V: Real>(&mut self, precision: &'static str) {
        let m = self.matrix;
        let dense_bytes = (m.rows() as u128).pow(2) * core::mem::size_of::<T>() as u128;
        if F::NAME == "dense" && dense_bytes > MAX_DENSE_BYTES {
            return;
        }
        let x: Vec<V> = (0..m.rows())
            .map(|i| V::from_f64(1.0 + (i % 7) as f64 * 0.1))
            .collect();
        let mut y = vec![V::zero(); m.rows()];
        for backend in Backend::available() {
            let Ok(matrix) =
                m.assemble::<T, F::Matrix<T>>(&BuildOptions::for_backend::<V>(backend))
            else {
                continue;
            };
            let memory = matrix.memory();
            let traffic_bytes = memory.total() + 2 * m.rows() * core::mem::size_of::<V>();
            (self.measure)(SpmvCase {
                format: F::NAME,
                backend,
                precision,
                memory,
                traffic_bytes,
                spmv: &mut || matrix.spmv(backend, black_box(&x), &mut y),
            });
        }
    }
}

impl FormatVisitor for Cases<'_> {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        self.run::<F, f64, f64>("f64");
        self.run::<F, f32, f32>("f32");
        self.run::<F, f32, f64>("mixed");
    }
}

/// The STREAM triad `a = b + 3 c` in parallel chunks; STREAM counts 24 bytes an element.
pub fn stream_triad(a: &mut [f64], b: &[f64], c: &[f64]) {
    a.par_chunks_mut(1 << 14)
        .zip(b.par_chunks(1 << 14).zip(c.par_chunks(1 << 14)))
        .for_each(|(a, (b, c))| {
            for i in 0..a.len() {
                a[i] = b[i] + 3.0 * c[i];
            }
        })
}
