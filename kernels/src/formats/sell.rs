//! SELL-C-sigma (Kreutzer, Hager, Wellein, Fehske & Bishop, SIAM J. Sci. Comput. 2014).
//!
//! Rows are sorted by length (longest first) inside windows of sigma rows, then cut into
//! slices of C rows; each slice is stored column-major and padded only to its own longest
//! row, so one SIMD register holds slot j of C consecutive rows. Slot 0 of every row is its
//! diagonal, as in extended ELL. Sorting never moves a row out of its window, so windows
//! are independent parallel tasks writing disjoint parts of y.

use std::ops::Range;

use crate::grow::Grow;
use pulp::{Simd, WithSimd};
use rayon::prelude::*;

use super::builder::{copy_entries, unpadded, Disjoint};
use super::{BuildOptions, Format, FormatError, MemoryFootprint, RowLayout, RowWriter, SparseMatrix};
use crate::backend::Backend;
use crate::real::{Real, Stored};

/// Marker for SELL-C-sigma.
pub struct Sell;

impl Format for Sell {
    const NAME: &'static str = "sell";
    const DESCRIPTION: &'static str =
        "SELL-C-sigma: C = SIMD lanes, rows sorted in windows of sigma, diagonal first";
    type Matrix<T: Real> = SellMatrix<T>;
}

pub struct SellMatrix<T> {
    rows: usize,
    /// Slice height C.
    c: usize,
    /// Sorting window sigma, a multiple of C.
    sigma: usize,
    /// `perm[k]` is the row stored at sorted position k.
    perm: Vec<u32>,
    /// `position[row]`: where `perm` holds `row` (setups read rows by their number).
    position: Vec<u32>,
    /// Slot count of each slice (its longest row).
    widths: Vec<u32>,
    /// Start of each slice in `cols` / `vals`, plus the end.
    slice_start: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<T>,
    nnz: usize,
    /// Row buffers of the assembly, one per group of slices, kept for the next one.
    scratch: Vec<(Vec<u32>, Vec<T>)>,
}

/// Slices per task of the assembly: every group keeps its own row buffer.
const SLICES_PER_GROUP: usize = 64;

impl<T: Real> SellMatrix<T> {
    pub fn slice_height(&self) -> usize {
        self.c
    }

    pub fn sort_window(&self) -> usize {
        self.sigma
    }
}

impl<T: Real> SparseMatrix<T> for SellMatrix<T> {
    fn assemble<F>(
        layout: &RowLayout,
        options: &BuildOptions,
        fill: F,
    ) -> Result<Self, FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let mut matrix = SellMatrix {
            rows: 0,
            c: 1,
            sigma: 1,
            perm: Vec::new(),
            position: Vec::new(),
            widths: Vec::new(),
            slice_start: Vec::new(),
            cols: Vec::new(),
            vals: Vec::new(),
            nnz: 0,
            scratch: Vec::new(),
        };
        matrix.reassemble(layout, options, fill)?;
        Ok(matrix)
    }

    fn reassemble<F>(
        &mut self,
        layout: &RowLayout,
        options: &BuildOptions,
        fill: F,
    ) -> Result<(), FormatError>
    where
        F: Fn(usize, &mut RowWriter<'_, T>) + Sync,
    {
        let rows = layout.rows();
        let c = options.slice_height.max(1);
        let sigma = options.sort_window.max(c).div_ceil(c) * c;
        (self.rows, self.c, self.sigma) = (rows, c, sigma);

        // Longest rows first inside each window; ties keep row order (the sort key is
        // unique, so the unstable sort has one answer and needs no buffer).
        self.perm.clear();
        self.perm.reserve_for(rows);
        self.perm.par_extend((0..rows as u32).into_par_iter());
        self.perm.par_chunks_mut(sigma).for_each(|window| {
            window.sort_unstable_by_key(|&r| (std::cmp::Reverse(layout.capacity(r as usize)), r));
        });

        self.position.clear();
        self.position.grow_to(rows, 0);
        let position = Disjoint::new(&mut self.position);
        self.perm.par_iter().enumerate().for_each(|(k, &row)| {
            // SAFETY: `perm` is a permutation, so every row's slot is written once.
            unsafe { position.range(row as usize..row as usize + 1)[0] = k as u32 };
        });
        let slices = rows.div_ceil(c);
        let perm = &self.perm;
        self.widths.clear();
        self.widths.reserve_for(slices);
        self.widths.par_extend((0..slices).into_par_iter().map(|s| {
            perm[s * c..((s + 1) * c).min(rows)]
                .iter()
                .map(|&r| layout.capacity(r as usize) as u32)
                .max()
                .unwrap_or(1)
        }));
        self.slice_start.clear();
        self.slice_start.push(0usize);
        let mut total = 0;
        for &w in &self.widths {
            total += c * w as usize;
            self.slice_start.push(total);
        }
        if rows > u32::MAX as usize || total > isize::MAX as usize / 8 {
            return Err(FormatError::IndexOverflow {
                format: Sell::NAME,
                entries: total,
            });
        }
        self.cols.clear();
        self.cols.grow_to(total, 0);
        self.vals.clear();
        self.vals.grow_to(total, T::zero());

        let groups = slices.div_ceil(SLICES_PER_GROUP);
        let capacity = layout.max_capacity();
        if self.scratch.len() < groups {
            self.scratch.resize_with(groups, Default::default);
        }
        let (cols, vals) = (Disjoint::new(&mut self.cols), Disjoint::new(&mut self.vals));
        let slice_start = &self.slice_start;
        self.nnz = self.scratch[..groups]
            .par_iter_mut()
            .enumerate()
            .map(|(g, (row_cols, row_vals))| {
                row_cols.resize(capacity, 0);
                row_vals.resize(capacity, T::zero());
                let mut nnz = 0;
                for s in g * SLICES_PER_GROUP..((g + 1) * SLICES_PER_GROUP).min(slices) {
                    let range = slice_start[s]..slice_start[s + 1];
                    // SAFETY: slices occupy disjoint ranges and each is filled by one task.
                    let (slice_cols, slice_vals) =
                        unsafe { (cols.range(range.clone()), vals.range(range)) };
                    let first = s * c;
                    let in_slice = (rows - first).min(c);
                    let width = slice_cols.len() / c;
                    for r in 0..c {
                        // Rows past the end pad the last slice; they address row `first`.
                        let row = perm[first + r.min(in_slice - 1)] as usize;
                        let len = if r < in_slice {
                            let cap = layout.capacity(row);
                            let mut writer =
                                RowWriter::new(row, &mut row_cols[..cap], &mut row_vals[..cap]);
                            fill(row, &mut writer);
                            writer.finish(rows)?
                        } else {
                            0
                        };
                        nnz += len;
                        for j in 0..width {
                            let (col, val) = if j < len {
                                (row_cols[j], row_vals[j])
                            } else {
                                (row as u32, T::zero())
                            };
                            slice_cols[j * c + r] = col;
                            slice_vals[j * c + r] = val;
                        }
                    }
                }
                Ok(nnz)
            })
            .try_reduce(|| 0, |a, b| Ok(a + b))?;
        Ok(())
    }

    fn rows(&self) -> usize {
        self.rows
    }

    fn nnz(&self) -> usize {
        self.nnz
    }

    fn memory(&self) -> MemoryFootprint {
        let entry = core::mem::size_of::<T>() + 4;
        MemoryFootprint {
            values: self.vals.len() * core::mem::size_of::<T>(),
            indices: self.cols.len() * 4
                + self.perm.len() * 8
                + self.widths.len() * 4
                + self.slice_start.len() * core::mem::size_of::<usize>(),
            padding: (self.vals.len() - self.nnz) * entry,
        }
    }

    fn diagonal_entry(&self, row: usize) -> T {
        let k = self.position[row] as usize;
        self.vals[self.slice_start[k / self.c] + k % self.c]
    }

    fn copy_row<U: Real>(&self, row: usize, cols: &mut [u32], vals: &mut [U]) -> usize {
        let Some(&k) = self.position.get(row) else {
            return 0;
        };
        let k = k as usize;
        let (slice, lane) = (k / self.c, k % self.c);
        let at = |j: usize| self.slice_start[slice] + j * self.c + lane;
        let slots = (0..self.widths[slice] as usize).map(|j| (self.cols[at(j)], self.vals[at(j)]));
        copy_entries(unpadded(row, self.vals[at(0)], slots), cols, vals)
    }

    fn spmv_range<V: Real>(&self, backend: Backend, x: &[V], y: &mut [V], rows: Range<usize>)
    where
        T: Stored<V>,
    {
        assert!(
            x.len() == self.rows && y.len() == self.rows,
            "spmv: x or y has the wrong length"
        );
        // A sorting window's rows are computed together: ranges start at windows.
        assert!(
            rows.start % self.sigma == 0
                && (rows.end % self.sigma == 0 || rows.end == self.rows)
                && rows.end <= self.rows,
            "spmv: rows {rows:?} do not start and end at sorting windows"
        );
        let first_window = rows.start / self.sigma;
        y[rows]
            .par_chunks_mut(self.sigma)
            .enumerate()
            .for_each(|(window, y)| {
                backend.run(SellWindow {
                    matrix: self,
                    first_slice: (first_window + window) * self.sigma / self.c,
                    x,
                    y,
                })
            });
    }

    fn range_start(&self, row: usize) -> usize {
        row.min(self.rows) / self.sigma * self.sigma
    }
}

/// One sorting window: its slices write only to this window's rows.
struct SellWindow<'a, T, V> {
    matrix: &'a SellMatrix<T>,
    first_slice: usize,
    x: &'a [V],
    y: &'a mut [V],
}

impl<T: Stored<V>, V: Real> WithSimd for SellWindow<'_, T, V> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let m = self.matrix;
        let c = m.c;
        let lanes = V::lanes::<S>();
        let window_first_row = self.first_slice * c;
        let slices = self.y.len().div_ceil(c);
        for s in self.first_slice..self.first_slice + slices {
            let base = m.slice_start[s];
            let width = m.widths[s] as usize;
            let first = s * c;
            let in_slice = (m.rows - first).min(c);
            let targets = &m.perm[first..first + in_slice];
            if c % lanes == 0 {
                for group in (0..c).step_by(lanes) {
                    let mut acc = V::splat(simd, V::zero());
                    for j in 0..width {
                        let at = base + j * c + group;
                        let a = T::load_widened(simd, &m.vals[at..]);
                        // SAFETY: every stored column is < rows == x.len() (checked above).
                        let xs = unsafe { V::gather(simd, self.x, &m.cols[at..at + lanes]) };
                        acc = V::vfma(simd, a, xs, acc);
                    }
                    let results: &[V] = bytemuck::cast_slice(core::slice::from_ref(&acc));
                    for (lane, &value) in results.iter().enumerate() {
                        if let Some(&row) = targets.get(group + lane) {
                            self.y[row as usize - window_first_row] = value;
                        }
                    }
                }
            } else {
                // Slices narrower than this backend's registers: one row at a time.
                for (r, &row) in targets.iter().enumerate() {
                    let mut sum = V::zero();
                    for j in 0..width {
                        let at = base + j * c + r;
                        sum += m.vals[at].widen() * self.x[m.cols[at] as usize];
                    }
                    self.y[row as usize - window_first_row] = sum;
                }
            }
        }
    }
}
