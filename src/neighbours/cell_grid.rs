//! A uniform cell grid over the domain. Particles are renumbered by cell with a stable
//! counting sort, so the particles of a row of cells are contiguous in memory and a query
//! scans a few contiguous ranges; the neighbours come out in ascending order.

use mps_kernels::Real;

use super::list::{distance2, NeighbourList};
use crate::scene::Aabb;

/// Skip a row of cells only if it is clearly out of reach, so that rounding in the pruning
/// can never drop a pair the exact distance test would keep.
const PRUNE_SLACK: f64 = 1.0 + 1e-4;

#[derive(Clone, Debug)]
pub struct CellGrid {
    origin: [f64; 3],
    cell_size: f64,
    dims: [usize; 3],
    /// Particles of cell `c` are `cell_start[c]..cell_start[c + 1]` after [`CellGrid::sort`].
    cell_start: Vec<u32>,
}

impl CellGrid {
    pub fn new(domain: &Aabb, cell_size: f64) -> Self {
        let dims = std::array::from_fn(|k| {
            (((domain.max[k] - domain.min[k]) / cell_size).ceil() as usize).max(1)
        });
        CellGrid {
            origin: domain.min,
            cell_size,
            dims,
            cell_start: Vec::new(),
        }
    }

    /// Cell coordinates, clamped so that points on (or rounding past) the edge stay inside.
    #[inline(always)]
    fn coords<R: Real>(&self, p: &[R; 3]) -> [usize; 3] {
        std::array::from_fn(|k| self.coord(k, p[k].as_f64()))
    }

    /// The cell coordinate along axis `k` of `x`, clamped to the grid: the saturating cast is
    /// `floor` clamped at 0, without a libm call.
    #[inline(always)]
    fn coord(&self, k: usize, x: f64) -> usize {
        (((x - self.origin[k]) / self.cell_size) as usize).min(self.dims[k] - 1)
    }

    #[inline(always)]
    fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Stable counting sort by cell of the particles `keep` accepts. Returns the new order
    /// (`order[new] = old`) and leaves the grid describing it.
    pub fn sort<R, K>(&mut self, positions: &[[R; 3]], keep: K) -> Vec<u32>
    where
        R: Real,
        K: Fn(usize) -> bool + Sync,
    {
        use rayon::prelude::*;
        let keys: Vec<u32> = positions
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                if keep(i) {
                    self.index(self.coords(p)) as u32
                } else {
                    u32::MAX
                }
            })
            .collect();
        let cells = self.dims.iter().product::<usize>();
        let mut start = vec![0u32; cells + 1];
        for &k in keys.iter().filter(|&&k| k != u32::MAX) {
            start[k as usize + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut next = start[..cells].to_vec();
        let mut order = vec![0u32; start[cells] as usize];
        for (i, &k) in keys.iter().enumerate().filter(|&(_, &k)| k != u32::MAX) {
            order[next[k as usize] as usize] = i as u32;
            next[k as usize] += 1;
        }
        self.cell_start = start;
        order
    }

    /// Rebuilds `list` with the neighbours within its radius of each particle `has_row`
    /// accepts, for positions in the order of the last [`CellGrid::sort`], and `inner` (whose
    /// radius is at most the list's) with those within its radius, in the same pass.
    pub fn fill_lists<R, H>(
        &self,
        positions: &[[R; 3]],
        has_row: H,
        list: &mut NeighbourList,
        inner: &mut NeighbourList,
    ) where
        R: Real,
        H: Fn(usize) -> bool + Sync,
    {
        assert_eq!(
            self.cell_start.last().map_or(0, |&n| n as usize),
            positions.len(),
            "the grid describes a different particle order; sort first"
        );
        let radius = list.radius();
        debug_assert!(inner.radius() <= radius);
        let reach = (radius / self.cell_size).ceil() as isize;
        let radius2 = <R as Real>::from_f64(radius * radius);
        let inner2 = <R as Real>::from_f64(inner.radius() * inner.radius());
        let prune2 = radius * radius * PRUNE_SLACK;
        list.rebuild_with_inner(inner, positions.len(), |i, out, inner_out| {
            if !has_row(i) {
                return;
            }
            let pi = &positions[i];
            let c = self.coords(pi);
            let row_start = out.len();
            // Distance from the particle to the slab of cells `cell` along axis `k`.
            let gap = |k: usize, cell: isize| {
                let lo = self.origin[k] + cell as f64 * self.cell_size;
                let x = pi[k].as_f64();
                (lo - x).max(x - (lo + self.cell_size)).max(0.0)
            };
            let x_lo = (c[0] as isize - reach).max(0) as usize;
            let x_hi = (c[0] as isize + reach).min(self.dims[0] as isize - 1) as usize;
            for cz in c[2] as isize - reach..=c[2] as isize + reach {
                if cz < 0 || cz >= self.dims[2] as isize {
                    continue;
                }
                let gz = gap(2, cz);
                for cy in c[1] as isize - reach..=c[1] as isize + reach {
                    if cy < 0 || cy >= self.dims[1] as isize {
                        continue;
                    }
                    let gy = gap(1, cy);
                    if gy * gy + gz * gz > prune2 {
                        continue;
                    }
                    let (cy, cz) = (cy as usize, cz as usize);
                    let first = self.cell_start[self.index([x_lo, cy, cz])] as usize;
                    let last = self.cell_start[self.index([x_hi, cy, cz]) + 1] as usize;
                    // Branch-free compaction: write every candidate, keep those within reach.
                    // About a quarter of the candidates are kept, a pattern no branch
                    // predictor learns.
                    let start = out.len();
                    out.resize(start + (last - first), 0);
                    let mut kept = start;
                    for (j, pj) in (first..last).zip(&positions[first..last]) {
                        out[kept] = j as u32;
                        kept += usize::from(j != i && distance2(pi, pj) < radius2);
                    }
                    out.truncate(kept);
                }
            }
            // The inner pairs, from the row just found (its positions are still in cache),
            // compacted the same way.
            let start = inner_out.len();
            inner_out.resize(start + (out.len() - row_start), 0);
            let mut kept = start;
            for &j in &out[row_start..] {
                inner_out[kept] = j;
                kept += usize::from(distance2(pi, &positions[j as usize]) < inner2);
            }
            inner_out.truncate(kept);
        });
    }

    /// A new list of radius `radius` (see [`CellGrid::fill_lists`]).
    pub fn neighbour_list<R, H>(
        &self,
        positions: &[[R; 3]],
        has_row: H,
        radius: f64,
    ) -> NeighbourList
    where
        R: Real,
        H: Fn(usize) -> bool + Sync,
    {
        let mut list = NeighbourList::new(radius);
        self.fill_lists(positions, has_row, &mut list, &mut NeighbourList::new(0.0));
        list
    }
}
