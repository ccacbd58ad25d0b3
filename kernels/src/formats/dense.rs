//! Dense N x N storage: the paper's baseline. Refuses sizes that would not fit in memory.

use std::ops::Range;

use rayon::prelude::*;

use super::builder::{copy_entries, unpadded, Scratch};
use super::row_kernel::{spmv_rows, RowSource};
use super::{BuildOptions, Format, FormatError, MemoryFootprint, RowLayout, RowWriter, SparseMatrix};
use crate::backend::Backend;
use crate::memory::available_memory_bytes;
use crate::real::{Real, Stored};

/// Marker for the dense format.
pub struct Dense;

impl Format for Dense {
    const NAME: &'static str = "dense";
    const DESCRIPTION: &'static str = "dense N x N row-major (the paper's baseline)";
    type Matrix<T: Real> = DenseMatrix<T>;
}

pub struct DenseMatrix<T> {
    n: usize,
    values: Vec<T>,
    nnz: usize,
}

impl<T: Real> RowSource<T> for DenseMatrix<T> {
    #[inline(always)]
    fn row(&self, i: usize) -> (&[T], Option<&[u32]>) {
        (&self.values[i * self.n..(i + 1) * self.n], None)
    }
}

impl<T: Real> SparseMatrix<T> for DenseMatrix<T> {
    fn assemble<F>(layout: &RowLayout, _: &BuildOptions, fill: F) -> Result<Self, FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let n = layout.rows();
        let bytes = (n as u128) * (n as u128) * (core::mem::size_of::<T>() as u128);
        let available = available_memory_bytes();
        if bytes > available * 9 / 10 {
            return Err(FormatError::TooLarge {
                format: Dense::NAME,
                rows: n,
                bytes,
                available,
            });
        }
        let mut values = vec![T::zero(); n * n];
        let nnz = values
            .par_chunks_mut(n.max(1))
            .enumerate()
            .map_init(
                || Scratch::new(layout),
                |scratch, (row, dense_row)| {
                    let (cols, vals) = scratch.fill(layout, row, &fill)?;
                    for (&c, &v) in cols.iter().zip(vals) {
                        dense_row[c as usize] += v;
                    }
                    Ok(cols.len())
                },
            )
            .try_reduce(|| 0, |a, b| Ok(a + b))?;
        Ok(DenseMatrix { n, values, nnz })
    }

    fn rows(&self) -> usize {
        self.n
    }

    fn nnz(&self) -> usize {
        self.nnz
    }

    fn memory(&self) -> MemoryFootprint {
        let values = self.values.len() * core::mem::size_of::<T>();
        MemoryFootprint {
            values,
            indices: 0,
            padding: (self.values.len() - self.nnz) * core::mem::size_of::<T>(),
        }
    }

    fn diagonal_entry(&self, row: usize) -> T {
        self.values[row * self.n + row]
    }

    fn copy_row<U: Real>(&self, row: usize, cols: &mut [u32], vals: &mut [U]) -> usize {
        let values = &self.values[row * self.n..(row + 1) * self.n];
        let slots = (0..self.n as u32)
            .zip(values.iter().copied())
            .filter(|&(_, v)| v != T::zero());
        copy_entries(unpadded(row, values[row], slots), cols, vals)
    }

    fn spmv_range<V: Real>(&self, backend: Backend, x: &[V], y: &mut [V], rows: Range<usize>)
    where
        T: Stored<V>,
    {
        assert_eq!(y.len(), self.n, "spmv: y has the wrong length");
        spmv_rows(backend, self, x, y, rows);
    }
}
