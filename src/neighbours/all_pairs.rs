//! The O(N^2) search of the paper's baseline: kept for tests and benchmarks only.

use mps_kernels::Real;

use super::list::{distance2, NeighbourList};

/// Every `j != i` within `radius` of each particle `i` that `has_row` accepts, ascending.
pub fn all_pairs<R, H>(positions: &[[R; 3]], has_row: H, radius: f64) -> NeighbourList
where
    R: Real,
    H: Fn(usize) -> bool + Sync,
{
    let mut list = NeighbourList::new(radius);
    all_pairs_into(positions, has_row, &mut list, &mut NeighbourList::new(0.0));
    list
}

/// Refills `list` and `inner` (a smaller radius) with all pairs, like [`all_pairs`].
pub fn all_pairs_into<R, H>(
    positions: &[[R; 3]],
    has_row: H,
    list: &mut NeighbourList,
    inner: &mut NeighbourList,
) where
    R: Real,
    H: Fn(usize) -> bool + Sync,
{
    let radius2 = <R as Real>::from_f64(list.radius() * list.radius());
    let inner2 = <R as Real>::from_f64(inner.radius() * inner.radius());
    list.rebuild_with_inner(inner, positions.len(), |i, out, inner_out| {
        if !has_row(i) {
            return;
        }
        let pi = &positions[i];
        for (j, pj) in positions.iter().enumerate() {
            let r2 = distance2(pi, pj);
            if j != i && r2 < radius2 {
                out.push(j as u32);
                if r2 < inner2 {
                    inner_out.push(j as u32);
                }
            }
        }
    });
}
