//! Standard ELL (as in the textbook code): left-packed rows of the longest row's width, the
//! diagonal kept at its column-ordered place, and an index array saying where it sits.
//! Also the row-major storage that extended ELL shares.

use std::ops::Range;

use crate::grow::Grow;
use rayon::prelude::*;

use super::builder::{copy_entries, fill_rows, unpadded};
use super::row_kernel::{spmv_rows, RowSource};
use super::{BuildOptions, Format, FormatError, MemoryFootprint, RowLayout, RowWriter, SparseMatrix};
use crate::backend::Backend;
use crate::real::{Real, Stored};

/// N rows x `width` slots, row-major, padded with zeros addressing the row's own column.
pub struct EllStorage<T> {
    pub(crate) rows: usize,
    pub(crate) width: usize,
    pub(crate) cols: Vec<u32>,
    pub(crate) vals: Vec<T>,
    pub(crate) lengths: Vec<u32>,
}

impl<T: Real> EllStorage<T> {
    /// Fills every row with its diagonal in slot 0.
    pub(crate) fn assemble<F>(layout: &RowLayout, fill: &F) -> Result<Self, FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let mut storage = EllStorage {
            rows: 0,
            width: 0,
            cols: Vec::new(),
            vals: Vec::new(),
            lengths: Vec::new(),
        };
        storage.refill(layout, fill)?;
        Ok(storage)
    }

    /// [`EllStorage::assemble`] into these buffers.
    pub(crate) fn refill<F>(&mut self, layout: &RowLayout, fill: &F) -> Result<(), FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let rows = layout.rows();
        let width = layout.max_capacity();
        self.rows = rows;
        self.width = width;
        self.cols.clear();
        self.cols.grow_to(rows * width, 0);
        self.vals.clear();
        self.vals.grow_to(rows * width, T::zero());
        let slots = |row: usize| row * width..(row + 1) * width;
        fill_rows(rows, slots, &mut self.cols, &mut self.vals, &mut self.lengths, fill)?;
        // Every row may use the full width here; hold rows to their stated capacity so that
        // all formats accept exactly the same input.
        let lengths = &self.lengths;
        match (0..rows)
            .into_par_iter()
            .find_first(|&r| lengths[r] as usize > layout.capacity(r))
        {
            Some(row) => Err(FormatError::RowOverflow {
                row,
                capacity: layout.capacity(row),
            }),
            None => Ok(()),
        }
    }

    /// `SparseMatrix::copy_row` for a row whose diagonal sits in slot `diagonal_slot`.
    pub(crate) fn copy_row<U: Real>(
        &self,
        row: usize,
        diagonal_slot: usize,
        cols: &mut [u32],
        vals: &mut [U],
    ) -> usize {
        let range = row * self.width..(row + 1) * self.width;
        let (c, v) = (&self.cols[range.clone()], &self.vals[range]);
        let slots = c.iter().copied().zip(v.iter().copied());
        copy_entries(unpadded(row, v[diagonal_slot], slots), cols, vals)
    }

    pub(crate) fn nnz(&self) -> usize {
        self.lengths.iter().map(|&l| l as usize).sum()
    }

    pub(crate) fn memory(&self, extra_index_bytes: usize) -> MemoryFootprint {
        let slots = self.rows * self.width;
        MemoryFootprint {
            values: slots * core::mem::size_of::<T>(),
            indices: slots * 4 + extra_index_bytes,
            padding: (slots - self.nnz()) * (core::mem::size_of::<T>() + 4),
        }
    }
}

impl<T: Real> RowSource<T> for EllStorage<T> {
    #[inline(always)]
    fn row(&self, i: usize) -> (&[T], Option<&[u32]>) {
        let range = i * self.width..(i + 1) * self.width;
        (&self.vals[range.clone()], Some(&self.cols[range]))
    }
}

/// Marker for standard ELL.
pub struct Ell;

impl Format for Ell {
    const NAME: &'static str = "ell";
    const DESCRIPTION: &'static str =
        "ELL, width of the longest row, diagonal in column order + diagonal-index array";
    type Matrix<T: Real> = EllMatrix<T>;
}

pub struct EllMatrix<T> {
    storage: EllStorage<T>,
    diagonal_index: Vec<u32>,
}

impl<T: Real> EllMatrix<T> {
    /// Moves each diagonal from slot 0 to before the first larger column, as a textbook
    /// assembly that writes entries in column order would leave it, and records its place.
    fn place_diagonals(&mut self) {
        let storage = &mut self.storage;
        let width = storage.width.max(1);
        let lengths = &storage.lengths;
        self.diagonal_index.clear();
        self.diagonal_index.reserve_for(storage.rows);
        self.diagonal_index.par_extend(
            storage
                .cols
                .par_chunks_mut(width)
                .zip(storage.vals.par_chunks_mut(width))
                .enumerate()
                .map(|(row, (cols, vals))| {
                    let len = lengths[row] as usize;
                    let place = cols[1..len]
                        .iter()
                        .position(|&c| c as usize > row)
                        .unwrap_or(len - 1);
                    cols[..=place].rotate_left(1);
                    vals[..=place].rotate_left(1);
                    place as u32
                }),
        );
    }
}

impl<T: Real> SparseMatrix<T> for EllMatrix<T> {
    fn assemble<F>(layout: &RowLayout, _: &BuildOptions, fill: F) -> Result<Self, FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let mut matrix = EllMatrix {
            storage: EllStorage::assemble(layout, &fill)?,
            diagonal_index: Vec::new(),
        };
        matrix.place_diagonals();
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
        self.storage.refill(layout, &fill)?;
        self.place_diagonals();
        Ok(())
    }

    fn rows(&self) -> usize {
        self.storage.rows
    }

    fn nnz(&self) -> usize {
        self.storage.nnz()
    }

    fn memory(&self) -> MemoryFootprint {
        self.storage.memory(self.diagonal_index.len() * 4)
    }

    fn diagonal_entry(&self, row: usize) -> T {
        self.storage.vals[row * self.storage.width + self.diagonal_index[row] as usize]
    }

    fn copy_row<U: Real>(&self, row: usize, cols: &mut [u32], vals: &mut [U]) -> usize {
        self.storage
            .copy_row(row, self.diagonal_index[row] as usize, cols, vals)
    }

    fn spmv_range<V: Real>(&self, backend: Backend, x: &[V], y: &mut [V], rows: Range<usize>)
    where
        T: Stored<V>,
    {
        assert_eq!(y.len(), self.rows(), "spmv: y has the wrong length");
        spmv_rows(backend, &self.storage, x, y, rows);
    }
}
