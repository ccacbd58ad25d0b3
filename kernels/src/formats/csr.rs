//! Compressed sparse rows, each row stored diagonal first (so the diagonal needs no search).

use std::ops::Range;

use crate::grow::Grow;
use rayon::prelude::*;

use super::builder::{copy_entries, fill_rows, unpadded};
use super::row_kernel::{spmv_rows, RowSource};
use super::{BuildOptions, Format, FormatError, MemoryFootprint, RowLayout, RowWriter, SparseMatrix};
use crate::backend::Backend;
use crate::real::{Real, Stored};

/// Marker for the CSR format.
pub struct Csr;

impl Format for Csr {
    const NAME: &'static str = "csr";
    const DESCRIPTION: &'static str = "compressed sparse rows, diagonal first in each row";
    type Matrix<T: Real> = CsrMatrix<T>;
}

pub struct CsrMatrix<T> {
    offsets: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<T>,
    /// Entries written per row (the rest of its slots is padding).
    lengths: Vec<u32>,
    nnz: usize,
}

impl<T: Real> RowSource<T> for CsrMatrix<T> {
    #[inline(always)]
    fn row(&self, i: usize) -> (&[T], Option<&[u32]>) {
        let range = self.offsets[i]..self.offsets[i + 1];
        (&self.vals[range.clone()], Some(&self.cols[range]))
    }
}

impl<T: Real> SparseMatrix<T> for CsrMatrix<T> {
    fn assemble<F>(layout: &RowLayout, options: &BuildOptions, fill: F) -> Result<Self, FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let mut matrix = CsrMatrix {
            offsets: Vec::new(),
            cols: Vec::new(),
            vals: Vec::new(),
            lengths: Vec::new(),
            nnz: 0,
        };
        matrix.reassemble(layout, options, fill)?;
        Ok(matrix)
    }

    fn reassemble<F>(
        &mut self,
        layout: &RowLayout,
        _: &BuildOptions,
        fill: F,
    ) -> Result<(), FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        self.offsets.clear();
        self.offsets.push(0);
        let mut total = 0;
        for &c in layout.capacities() {
            total += c as usize;
            self.offsets.push(total);
        }
        self.cols.clear();
        self.cols.grow_to(total, 0);
        self.vals.clear();
        self.vals.grow_to(total, T::zero());
        let offsets = &self.offsets;
        let slots = |row: usize| offsets[row]..offsets[row + 1];
        fill_rows(
            layout.rows(),
            slots,
            &mut self.cols,
            &mut self.vals,
            &mut self.lengths,
            &fill,
        )?;
        self.nnz = self.lengths.par_iter().map(|&l| l as usize).sum();
        Ok(())
    }

    fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    fn nnz(&self) -> usize {
        self.nnz
    }

    fn memory(&self) -> MemoryFootprint {
        let entry = core::mem::size_of::<T>() + 4;
        MemoryFootprint {
            values: self.vals.len() * core::mem::size_of::<T>(),
            indices: self.cols.len() * 4 + self.offsets.len() * core::mem::size_of::<usize>(),
            padding: (self.vals.len() - self.nnz) * entry,
        }
    }

    fn diagonal_entry(&self, row: usize) -> T {
        self.vals[self.offsets[row]]
    }

    fn copy_row<U: Real>(&self, row: usize, cols: &mut [u32], vals: &mut [U]) -> usize {
        let (v, c) = self.row(row);
        let slots = c.unwrap_or_default().iter().copied().zip(v.iter().copied());
        copy_entries(unpadded(row, v[0], slots), cols, vals)
    }

    fn spmv_range<V: Real>(&self, backend: Backend, x: &[V], y: &mut [V], rows: Range<usize>)
    where
        T: Stored<V>,
    {
        assert_eq!(y.len(), self.rows(), "spmv: y has the wrong length");
        spmv_rows(backend, self, x, y, rows);
    }
}
