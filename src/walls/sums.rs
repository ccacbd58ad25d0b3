//! The walls' contribution to the operators (docs/walls.md): sums over the virtual wall
//! points within reach of a fluid particle, summed directly at its position from the points
//! binned once per run. These are exactly the sums that wall and dummy particles at the same
//! lattice points would give, at any position; interpolating them from a grid instead made
//! still water move (docs/walls.md).

use mps_kernels::select::{select_within, Coordinates, Sphere};
use mps_kernels::{Backend, Real};

use crate::neighbours::{distance2, f32_limit2, slab_gap, PRUNE_SLACK};
use crate::weight::weight;

/// The sums over the virtual wall points `v` within reach of a position `x`, `r = v - x`
/// (`w_d`, `w_l`: the weights at the number-density and Laplacian radii).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallSums<T = f64> {
    /// `N = sum w_d(|r|)`: the walls' part of the number density.
    pub number_density: T,
    /// `D = sum w_d r / |r|^2`: the divergence, density rate and shifting terms.
    pub gradient: [T; 3],
    /// `T = sum w_d r (x) r / |r|^2` (xx, xy, xz, yy, yz, zz): the corrective matrix and the
    /// mirrored pressure gradient.
    pub moment: [T; 6],
    /// `E = sum_{|r| < r_d} r / |r|^3`: the HS density rate's term.
    pub rate: [T; 3],
    /// `L = sum w_l(|r|)`: the viscosity's no-slip term.
    pub laplacian: T,
    /// `G = sum w_l r`: the Neumann term of the textbook Laplacian's row.
    pub laplacian_offset: [T; 3],
    /// `G_hl = sum (w_l + 1)^3 r`: the Neumann term of the higher-order Laplacian's row.
    pub higher_order_offset: [T; 3],
    /// `C = sum w_d r`: the neighbourhood's centroid.
    pub offset: [T; 3],
    /// Moving walls' velocity terms, which walls at rest leave out (zero without motion),
    /// over the moving walls `b` at velocity `u_b`: `sum_b u_b . E_b` (the HS rate's),
    /// `sum_b u_b (x) D_b` (the divergence's, row a: `u_a D`) and `sum_b u_b L_b` (the
    /// viscosity's).
    pub moving_rate: T,
    pub moving_gradient: [[T; 3]; 3],
    pub moving_laplacian: [T; 3],
}

/// The values of [`WallSums`], in order.
const VALUES: usize = 23;

impl WallSums {
    fn from_values(v: &[f64; VALUES]) -> Self {
        let three = |k: usize| [v[k], v[k + 1], v[k + 2]];
        WallSums {
            number_density: v[0],
            gradient: three(1),
            moment: [v[4], v[5], v[6], v[7], v[8], v[9]],
            rate: three(10),
            laplacian: v[13],
            laplacian_offset: three(14),
            higher_order_offset: three(17),
            offset: three(20),
            ..WallSums::default()
        }
    }

    /// Adds the sums of a wall moving at `velocity`, and its velocity terms.
    pub fn add_moving(&mut self, other: &WallSums, velocity: [f64; 3]) {
        let add3 = |a: &mut [f64; 3], b: &[f64; 3]| (0..3).for_each(|k| a[k] += b[k]);
        self.number_density += other.number_density;
        add3(&mut self.gradient, &other.gradient);
        (0..6).for_each(|k| self.moment[k] += other.moment[k]);
        add3(&mut self.rate, &other.rate);
        self.laplacian += other.laplacian;
        add3(&mut self.laplacian_offset, &other.laplacian_offset);
        add3(&mut self.higher_order_offset, &other.higher_order_offset);
        add3(&mut self.offset, &other.offset);
        self.moving_rate += (0..3).map(|k| velocity[k] * other.rate[k]).sum::<f64>();
        for (row, &u) in self.moving_gradient.iter_mut().zip(&velocity) {
            add3(row, &other.gradient.map(|d| u * d));
        }
        add3(
            &mut self.moving_laplacian,
            &velocity.map(|u| u * other.laplacian),
        );
    }

    /// The same sums in the working precision.
    pub fn cast<R: Real>(&self) -> WallSums<R> {
        let r = <R as Real>::from_f64;
        WallSums {
            number_density: r(self.number_density),
            gradient: self.gradient.map(r),
            moment: self.moment.map(r),
            rate: self.rate.map(r),
            laplacian: r(self.laplacian),
            laplacian_offset: self.laplacian_offset.map(r),
            higher_order_offset: self.higher_order_offset.map(r),
            offset: self.offset.map(r),
            moving_rate: r(self.moving_rate),
            moving_gradient: self.moving_gradient.map(|row| row.map(r)),
            moving_laplacian: self.moving_laplacian.map(r),
        }
    }
}

impl<R: Real> WallSums<R> {
    /// `T v`, the symmetric moment applied to `v`.
    pub fn moment_times(&self, v: &[R; 3]) -> [R; 3] {
        let t = &self.moment;
        [
            t[0] * v[0] + t[1] * v[1] + t[2] * v[2],
            t[1] * v[0] + t[3] * v[1] + t[4] * v[2],
            t[2] * v[0] + t[4] * v[1] + t[5] * v[2],
        ]
    }

    /// The moment as a full matrix.
    pub fn moment_matrix(&self) -> [[R; 3]; 3] {
        let t = &self.moment;
        [[t[0], t[1], t[2]], [t[1], t[3], t[4]], [t[2], t[4], t[5]]]
    }
}

/// Adds the terms of virtual point `v` seen from `x` to `values`.
#[inline]
fn add(
    values: &mut [f64; VALUES],
    x: [f64; 3],
    v: [f64; 3],
    density_radius: f64,
    laplacian_radius: f64,
) {
    let r = [v[0] - x[0], v[1] - x[1], v[2] - x[2]];
    let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    if r2 >= laplacian_radius * laplacian_radius || r2 == 0.0 {
        return;
    }
    let distance = r2.sqrt();
    let w_l = weight(distance, laplacian_radius);
    values[13] += w_l;
    let cube = (w_l + 1.0).powi(3);
    for k in 0..3 {
        values[14 + k] += w_l * r[k];
        values[17 + k] += cube * r[k];
    }
    let w_d = weight(distance, density_radius);
    if w_d == 0.0 {
        return;
    }
    values[0] += w_d;
    let scaled = w_d / r2;
    let inverse_cube = 1.0 / (r2 * distance);
    for k in 0..3 {
        values[1 + k] += scaled * r[k];
        values[10 + k] += inverse_cube * r[k];
        values[20 + k] += w_d * r[k];
    }
    let upper = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    for (m, (a, b)) in upper.into_iter().enumerate() {
        values[4 + m] += scaled * r[a] * r[b];
    }
}

/// The virtual wall points, binned in cubes of `bin_size` to find those within a radius, and
/// the radii of the sums over them.
pub struct WallPoints {
    origin: [f64; 3],
    size: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    /// Per bin: whether any point lies within [`DILATION`] bins of it along every axis. Most
    /// fluid particles are far from every wall; a query that reaches no further than that
    /// from such a bin finds nothing, so it returns without scanning the columns.
    occupied_near: Vec<bool>,
    points: Vec<[f64; 3]>,
    /// The points relative to `origin` in f32, one array per axis: [`WallPoints::near`]'s
    /// candidate test.
    coordinates: [Vec<f32>; 3],
    /// The instruction set of that test.
    backend: Backend,
    density_radius: f64,
    laplacian_radius: f64,
}

impl WallPoints {
    /// `points` in bins of `bin_size`: half the largest radius asked for keeps the bins
    /// scanned for it close to its sphere.
    pub fn new(
        points: &[[f64; 3]],
        density_radius: f64,
        laplacian_radius: f64,
        bin_size: f64,
    ) -> Self {
        let size = bin_size;
        let lo = points.iter().fold([f64::INFINITY; 3], |m, p| {
            std::array::from_fn(|k| m[k].min(p[k]))
        });
        let hi = points.iter().fold([f64::NEG_INFINITY; 3], |m, p| {
            std::array::from_fn(|k| m[k].max(p[k]))
        });
        let origin = if points.is_empty() { [0.0; 3] } else { lo };
        let dims: [usize; 3] = std::array::from_fn(|k| {
            if points.is_empty() {
                1
            } else {
                ((hi[k] - lo[k]) / size).floor() as usize + 1
            }
        });
        let bin_of = |p: &[f64; 3]| {
            let c: [usize; 3] =
                std::array::from_fn(|k| (((p[k] - origin[k]) / size) as usize).min(dims[k] - 1));
            (c[0] * dims[1] + c[1]) * dims[2] + c[2]
        };
        let mut start = vec![0u32; dims[0] * dims[1] * dims[2] + 1];
        for p in points {
            start[bin_of(p) + 1] += 1;
        }
        for b in 1..start.len() {
            start[b] += start[b - 1];
        }
        let mut fill = start.clone();
        let mut sorted = vec![[0.0; 3]; points.len()];
        for p in points {
            let b = bin_of(p);
            sorted[fill[b] as usize] = *p;
            fill[b] += 1;
        }
        let occupied_near = dilate(&start, dims);
        let coordinates =
            std::array::from_fn(|k| sorted.iter().map(|p| (p[k] - origin[k]) as f32).collect());
        WallPoints {
            origin,
            size,
            dims,
            start,
            occupied_near,
            points: sorted,
            coordinates,
            backend: Backend::detect(),
            density_radius,
            laplacian_radius,
        }
    }

    /// The points with their candidate test on `backend` (the widest this CPU has by
    /// default).
    pub fn with_backend(self, backend: Backend) -> Self {
        WallPoints { backend, ..self }
    }

    /// The radius beyond which a point adds nothing to any sum.
    pub fn laplacian_radius(&self) -> f64 {
        self.laplacian_radius
    }

    /// The sums at `x` over the points within the Laplacian radius.
    pub fn sums(&self, x: [f64; 3]) -> WallSums {
        let mut values = [0.0; VALUES];
        self.for_each_near(x, self.laplacian_radius, |k| self.add(&mut values, x, k));
        WallSums::from_values(&values)
    }

    /// The sums at `x` over `candidates` (indices into the binned points, a superset of those
    /// within the Laplacian radius of `x`, ascending so that the sums run in the same order
    /// as [`WallPoints::sums`]).
    pub fn sums_over(&self, x: [f64; 3], candidates: &[u32]) -> WallSums {
        let mut values = [0.0; VALUES];
        for &k in candidates {
            self.add(&mut values, x, k);
        }
        WallSums::from_values(&values)
    }

    /// `L = sum w_l(|r|)` at `x` over `candidates` alone (the viscosity needs no other sum).
    pub fn laplacian_over(&self, x: [f64; 3], candidates: &[u32]) -> f64 {
        candidates.iter().map(|&k| self.laplacian_term(x, k)).sum()
    }

    /// `L` at `x` over the points within the Laplacian radius.
    pub fn laplacian(&self, x: [f64; 3]) -> f64 {
        let mut l = 0.0;
        self.for_each_near(x, self.laplacian_radius, |k| l += self.laplacian_term(x, k));
        l
    }

    /// Point `k`'s `w_l(|r|)` seen from `x`.
    fn laplacian_term(&self, x: [f64; 3], k: u32) -> f64 {
        let r2 = distance2(&x, &self.points[k as usize]);
        let radius = self.laplacian_radius;
        if r2 >= radius * radius || r2 == 0.0 {
            0.0
        } else {
            weight(r2.sqrt(), radius)
        }
    }

    /// Appends to `out` the indices of the points within `radius` of `x`, ascending (and
    /// some up to [`crate::neighbours::LIST_TOLERANCE`] beyond it: the test is in f32, and
    /// every sum tests the distance itself).
    pub fn near(&self, x: [f64; 3], radius: f64, out: &mut Vec<u32>) {
        // Every point within `radius` of `x` lies in the bins, so `x` within `radius` of them.
        let extent = (0..3)
            .map(|k| self.dims[k] as f64 * self.size)
            .fold(0.0, f64::max);
        let sphere = Sphere {
            centre: std::array::from_fn(|k| (x[k] - self.origin[k]) as f32),
            limit2: f32_limit2(radius, extent + radius),
            skip: usize::MAX,
        };
        let [xs, ys, zs] = &self.coordinates;
        let points = Coordinates {
            x: xs,
            y: ys,
            z: zs,
        };
        // The columns' ranges first, then one test over them.
        let emit = |out: &mut Vec<u32>, ranges: &[(usize, usize)]| {
            select_within(self.backend, points, sphere, ranges, out);
        };
        const GATHERED: usize = 25;
        let mut ranges = [(0usize, 0usize); GATHERED];
        let mut count = 0;
        self.for_each_column(x, radius, |candidates| {
            if candidates.is_empty() {
                return;
            }
            if count == GATHERED {
                emit(out, &ranges);
                count = 0;
            }
            ranges[count] = (candidates.start as usize, candidates.end as usize);
            count += 1;
        });
        emit(out, &ranges[..count]);
    }

    #[inline]
    fn add(&self, values: &mut [f64; VALUES], x: [f64; 3], k: u32) {
        let v = self.points[k as usize];
        add(values, x, v, self.density_radius, self.laplacian_radius);
    }

    /// Calls `f` with the index of every point in the bins that `radius` around `x` reaches (a
    /// superset of those within it), ascending.
    fn for_each_near(&self, x: [f64; 3], radius: f64, mut f: impl FnMut(u32)) {
        self.for_each_column(x, radius, |candidates| candidates.for_each(&mut f));
    }

    /// Calls `f` with the points of each column of bins (contiguous along z) that `radius`
    /// around `x` reaches, in ascending order: only the columns the sphere touches, and in
    /// each only the bins its chord along z reaches.
    fn for_each_column(&self, x: [f64; 3], radius: f64, mut f: impl FnMut(std::ops::Range<u32>)) {
        let reach = (radius / self.size).ceil() as i64;
        let bin = |k: usize, at: f64| floor_i64((at - self.origin[k]) / self.size);
        let c: [i64; 3] = std::array::from_fn(|k| bin(k, x[k]));
        let inside = (0..3).all(|k| (0..self.dims[k] as i64).contains(&c[k]));
        if inside && reach <= DILATION {
            let centre = (c[0] as usize * self.dims[1] + c[1] as usize) * self.dims[2];
            if !self.occupied_near[centre + c[2] as usize] {
                return;
            }
        }
        let range = |k: usize| (c[k] - reach).max(0)..=(c[k] + reach).min(self.dims[k] as i64 - 1);
        let gap =
            |k: usize, b: i64| slab_gap(x[k], self.origin[k] + b as f64 * self.size, self.size);
        let reach2 = radius * radius * PRUNE_SLACK;
        for i in range(0) {
            let gx = gap(0, i);
            for j in range(1) {
                let gy = gap(1, j);
                let chord2 = reach2 - gx * gx - gy * gy;
                if chord2 < 0.0 {
                    continue;
                }
                let chord = chord2.sqrt();
                let lo = bin(2, x[2] - chord).max(*range(2).start());
                let hi = bin(2, x[2] + chord).min(*range(2).end());
                if lo > hi {
                    continue;
                }
                // The bins of one (i, j) column are contiguous.
                let b = (i as usize * self.dims[1] + j as usize) * self.dims[2];
                f(self.start[b + lo as usize]..self.start[b + hi as usize + 1]);
            }
        }
    }
}

/// How far (in bins, along each axis) [`WallPoints`]' occupancy is spread: the reach of its
/// queries, whose radii are at most twice the bin size.
const DILATION: i64 = 2;

/// `floor(v) as i64` without a libm call (the core crate's baseline x86-64 has no `roundsd`);
/// the same value for every `v`, saturating alike.
#[inline]
fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    t.saturating_sub(i64::from((t as f64) > v))
}

/// Per bin of `dims` (points counted by the prefix sums `start`): whether a bin within
/// [`DILATION`] of it along every axis holds a point (a separable maximum filter).
fn dilate(start: &[u32], dims: [usize; 3]) -> Vec<bool> {
    let mut occupied: Vec<bool> = start.windows(2).map(|w| w[1] > w[0]).collect();
    let strides = [dims[1] * dims[2], dims[2], 1];
    for axis in 0..3 {
        let (n, stride) = (dims[axis], strides[axis]);
        let before = occupied.clone();
        for (b, spread) in occupied.iter_mut().enumerate() {
            let at = (b / stride % n) as i64;
            let lo = (at - DILATION).max(0);
            let hi = (at + DILATION).min(n as i64 - 1);
            let base = b - at as usize * stride;
            *spread = (lo..=hi).any(|m| before[base + m as usize * stride]);
        }
    }
    occupied
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::LIST_TOLERANCE;

    const L0: f64 = 0.01;
    const RD: f64 = 2.1 * L0;
    const RL: f64 = 3.1 * L0;

    /// A floor: four layers of lattice points below `y = 0` (the wall face at `-l0 / 2`)
    /// over `[-4 l0, 14 l0)^2`, as the particle model's wall and dummy layers.
    fn floor() -> Vec<[f64; 3]> {
        let mut points = Vec::new();
        for i in -4..14 {
            for j in 1..=4 {
                for k in -4..14 {
                    points.push([i as f64 * L0, -(j as f64) * L0, k as f64 * L0]);
                }
            }
        }
        points
    }

    /// The sums at `x` over every one of `points`, unbinned: the reference.
    fn every_point(x: [f64; 3], points: &[[f64; 3]]) -> WallSums {
        let mut values = [0.0; VALUES];
        for v in points {
            add(&mut values, x, *v, RD, RL);
        }
        WallSums::from_values(&values)
    }

    fn values(s: &WallSums) -> Vec<f64> {
        let mut v = vec![s.number_density, s.laplacian];
        for part in [
            &s.gradient[..],
            &s.moment,
            &s.rate,
            &s.laplacian_offset,
            &s.higher_order_offset,
            &s.offset,
        ] {
            v.extend_from_slice(part);
        }
        v
    }

    #[test]
    fn the_binned_sums_are_the_sums_over_every_point() {
        let (points, mut seed) = (floor(), 12345_u64);
        let binned = WallPoints::new(&points, RD, RL, RL);
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let x = [
                10.0 * L0 * next(),
                4.0 * L0 * next() - 0.5 * L0,
                10.0 * L0 * next(),
            ];
            // Equal but for the order of the sums.
            let (a, b) = (binned.sums(x), every_point(x, &points));
            for (a, b) in values(&a).into_iter().zip(values(&b)) {
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                    "{x:?}: {a} against {b}"
                );
            }
        }
    }

    #[test]
    fn a_query_lists_the_points_within_its_radius_and_none_beyond_the_tolerance_far_from_the_walls_too(
    ) {
        // The floor and one point 40 l0 above it: the bins between are empty, so most
        // queries there return at once from the occupancy test; each must still find what
        // a scan of every point finds.
        let mut points = floor();
        points.push([5.0 * L0, 40.0 * L0, 5.0 * L0]);
        let radius = RL + 0.5 * L0;
        let binned = WallPoints::new(&points, RD, RL, 0.5 * radius);
        for step in 0..400 {
            let t = step as f64 / 400.0;
            let x = [
                (14.0 * t * 7.0).fract() * 16.0 * L0 - 3.0 * L0,
                46.0 * L0 * t - 3.0 * L0,
                (14.0 * t * 3.0).fract() * 16.0 * L0 - 3.0 * L0,
            ];
            let mut listed = Vec::new();
            binned.near(x, radius, &mut listed);
            assert!(listed.windows(2).all(|w| w[0] < w[1]), "ascending");
            let beyond = radius * (1.0 + LIST_TOLERANCE);
            let mut found: Vec<[f64; 3]> = (listed.iter())
                .map(|&k| binned.points[k as usize])
                .filter(|v| distance2(&x, v) < radius * radius)
                .collect();
            assert!(
                (listed.iter())
                    .all(|&k| distance2(&x, &binned.points[k as usize]) < beyond * beyond),
                "at {x:?}: a point beyond the tolerance"
            );
            let mut expected: Vec<[f64; 3]> = points
                .iter()
                .filter(|v| distance2(&x, v) < radius * radius)
                .copied()
                .collect();
            for set in [&mut found, &mut expected] {
                set.sort_by(|a, b| a.partial_cmp(b).unwrap());
            }
            assert_eq!(found, expected, "at {x:?}");
            assert_eq!(binned.sums(x), binned.sums_over(x, &listed));
        }
    }

    #[test]
    fn the_dilated_occupancy_is_a_brute_force_maximum_over_the_neighbouring_bins() {
        let dims = [11, 9, 13];
        let bins = dims.iter().product::<usize>();
        let mut seed = 99_u64;
        // About one bin in 150 holds points: some bins see one within two bins, some none.
        let counts: Vec<u32> = (0..bins)
            .map(|_| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                u32::from((seed >> 33) % 150 == 0) * 3
            })
            .collect();
        let mut start = vec![0u32];
        for c in &counts {
            start.push(start.last().unwrap() + c);
        }
        let index =
            |c: [i64; 3]| ((c[0] as usize * dims[1]) + c[1] as usize) * dims[2] + c[2] as usize;
        let dilated = dilate(&start, dims);
        assert!(dilated.contains(&true) && dilated.contains(&false));
        for i in 0..dims[0] as i64 {
            for j in 0..dims[1] as i64 {
                for k in 0..dims[2] as i64 {
                    let mut any = false;
                    for a in (i - DILATION).max(0)..=(i + DILATION).min(dims[0] as i64 - 1) {
                        for b in (j - DILATION).max(0)..=(j + DILATION).min(dims[1] as i64 - 1) {
                            for c in (k - DILATION).max(0)..=(k + DILATION).min(dims[2] as i64 - 1)
                            {
                                any |= counts[index([a, b, c])] > 0;
                            }
                        }
                    }
                    assert_eq!(dilated[index([i, j, k])], any, "bin {:?}", [i, j, k]);
                }
            }
        }
    }

    #[test]
    fn floor_without_libm_is_floor() {
        for v in [
            -2.5,
            -2.0,
            -1.0 - 1e-16,
            -0.5,
            -0.0,
            0.0,
            1e-300,
            0.5,
            1.0,
            2.0 - 1e-15,
            3.0,
            7.9,
            -1e19,
            1e19,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(floor_i64(v), v.floor() as i64, "{v}");
        }
    }

    #[test]
    fn a_list_built_with_a_skin_gives_the_sums_until_a_move_of_half_of_it() {
        // Verlet's rule for static points: listed at x within r_l + s, the points within r_l
        // of any x' with |x' - x| <= s / 2 are all in the list, and in the same order.
        let skin = 0.5 * L0;
        let binned = WallPoints::new(&floor(), RD, RL, 0.5 * (RL + skin));
        for (x, step) in [
            ([5.0 * L0, 0.3 * L0, 5.0 * L0], [0.25 * L0, -0.1 * L0, 0.0]),
            (
                [0.2 * L0, 2.0 * L0, 9.1 * L0],
                [-0.1 * L0, 0.2 * L0, 0.1 * L0],
            ),
            ([7.0 * L0, 3.3 * L0, 2.0 * L0], [0.0, -0.25 * L0, 0.0]),
        ] {
            let mut list = Vec::new();
            binned.near(x, RL + skin, &mut list);
            let moved = std::array::from_fn(|k| x[k] + step[k]);
            assert_eq!(binned.sums_over(moved, &list), binned.sums(moved));
            assert_eq!(
                binned.laplacian_over(moved, &list),
                binned.sums(moved).laplacian
            );
        }
    }

    #[test]
    fn beyond_the_laplacian_radius_every_sum_is_zero() {
        let x = [5.0 * L0, 3.5 * L0, 5.0 * L0];
        assert_eq!(
            WallPoints::new(&floor(), RD, RL, RL).sums(x),
            WallSums::default()
        );
    }

    #[test]
    fn a_plane_wall_pulls_straight_down() {
        // Above the middle of a symmetric floor the sums' tangential parts cancel.
        let x = [5.0 * L0, 0.7 * L0, 5.0 * L0];
        let s = every_point(x, &floor());
        assert!(s.gradient[1] < 0.0 && s.offset[1] < 0.0 && s.laplacian_offset[1] < 0.0);
        assert!(s.rate[1] < 0.0 && s.higher_order_offset[1] < 0.0);
        for v in [
            s.gradient[0],
            s.gradient[2],
            s.offset[0],
            s.offset[2],
            s.rate[0],
        ] {
            assert!(v.abs() < 1e-9 * s.gradient[1].abs().max(1.0), "{v}");
        }
    }
}
