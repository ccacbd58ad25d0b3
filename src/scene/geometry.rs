//! The particles of a scene: a cubic lattice anchored at the tank's inner corner, classified
//! box by box with the textbook's rules and EPS margins (later rules override earlier ones).

use super::aabb::Aabb;
use super::description::{Block, Obstacle, SceneDescription};
use crate::particles::{InitialParticle, ParticleType};
use crate::walls::{Cuboid, Mesh, MeshWall, MovingShape, ObstacleSolid, Solid, WallShape};

/// Wall layers, and wall + dummy layers, around the tank and at the faces of obstacles.
const WALL_LAYERS: f64 = 2.0;
pub const SOLID_LAYERS: f64 = 4.0;
/// Free lattice cells around the outer walls before the domain box ends.
const DOMAIN_MARGIN_LAYERS: f64 = 4.0;

/// Interior lattice points along one axis: `k l0` for `k = 1..=count` lie inside the tank's
/// half-open interval `(lo, hi]` with the margin of `particles`; the first wall layer on
/// the high side is the next point.
pub fn interior_points(lo: f64, hi: f64, l0: f64) -> f64 {
    ((hi - lo) / l0 + 0.01).floor()
}

/// Whether `v` lies in the half-open interval `(lo, hi]` with the textbook's margin `eps`.
fn within(v: f64, lo: f64, hi: f64, eps: f64) -> bool {
    v > lo + eps && v <= hi + eps
}

/// Whether `p` lies in box `b` shrunk by `shrink` on every side, as [`within`] says.
fn inside_block(p: &[f64; 3], b: &Block, shrink: f64, eps: f64) -> bool {
    (0..3).all(|k| within(p[k], b.min[k] + shrink, b.max[k] - shrink, eps))
}

/// Per particle, the index of the moving obstacle (`[[obstacle]] motion`) it belongs to:
/// the obstacle whose rule of [`particles`] made it a wall or dummy particle last (boxes in
/// order, then meshes), if that one moves; `None` for every other particle.
pub fn moving_obstacle_of(
    scene: &SceneDescription,
    l0: f64,
    particles: &[InitialParticle],
    meshes: &[Option<Mesh>],
) -> Vec<Option<usize>> {
    let eps = 0.01 * l0;
    if scene.obstacles.iter().all(|o| o.motion.is_none()) {
        return vec![None; particles.len()];
    }
    particles
        .iter()
        .map(|p| {
            if p.kind == ParticleType::Fluid {
                return None;
            }
            let x = p.position;
            let in_box = |o: &Obstacle| o.as_box().is_some_and(|b| inside_block(&x, &b, 0.0, eps));
            let in_mesh = |m: &Option<Mesh>| {
                m.as_ref()
                    .and_then(|m| m.distance(x, SOLID_LAYERS * l0))
                    .is_some_and(|(d, _)| d < 0.0)
            };
            let owner = (meshes.iter().rposition(in_mesh))
                .or_else(|| scene.obstacles.iter().rposition(in_box));
            owner.filter(|&k| scene.obstacles[k].motion.is_some())
        })
        .collect()
}

/// Lattice points of the tank's bounding box (walls included), classified. `meshes[i]` is
/// obstacle i's mesh, if it is one: its lattice points within two spacings of its surface
/// are walls, the next two dummies, as at a box's faces; fluid boxes fill every lattice point
/// outside it, so that the lattice stays complete: a hole between the fluid and the walls is
/// a number-density deficit that sets still water moving (on a 30-degree slope, 0.9 m/s in
/// the first 0.25 s with a half-spacing gap, docs/walls.md).
pub fn particles(
    scene: &SceneDescription,
    l0: f64,
    meshes: &[Option<Mesh>],
) -> Vec<InitialParticle> {
    let eps = 0.01 * l0;
    let within = |v: f64, lo: f64, hi: f64| within(v, lo, hi, eps);
    let (lo, hi) = (scene.tank.min, scene.tank.max);
    let layers = SOLID_LAYERS as i64;
    let counts: [i64; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / l0) as i64 + layers);
    let inside_block = |p: &[f64; 3], b: &Block, shrink: f64| inside_block(p, b, shrink, eps);
    let mut out = Vec::new();
    for ix in -layers..=counts[0] {
        for iy in -layers..=counts[1] {
            for iz in -layers..=counts[2] {
                let p = [
                    lo[0] + ix as f64 * l0,
                    lo[1] + iy as f64 * l0,
                    lo[2] + iz as f64 * l0,
                ];
                // The walls of an open-top tank: around the sides and below, none above.
                let box_of = |layers: f64| {
                    within(p[0], lo[0] - layers * l0, hi[0] + layers * l0)
                        && within(p[1], lo[1] - layers * l0, hi[1])
                        && within(p[2], lo[2] - layers * l0, hi[2] + layers * l0)
                };
                let mut kind = None;
                if box_of(SOLID_LAYERS) {
                    kind = Some(ParticleType::Dummy);
                }
                if box_of(WALL_LAYERS) {
                    kind = Some(ParticleType::Wall);
                }
                // The top rim of the whole footprint is wall: it faces the air.
                if within(p[0], lo[0] - SOLID_LAYERS * l0, hi[0] + SOLID_LAYERS * l0)
                    && within(p[1], hi[1] - WALL_LAYERS * l0, hi[1])
                    && within(p[2], lo[2] - SOLID_LAYERS * l0, hi[2] + SOLID_LAYERS * l0)
                {
                    kind = Some(ParticleType::Wall);
                }
                // The tank interior is empty.
                if within(p[0], lo[0], hi[0]) && p[1] > lo[1] + eps && within(p[2], lo[2], hi[2]) {
                    kind = None;
                }
                for b in scene.obstacles.iter().filter_map(Obstacle::as_box) {
                    let b = &b;
                    if inside_block(&p, b, 0.0) {
                        kind = if !inside_block(&p, b, WALL_LAYERS * l0) {
                            Some(ParticleType::Wall)
                        } else if !inside_block(&p, b, SOLID_LAYERS * l0) {
                            Some(ParticleType::Dummy)
                        } else {
                            None
                        };
                    }
                }
                for mesh in meshes.iter().flatten() {
                    match mesh.distance(p, SOLID_LAYERS * l0) {
                        Some((d, _)) if d < -WALL_LAYERS * l0 => kind = Some(ParticleType::Dummy),
                        Some((d, _)) if d < 0.0 => kind = Some(ParticleType::Wall),
                        _ => {}
                    }
                }
                let in_mesh = || meshes.iter().flatten().any(|m| m.contains(p));
                // The textbook's water test is strict at the top.
                for b in &scene.fluid_boxes {
                    if within(p[0], b.min[0], b.max[0])
                        && p[1] > b.min[1] + eps
                        && p[1] < b.max[1] + eps
                        && within(p[2], b.min[2], b.max[2])
                        && !in_mesh()
                    {
                        kind = Some(ParticleType::Fluid);
                    }
                }
                if let Some(kind) = kind {
                    out.push(InitialParticle { position: p, kind });
                }
            }
        }
    }
    out
}

/// The walls as geometry: the fluid of `particles` (less any inside a wall) and the shape of
/// its walls, whose virtual points are the wall and dummy particles that `particles` made:
/// those of a moving obstacle go with it, the rest stay.
pub fn wall_shape(
    scene: &SceneDescription,
    l0: f64,
    particles: Vec<InitialParticle>,
    meshes: &[Option<Mesh>],
) -> (Vec<InitialParticle>, WallShape) {
    let owner = moving_obstacle_of(scene, l0, &particles, meshes);
    let mut bodies: Vec<(usize, Vec<[f64; 3]>)> = (scene.obstacles.iter().enumerate())
        .filter(|(_, o)| o.motion.is_some())
        .map(|(k, _)| (k, Vec::new()))
        .collect();
    let (mut fluid, mut points) = (Vec::new(), Vec::new());
    for (p, owner) in particles.into_iter().zip(owner) {
        match (p.kind, owner) {
            (ParticleType::Fluid, _) => fluid.push(p),
            (_, None) => points.push(p.position),
            (_, Some(k)) => {
                let body = bodies
                    .iter_mut()
                    .find(|b| b.0 == k)
                    .expect("a moving obstacle");
                body.1.push(p.position);
            }
        }
    }
    let at_rest = |k: usize| scene.obstacles[k].motion.is_none();
    let solid = solid(scene, l0, &points, meshes, at_rest);
    let bodies: Vec<MovingShape> = bodies
        .into_iter()
        .filter_map(|(k, points)| {
            Some(MovingShape {
                solid: obstacle_solid(scene, l0, k, &points, meshes)?,
                motion: scene.obstacles[k].motion?,
                points,
            })
        })
        .collect();
    let clear = |x: [f64; 3]| {
        solid.distance(x).0 > 0.0
            && (bodies.iter()).all(|b| b.solid.distance(x).is_none_or(|(d, _)| d > 0.0))
    };
    fluid.retain(|p| clear(p.position));
    let shape = WallShape {
        points,
        solid,
        bodies,
        anchor: scene.tank.min,
    };
    (fluid, shape)
}

/// Obstacle `k`'s solid: a box's lattice interval `(a, b]` of wall points is the solid
/// `[a + l0/2, b + l0/2]`, the union of the points' l0 cubes; a mesh's, the cubes of those of
/// `points` inside it (`None` for a mesh obstacle whose mesh was not read).
fn obstacle_solid(
    scene: &SceneDescription,
    l0: f64,
    k: usize,
    points: &[[f64; 3]],
    meshes: &[Option<Mesh>],
) -> Option<ObstacleSolid> {
    match (scene.obstacles[k].as_box(), &meshes[k]) {
        (Some(b), _) => Some(ObstacleSolid::Box(Cuboid {
            min: b.min.map(|v| v + 0.5 * l0),
            max: b.max.map(|v| v + 0.5 * l0),
        })),
        (None, Some(mesh)) => Some(ObstacleSolid::Mesh(Box::new(MeshWall::new(
            mesh.clone(),
            points,
            scene.tank.min,
            l0,
        )))),
        (None, None) => None,
    }
}

/// The solid of the walls whose wall and dummy lattice points are `points`, with the
/// obstacles `keep` accepts (by index): a lattice interval `(a, b]` of wall points is the
/// solid `[a + l0/2, b + l0/2]`, the union of the points' l0 cubes.
pub fn solid(
    scene: &SceneDescription,
    l0: f64,
    points: &[[f64; 3]],
    meshes: &[Option<Mesh>],
    keep: impl Fn(usize) -> bool,
) -> Solid {
    let (lo, hi) = (scene.tank.min, scene.tank.max);
    let (half, solid) = (0.5 * l0, SOLID_LAYERS * l0);
    let shift = |b: [f64; 3]| b.map(|v| v + half);
    // Boxes first, then meshes: the order [`particles`] applies their rules in.
    let is_box = |k: &usize| scene.obstacles[*k].as_box().is_some();
    let (boxes, others): (Vec<usize>, Vec<usize>) = (0..scene.obstacles.len())
        .filter(|&k| keep(k))
        .partition(is_box);
    Solid {
        outer: Cuboid {
            min: shift(lo.map(|v| v - solid)),
            max: shift([hi[0] + solid, hi[1], hi[2] + solid]),
        },
        inner: Cuboid {
            min: shift(lo),
            max: [hi[0] + half, f64::INFINITY, hi[2] + half],
        },
        obstacles: (boxes.into_iter().chain(others))
            .filter_map(|k| obstacle_solid(scene, l0, k, points, meshes))
            .collect(),
    }
}

/// The signed distance of `mesh`'s deepest lattice point (the lattice anchored at the tank's
/// corner, spacing `l0`): how thick the lattice sees it.
pub fn deepest_point(scene: &SceneDescription, l0: f64, mesh: &Mesh) -> f64 {
    let anchor = scene.tank.min;
    let [lo, hi] = mesh.bounds;
    let range = |k: usize| {
        ((lo[k] - anchor[k]) / l0).floor() as i64..=((hi[k] - anchor[k]) / l0).ceil() as i64
    };
    let mut deepest = f64::INFINITY;
    for i in range(0) {
        for j in range(1) {
            for k in range(2) {
                let p = [
                    anchor[0] + i as f64 * l0,
                    anchor[1] + j as f64 * l0,
                    anchor[2] + k as f64 * l0,
                ];
                if let Some((d, _)) = mesh.distance(p, f64::MAX) {
                    deepest = deepest.min(d);
                }
            }
        }
    }
    deepest
}

/// The domain box: the walls plus a margin, and the headroom above the rim.
pub fn domain(scene: &SceneDescription, l0: f64) -> Aabb {
    let (lo, hi) = (scene.tank.min, scene.tank.max);
    let margin = DOMAIN_MARGIN_LAYERS * l0;
    let solid = SOLID_LAYERS * l0;
    Aabb {
        min: [
            lo[0] - solid - margin,
            lo[1] - solid - margin,
            lo[2] - solid - margin,
        ],
        max: [
            hi[0] + solid + margin,
            hi[1] + scene.tank.headroom,
            hi[2] + solid + margin,
        ],
    }
}

/// Particles the geometry will produce, from volumes (no allocation): for the memory check.
pub fn estimated_particles(scene: &SceneDescription, l0: f64) -> f64 {
    let (lo, hi) = (scene.tank.min, scene.tank.max);
    let cell = l0 * l0 * l0;
    let volume = |min: [f64; 3], max: [f64; 3]| (0..3).map(|k| max[k] - min[k]).product::<f64>();
    let solid = SOLID_LAYERS * l0;
    let outer = volume(
        [lo[0] - solid, lo[1] - solid, lo[2] - solid],
        [hi[0] + solid, hi[1], hi[2] + solid],
    );
    let blocks: f64 = scene
        .obstacles
        .iter()
        .filter_map(Obstacle::as_box)
        .map(|b| volume(b.min, b.max))
        .sum();
    (outer - volume(lo, hi) + blocks) / cell + estimated_fluid_particles(scene, l0)
}

/// Fluid particles the geometry will produce, from the fluid boxes' volumes (obstacles
/// inside them not subtracted).
pub fn estimated_fluid_particles(scene: &SceneDescription, l0: f64) -> f64 {
    let volume = |b: &Block| (0..3).map(|k| b.max[k] - b.min[k]).product::<f64>();
    scene.fluid_boxes.iter().map(volume).sum::<f64>() / (l0 * l0 * l0)
}
