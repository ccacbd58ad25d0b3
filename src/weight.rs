//! The MPS weight function of the textbook.

use mps_kernels::Real;

/// `w(r) = re / r - 1` inside the radius `re`, 0 outside.
#[inline(always)]
pub fn weight<R: Real>(r: R, re: R) -> R {
    if r < re {
        re / r - R::one()
    } else {
        R::zero()
    }
}
