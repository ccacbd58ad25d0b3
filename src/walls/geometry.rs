//! The walls of a run under the geometry model: the solid's signed distance and the binned
//! virtual wall points, built once per run, and what a fluid particle reads of them.
//!
//! The walls never move, so the points near each fluid particle are listed with the fluid's
//! neighbour list, at its radius and at the positions it was built at: while that list covers
//! the Laplacian radius (Verlet's rule, [`crate::neighbours`]), so does this one, and the sums
//! read only its points instead of scanning the bins at every step. A particle that has moved
//! less than half the skin since its row was listed keeps the row through a rebuild
//! ([`WallGeometry::refresh`]): the fluid list is rebuilt for its fastest particles, and most
//! of those by the walls are slower.

use mps_kernels::{Backend, Real};

use super::solid::{ObstacleSolid, Solid};
use super::sums::{WallPoints, WallSums};
use super::WallShape;
use crate::chunked_rows::ChunkedRows;
use crate::neighbours::{distance2, Neighbourhood};
use crate::particles::{ParticleType, Particles};
use crate::scene::description::Motion;
use crate::scene::Parameters;

pub struct WallGeometry {
    solid: Solid,
    points: WallPoints,
    /// Per particle, the points within the list radius of where its row was listed (fluid
    /// particles only).
    near: ChunkedRows<u32, Listed>,
    /// The rows of the rebuild before, which rows of `near` are copied from.
    previous: ChunkedRows<u32, Listed>,
    /// The neighbour-list rebuild `near` belongs to.
    near_rebuild: Option<usize>,
    /// The moving obstacles (`crate::walls::motion`), read where they are now.
    bodies: Vec<MovingWall>,
}

/// Whose row of wall points it is and where it was listed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Listed {
    id: u32,
    at: [f64; 3],
}

impl Listed {
    /// A particle without a row: never kept.
    const NONE: Listed = Listed {
        id: u32::MAX,
        at: [f64::NAN; 3],
    };
}

impl Default for Listed {
    fn default() -> Self {
        Listed::NONE
    }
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
            previous: ChunkedRows::default(),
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

    /// Lists the points near each fluid particle again if `hood` was rebuilt since. A
    /// particle within half the skin of where its row of the rebuild before was listed keeps
    /// that row: the points never move, so it still holds every point within the Laplacian
    /// radius of wherever Verlet's rule lets the particle go before the next rebuild, and the
    /// sums over it (a superset, ascending, every point's distance tested) are the same bits.
    pub fn refresh<R: Real>(&mut self, particles: &Particles<R>, hood: &Neighbourhood<R>) {
        if self.near_rebuild == Some(hood.rebuilds()) {
            return;
        }
        // Only the rebuild just before was renumbered along with this one's particles.
        let follows = self.near_rebuild.map(|r| r + 1) == Some(hood.rebuilds());
        std::mem::swap(&mut self.near, &mut self.previous);
        let (points, previous) = (&self.points, &self.previous);
        let radius = hood.list().radius();
        let keep = 0.5 * (radius - points.laplacian_radius());
        let (built_at, kind, id) = (hood.built_at(), &particles.kind, &particles.id);
        let previous_index = hood.previous_index();
        self.near.rebuild(built_at.len(), |i, out| {
            if !hood.has_row(i) || kind[i] != ParticleType::Fluid {
                return Listed::NONE;
            }
            let at = built_at[i].map(Real::as_f64);
            let old = previous_index[i] as usize;
            if follows && old < previous.len() {
                let listed = *previous.datum(old);
                if listed.id == id[i] && distance2(&at, &listed.at) <= keep * keep {
                    out.extend_from_slice(previous.row(old));
                    return listed;
                }
            }
            points.near(at, radius, out);
            Listed { id: id[i], at }
        });
        self.near_rebuild = Some(hood.rebuilds());
    }

    /// Rows kept through the last refresh: listed elsewhere than where the list was built.
    #[cfg(test)]
    fn kept_rows<R: Real>(&self, hood: &Neighbourhood<R>) -> usize {
        (0..self.near.len())
            .filter(|&i| {
                let at = self.near.datum(i).at;
                !at[0].is_nan() && at != hood.built_at()[i].map(Real::as_f64)
            })
            .count()
    }

    /// Whether the signed distance at `x` ([`WallGeometry::surface`]) is surely above
    /// `margin`.
    pub fn is_farther_than<R: Real>(&self, x: &[R; 3], margin: f64) -> bool {
        let x = x.map(Real::as_f64);
        self.solid.is_farther_than(x, margin)
            && (self.bodies.iter()).all(|b| b.solid.is_farther_than(b.at_rest(x), margin))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::SearchMethod;
    use crate::particle_set::ParticleSet;
    use crate::scene::{Scene, SceneDescription};
    use crate::walls::WallModel;

    #[test]
    fn rows_kept_through_a_rebuild_give_the_sums_of_a_fresh_listing() {
        let mut d = SceneDescription::load("dam-break-obstacle").expect("a built-in scene");
        d.particles.spacing = 0.05;
        d.mps.wall_model = Some(WallModel::Geometry);
        let scene = Scene::new(d).expect("a valid scene");
        let p = &scene.parameters;
        let skin = 0.2;
        let backend = Backend::detect();
        let mut set = ParticleSet::<f64>::new(&scene, SearchMethod::CellGrid, skin, backend);
        let list_radius = p.laplacian_radius() + skin * p.l0;
        let shape = scene.walls.as_ref().expect("geometry walls");
        let mut walls = WallGeometry::new(shape, p, list_radius, backend);
        set.neighbourhood.rebuild(&mut set.particles);
        walls.refresh(&set.particles, &set.neighbourhood);
        assert_eq!(walls.kept_rows(&set.neighbourhood), 0);
        // Every third particle moves by 0.3 l0, beyond half the skin; the rest by 0.09 l0.
        let step = |i: usize, length: f64| {
            let a = 0.7 * i as f64;
            [a.cos() * a.sin(), a.sin() * a.sin(), a.cos()].map(|u| u * length * p.l0)
        };
        let fluid: Vec<usize> = set.particles.indices_of(ParticleType::Fluid).collect();
        for &i in &fluid {
            let length = if i % 3 == 0 { 0.3 } else { 0.09 };
            let d = step(i, length);
            (0..3).for_each(|k| set.particles.position[i][k] += d[k]);
        }
        set.neighbourhood.rebuild(&mut set.particles);
        walls.refresh(&set.particles, &set.neighbourhood);
        let kept = walls.kept_rows(&set.neighbourhood);
        assert!(
            kept > fluid.len() / 3,
            "{kept} of {} rows kept",
            fluid.len()
        );
        let mut fresh = WallGeometry::new(shape, p, list_radius, backend);
        fresh.refresh(&set.particles, &set.neighbourhood);
        // Anywhere Verlet's rule lets a particle go before the next rebuild: half the skin.
        for i in set.particles.indices_of(ParticleType::Fluid) {
            let d = step(i + 1, 0.5 * skin);
            let x: [f64; 3] = std::array::from_fn(|k| set.particles.position[i][k] + d[k]);
            assert_eq!(walls.sums(i, &x), fresh.sums(i, &x), "particle {i}");
            assert_eq!(walls.viscous(i, &x), fresh.viscous(i, &x), "particle {i}");
        }
    }
}
