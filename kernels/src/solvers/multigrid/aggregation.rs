//! Aggregates: which coarse unknown each row belongs to (piecewise-constant prolongation).
//!
//! Algebraic aggregates come from pairwise matching (Notay, "An aggregation-based algebraic
//! multigrid method", ETNA 37, 2010): each unpaired row is paired with its most strongly
//! negatively coupled unpaired neighbour, provided the coupling is at least `STRONG` times the
//! row's strongest one; rows that stay alone become singletons. Repeating the matching on the
//! Galerkin matrix of the pairs gives aggregates of up to 4, 8, ... rows. Rows with a
//! dominant diagonal (`a_ii >= DOMINANT sum_j |a_ij|`) get no coarse unknown: the smoother
//! alone handles them (splash particles, rows held mostly by the free surface).
//!
//! Matching runs independently in fixed blocks of rows (never across them), so it is parallel
//! and its result does not depend on the thread count; rows are spatially ordered, so the
//! blocks are compact slabs and the coarse rows inherit the order.

use rayon::prelude::*;

use super::level::LevelMatrix;
use crate::grow::Grow;
use crate::real::Native;
use crate::solvers::SetupError;

/// "No coarse unknown": the row is left to the smoother.
pub const NO_AGGREGATE: u32 = u32::MAX;
/// Not yet matched (internal to a matching pass).
const UNMATCHED: u32 = u32::MAX - 1;
/// A coupling is strong when `-a_ij >= STRONG max_k(-a_ik)` (Notay's beta).
const STRONG: f64 = 0.25;
/// `a_ii >= DOMINANT * sum_{j != i} |a_ij|` makes a row dominant (Notay's 5).
const DOMINANT: f64 = 5.0;
/// Rows per matching block.
const BLOCK: usize = 16_384;

/// A row -> aggregate map and, for each aggregate, its rows in ascending order.
#[derive(Debug, Default)]
pub(crate) struct Aggregates {
    of_row: Vec<u32>,
    offsets: Vec<usize>,
    members: Vec<u32>,
}

impl Aggregates {
    pub(crate) fn count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub(crate) fn of_row(&self) -> &[u32] {
        &self.of_row
    }

    #[inline(always)]
    pub(crate) fn members(&self, aggregate: usize) -> &[u32] {
        &self.members[self.offsets[aggregate]..self.offsets[aggregate + 1]]
    }

    /// Caller-given ids (any values below the row count, or [`NO_AGGREGATE`]), renumbered in
    /// order of first appearance; `renumber` is scratch.
    pub(crate) fn set_ids(
        &mut self,
        ids: &[u32],
        renumber: &mut Vec<u32>,
    ) -> Result<(), SetupError> {
        let rows = ids.len();
        renumber.clear();
        renumber.grow_to(rows, NO_AGGREGATE);
        self.of_row.grow_to(rows, NO_AGGREGATE);
        let mut count = 0;
        for (row, (&id, out)) in ids.iter().zip(&mut self.of_row).enumerate() {
            if id == NO_AGGREGATE {
                *out = NO_AGGREGATE;
                continue;
            }
            let slot = renumber
                .get_mut(id as usize)
                .ok_or(SetupError::AggregateOutOfRange { row, id, rows })?;
            if *slot == NO_AGGREGATE {
                *slot = count;
                count += 1;
            }
            *out = *slot;
        }
        self.index(count as usize);
        Ok(())
    }

    /// Rows -> aggregates of a distributed level: `of_row` holds the global aggregate of
    /// every local row (own rows and halo copies alike, [`NO_AGGREGATE`] for none), of
    /// `count` in all; the member lists hold only the first `owned` rows, so each process
    /// restricts onto its own aggregates while prolongation reaches its copies too.
    pub(crate) fn set_global(&mut self, of_row: &[u32], owned: usize, count: usize) {
        self.of_row.clear();
        self.of_row.extend_from_slice(of_row);
        self.index_rows(count, owned);
    }

    /// Member lists from `of_row` (a counting sort, rows stay ascending).
    fn index(&mut self, count: usize) {
        self.index_rows(count, self.of_row.len());
    }

    /// Member lists of the first `rows` rows only.
    fn index_rows(&mut self, count: usize, rows: usize) {
        let of_row = &self.of_row[..rows];
        self.offsets.clear();
        self.offsets.grow_to(count + 1, 0);
        for &a in of_row {
            if a != NO_AGGREGATE {
                self.offsets[a as usize + 1] += 1;
            }
        }
        for a in 0..count {
            self.offsets[a + 1] += self.offsets[a];
        }
        self.members.grow_to(self.offsets[count], 0);
        // Fill from the back, so each aggregate ends up in ascending row order.
        for (row, &a) in of_row.iter().enumerate().rev() {
            if a != NO_AGGREGATE {
                let end = &mut self.offsets[a as usize + 1];
                *end -= 1;
                self.members[*end] = row as u32;
            }
        }
        // Each end cursor moved back to its aggregate's start: shift them into place.
        self.offsets.copy_within(1.., 0);
        self.offsets[count] = self.members.len();
    }
}

impl Aggregates {
    /// One pairwise matching of the rows of `a`. With `sums` (the row sums `sum_j |a_ij|`),
    /// rows with a dominant diagonal get [`NO_AGGREGATE`]. `block_counts` is scratch.
    pub(crate) fn pair<H: Native>(
        &mut self,
        a: &LevelMatrix<H>,
        sums: Option<&[H]>,
        block_counts: &mut Vec<u32>,
    ) {
        let rows = a.rows();
        self.of_row.grow_to(rows, UNMATCHED);
        block_counts.grow_to(rows.div_ceil(BLOCK), 0);
        self.of_row
            .par_chunks_mut(BLOCK)
            .zip(block_counts.par_iter_mut())
            .enumerate()
            .for_each(|(block, (ids, count))| *count = match_block(a, sums, block * BLOCK, ids));
        let mut total = 0;
        for count in block_counts.iter_mut() {
            let n = *count;
            *count = total;
            total += n;
        }
        self.of_row
            .par_chunks_mut(BLOCK)
            .zip(block_counts.par_iter())
            .for_each(|(ids, &base)| {
                for id in ids.iter_mut().filter(|id| **id != NO_AGGREGATE) {
                    *id += base;
                }
            });
        self.index(total as usize);
    }

    /// Follows each row's aggregate to its aggregate in `next` (a matching of the aggregates).
    pub(crate) fn compose(&mut self, next: &Aggregates) {
        self.of_row.par_iter_mut().for_each(|a| {
            if *a != NO_AGGREGATE {
                *a = next.of_row[*a as usize];
            }
        });
        self.index(next.count());
    }
}

fn dominant<H: Native>(diagonal: H, sum: H) -> bool {
    diagonal.as_f64() >= DOMINANT * (sum - diagonal).as_f64()
}

/// Matches the rows `first..first + ids.len()` among themselves, in row order; returns the
/// number of aggregates, numbered from 0.
fn match_block<H: Native>(
    a: &LevelMatrix<H>,
    sums: Option<&[H]>,
    first: usize,
    ids: &mut [u32],
) -> u32 {
    let end = first + ids.len();
    for (k, id) in ids.iter_mut().enumerate() {
        let row = first + k;
        *id = match sums {
            Some(sums) if dominant(a.entries(row).1[0], sums[row]) => NO_AGGREGATE,
            _ => UNMATCHED,
        };
    }
    let mut count = 0;
    for k in 0..ids.len() {
        if ids[k] != UNMATCHED {
            continue;
        }
        let row = first + k;
        let (cols, vals) = a.entries(row);
        let mut strongest = H::zero();
        let (mut partner, mut coupling) = (None, H::zero());
        for (&col, &v) in cols[1..].iter().zip(&vals[1..]) {
            strongest = strongest.max(-v);
            let col = col as usize;
            // Rows before this one are all decided; only later ones can still be free.
            if col > row && col < end && v < coupling && ids[col - first] == UNMATCHED {
                (partner, coupling) = (Some(col - first), v);
            }
        }
        ids[k] = count;
        if let Some(j) = partner {
            if -coupling.as_f64() >= STRONG * strongest.as_f64() {
                ids[j] = count;
            }
        }
        count += 1;
    }
    count
}
