//! Variable-length rows (CSR-like) built in parallel and rebuilt in place every step.
//!
//! Rows are grouped in fixed blocks of [`ROWS_PER_BLOCK`]; each block owns its offsets and
//! entries and is filled by one task, in row order, so the result is the same for any
//! thread count. Blocks keep their buffers between rebuilds: after the first steps a rebuild
//! allocates nothing, and nothing is copied into one big array.

use rayon::prelude::*;

/// Rows per block (a power of two, so that locating a row is a shift and a mask).
const ROWS_PER_BLOCK: usize = 256;

#[derive(Clone, Debug, Default, PartialEq)]
struct Block<E, X> {
    /// `offsets[k]..offsets[k + 1]` are the entries of the block's row `k`.
    offsets: Vec<u32>,
    entries: Vec<E>,
    data: Vec<X>,
}

/// Rows of entries `E`, with one datum `X` per row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChunkedRows<E, X> {
    rows: usize,
    blocks: Vec<Block<E, X>>,
}

impl<E, X> ChunkedRows<E, X>
where
    E: Send + Sync,
    X: Send + Sync,
{
    /// Refills rows `0..rows`: `fill(i, out)` appends the entries of row `i` and returns its
    /// datum.
    pub fn rebuild<F>(&mut self, rows: usize, fill: F)
    where
        F: Fn(usize, &mut Vec<E>) -> X + Sync,
    {
        self.rows = rows;
        let blocks = rows.div_ceil(ROWS_PER_BLOCK);
        self.blocks.truncate(blocks);
        self.blocks.resize_with(blocks, || Block {
            offsets: Vec::new(),
            entries: Vec::new(),
            data: Vec::new(),
        });
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| {
                block.offsets.clear();
                block.entries.clear();
                block.data.clear();
                block.offsets.push(0);
                for i in b * ROWS_PER_BLOCK..((b + 1) * ROWS_PER_BLOCK).min(rows) {
                    let datum = fill(i, &mut block.entries);
                    block.data.push(datum);
                    block.offsets.push(block.entries.len() as u32);
                }
            });
    }

    pub fn len(&self) -> usize {
        self.rows
    }

    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    #[inline(always)]
    pub fn row(&self, i: usize) -> &[E] {
        let block = &self.blocks[i / ROWS_PER_BLOCK];
        let k = i % ROWS_PER_BLOCK;
        &block.entries[block.offsets[k] as usize..block.offsets[k + 1] as usize]
    }

    #[inline(always)]
    pub fn datum(&self, i: usize) -> &X {
        &self.blocks[i / ROWS_PER_BLOCK].data[i % ROWS_PER_BLOCK]
    }

    /// Entries in all rows.
    pub fn entries(&self) -> usize {
        self.blocks.iter().map(|b| b.entries.len()).sum()
    }

    /// Row lengths, in row order.
    pub fn lengths(&self) -> impl Iterator<Item = usize> + '_ {
        self.blocks
            .iter()
            .flat_map(|b| b.offsets.windows(2).map(|w| (w[1] - w[0]) as usize))
    }
}
