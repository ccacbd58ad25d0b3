//! The solid of a scene as a signed distance: the tank's walls, the obstacle boxes and the
//! obstacle meshes, each the union of the l0 cubes around its lattice points (so the surface
//! lies half a spacing beyond the outermost wall layer, where the particle model's wall face
//! is, and the fluid touches the same walls whose sums it reads). Positive in the fluid,
//! negative inside a wall; its gradient, the normal, points into the fluid.

use std::collections::HashSet;

use super::Mesh;

/// An axis-aligned box `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Cuboid {
    /// The signed distance to the box (positive outside) and its gradient.
    fn distance(&self, x: [f64; 3]) -> (f64, [f64; 3]) {
        let q: [f64; 3] = std::array::from_fn(|k| (self.min[k] - x[k]).max(x[k] - self.max[k]));
        let sign = |k: usize| {
            if x[k] < 0.5 * (self.min[k] + self.max[k]) {
                -1.0
            } else {
                1.0
            }
        };
        let outside: [f64; 3] = q.map(|v| v.max(0.0));
        let length = (outside[0].powi(2) + outside[1].powi(2) + outside[2].powi(2)).sqrt();
        if length > 0.0 {
            return (
                length,
                std::array::from_fn(|k| sign(k) * outside[k] / length),
            );
        }
        let axis = (0..3).fold(0, |a, k| if q[k] > q[a] { k } else { a });
        let mut normal = [0.0; 3];
        normal[axis] = sign(axis);
        (q[axis], normal)
    }

    /// Whether `x` lies more than `margin` inside the box along every axis (its distance
    /// below `-margin`).
    fn holds_deeper_than(&self, x: [f64; 3], margin: f64) -> bool {
        (0..3).all(|k| x[k] > self.min[k] + margin && x[k] < self.max[k] - margin)
    }

    /// Whether `x` lies more than `margin` outside the box along some axis (its distance
    /// above `margin`).
    fn is_farther_than(&self, x: [f64; 3], margin: f64) -> bool {
        (0..3).any(|k| x[k] < self.min[k] - margin || x[k] > self.max[k] + margin)
    }
}

/// The walls: an open-top tank (the `outer` box less the `inner` one, open upwards) and
/// the obstacles, boxes and meshes (whose surface is the mesh's own).
#[derive(Clone, Debug)]
pub struct Solid {
    pub outer: Cuboid,
    /// The tank's interior; its top is at infinity.
    pub inner: Cuboid,
    pub obstacles: Vec<ObstacleSolid>,
}

/// A mesh obstacle as the lattice sees it: the l0 cubes of its lattice points inside it (its
/// virtual wall points). On a slope they make a staircase; a fluid particle kept off the
/// mesh's own surface instead, while its sums come from the staircase, set still water on a
/// 30-degree slope moving at 0.2 m/s within 1 s (docs/walls.md).
#[derive(Clone, Debug)]
pub struct MeshWall {
    pub mesh: Mesh,
    /// Lattice indices of the cubes.
    cells: HashSet<[i64; 3]>,
    anchor: [f64; 3],
    l0: f64,
}

impl MeshWall {
    /// The cubes of those of `points` (lattice points of spacing `l0` from `anchor`) that lie
    /// inside `mesh`.
    pub fn new(mesh: Mesh, points: &[[f64; 3]], anchor: [f64; 3], l0: f64) -> Self {
        let index =
            |p: &[f64; 3]| std::array::from_fn(|k| ((p[k] - anchor[k]) / l0).round() as i64);
        let cells = points
            .iter()
            .filter(|&&p| mesh.contains(p))
            .map(index)
            .collect();
        MeshWall {
            mesh,
            cells,
            anchor,
            l0,
        }
    }

    fn cube(&self, c: [i64; 3]) -> Cuboid {
        let centre: [f64; 3] = std::array::from_fn(|k| self.anchor[k] + c[k] as f64 * self.l0);
        Cuboid {
            min: centre.map(|v| v - 0.5 * self.l0),
            max: centre.map(|v| v + 0.5 * self.l0),
        }
    }

    /// Whether `x` is more than `margin` from every cube: beyond the mesh's bounds, which
    /// hold the cubes' centres, by half a spacing and `margin`.
    fn is_farther_than(&self, x: [f64; 3], margin: f64) -> bool {
        let [lo, hi] = self.mesh.bounds;
        let reach = 0.5 * self.l0 + margin;
        (0..3).any(|k| x[k] < lo[k] - reach || x[k] > hi[k] + reach)
    }

    /// The signed distance to the cubes' union where it is below half a spacing (`None`
    /// further out); inside, to the nearest face that no other cube covers.
    fn distance(&self, x: [f64; 3]) -> Option<(f64, [f64; 3])> {
        // Beyond 1.5 l0 of every cube (2 l0 of the bounds) nothing is within half a spacing.
        if self.is_farther_than(x, 1.5 * self.l0) {
            return None;
        }
        let here: [i64; 3] =
            std::array::from_fn(|k| ((x[k] - self.anchor[k]) / self.l0).round() as i64);
        if self.cells.contains(&here) {
            let cube = self.cube(here);
            let mut best: Option<(f64, [f64; 3])> = None;
            for k in 0..3 {
                for (side, depth) in [(-1, x[k] - cube.min[k]), (1, cube.max[k] - x[k])] {
                    let mut next = here;
                    next[k] += side;
                    if !self.cells.contains(&next) && best.is_none_or(|b| depth < -b.0) {
                        let mut normal = [0.0; 3];
                        normal[k] = side as f64;
                        best = Some((-depth, normal));
                    }
                }
            }
            // Deep inside, no face of its own cube is exposed: the mesh's own surface.
            return best.or_else(|| self.mesh.distance(x, f64::MAX));
        }
        let mut best: Option<(f64, [f64; 3])> = None;
        for offset in 0..27 {
            let c = [
                here[0] + offset / 9 - 1,
                here[1] + (offset / 3) % 3 - 1,
                here[2] + offset % 3 - 1,
            ];
            if self.cells.contains(&c) {
                let (d, n) = self.cube(c).distance(x);
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d, n));
                }
            }
        }
        best.filter(|b| b.0 < 0.5 * self.l0)
    }
}

/// One obstacle's solid alone: a moving obstacle's, at its place in the scene.
#[derive(Clone, Debug)]
pub enum ObstacleSolid {
    Box(Cuboid),
    Mesh(Box<MeshWall>),
}

impl ObstacleSolid {
    /// The signed distance and normal as [`Solid::distance`] gives them (`None` where a
    /// mesh's is not exact, beyond half a spacing of it).
    pub fn distance(&self, x: [f64; 3]) -> Option<(f64, [f64; 3])> {
        match self {
            ObstacleSolid::Box(b) => Some(b.distance(x)),
            ObstacleSolid::Mesh(m) => m.distance(x),
        }
    }

    /// Whether `x` is surely more than `margin` from the obstacle (its distance, where
    /// [`ObstacleSolid::distance`] gives one, above `margin`).
    pub fn is_farther_than(&self, x: [f64; 3], margin: f64) -> bool {
        match self {
            ObstacleSolid::Box(b) => b.is_farther_than(x, margin),
            ObstacleSolid::Mesh(m) => m.is_farther_than(x, margin),
        }
    }
}

impl Solid {
    /// The signed distance from `x` to the walls (positive in the fluid) and the unit normal
    /// pointing away from the nearest wall: exact within half a spacing of a mesh obstacle,
    /// and at any distance from the tank and the boxes; further from a mesh it may be larger
    /// (the contact stages read it only within half a spacing).
    pub fn distance(&self, x: [f64; 3]) -> (f64, [f64; 3]) {
        let (outer, n_outer) = self.outer.distance(x);
        let (inner, n_inner) = self.inner.distance(x);
        // The tank wall is `outer` minus `inner`: its distance is max(d_outer, -d_inner).
        let mut best = if outer > -inner {
            (outer, n_outer)
        } else {
            (-inner, n_inner.map(|v| -v))
        };
        for (d, n) in self.obstacles.iter().filter_map(|o| o.distance(x)) {
            if d < best.0 {
                best = (d, n);
            }
        }
        best
    }

    /// Whether [`Solid::distance`] at `x` is surely above `margin`: a test of a few
    /// comparisons, true for most of the fluid, so that the stages that act only near a
    /// wall skip the distance there (the tank's interior shrunk by `margin`, every obstacle's
    /// bounds grown by it).
    pub fn is_farther_than(&self, x: [f64; 3], margin: f64) -> bool {
        self.inner.holds_deeper_than(x, margin)
            && self.obstacles.iter().all(|o| o.is_farther_than(x, margin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tank() -> Solid {
        Solid {
            outer: Cuboid {
                min: [-0.5; 3],
                max: [1.5, 1.0, 1.5],
            },
            inner: Cuboid {
                min: [0.0; 3],
                max: [1.0, f64::INFINITY, 1.0],
            },
            obstacles: vec![ObstacleSolid::Box(Cuboid {
                min: [0.4, 0.0, 0.4],
                max: [0.6, 0.2, 0.6],
            })],
        }
    }

    #[test]
    fn distances_to_floor_side_wall_and_obstacle() {
        let s = tank();
        let (d, n) = s.distance([0.2, 0.1, 0.2]);
        assert!((d - 0.1).abs() < 1e-12 && n == [0.0, 1.0, 0.0], "{d} {n:?}");
        let (d, n) = s.distance([0.95, 0.5, 0.5]);
        assert!(
            (d - 0.05).abs() < 1e-12 && n == [-1.0, 0.0, 0.0],
            "{d} {n:?}"
        );
        let (d, n) = s.distance([0.5, 0.25, 0.5]);
        assert!(
            (d - 0.05).abs() < 1e-12 && n == [0.0, 1.0, 0.0],
            "{d} {n:?}"
        );
        // Inside the floor: negative, the normal still pointing up into the fluid.
        let (d, n) = s.distance([0.2, -0.01, 0.3]);
        assert!(
            (d + 0.01).abs() < 1e-12 && n == [0.0, 1.0, 0.0],
            "{d} {n:?}"
        );
        // Inside the obstacle, nearest its top.
        let (d, n) = s.distance([0.5, 0.19, 0.5]);
        assert!(
            (d + 0.01).abs() < 1e-12 && n == [0.0, 1.0, 0.0],
            "{d} {n:?}"
        );
        // Above the rim, outside the tank: the distance to the rim's edge.
        let (d, _) = s.distance([1.2, 1.3, 0.5]);
        assert!((d - 0.3).abs() < 1e-12, "{d}");
    }

    #[test]
    fn a_point_said_to_be_farther_than_a_margin_is() {
        let s = tank();
        let mut seed = 7_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for margin in [0.0, 0.05, 0.2] {
            let mut farther = 0;
            for _ in 0..20_000 {
                let x = [2.2 * next() - 0.6, 1.8 * next() - 0.6, 2.2 * next() - 0.6];
                let d = s.distance(x).0;
                if s.is_farther_than(x, margin) {
                    farther += 1;
                    assert!(d > margin, "{x:?}: {d} within {margin}");
                }
                // Inside the tank, beyond the margin's reach of its walls and the obstacle's
                // bounds, the test must say so.
                let clear = (0..3).all(|k| x[k] > margin && x[k] < 1.0 - margin)
                    && (0..3).any(|k| {
                        let (lo, hi) = ([0.4, 0.0, 0.4][k], [0.6, 0.2, 0.6][k]);
                        x[k] < lo - margin || x[k] > hi + margin
                    });
                assert!(!clear || s.is_farther_than(x, margin), "{x:?}");
            }
            assert!(farther > 500, "{farther} of 20000 at {margin}");
        }
    }
}
