//! How the rows of one linear system are spread over processes, as the solvers see it: each
//! process holds its own rows first and then copies of the rows of others that its rows couple
//! to (the halo). Vector updates and dot products run over the own rows, a dot product is
//! summed over the processes in a fixed order, and the halo of a vector is refreshed from its
//! owners before every product with the matrix. One process is [`WholeSystem`]: every row is
//! its own, nothing is exchanged, and CG does exactly what it did before.
//!
//! The trait moves plain words, so that one object serves CG's vectors (f32 or f64), the
//! multigrid's hierarchy (in its own precision) and its integer aggregate ids alike; typed
//! callers go through [`refresh_halo`] ([`HaloValue`]: f32, f64, u32, u64).

use bytemuck::Pod;

/// The solvers' view of a row distribution. Every process calls each method together.
pub trait Distribution {
    /// Rows this process owns: the first `owned_rows` of every vector.
    fn owned_rows(&self, rows: usize) -> usize;
    /// The own rows that couple to no halo row, numbered first: their product with the
    /// matrix runs while the halo travels. 0 (the default): none is known to.
    fn interior_rows(&self) -> usize {
        0
    }
    /// This process's place among them, from 0 (the order of [`Distribution::all_gather`]).
    fn process(&self) -> usize;
    /// `local` summed over every process, in an order that does not depend on timing.
    fn sum(&self, local: f64) -> f64;
    /// The halo entries of `v` (those after the own rows) from their owners, 4-byte values,
    /// with `during` run on `v` while they travel (`v`'s halo as it was; the new one is
    /// written after `during` returns).
    fn refresh_halo_4(&self, v: &mut [u32], during: &mut dyn FnMut(&[u32]));
    /// As [`Distribution::refresh_halo_4`], for 8-byte values.
    fn refresh_halo_8(&self, v: &mut [u64], during: &mut dyn FnMut(&[u64]));
    /// Every process's `local` bytes joined in process order (the same on every process).
    fn all_gather(&self, local: &[u8]) -> Vec<u8>;
    /// One process with every row: what [`WholeSystem`] is.
    fn is_whole(&self) -> bool {
        false
    }
}

/// A value whose halo entries can be refreshed: one of 4 or 8 bytes.
pub trait HaloValue: Pod {
    /// The halo entries of `v` from their owners, with `during` run on `v` while they travel.
    fn refresh(distribution: &dyn Distribution, v: &mut [Self], during: &mut dyn FnMut(&[Self]));
}

macro_rules! halo_value {
    ($method:ident: $($t:ty),*) => {$(
        impl HaloValue for $t {
            fn refresh(
                distribution: &dyn Distribution,
                v: &mut [Self],
                during: &mut dyn FnMut(&[Self]),
            ) {
                let words = bytemuck::cast_slice_mut(v);
                distribution.$method(words, &mut |words| during(bytemuck::cast_slice(words)));
            }
        }
    )*};
}
halo_value!(refresh_halo_4: u32, f32);
halo_value!(refresh_halo_8: u64, f64);

/// The halo entries of `v` from their owners.
pub fn refresh_halo<T: HaloValue>(distribution: &dyn Distribution, v: &mut [T]) {
    T::refresh(distribution, v, &mut |_| {});
}

/// The halo entries of `v` from their owners, with `during` run on `v` (its old halo) while
/// they travel.
pub fn refresh_halo_around<T: HaloValue>(
    distribution: &dyn Distribution,
    v: &mut [T],
    during: &mut dyn FnMut(&[T]),
) {
    T::refresh(distribution, v, during);
}

/// The whole system in one process.
#[derive(Clone, Copy, Debug, Default)]
pub struct WholeSystem;

impl Distribution for WholeSystem {
    fn owned_rows(&self, rows: usize) -> usize {
        rows
    }

    fn process(&self) -> usize {
        0
    }

    fn sum(&self, local: f64) -> f64 {
        local
    }

    fn refresh_halo_4(&self, v: &mut [u32], during: &mut dyn FnMut(&[u32])) {
        during(v);
    }

    fn refresh_halo_8(&self, v: &mut [u64], during: &mut dyn FnMut(&[u64])) {
        during(v);
    }

    fn all_gather(&self, local: &[u8]) -> Vec<u8> {
        local.to_vec()
    }

    fn is_whole(&self) -> bool {
        true
    }
}
