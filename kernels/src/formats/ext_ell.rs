//! Extended ELL (Saito & Yoshida): ELL whose diagonal is always slot 0 of its row, so there is
//! no diagonal-index array (N x 4 bytes saved) and the assembly never searches for it.

use std::ops::Range;

use super::ell::EllStorage;
use super::{BuildOptions, Format, FormatError, MemoryFootprint, RowLayout, RowWriter, SparseMatrix};
use super::row_kernel::spmv_rows;
use crate::backend::Backend;
use crate::real::{Real, Stored};

/// Marker for extended ELL.
pub struct ExtEll;

impl Format for ExtEll {
    const NAME: &'static str = "ext-ell";
    const DESCRIPTION: &'static str = "extended ELL: diagonal always in slot 0, no index array";
    type Matrix<T: Real> = ExtEllMatrix<T>;
}

pub struct ExtEllMatrix<T> {
    storage: EllStorage<T>,
}

impl<T: Real> SparseMatrix<T> for ExtEllMatrix<T> {
    fn assemble<F>(layout: &RowLayout, _: &BuildOptions, fill: F) -> Result<Self, FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        Ok(ExtEllMatrix {
            storage: EllStorage::assemble(layout, &fill)?,
        })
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
        self.storage.refill(layout, &fill)
    }

    fn rows(&self) -> usize {
        self.storage.rows
    }

    fn nnz(&self) -> usize {
        self.storage.nnz()
    }

    fn memory(&self) -> MemoryFootprint {
        self.storage.memory(0)
    }

    fn diagonal_entry(&self, row: usize) -> T {
        self.storage.vals[row * self.storage.width]
    }

    fn copy_row<U: Real>(&self, row: usize, cols: &mut [u32], vals: &mut [U]) -> usize {
        self.storage.copy_row(row, 0, cols, vals)
    }

    fn spmv_range<V: Real>(&self, backend: Backend, x: &[V], y: &mut [V], rows: Range<usize>)
    where
        T: Stored<V>,
    {
        assert_eq!(y.len(), self.rows(), "spmv: y has the wrong length");
        spmv_rows(backend, &self.storage, x, y, rows);
    }
}
