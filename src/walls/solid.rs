//! The solid of a scene as a signed distance: the tank's walls and the obstacle boxes, each
//! the union of the l0 cubes around its lattice points (so the surface lies half a spacing
//! beyond the outermost wall layer, where the particle model's wall face is). Positive in the
//! fluid, negative inside a wall; its gradient, the normal, points into the fluid.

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
}

/// The walls: an open-top tank (the `outer` box less the `inner` one, open upwards),
/// obstacle boxes and obstacle meshes (whose surface is the mesh's own).
#[derive(Clone, Debug)]
pub struct Solid {
    pub outer: Cuboid,
    /// The tank's interior; its top is at infinity.
    pub inner: Cuboid,
    pub obstacles: Vec<Cuboid>,
    pub meshes: Vec<Mesh>,
}

impl Solid {
    /// The signed distance from `x` to the walls (positive in the fluid) and the unit normal
    /// pointing away from the nearest wall.
    pub fn distance(&self, x: [f64; 3]) -> (f64, [f64; 3]) {
        let (outer, n_outer) = self.outer.distance(x);
        let (inner, n_inner) = self.inner.distance(x);
        // The tank wall is `outer` minus `inner`: its distance is max(d_outer, -d_inner).
        let mut best = if outer > -inner {
            (outer, n_outer)
        } else {
            (-inner, n_inner.map(|v| -v))
        };
        for b in &self.obstacles {
            let (d, n) = b.distance(x);
            if d < best.0 {
                best = (d, n);
            }
        }
        for mesh in &self.meshes {
            // Only a surface nearer than the best so far can be nearer.
            if let Some((d, n)) = mesh.distance(x, best.0.abs()) {
                if d < best.0 {
                    best = (d, n);
                }
            }
        }
        best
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
            obstacles: vec![Cuboid {
                min: [0.4, 0.0, 0.4],
                max: [0.6, 0.2, 0.6],
            }],
            meshes: Vec::new(),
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
}
