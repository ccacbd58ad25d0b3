//! An obstacle given as a closed triangle mesh (an STL file, binary or ASCII): its signed
//! distance from a BVH over its triangles (dimforge's parry), inside told by the
//! angle-weighted pseudo-normals (Baerentzen & Aanaes 2005).

use std::path::Path;

use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

/// A closed, consistently oriented triangle mesh in scene coordinates.
#[derive(Clone)]
pub struct Mesh {
    triangles: TriMesh,
    /// Its bounding box `[min, max]`.
    pub bounds: [[f64; 3]; 2],
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("triangles", &self.triangles.indices().len())
            .field("bounds", &self.bounds)
            .finish()
    }
}

impl Mesh {
    /// Reads `path`, scales it by `scale` about the origin and moves it by `offset`.
    pub fn load(path: &Path, scale: f64, offset: [f64; 3]) -> Result<Self, String> {
        let shown = path.display();
        let mut file = std::fs::File::open(path)
            .map_err(|e| format!("cannot read the mesh file {shown}: {e}"))?;
        let stl = stl_io::read_stl(&mut file)
            .map_err(|e| format!("{shown} is not an STL file (binary or ASCII): {e}"))?;
        let vertices: Vec<[f64; 3]> = stl
            .vertices
            .iter()
            .map(|v| std::array::from_fn(|k| f64::from(v.0[k]) * scale + offset[k]))
            .collect();
        let triangles: Vec<[u32; 3]> = stl
            .faces
            .iter()
            .map(|f| f.vertices.map(|v| v as u32))
            .collect();
        Self::new(vertices, triangles).map_err(|e| format!("the mesh {shown} {e}"))
    }

    /// A mesh of these triangles (indices into `vertices`); an error names what is wrong
    /// with it ("is not closed: ...").
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self, String> {
        if triangles.is_empty() {
            return Err("has no triangles".into());
        }
        if vertices.iter().flatten().any(|v| !v.is_finite()) {
            return Err("has a vertex that is not a finite point".into());
        }
        if triangles
            .iter()
            .flatten()
            .any(|&i| i as usize >= vertices.len())
        {
            return Err("has a triangle whose vertex does not exist".into());
        }
        // STL repeats a shared vertex in every facet: one index per distinct point.
        let (vertices, mut triangles) = merge_duplicates(&vertices, &triangles);
        triangles.retain(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        check_closed(&triangles)?;
        // Outward normals give a positive volume; a mesh written inside out is turned.
        if signed_volume(&vertices, &triangles) < 0.0 {
            triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        let bounds = vertices.iter().fold(
            [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]],
            |[lo, hi], v| {
                [
                    std::array::from_fn(|k| lo[k].min(v[k])),
                    std::array::from_fn(|k| hi[k].max(v[k])),
                ]
            },
        );
        let points = vertices
            .iter()
            .map(|v| Vector::new(v[0], v[1], v[2]))
            .collect();
        let flags = TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES;
        let triangles = TriMesh::with_flags(points, triangles, flags)
            .map_err(|e| format!("cannot be indexed for distance queries: {e}"))?;
        Ok(Mesh { triangles, bounds })
    }

    /// The signed distance from `x` to the surface (positive outside the mesh, in the fluid)
    /// and the unit normal pointing away from the mesh; `None` where the surface is further
    /// than `reach`, or `x` is outside the bounds by more than `reach`.
    pub fn distance(&self, x: [f64; 3], reach: f64) -> Option<(f64, [f64; 3])> {
        let [lo, hi] = self.bounds;
        if (0..3).any(|k| x[k] < lo[k] - reach || x[k] > hi[k] + reach) {
            return None;
        }
        let point = Vector::new(x[0], x[1], x[2]);
        let projection = self
            .triangles
            .project_local_point_with_max_dist(point, false, reach)?;
        let away = point - projection.point;
        let length = away.length();
        let sign = if projection.is_inside { -1.0 } else { 1.0 };
        let normal = if length > 0.0 {
            let n = away * (sign / length);
            [n.x, n.y, n.z]
        } else {
            [0.0; 3]
        };
        Some((sign * length, normal))
    }
}

impl Mesh {
    /// Whether `x` lies inside the mesh.
    pub fn contains(&self, x: [f64; 3]) -> bool {
        let [lo, hi] = self.bounds;
        (0..3).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
            && self
                .triangles
                .contains_local_point(Vector::new(x[0], x[1], x[2]))
    }
}

/// The distinct points of `vertices` and the triangles over them.
fn merge_duplicates(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut index: std::collections::HashMap<[u64; 3], u32> = Default::default();
    let mut distinct = Vec::new();
    let renumbered: Vec<u32> = vertices
        .iter()
        .map(|v| {
            *index.entry(v.map(f64::to_bits)).or_insert_with(|| {
                distinct.push(*v);
                distinct.len() as u32 - 1
            })
        })
        .collect();
    let triangles = triangles
        .iter()
        .map(|t| t.map(|i| renumbered[i as usize]))
        .collect();
    (distinct, triangles)
}

/// Every edge must be shared by exactly two triangles, once in each direction.
fn check_closed(triangles: &[[u32; 3]]) -> Result<(), String> {
    let mut edges: std::collections::HashMap<(u32, u32), i32> = Default::default();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    match edges.iter().find(|(_, &count)| count != 2) {
        None => Ok(()),
        Some((&(a, b), &count)) => Err(format!(
            "is not closed: the edge between vertices {a} and {b} belongs to {count} \
             triangle(s), not 2 (a closed surface is needed to tell inside from outside)"
        )),
    }
}

/// The volume the triangles enclose, positive for outward normals.
fn signed_volume(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let cross = [
                b[1] * c[2] - b[2] * c[1],
                b[2] * c[0] - b[0] * c[2],
                b[0] * c[1] - b[1] * c[0],
            ];
            (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube `[0, 1]^3`, its triangles wound outwards (`inside_out` turns them).
    fn cube(inside_out: bool) -> Mesh {
        let vertices = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let mut faces = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        if inside_out {
            faces.iter_mut().for_each(|t: &mut [u32; 3]| t.swap(1, 2));
        }
        Mesh::new(vertices, faces).expect("a closed cube")
    }

    #[test]
    fn the_cube_has_signed_distances_and_outward_normals_either_way_it_is_wound() {
        for inside_out in [false, true] {
            let c = cube(inside_out);
            let (d, n) = c.distance([0.5, 1.25, 0.5], 1.0).unwrap();
            assert!(
                (d - 0.25).abs() < 1e-12 && n == [0.0, 1.0, 0.0],
                "{d} {n:?}"
            );
            let (d, n) = c.distance([0.5, 0.9, 0.4], 1.0).unwrap();
            assert!((d + 0.1).abs() < 1e-12, "{d}");
            assert!((n[1] - 1.0).abs() < 1e-12, "{n:?}");
            let (d, _) = c.distance([0.2, 0.5, 0.5], 1.0).unwrap();
            assert!((d + 0.2).abs() < 1e-12, "{d}");
            assert!(c.distance([3.0, 0.5, 0.5], 1.0).is_none());
        }
    }

    #[test]
    fn an_open_mesh_is_refused() {
        let mut faces: Vec<[u32; 3]> = vec![[0, 1, 2], [0, 2, 3], [0, 3, 1]];
        let e = Mesh::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            faces.clone(),
        )
        .unwrap_err();
        assert!(e.contains("not closed"), "{e}");
        faces.push([1, 3, 2]);
        let tetrahedron = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(Mesh::new(tetrahedron, faces).is_ok());
    }
}
