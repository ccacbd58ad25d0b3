//! The walls of a run under the geometry model: the solid's signed distance and the binned
//! virtual wall points, built once per run, and what a fluid particle reads of them.

use mps_kernels::Real;

use super::solid::Solid;
use super::sums::{WallPoints, WallSums};
use super::WallShape;
use crate::scene::Parameters;

pub struct WallGeometry {
    solid: Solid,
    points: WallPoints,
}

impl WallGeometry {
    /// The walls of `shape` at the scene's radii.
    pub fn new(shape: &WallShape, parameters: &Parameters) -> Self {
        WallGeometry {
            solid: shape.solid.clone(),
            points: WallPoints::new(
                &shape.points,
                parameters.density_radius(),
                parameters.laplacian_radius(),
            ),
        }
    }

    /// The signed distance to the walls at `x` and the normal there.
    pub fn distance<R: Real>(&self, x: &[R; 3]) -> (R, [R; 3]) {
        let (d, n) = self.solid.distance(x.map(Real::as_f64));
        (<R as Real>::from_f64(d), n.map(<R as Real>::from_f64))
    }

    /// The walls' sums at `x`.
    pub fn sums<R: Real>(&self, x: &[R; 3]) -> WallSums<R> {
        self.points.sums(x.map(Real::as_f64)).cast()
    }
}
