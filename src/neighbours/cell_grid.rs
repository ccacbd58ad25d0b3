//! A uniform cell grid over the domain. Particles are renumbered by cell with a stable
//! counting sort, so the particles of a row of cells are contiguous in memory and a query
//! scans a few contiguous ranges; the neighbours come out in ascending order.

use mps_kernels::select::{select_within_on, Coordinates, Sphere};
use mps_kernels::{Backend, Real, Simd, WithSimd};
use rayon::prelude::*;

use super::list::NeighbourList;
use crate::scene::Aabb;

/// Skip a row of cells only if it is clearly out of reach, so that rounding in the pruning
/// can never drop a pair the exact distance test would keep.
pub(crate) const PRUNE_SLACK: f64 = 1.0 + 1e-4;

/// Distance along one axis from `x` to the slab `[lo, lo + size)` of a cell (0 inside it):
/// a lower bound of the distance along that axis to anything in the cell.
#[inline(always)]
pub(crate) fn slab_gap(x: f64, lo: f64, size: f64) -> f64 {
    (lo - x).max(x - (lo + size)).max(0.0)
}

/// The list may hold pairs up to this fraction of its radius beyond it (f32 distances decide
/// which candidates it keeps); it always holds every pair within its radius, and every
/// stage tests the distance itself.
pub const LIST_TOLERANCE: f64 = 1e-4;

/// The squared distance an f32 test of coordinates within `extent` of their origin accepts:
/// wide enough that rounding never drops a pair within `radius` ([`LIST_TOLERANCE`] of it
/// beyond). A coordinate is off by at most half an f32 ulp of the extent, a difference by
/// twice that plus its own rounding: far below the tolerance at any spacing a run can hold
/// in memory.
pub(crate) fn f32_limit2(radius: f64, extent: f64) -> f32 {
    let error = 4.0 * f64::from(f32::EPSILON) * extent;
    let limit = radius * (1.0 + LIST_TOLERANCE).max(1.0 + 8.0 * error / radius);
    (limit * limit) as f32
}

/// Rows of cells a list query gathers before it compacts their candidates: (2 reach + 1)^2
/// at [`super::CELLS_PER_RADIUS`] cells per radius (reach 2); a finer grid compacts in turns.
const MAX_ROWS: usize = 25;

/// Key of a particle the sort leaves out.
const NO_CELL: u32 = u32::MAX;

#[derive(Clone, Debug)]
pub struct CellGrid {
    origin: [f64; 3],
    cell_size: f64,
    dims: [usize; 3],
    /// Particles of cell `c` are `cell_start[c]..cell_start[c + 1]` after [`CellGrid::sort`].
    cell_start: Vec<u32>,
    /// Scratch of the sort and of [`CellGrid::near`], kept between rebuilds.
    keys: Vec<u32>,
    counts: Vec<u32>,
    order: Vec<u32>,
    has_source: Vec<bool>,
    near_cell: Vec<bool>,
    /// The f32 coordinates [`CellGrid::fill_list`] tests, kept between rebuilds.
    coordinates: [Vec<f32>; 3],
    /// The instruction set of the list's candidate test.
    backend: Backend,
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
            keys: Vec::new(),
            counts: Vec::new(),
            order: Vec::new(),
            has_source: Vec::new(),
            near_cell: Vec::new(),
            coordinates: Default::default(),
            backend: Backend::detect(),
        }
    }

    /// The grid with its candidate test on `backend` (the widest this CPU has by default).
    pub fn with_backend(self, backend: Backend) -> Self {
        CellGrid { backend, ..self }
    }

    fn cells(&self) -> usize {
        self.dims.iter().product()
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

    /// Stable counting sort by cell of the particles `keep` accepts, in parallel: each chunk
    /// of particles counts its cells, the counts are prefix-summed in (cell, chunk) order and
    /// every chunk scatters its particles. A stable sort has one answer, so the order does not
    /// depend on the number of chunks or threads. Returns the new order (`order[new] = old`)
    /// and leaves the grid describing it.
    pub fn sort<R, K>(&mut self, positions: &[[R; 3]], keep: K) -> &[u32]
    where
        R: Real,
        K: Fn(usize) -> bool + Sync,
    {
        let cells = self.cells();
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.par_extend(positions.par_iter().enumerate().map(|(i, p)| {
            if keep(i) {
                self.index(self.coords(p)) as u32
            } else {
                NO_CELL
            }
        }));
        // Few chunks: each holds a count per cell.
        let chunks = rayon::current_num_threads()
            .min(keys.len() / 16_384)
            .clamp(1, 8);
        let chunk_len = keys.len().div_ceil(chunks).max(1);
        let mut counts = std::mem::take(&mut self.counts);
        counts.clear();
        counts.resize(chunks * cells, 0);
        counts
            .par_chunks_mut(cells)
            .zip(keys.par_chunks(chunk_len))
            .for_each(|(count, keys)| {
                for &k in keys.iter().filter(|&&k| k != NO_CELL) {
                    count[k as usize] += 1;
                }
            });
        // Exclusive prefix over (cell, chunk): counts[t][c] becomes where chunk t's first
        // particle of cell c goes.
        let mut start = std::mem::take(&mut self.cell_start);
        start.clear();
        start.resize(cells + 1, 0);
        let mut total = 0u32;
        for c in 0..cells {
            start[c] = total;
            for t in 0..chunks {
                let n = counts[t * cells + c];
                counts[t * cells + c] = total;
                total += n;
            }
        }
        start[cells] = total;
        let mut order = std::mem::take(&mut self.order);
        order.clear();
        order.resize(total as usize, 0);
        let out = SharedSlice(order.as_mut_ptr());
        counts
            .par_chunks_mut(cells)
            .zip(keys.par_chunks(chunk_len))
            .enumerate()
            .for_each(|(t, (next, keys))| {
                let out = &out;
                for (i, &k) in keys.iter().enumerate() {
                    if k != NO_CELL {
                        let at = next[k as usize];
                        next[k as usize] += 1;
                        // SAFETY: the prefix sum gives every (cell, chunk) pair a disjoint
                        // range of `order`, and each chunk writes only its own ranges.
                        unsafe { out.write(at as usize, (t * chunk_len + i) as u32) };
                    }
                }
            });
        self.cell_start = start;
        self.keys = keys;
        self.counts = counts;
        self.order = order;
        &self.order
    }

    /// The order of the last [`CellGrid::sort`]: `order()[new] = old`.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Per particle (at `positions`, in the order of the last [`CellGrid::sort`]): whether a
    /// particle that `is_source` accepts lies in its cell or in a cell up to `radius` away.
    pub fn near<R: Real>(
        &mut self,
        positions: &[[R; 3]],
        radius: f64,
        is_source: impl Fn(usize) -> bool + Sync,
        out: &mut Vec<bool>,
    ) {
        let reach = (radius / self.cell_size).ceil() as isize;
        let cells = self.cells();
        let (mut has_source, mut near_cell) = (
            std::mem::take(&mut self.has_source),
            std::mem::take(&mut self.near_cell),
        );
        let grid = &*self;
        has_source.clear();
        has_source.par_extend((0..cells).into_par_iter().map(|c| {
            (grid.cell_start[c] as usize..grid.cell_start[c + 1] as usize).any(&is_source)
        }));
        let [nx, ny, nz] = grid.dims.map(|d| d as isize);
        near_cell.clear();
        near_cell.par_extend((0..cells).into_par_iter().map(|c| {
            let (x, y, z) = (
                (c % nx as usize) as isize,
                (c / nx as usize % ny as usize) as isize,
                (c / (nx * ny) as usize) as isize,
            );
            let range = |v: isize, n: isize| (v - reach).max(0)..=(v + reach).min(n - 1);
            range(z, nz).any(|cz| {
                range(y, ny).any(|cy| {
                    range(x, nx)
                        .any(|cx| has_source[grid.index([cx as usize, cy as usize, cz as usize])])
                })
            })
        }));
        out.clear();
        out.par_extend(
            positions
                .par_iter()
                .map(|p| near_cell[grid.index(grid.coords(p))]),
        );
        self.has_source = has_source;
        self.near_cell = near_cell;
    }

    /// Calls `f` with every particle (in the order of the last [`CellGrid::sort`]) whose cell
    /// lies within `radius` of `point` along every axis: a superset of the particles within
    /// `radius` of it at the positions of the sort.
    pub fn for_each_near(&self, point: [f64; 3], radius: f64, mut f: impl FnMut(usize)) {
        let lo: [usize; 3] = std::array::from_fn(|k| self.coord(k, point[k] - radius));
        let hi: [usize; 3] = std::array::from_fn(|k| self.coord(k, point[k] + radius));
        for cz in lo[2]..=hi[2] {
            for cy in lo[1]..=hi[1] {
                let first = self.cell_start[self.index([lo[0], cy, cz])] as usize;
                let last = self.cell_start[self.index([hi[0], cy, cz]) + 1] as usize;
                (first..last).for_each(&mut f);
            }
        }
    }

    /// Rebuilds `list` with the neighbours within its radius of each particle `has_row`
    /// accepts (and some up to [`LIST_TOLERANCE`] beyond it), for positions in the order of
    /// the last [`CellGrid::sort`].
    pub fn fill_list<R, H>(&mut self, positions: &[[R; 3]], has_row: H, list: &mut NeighbourList)
    where
        R: Real,
        H: Fn(usize) -> bool + Sync,
    {
        assert_eq!(
            self.cell_start.last().map_or(0, |&n| n as usize),
            positions.len(),
            "the grid describes a different particle order; sort first"
        );
        let radius = list.radius();
        let reach = (radius / self.cell_size).ceil() as isize;
        let prune2 = radius * radius * PRUNE_SLACK;
        let mut coordinates = std::mem::take(&mut self.coordinates);
        let limit2 = self.compact_positions(positions, radius, &mut coordinates);
        let [xs, ys, zs] = &coordinates;
        let points = Coordinates {
            x: xs,
            y: ys,
            z: zs,
        };
        list.rebuild(positions.len(), |i, out| {
            if has_row(i) {
                self.backend.run(ListRow {
                    grid: self,
                    position: positions[i].map(Real::as_f64),
                    i,
                    points,
                    limit2,
                    prune2,
                    reach,
                    out,
                });
            }
        });
        self.coordinates = coordinates;
    }

    /// Fills `coordinates` with the positions relative to the grid's origin in f32, one
    /// array per axis, and returns the squared distance the f32 test accepts: wide enough
    /// that rounding never drops a pair within `radius` ([`LIST_TOLERANCE`] of it beyond).
    fn compact_positions<R: Real>(
        &self,
        positions: &[[R; 3]],
        radius: f64,
        coordinates: &mut [Vec<f32>; 3],
    ) -> f32 {
        for (k, axis) in coordinates.iter_mut().enumerate() {
            axis.clear();
            axis.par_extend(
                positions
                    .par_iter()
                    .map(|p| (p[k].as_f64() - self.origin[k]) as f32),
            );
        }
        let extent = (0..3)
            .map(|k| self.dims[k] as f64 * self.cell_size)
            .fold(0.0, f64::max);
        f32_limit2(radius, extent)
    }

    /// A new list of radius `radius` (see [`CellGrid::fill_list`]).
    pub fn neighbour_list<R, H>(
        &mut self,
        positions: &[[R; 3]],
        has_row: H,
        radius: f64,
    ) -> NeighbourList
    where
        R: Real,
        H: Fn(usize) -> bool + Sync,
    {
        let mut list = NeighbourList::new(radius);
        self.fill_list(positions, has_row, &mut list);
        list
    }
}

/// One particle's row of the list, compiled for the backend's instruction set as a whole
/// (the set-up of its rows of cells too, not only the candidate test).
struct ListRow<'a, 'o> {
    grid: &'a CellGrid,
    position: [f64; 3],
    i: usize,
    points: Coordinates<'a>,
    limit2: f32,
    prune2: f64,
    reach: isize,
    out: &'o mut Vec<u32>,
}

impl WithSimd for ListRow<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let ListRow {
            grid,
            position: p,
            i,
            points,
            limit2,
            prune2,
            reach,
            out,
        } = self;
        let c = grid.coords(&p);
        // Distance from the particle to the slab of cells `cell` along axis `k`.
        let gap = |k: usize, cell: isize| {
            let lo = grid.origin[k] + cell as f64 * grid.cell_size;
            slab_gap(p[k], lo, grid.cell_size)
        };
        // The contiguous candidate ranges first, then one test over all of them.
        let sphere = Sphere {
            centre: [points.x[i], points.y[i], points.z[i]],
            limit2,
            skip: i,
        };
        let mut emit =
            |ranges: &[(usize, usize)]| select_within_on(simd, points, sphere, ranges, out);
        let mut ranges = [(0usize, 0usize); MAX_ROWS];
        let mut count = 0;
        for cz in c[2] as isize - reach..=c[2] as isize + reach {
            if cz < 0 || cz >= grid.dims[2] as isize {
                continue;
            }
            let gz = gap(2, cz);
            for cy in c[1] as isize - reach..=c[1] as isize + reach {
                if cy < 0 || cy >= grid.dims[1] as isize {
                    continue;
                }
                let gy = gap(1, cy);
                let chord2 = prune2 - gy * gy - gz * gz;
                if chord2 < 0.0 {
                    continue;
                }
                // Only the cells the sphere's chord along x reaches in this row: a
                // neighbour at least `gy`, `gz` away across is within `chord` along x.
                let chord = chord2.sqrt();
                let (x_lo, x_hi) = (grid.coord(0, p[0] - chord), grid.coord(0, p[0] + chord));
                let (cy, cz) = (cy as usize, cz as usize);
                let first = grid.cell_start[grid.index([x_lo, cy, cz])] as usize;
                let last = grid.cell_start[grid.index([x_hi, cy, cz]) + 1] as usize;
                if count == MAX_ROWS {
                    emit(&ranges);
                    count = 0;
                }
                ranges[count] = (first, last);
                count += 1;
            }
        }
        emit(&ranges[..count]);
    }
}

/// A raw output pointer shared by tasks that write disjoint indices.
struct SharedSlice(*mut u32);

// SAFETY: used only where every index is written by exactly one task.
unsafe impl Sync for SharedSlice {}

impl SharedSlice {
    /// # Safety
    /// `at` is in bounds and no other task writes it.
    unsafe fn write(&self, at: usize, value: u32) {
        *self.0.add(at) = value;
    }
}
