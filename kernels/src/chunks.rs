//! Fixed-shape parallel loops: the work is split into chunks of a fixed size and combined
//! along a binary tree that depends only on the length, never on the thread count or on work
//! stealing, so reductions give the same bits on 1 or 32 cores.

/// Elements per leaf of the vector kernels: big enough to amortise a task, small enough to
/// load-balance 31 k-row vectors over a few cores.
pub const CHUNK: usize = 4096;

/// A bundle of equally long slices that can be cut at the same place.
pub trait Split: Sized + Send {
    fn len(&self) -> usize;
    fn split_at(self, mid: usize) -> (Self, Self);
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl<T: Sync> Split for &[T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        <[T]>::split_at(self, mid)
    }
}

impl<T: Send> Split for &mut [T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        <[T]>::split_at_mut(self, mid)
    }
}

macro_rules! impl_split_tuple {
    ($($name:ident $idx:tt),+) => {
        impl<$($name: Split),+> Split for ($($name,)+) {
            fn len(&self) -> usize {
                self.0.len()
            }
            fn split_at(self, mid: usize) -> (Self, Self) {
                $(let $name = self.$idx.split_at(mid);)+
                (($($name.0,)+), ($($name.1,)+))
            }
        }
    };
}
#[allow(non_snake_case)]
mod tuples {
    use super::Split;
    impl_split_tuple!(A 0, B 1);
    impl_split_tuple!(A 0, B 1, C 2);
    impl_split_tuple!(A 0, B 1, C 2, D 3);
}

/// Applies `leaf` to consecutive chunks of `chunk` elements, in parallel.
pub fn for_each_chunk<P, F>(parts: P, chunk: usize, leaf: &F)
where
    P: Split,
    F: Fn(P) + Sync,
{
    reduce_chunks(parts, chunk, &|p| leaf(p), &|(), ()| ());
}

/// `leaf` over consecutive chunks of `chunk` elements, combined along a fixed binary tree.
pub fn reduce_chunks<P, R, F, C>(parts: P, chunk: usize, leaf: &F, combine: &C) -> R
where
    P: Split,
    R: Send,
    F: Fn(P) -> R + Sync,
    C: Fn(R, R) -> R + Sync,
{
    let chunks = parts.len().div_ceil(chunk.max(1));
    if chunks <= 1 {
        return leaf(parts);
    }
    let mid = (chunks / 2) * chunk;
    let (left, right) = parts.split_at(mid);
    let (a, b) = rayon::join(
        || reduce_chunks(left, chunk, leaf, combine),
        || reduce_chunks(right, chunk, leaf, combine),
    );
    combine(a, b)
}
