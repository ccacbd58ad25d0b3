//! The neighbour search's candidate test: which points of a few contiguous ranges lie within
//! a distance of a centre, a register of candidates at a time, the kept indices compacted
//! without a branch per candidate.
//!
//! The squared distance is `(dx * dx + dy * dy) + dz * dz` in f32, one rounding per
//! operation and no fused multiply-add, so every backend keeps exactly the candidates the
//! scalar loop keeps, in the same (ascending) order. Compaction is the one operation pulp
//! lacks: AVX-512 compresses a register of indices by its comparison mask, AVX2 permutes
//! them by a table indexed by the mask, the scalar backend offers one index at a time.

use pulp::{Simd, WithSimd};

use crate::backend::Backend;
#[cfg(target_arch = "x86_64")]
use crate::real::{as_isa, LANE_MASK_32};

/// Points stored one coordinate array per axis.
#[derive(Clone, Copy, Debug)]
pub struct Coordinates<'a> {
    pub x: &'a [f32],
    pub y: &'a [f32],
    pub z: &'a [f32],
}

/// What a selection keeps: the points other than `skip` whose squared distance to `centre`
/// is below `limit2`.
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    pub centre: [f32; 3],
    pub limit2: f32,
    pub skip: usize,
}

/// Appends to `out`, ascending within each range and range after range, the index `j` of
/// every point of `ranges` (half-open index ranges into `points`) that `sphere` keeps.
///
/// # Panics
/// If a range reaches beyond the coordinate arrays.
pub fn select_within(
    backend: Backend,
    points: Coordinates<'_>,
    sphere: Sphere,
    ranges: &[(usize, usize)],
    out: &mut Vec<u32>,
) {
    struct Select<'a, 'o> {
        points: Coordinates<'a>,
        sphere: Sphere,
        ranges: &'a [(usize, usize)],
        out: &'o mut Vec<u32>,
    }
    impl WithSimd for Select<'_, '_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) {
            select_within_on(simd, self.points, self.sphere, self.ranges, self.out)
        }
    }
    backend.run(Select {
        points,
        sphere,
        ranges,
        out,
    });
}

/// [`select_within`] inside a kernel already compiled for backend `S` (a caller's own
/// [`WithSimd`] body, whose set-up then runs on the same instruction set).
#[inline(always)]
pub fn select_within_on<S: Simd>(
    simd: S,
    points: Coordinates<'_>,
    sphere: Sphere,
    ranges: &[(usize, usize)],
    out: &mut Vec<u32>,
) {
    let Sphere {
        centre,
        limit2,
        skip,
    } = sphere;
    let lanes = core::mem::size_of::<S::f32s>() / core::mem::size_of::<f32>();
    let Coordinates { x, y, z } = points;
    let offers: usize = ranges.iter().map(|&(a, b)| b.saturating_sub(a)).sum();
    let start = out.len();
    // A whole register is stored at the next free slot each time: room for one more.
    out.resize(start + offers + lanes, 0);
    let slots = &mut out[start..];
    let [cx, cy, cz] = centre.map(|c| simd.splat_f32s(c));
    let limit2 = simd.splat_f32s(limit2);
    let mut kept = 0;
    for &(first, last) in ranges {
        let (xs, ys, zs) = (&x[first..last], &y[first..last], &z[first..last]);
        let mut at = 0;
        while at < xs.len() {
            let n = lanes.min(xs.len() - at);
            let load = |v: &[f32]| load_partial(simd, &v[at..at + n]);
            let (dx, dy, dz) = (
                simd.sub_f32s(load(xs), cx),
                simd.sub_f32s(load(ys), cy),
                simd.sub_f32s(load(zs), cz),
            );
            let d2 = simd.add_f32s(
                simd.add_f32s(simd.mul_f32s(dx, dx), simd.mul_f32s(dy, dy)),
                simd.mul_f32s(dz, dz),
            );
            let j = first + at;
            let mut bits = mask_bits(simd, simd.less_than_f32s(d2, limit2));
            bits &= (1u32 << n) - 1;
            if (j..j + n).contains(&skip) {
                bits &= !(1u32 << (skip - j));
            }
            kept += compress(simd, bits, j as u32, &mut slots[kept..]);
            at += n;
        }
    }
    out.truncate(start + kept);
}

/// Loads `v.len() <= lanes` values, zero-filling the rest: a masked load on AVX2 and
/// AVX-512 (pulp's partial loads jump through a table of stubs, a mispredicted branch on
/// ranges whose lengths vary).
#[inline(always)]
fn load_partial<S: Simd>(simd: S, v: &[f32]) -> S::f32s {
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(v4) = as_isa::<S, pulp::x86::V4>(simd) {
            assert!(v.len() <= 16);
            let mask = ((1u32 << v.len()) - 1) as u16;
            // SAFETY: the mask reads only the `v.len()` values of `v`.
            let lanes = unsafe { v4.avx512f._mm512_maskz_loadu_ps(mask, v.as_ptr()) };
            // SAFETY: V4's f32s is a plain 512-bit register.
            return unsafe { core::mem::transmute_copy(&lanes) };
        }
        if let Some(v3) = as_isa::<S, pulp::x86::V3>(simd) {
            assert!(v.len() <= 8);
            // SAFETY: `LANE_MASK_32[8 - len..]` is 8 lanes, the first `len` all-ones.
            let mask: core::arch::x86_64::__m256i = unsafe {
                core::ptr::read_unaligned(LANE_MASK_32[8 - v.len()..].as_ptr() as *const _)
            };
            // SAFETY: the mask reads only the `v.len()` values of `v`.
            let lanes = unsafe { v3.avx._mm256_maskload_ps(v.as_ptr(), mask) };
            // SAFETY: V3's f32s is a plain 256-bit register.
            return unsafe { core::mem::transmute_copy(&lanes) };
        }
    }
    simd.partial_load_f32s(v)
}

/// The comparison mask as one bit a lane, lane 0 lowest.
#[inline(always)]
fn mask_bits<S: Simd>(simd: S, mask: S::m32s) -> u32 {
    #[cfg(target_arch = "x86_64")]
    {
        if as_isa::<S, pulp::x86::V4>(simd).is_some() {
            // SAFETY: V4's m32s is its 16-bit mask register.
            let bits: u16 = unsafe { core::mem::transmute_copy(&mask) };
            return u32::from(bits);
        }
        if let Some(v3) = as_isa::<S, pulp::x86::V3>(simd) {
            // SAFETY: V3's m32s is a 256-bit register of all-ones / all-zeros lanes.
            let lanes: core::arch::x86_64::__m256 = unsafe { core::mem::transmute_copy(&mask) };
            return v3.avx._mm256_movemask_ps(lanes) as u32;
        }
    }
    // Any other backend: one lane per register, or a register of all-ones / all-zeros u32.
    let mut bits = 0u32;
    let lanes = simd.select_u32s(mask, simd.splat_u32s(1), simd.splat_u32s(0));
    let lanes: &[u32] = bytemuck::cast_slice(core::slice::from_ref(&lanes));
    for (k, &lane) in lanes.iter().enumerate() {
        bits |= lane << k;
    }
    bits
}

/// Writes `first + k` for every set bit `k` of `bits`, ascending, at the front of `slots`
/// (which has room for a whole register) and returns how many.
#[inline(always)]
fn compress<S: Simd>(simd: S, bits: u32, first: u32, slots: &mut [u32]) -> usize {
    let kept = bits.count_ones() as usize;
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{__m256i, __m512i};
        if let Some(v4) = as_isa::<S, pulp::x86::V4>(simd) {
            assert!(slots.len() >= 16);
            let index = v4.avx512f._mm512_add_epi32(
                v4.avx512f._mm512_set1_epi32(first as i32),
                // SAFETY: a plain register of 16 u32.
                unsafe { core::mem::transmute::<[u32; 16], __m512i>(IOTA_16) },
            );
            // The register form: the memory form of `vpcompressd` is microcoded on some cores.
            let packed = v4.avx512f._mm512_maskz_compress_epi32(bits as u16, index);
            // SAFETY: `slots` holds at least 16 u32 (checked above).
            unsafe {
                v4.avx512f
                    ._mm512_storeu_epi32(slots.as_mut_ptr() as *mut i32, packed)
            };
            return kept;
        }
        if let Some(v3) = as_isa::<S, pulp::x86::V3>(simd) {
            assert!(slots.len() >= 8);
            let positions = v3
                .sse2
                ._mm_set_epi64x(0, COMPRESS_8[bits as usize & 0xff] as i64);
            let order = v3.avx2._mm256_cvtepu8_epi32(positions);
            let index = v3
                .avx2
                ._mm256_add_epi32(v3.avx._mm256_set1_epi32(first as i32), order);
            // SAFETY: `slots` holds at least 8 u32 (checked above).
            unsafe {
                v3.avx
                    ._mm256_storeu_si256(slots.as_mut_ptr() as *mut __m256i, index);
            }
            return kept;
        }
    }
    let lanes = core::mem::size_of::<S::u32s>() / core::mem::size_of::<u32>();
    let mut at = 0;
    for k in 0..lanes as u32 {
        slots[at] = first + k;
        at += ((bits >> k) & 1) as usize;
    }
    at
}

#[cfg(target_arch = "x86_64")]
const IOTA_16: [u32; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];

/// For each 8-bit mask, the positions of its set bits, ascending, one byte each (the
/// unused bytes zero): AVX2's compaction by permutation.
#[cfg(target_arch = "x86_64")]
static COMPRESS_8: [u64; 256] = {
    let mut table = [0u64; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut bit, mut at, mut packed) = (0, 0, 0u64);
        while bit < 8 {
            if mask & (1 << bit) != 0 {
                packed |= (bit as u64) << (8 * at);
                at += 1;
            }
            bit += 1;
        }
        table[mask] = packed;
        mask += 1;
    }
    table
};

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar loop the kernel replaces, as the reference.
    fn reference(
        points: Coordinates<'_>,
        ranges: &[(usize, usize)],
        centre: [f32; 3],
        limit2: f32,
        skip: usize,
    ) -> Vec<u32> {
        let mut out = Vec::new();
        for &(first, last) in ranges {
            for j in first..last {
                let (dx, dy, dz) = (
                    points.x[j] - centre[0],
                    points.y[j] - centre[1],
                    points.z[j] - centre[2],
                );
                if j != skip && dx * dx + dy * dy + dz * dz < limit2 {
                    out.push(j as u32);
                }
            }
        }
        out
    }

    #[test]
    fn every_backend_keeps_what_the_scalar_loop_keeps() {
        // A jittered lattice, so that many points sit near the limit.
        let n = 700;
        let coordinate = |k: usize, salt: u32| {
            let h = (k as u32).wrapping_mul(2_654_435_761).wrapping_add(salt);
            (h % 1000) as f32 * 1e-3 + (k % 7) as f32 * 0.1
        };
        let (x, y, z): (Vec<f32>, Vec<f32>, Vec<f32>) = (
            (0..n).map(|k| coordinate(k, 1)).collect(),
            (0..n).map(|k| coordinate(k, 7)).collect(),
            (0..n).map(|k| coordinate(k, 13)).collect(),
        );
        let points = Coordinates {
            x: &x,
            y: &y,
            z: &z,
        };
        let range_sets: [&[(usize, usize)]; 5] = [
            &[(0, n)],
            &[(3, 4), (10, 27), (40, 40), (100, 133), (500, 517)],
            &[(0, 1), (1, 2), (2, 18), (18, 50)],
            &[],
            &[(650, 700), (0, 5)],
        ];
        for backend in Backend::available() {
            for ranges in range_sets {
                for (centre, limit2, skip) in [
                    ([0.3, 0.4, 0.35], 0.09, 15),
                    ([x[20], y[20], z[20]], 0.04, 20),
                    ([0.0, 0.0, 0.0], 10.0, 700),
                    ([0.5, 0.5, 0.5], 0.0, 0),
                ] {
                    let mut out = vec![99];
                    let sphere = Sphere {
                        centre,
                        limit2,
                        skip,
                    };
                    select_within(backend, points, sphere, ranges, &mut out);
                    let mut expected = vec![99];
                    expected.extend(reference(points, ranges, centre, limit2, skip));
                    assert_eq!(out, expected, "{} {ranges:?} {centre:?}", backend.name());
                }
            }
        }
    }
}
