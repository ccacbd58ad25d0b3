//! Every check a scene passes before a particle is allocated. Comparisons are written so that
//! NaN fails them (TOML allows `nan` and `inf`).

use super::description::{Block, SceneDescription};
use super::geometry::estimated_particles;
use super::geometry::SOLID_LAYERS;
use crate::error::SceneError;
use crate::walls::Mesh;

/// Bytes per particle of a run, measured at 357,120 particles (0.90 GB peak), rounded up.
pub const BYTES_PER_PARTICLE: f64 = 3_000.0;
/// Radii are measured on a lattice reaching 4 l0 (`LatticeConstants`).
const MAX_RADIUS: f64 = 4.0;

fn invalid(message: String) -> Result<(), SceneError> {
    Err(SceneError::Invalid(message))
}

fn positive(key: &str, v: f64) -> Result<(), SceneError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        invalid(format!("{key} = {v} must be a positive number"))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), SceneError> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        invalid(format!("{key} = {v} must be zero or positive"))
    }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        invalid(format!("{key} = {v} must lie in [{lo}, {hi}]"))
    }
}

fn finite_box(key: &str, b: &Block) -> Result<(), SceneError> {
    for k in 0..3 {
        if !(b.min[k].is_finite() && b.max[k].is_finite() && b.max[k] > b.min[k]) {
            return invalid(format!(
                "{key}: min = {:?}, max = {:?} is not a box (need finite min < max on every axis)",
                b.min, b.max
            ));
        }
    }
    Ok(())
}

/// Whether `inner` lies in `outer`, up to `eps`.
fn contains(outer: &Block, inner: &Block, eps: f64) -> bool {
    (0..3).all(|k| inner.min[k] >= outer.min[k] - eps && inner.max[k] <= outer.max[k] + eps)
}

/// Whether two boxes share a volume thicker than `eps`.
fn overlap(a: &Block, b: &Block, eps: f64) -> bool {
    (0..3).all(|k| a.min[k].max(b.min[k]) < a.max[k].min(b.max[k]) - eps)
}

/// The values, then the geometry, then the size against `available` bytes of memory.
pub fn validate(scene: &SceneDescription, available: Option<f64>) -> Result<(), SceneError> {
    let l0 = scene.particles.spacing;
    positive("particles.spacing", l0)?;
    for (i, preset) in scene.particles.presets.iter().enumerate() {
        positive(&format!("particles.presets[{i}].spacing"), preset.spacing)?;
    }

    let t = &scene.time;
    if let Some(dt) = t.dt {
        positive("time.dt", dt)?;
    }
    non_negative("time.end", t.end)?;
    if let Some(c) = t.courant {
        positive("time.courant", c)?;
    }
    match (t.dt, t.courant, t.adaptive) {
        (_, None, true) => return invalid("time.adaptive needs time.courant".into()),
        (None, _, false) => {
            return invalid(
                "time.dt is missing (or set time.adaptive = true with time.courant)".into(),
            )
        }
        _ => {}
    }
    if scene.output.every == 0 {
        return invalid("output.every = 0 must be at least 1".into());
    }

    let s = &scene.solver;
    if !(s.tolerance > 0.0 && s.tolerance < 1.0) {
        return invalid(format!(
            "solver.tolerance = {} must lie in (0, 1)",
            s.tolerance
        ));
    }
    if s.max_iterations == 0 {
        return invalid("solver.max_iterations = 0 must be at least 1".into());
    }

    let f = &scene.fluid;
    positive("fluid.density", f.density)?;
    if let Some(nu) = f.viscosity {
        non_negative("fluid.viscosity", nu)?;
    }
    if !f.gravity.iter().all(|g| g.is_finite()) {
        return invalid(format!("fluid.gravity = {:?} must be finite", f.gravity));
    }

    let m = &scene.mps;
    positive("mps.laplacian_radius", m.laplacian_radius())?;
    in_range(
        "mps.laplacian_radius",
        m.laplacian_radius(),
        1.0,
        MAX_RADIUS,
    )?;
    // The neighbour list is built at the Laplacian radius, so no stage may reach further.
    in_range(
        "mps.density_radius",
        m.density_radius,
        1.0,
        m.laplacian_radius(),
    )?;
    if !(m.surface_threshold > 0.0 && m.surface_threshold <= 1.0) {
        return invalid(format!(
            "mps.surface_threshold = {} must lie in (0, 1]",
            m.surface_threshold
        ));
    }
    non_negative("mps.relaxation", m.relaxation)?;
    if let Some(kappa) = m.compressibility {
        non_negative("mps.compressibility", kappa)?;
    }
    if let Some(c) = m.sound_speed {
        if !(c.is_finite() && c > 0.0) {
            return invalid(format!(
                "mps.sound_speed = {c} must be a positive speed in m/s"
            ));
        }
    }
    if let Some(gamma) = m.mixed_relaxation {
        non_negative("mps.mixed_relaxation", gamma)?;
    }
    if let Some(limit) = m.density_deviation_limit {
        if !(limit.is_finite() && limit > 0.0) {
            return invalid(format!(
                "mps.density_deviation_limit = {limit} must be a positive fraction of n0"
            ));
        }
    }
    if let Some(a) = m.shifting_coefficient {
        non_negative("mps.shifting_coefficient", a)?;
    }
    if let Some(c) = &m.collision {
        positive("mps.collision.distance", c.distance)?;
        in_range("mps.collision.distance", c.distance, 0.0, m.density_radius)?;
        in_range("mps.collision.restitution", c.restitution, 0.0, 1.0)?;
    }

    let tank = Block {
        min: scene.tank.min,
        max: scene.tank.max,
    };
    finite_box("tank", &tank)?;
    non_negative("tank.headroom", scene.tank.headroom)?;
    let radius = m.laplacian_radius() * l0;
    for k in 0..3 {
        let extent = tank.max[k] - tank.min[k];
        if extent < radius {
            return invalid(format!(
                "the tank is {extent} m wide along axis {k}, less than the interaction radius \
                 {radius} m ({} l0): make it larger or the spacing smaller",
                m.laplacian_radius()
            ));
        }
    }
    let eps = 0.01 * l0;
    for (i, o) in scene.obstacles.iter().enumerate() {
        let key = format!("obstacle[{i}]");
        let mesh_keys = o.scale.is_some() || o.offset.is_some();
        match (o.as_box(), &o.mesh) {
            (Some(b), None) if !mesh_keys => {
                finite_box(&key, &b)?;
                if !contains(&tank, &b, eps) {
                    return invalid(format!("{key} reaches outside the tank interior"));
                }
            }
            (None, Some(_)) if o.min.is_none() && o.max.is_none() => {
                if let Some(scale) = o.scale {
                    positive(&format!("{key}.scale"), scale)?;
                }
                if o.offset.is_some_and(|v| v.iter().any(|x| !x.is_finite())) {
                    return invalid(format!("{key}.offset must be a finite vector"));
                }
            }
            _ => {
                return invalid(format!(
                    "{key} needs either min and max (a box) or mesh (an STL file, with \
                     optional scale and offset)"
                ))
            }
        }
        if let Some(m) = &o.motion {
            if m.velocity.iter().any(|v| !v.is_finite())
                || !(m.start >= 0.0 && m.start.is_finite())
                || !(m.end > m.start && m.end.is_finite())
            {
                return invalid(format!(
                    "{key}.motion = {{ velocity = {:?}, start = {}, end = {} }}: needs a finite \
                     velocity and 0 <= start < end (s)",
                    m.velocity, m.start, m.end
                ));
            }
            if let Some(b) = o.as_box() {
                let d = m.displacement(m.end);
                let moved = Block {
                    min: std::array::from_fn(|k| b.min[k] + d[k]),
                    max: std::array::from_fn(|k| b.max[k] + d[k]),
                };
                if !contains(&travel(scene), &moved, eps) {
                    return invalid(format!(
                        "{key}.motion takes the box to min = {:?}, max = {:?}, outside the \
                         tank's interior and the headroom above it: a moving obstacle stays \
                         in them",
                        moved.min, moved.max
                    ));
                }
            }
        }
    }
    for (i, b) in scene.fluid_boxes.iter().enumerate() {
        let key = format!("fluid_box[{i}]");
        finite_box(&key, b)?;
        if !contains(&tank, b, eps) {
            return invalid(format!(
                "{key} (min = {:?}, max = {:?}) overlaps the tank walls: it must lie in the \
                 interior min = {:?}, max = {:?}",
                b.min, b.max, tank.min, tank.max
            ));
        }
        let box_overlaps =
            |o: &super::description::Obstacle| o.as_box().is_some_and(|o| overlap(b, &o, eps));
        if let Some(j) = scene.obstacles.iter().position(box_overlaps) {
            return invalid(format!("{key} overlaps the wall of obstacle[{j}]"));
        }
    }

    let mut names = std::collections::HashSet::new();
    for (i, probe) in scene.probes.iter().enumerate() {
        let key = format!("probe[{i}]");
        let name = probe.name.trim();
        if name.is_empty() || name.contains([',', '"', '\n']) || name == "time" {
            return invalid(format!(
                "{key}.name = {:?} must be a non-empty CSV column name other than \"time\" \
                 (no commas or quotes)",
                probe.name
            ));
        }
        if !names.insert(name) {
            return invalid(format!("{key}.name = {name:?} is used twice"));
        }
        let coordinates = match probe.kind.as_str() {
            "pressure" => 3,
            "level" => 2,
            other => {
                return invalid(format!(
                    "{key}.kind = {other:?}: expected \"pressure\" or \"level\""
                ))
            }
        };
        if probe.at.len() != coordinates || !probe.at.iter().all(|x| x.is_finite()) {
            return invalid(format!(
                "{key}.at = {:?}: a {} probe needs {coordinates} finite coordinates ({})",
                probe.at,
                probe.kind,
                if coordinates == 3 { "x, y, z" } else { "x, z" }
            ));
        }
        if let Some(d) = probe.diameter {
            if coordinates != 3 {
                return invalid(format!(
                    "{key}.diameter: only a pressure probe has a face (this one is {:?})",
                    probe.kind
                ));
            }
            positive(&format!("{key}.diameter"), d)?;
        }
        if let Some(rate) = probe.rate {
            positive(&format!("{key}.rate"), rate)?;
            let first = scene.probes.iter().find_map(|p| p.rate).unwrap_or(rate);
            if rate != first {
                return invalid(format!(
                    "{key}.rate = {rate} Hz, but another probe samples at {first} Hz: \
                     probes.csv has one row per sample, so every probe that gives a rate \
                     gives the same (the others are sampled at it too)"
                ));
            }
        }
        // A probe whose kernel never reaches the tank's interior (or the open top's headroom
        // above it) would read 0 for ever; a gauge scans the vertical over its (x, z).
        let (axes, reach): (&[usize], f64) = if coordinates == 3 {
            (&[0, 1, 2], radius)
        } else {
            (&[0, 2], 0.0)
        };
        for (&k, &x) in axes.iter().zip(&probe.at) {
            let top = if k == 1 { scene.tank.headroom } else { 0.0 };
            if !(tank.min[k] - reach <= x && x <= tank.max[k] + top + reach) {
                return invalid(format!(
                    "{key} ({name:?}) at {:?} lies outside the tank (interior min = {:?}, \
                     max = {:?}{}): it would read 0 for ever",
                    probe.at,
                    tank.min,
                    tank.max,
                    if coordinates == 3 {
                        format!(", the probe's kernel reaching {reach} m beyond it")
                    } else {
                        String::new()
                    }
                ));
            }
        }
    }

    let particles = estimated_particles(scene, l0);
    let bytes = particles * BYTES_PER_PARTICLE;
    let available = available.unwrap_or(f64::INFINITY);
    if !(particles < f64::from(u32::MAX) && bytes <= available) {
        return Err(SceneError::TooLarge {
            particles,
            bytes,
            available: available.min(f64::from(u32::MAX) * BYTES_PER_PARTICLE),
        });
    }
    Ok(())
}

/// `MemAvailable` from `/proc/meminfo`, when the system tells.
pub fn available_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Where a moving obstacle may go: the tank's interior and the headroom above it.
fn travel(scene: &SceneDescription) -> Block {
    let (lo, hi) = (scene.tank.min, scene.tank.max);
    Block {
        min: lo,
        max: [hi[0], hi[1] + scene.tank.headroom, hi[2]],
    }
}

/// The checks of the obstacles' meshes once they are read (`meshes[i]` is obstacle i's): each
/// reaches into the tank's interior, no further out than the tank's walls (a mesh may merge
/// into them, as a slope meets the floor), and holds a lattice point at least half a spacing
/// inside it
/// (`deepest[i]`, the signed distance of its deepest lattice point), else it is thinner than
/// the spacing resolves.
pub fn meshes(
    scene: &SceneDescription,
    meshes: &[Option<Mesh>],
    deepest: &[f64],
) -> Result<(), SceneError> {
    let (l0, eps) = (scene.particles.spacing, 0.01 * scene.particles.spacing);
    let tank = Block {
        min: scene.tank.min,
        max: scene.tank.max,
    };
    for (i, (mesh, &deepest)) in meshes.iter().zip(deepest).enumerate() {
        let Some(mesh) = mesh else { continue };
        let [min, max] = mesh.bounds;
        let file = scene.obstacles[i].mesh.as_deref().unwrap_or_default();
        let walls = SOLID_LAYERS * l0;
        let outer = Block {
            min: tank.min.map(|v| v - walls),
            max: [tank.max[0] + walls, tank.max[1], tank.max[2] + walls],
        };
        let bounds = Block { min, max };
        if !overlap(&tank, &bounds, eps) || !contains(&outer, &bounds, eps) {
            return invalid(format!(
                "obstacle[{i}]: the mesh {file} (bounds min = {min:?}, max = {max:?}) lies \
                 outside the tank (interior min = {:?}, max = {:?}, walls {walls} m thick): \
                 scale or offset it",
                tank.min, tank.max
            ));
        }
        if let Some(m) = &scene.obstacles[i].motion {
            let d = m.displacement(m.end);
            let moved = Block {
                min: std::array::from_fn(|k| min[k] + d[k]),
                max: std::array::from_fn(|k| max[k] + d[k]),
            };
            if !contains(&travel(scene), &moved, eps) {
                return invalid(format!(
                    "obstacle[{i}].motion takes the mesh {file} to bounds min = {:?}, max = \
                     {:?}, outside the tank's interior and the headroom above it: a moving \
                     obstacle stays in them",
                    moved.min, moved.max
                ));
            }
        }
        if deepest > -0.5 * l0 {
            return invalid(format!(
                "obstacle[{i}]: the mesh {file} is thinner than the spacing resolves: no \
                 lattice point lies half a spacing ({}) inside it; make it thicker or the \
                 spacing smaller",
                0.5 * l0
            ));
        }
    }
    Ok(())
}
