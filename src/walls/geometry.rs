//! The walls of a run under the geometry model: the solid's signed distance and the binned
//! virtual wall points, built once per run, and what a fluid particle reads of them.
//!
//! The walls never move, so the points near each fluid particle are listed with the fluid's
//! neighbour list, at its radius and at the positions it was built at: while that list covers
//! the Laplacian radius (Verlet's rule, [`crate::neighbours`]), so does this one, and the sums
//! read only its points instead of scanning the bins at every step.

use mps_kernels::{Backend, Real};

use super::solid::{ObstacleSolid, Solid};
use super::sums::{WallPoints, WallSums};
use super::WallShape;
use crate::chunked_rows::ChunkedRows;
use crate::neighbours::Neighbourhood;
use crate::particles::{ParticleType, Particles};
use crate::scene::description::Motion;
use crate::scene::Parameters;

pub struct WallGeometry {
    solid: Solid,
    points: WallPoints,
    /// Per particle, the points within the list radius of where the neighbour list was built
    /// (fluid particles only).
    near: ChunkedRows<u32, ()>,
    /// The neighbour-list rebuild `near` belongs to.
    near_rebuild: Option<usize>,
    /// The moving obstacles (`crate::walls::motion`), read where they are now.
    bodies: Vec<MovingWall>,
}

/// A moving obstacle: its points and solid at its place in the scene, its path, and where
/// and how fast it is in the current step.
struct MovingWall {
    points: WallPoints,
    solid: ObstacleSolid,
    motion: Motion,
    displacement: [f64; 3],
    velocity: [f64; 3],
}

impl MovingWall {
    /// `x` in the obstacle's own frame, its place in the scene.
    fn at_rest(&self, x: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| x[k] - self.displacement[k])
    }
}

impl WallGeometry {
    /// The walls of `shape` at the scene's radii, for neighbour lists of `list_radius`
    /// whose candidate test runs on `backend`.
    pub fn new(
        shape: &WallShape,
        parameters: &Parameters,
        list_radius: f64,
        backend: Backend,
    ) -> Self {
        let bin = |points: &[[f64; 3]]| {
            WallPoints::new(
                points,
                parameters.density_radius(),
                parameters.laplacian_radius(),
                0.5 * list_radius,
            )
            .with_backend(backend)
        };
        WallGeometry {
            solid: shape.solid.clone(),
            points: bin(&shape.points),
            near: ChunkedRows::default(),
            near_rebuild: None,
            bodies: (shape.bodies.iter())
                .map(|b| MovingWall {
                    points: bin(&b.points),
                    solid: b.solid.clone(),
                    motion: b.motion,
                    displacement: [0.0; 3],
                    velocity: [0.0; 3],
                })
                .collect(),
        }
    }

    /// Puts the moving obstacles where they are at the end of the step `(from, to]`, at
    /// its mean velocity.
    pub fn advance(&mut self, from: f64, to: f64) {
        for b in &mut self.bodies {
            b.displacement = b.motion.displacement(to);
            b.velocity = b.motion.step(from, to).1;
        }
    }

    /// Lists the points near each fluid particle again if `hood` was rebuilt since.
    pub fn refresh<R: Real>(&mut self, particles: &Particles<R>, hood: &Neighbourhood<R>) {
        if self.near_rebuild == Some(hood.rebuilds()) {
            return;
        }
        let (points, radius) = (&self.points, hood.list().radius());
        let (built_at, kind) = (hood.built_at(), &particles.kind);
        self.near.rebuild(built_at.len(), |i, out| {
            if hood.has_row(i) && kind[i] == ParticleType::Fluid {
                points.near(built_at[i].map(Real::as_f64), radius, out);
            }
        });
        self.near_rebuild = Some(hood.rebuilds());
    }

    /// The signed distance to the nearest wall at `x`, the normal there and the wall's
    /// velocity.
    pub fn surface<R: Real>(&self, x: &[R; 3]) -> (R, [R; 3], [R; 3]) {
        let x = x.map(Real::as_f64);
        let (mut d, mut n) = self.solid.distance(x);
        let mut u = [0.0; 3];
        for b in &self.bodies {
            if let Some((db, nb)) = b.solid.distance(b.at_rest(x)) {
                if db < d {
                    (d, n, u) = (db, nb, b.velocity);
                }
            }
        }
        let r = <R as Real>::from_f64;
        (r(d), n.map(r), u.map(r))
    }

    /// The walls' sums at fluid particle `i`, now at `x` (after [`WallGeometry::refresh`]).
    pub fn sums<R: Real>(&self, i: usize, x: &[R; 3]) -> WallSums<R> {
        let x = x.map(Real::as_f64);
        let mut sums = self.points.sums_over(x, self.near.row(i));
        for b in &self.bodies {
            sums.add_moving(&b.points.sums(b.at_rest(x)), b.velocity);
        }
        sums.cast()
    }

    /// What the viscosity needs of the walls at fluid particle `i`, now at `x`: `L`, and
    /// `sum_b u_b L_b` over the moving walls.
    pub fn viscous<R: Real>(&self, i: usize, x: &[R; 3]) -> (R, [R; 3]) {
        let x = x.map(Real::as_f64);
        let mut l = self.points.laplacian_over(x, self.near.row(i));
        let mut moving = [0.0; 3];
        for b in &self.bodies {
            let lb = b.points.laplacian(b.at_rest(x));
            l += lb;
            (0..3).for_each(|k| moving[k] += b.velocity[k] * lb);
        }
        let r = <R as Real>::from_f64;
        (r(l), moving.map(r))
    }
}
