//! The O(N^2) search of the paper's baseline: kept for tests and benchmarks only.

use mps_kernels::Real;

use super::list::{distance2, NeighbourList};

/// Every `j != i` within `radius` of each particle `i` that `has_row` accepts, ascending.
pub fn all_pairs<R, H>(positions: &[[R; 3]], has_row: H, radius: f64) -> NeighbourList
where
    R: Real,
    H: Fn(usize) -> bool + Sync,
{
    let radius2 = <R as Real>::from_f64(radius * radius);
    let mut list = NeighbourList::new(radius);
    list.rebuild(positions.len(), |i, out| {
        if !has_row(i) {
            return;
        }
        let pi = &positions[i];
        out.extend(
            positions
                .iter()
                .enumerate()
                .filter(|&(j, pj)| j != i && distance2(pi, pj) < radius2)
                .map(|(j, _)| j as u32),
        );
    });
    list
}
