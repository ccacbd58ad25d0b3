//! How the rows of one linear system are spread over processes, as CG sees it: each process
//! holds its own rows first and then copies of the rows of others that its rows couple to
//! (the halo). Vector updates and dot products run over the own rows, a dot product is
//! summed over the processes in a fixed order, and the halo of a vector is refreshed from
//! its owners before every product with the matrix. One process is [`WholeSystem`]: every
//! row is its own, nothing is exchanged, and CG does exactly what it did before.

/// The solver's view of a row distribution.
pub trait Distribution<V> {
    /// Rows this process owns: the first `owned_rows` of every vector.
    fn owned_rows(&self, rows: usize) -> usize;
    /// `local` summed over every process, in an order that does not depend on timing.
    fn sum(&self, local: f64) -> f64;
    /// The halo entries of `v` (those after the own rows) from their owners.
    fn refresh_halo(&self, v: &mut [V]);
    /// One process with every row: what [`WholeSystem`] is.
    fn is_whole(&self) -> bool {
        false
    }
}

/// The whole system in one process.
#[derive(Clone, Copy, Debug, Default)]
pub struct WholeSystem;

impl<V> Distribution<V> for WholeSystem {
    fn owned_rows(&self, rows: usize) -> usize {
        rows
    }

    fn sum(&self, local: f64) -> f64 {
        local
    }

    fn refresh_halo(&self, _: &mut [V]) {}

    fn is_whole(&self) -> bool {
        true
    }
}
