//! One level's matrix: CSR with the diagonal first in each row, refilled in place so that a
//! new setup reuses the buffers of the last one.

use rayon::prelude::*;

use crate::backend::Backend;
use crate::formats::row_kernel::{spmv_rows, RowSource};
use crate::formats::SparseMatrix;
use crate::grow::Grow;
use crate::real::{Native, Real};
use crate::solvers::SetupError;

/// Rows per parallel task of the setup loops.
pub(crate) const ROWS_PER_TASK: usize = 256;

#[derive(Debug)]
pub(crate) struct LevelMatrix<H> {
    offsets: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<H>,
}

impl<H> Default for LevelMatrix<H> {
    fn default() -> Self {
        LevelMatrix {
            offsets: vec![0],
            cols: Vec::new(),
            vals: Vec::new(),
        }
    }
}

impl<H: Real> RowSource<H> for LevelMatrix<H> {
    #[inline(always)]
    fn row(&self, i: usize) -> (&[H], Option<&[u32]>) {
        let range = self.offsets[i]..self.offsets[i + 1];
        (&self.vals[range.clone()], Some(&self.cols[range]))
    }
}

impl<H: Native> LevelMatrix<H> {
    pub(crate) fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    pub(crate) fn nnz(&self) -> usize {
        self.offsets[self.rows()]
    }

    /// Row `i`: columns and values, diagonal first.
    #[inline(always)]
    pub(crate) fn entries(&self, i: usize) -> (&[u32], &[H]) {
        let range = self.offsets[i]..self.offsets[i + 1];
        (&self.cols[range.clone()], &self.vals[range])
    }

    pub(crate) fn spmv(&self, backend: Backend, x: &[H], y: &mut [H]) {
        spmv_rows(backend, self, x, y, 0..y.len());
    }

    /// Sizes the matrix for `rows` rows whose lengths `length(row)` gives (computed in
    /// parallel), keeping the capacity of earlier setups.
    pub(crate) fn shape(&mut self, rows: usize, length: &(impl Fn(usize) -> usize + Sync)) {
        self.offsets.grow_to(rows + 1, 0);
        self.offsets[0] = 0;
        self.offsets[1..]
            .par_iter_mut()
            .with_min_len(ROWS_PER_TASK)
            .enumerate()
            .for_each(|(row, len)| *len = length(row));
        for row in 0..rows {
            self.offsets[row + 1] += self.offsets[row];
        }
        let nnz = self.offsets[rows];
        self.cols.grow_to(nnz, 0);
        self.vals.grow_to(nnz, H::zero());
    }

    /// Fills every row in parallel: `fill(row, cols, vals)` on slices of the row's length.
    pub(crate) fn fill(&mut self, fill: &(impl Fn(usize, &mut [u32], &mut [H]) + Sync)) {
        fill_block(0, &self.offsets, &mut self.cols, &mut self.vals, fill);
    }

    /// This level as a copy of `matrix`, values rounded to `H`.
    pub(crate) fn copy_from<T: Real, M: SparseMatrix<T>>(&mut self, matrix: &M) {
        self.shape(matrix.rows(), &|row| {
            matrix.copy_row::<H>(row, &mut [], &mut [])
        });
        self.fill(&|row, cols, vals| {
            matrix.copy_row(row, cols, vals);
        });
    }

    /// `sum_j |a_ij|` of every row into `out`, checking that the matrix can be SPD: finite
    /// entries and a positive diagonal.
    pub(crate) fn row_sums(&self, level: usize, out: &mut Vec<H>) -> Result<(), SetupError> {
        out.grow_to(self.rows(), H::zero());
        out.par_iter_mut()
            .with_min_len(ROWS_PER_TASK)
            .enumerate()
            .try_for_each(|(row, sum)| {
                let (_, vals) = self.entries(row);
                *sum = vals.iter().map(|v| v.abs()).sum();
                if !sum.is_finite() {
                    Err(SetupError::NonFinite { level, row })
                } else if vals[0] <= H::zero() {
                    Err(SetupError::NotPositiveDefinite { level, row })
                } else {
                    Ok(())
                }
            })
    }
}

/// Splits rows into blocks of [`ROWS_PER_TASK`] along a fixed tree and fills each block's
/// entries; no allocation, and each row is written by one task only.
fn fill_block<H: Send, F: Fn(usize, &mut [u32], &mut [H]) + Sync>(
    first: usize,
    offsets: &[usize],
    cols: &mut [u32],
    vals: &mut [H],
    fill: &F,
) {
    let rows = offsets.len() - 1;
    if rows <= ROWS_PER_TASK {
        let base = offsets[0];
        for (k, w) in offsets.windows(2).enumerate() {
            let range = w[0] - base..w[1] - base;
            fill(first + k, &mut cols[range.clone()], &mut vals[range]);
        }
        return;
    }
    let mid = rows.div_ceil(ROWS_PER_TASK) / 2 * ROWS_PER_TASK;
    let split = offsets[mid] - offsets[0];
    let (cols_left, cols_right) = cols.split_at_mut(split);
    let (vals_left, vals_right) = vals.split_at_mut(split);
    rayon::join(
        || fill_block(first, &offsets[..=mid], cols_left, vals_left, fill),
        || fill_block(first + mid, &offsets[mid..], cols_right, vals_right, fill),
    );
}
