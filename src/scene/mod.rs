//! What is simulated: a scene description (TOML), checked, turned into parameters, the
//! reference constants and the initial particles.

mod aabb;
mod builtin;
pub mod courant;
pub mod dam_break_3d;
pub mod description;
mod geometry;
mod lattice;
mod overlay;
mod parameters;
pub mod probe;
mod validate;

pub use crate::particles::InitialParticle;
pub use aabb::Aabb;
pub use builtin::{builtin, SCENE_NAMES};
pub use courant::TimeStepping;
pub use description::{SceneDescription, TEXTBOOK_LAPLACIAN_RADIUS};
pub use geometry::{estimated_fluid_particles, interior_points, SOLID_LAYERS};
pub use lattice::LatticeConstants;
pub use overlay::{overlay, MpsSetting};
pub use parameters::{Parameters, DIM};
pub use probe::{Probe, ProbeGeometry, ProbeKind};
pub use validate::{available_memory, validate, BYTES_PER_PARTICLE};

use crate::error::{Error, SceneError};
use crate::particles::ParticleType;
use crate::scheme::{Preset, Scheme};
use crate::walls::{Mesh, MovingParticles, WallModel, WallShape};

/// A complete initial condition.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    /// What it was built from, at the spacing used (written into checkpoints).
    pub description: SceneDescription,
    pub parameters: Parameters,
    pub time: TimeStepping,
    pub constants: LatticeConstants,
    /// The operators of `[mps]`.
    pub scheme: Scheme,
    /// The `[[probe]]`s, and what they measure with.
    pub probes: Vec<Probe>,
    /// The probes' acquisition rate (Hz); `None`: one row per step.
    pub probe_rate: Option<f64>,
    pub probe_geometry: ProbeGeometry,
    pub particles: Vec<InitialParticle>,
    /// The walls as geometry (`[mps] wall_model = "geometry"`); `None` with wall particles.
    pub walls: Option<WallShape>,
    /// With wall particles, those that move with an obstacle; `None` if none moves.
    pub moving: Option<MovingParticles>,
    pub domain: Aabb,
}

impl Scene {
    /// Checks the description (its size against this machine's memory first), then builds it.
    pub fn new(description: SceneDescription) -> Result<Self, SceneError> {
        validate(&description, available_memory())?;
        let l0 = description.particles.spacing;
        let m = &description.mps;
        let constants = LatticeConstants::new(l0, m.density_radius * l0, m.laplacian_radius() * l0);
        let time = TimeStepping::new(&description, l0, constants.lambda)?;
        let parameters = Parameters::from_description(&description, l0, time.dt_max);
        let scheme = description.mps.scheme();
        let domain = geometry::domain(&description, l0);
        let probe_geometry = ProbeGeometry {
            radius: parameters.density_radius(),
            n0: constants.n0_density,
            l0,
            // The floor's face: its wall layer lies at the tank's floor, the first fluid
            // layer a spacing above it.
            floor: description.tank.min[1] + 0.5 * l0,
            top: domain.max[1],
            mirror: (description.mps.wall_model == Some(WallModel::Geometry))
                .then(|| parameters.gravity.map(|g| g * parameters.density)),
        };
        let meshes = load_meshes(&description)?;
        let deepest: Vec<f64> = meshes
            .iter()
            .map(|m| {
                m.as_ref().map_or(f64::NEG_INFINITY, |m| {
                    geometry::deepest_point(&description, l0, m)
                })
            })
            .collect();
        validate::meshes(&description, &meshes, &deepest)?;
        let mut particles = geometry::particles(&description, l0, &meshes);
        let walls = match description.mps.wall_model.unwrap_or(WallModel::Particles) {
            WallModel::Particles => None,
            WallModel::Geometry => {
                let (fluid, shape) = geometry::wall_shape(&description, l0, particles, &meshes);
                particles = fluid;
                Some(shape)
            }
        };
        let probes = scene_probes(&description, l0, &particles, walls.as_ref(), &meshes)?;
        let moving = match walls {
            Some(_) => None,
            None => {
                let owner = geometry::moving_obstacle_of(&description, l0, &particles, &meshes);
                let motions: Vec<_> = description.obstacles.iter().map(|o| o.motion).collect();
                MovingParticles::new(&owner, &motions)
            }
        };
        Ok(Scene {
            moving,
            probes,
            probe_rate: description.probes.iter().find_map(|p| p.rate),
            probe_geometry,
            name: description.name.clone(),
            scheme,
            particles,
            walls,
            domain,
            description,
            parameters,
            time,
            constants,
        })
    }

    /// From TOML text.
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        Scene::new(SceneDescription::from_toml(text)?)
    }

    /// A built-in scene (see [`SCENE_NAMES`]) at its own spacing, or a TOML file.
    pub fn load(name_or_path: &str) -> Result<Self, Error> {
        Scene::new(SceneDescription::load(name_or_path)?).map_err(Error::scene(name_or_path))
    }

    /// The same scene with the operator preset `preset` (keys that name single operators
    /// still apply over it).
    pub fn with_scheme(&self, preset: Preset) -> Result<Self, SceneError> {
        let mut d = self.description.clone();
        d.mps.scheme = Some(preset);
        Scene::new(d)
    }

    /// The same scene with a fixed step `dt` (`Some`) or its own stepping, and the Courant
    /// number `courant` if given.
    pub fn with_time_step(
        &self,
        dt: Option<f64>,
        courant: Option<f64>,
    ) -> Result<Self, SceneError> {
        let mut d = self.description.clone();
        d.set_time_step(dt, courant);
        Scene::new(d)
    }

    /// The same scene at spacing `l0`.
    pub fn with_spacing(&self, l0: f64) -> Result<Self, SceneError> {
        let mut d = self.description.clone();
        d.particles.spacing = l0;
        Scene::new(d)
    }

    pub fn wall_model(&self) -> WallModel {
        if self.walls.is_some() {
            WallModel::Geometry
        } else {
            WallModel::Particles
        }
    }

    pub fn count(&self, kind: ParticleType) -> usize {
        self.particles.iter().filter(|p| p.kind == kind).count()
    }
}

/// The mesh of every obstacle that has one, scaled and moved.
fn load_meshes(d: &SceneDescription) -> Result<Vec<Option<Mesh>>, SceneError> {
    d.obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            o.mesh
                .as_ref()
                .map(|file| {
                    let (scale, offset) = (o.scale.unwrap_or(1.0), o.offset.unwrap_or([0.0; 3]));
                    Mesh::load(std::path::Path::new(file), scale, offset)
                        .map_err(|e| SceneError::Invalid(format!("obstacle[{i}]: {e}")))
                })
                .transpose()
        })
        .collect()
}

/// The scene's probes; a face lies in the wall nearest its centre, whose normal comes from
/// the walls' solid (built here for wall particles only if some probe has a face), and its
/// centre within a spacing of that wall's surface.
fn scene_probes(
    d: &SceneDescription,
    l0: f64,
    particles: &[InitialParticle],
    walls: Option<&WallShape>,
    meshes: &[Option<Mesh>],
) -> Result<Vec<Probe>, SceneError> {
    let faces = d.probes.iter().any(|p| p.diameter.is_some());
    let built;
    let solid = match walls {
        Some(shape) => Some(&shape.solid),
        None if faces => {
            let points: Vec<[f64; 3]> = (particles.iter())
                .filter(|p| p.kind != ParticleType::Fluid)
                .map(|p| p.position)
                .collect();
            built = geometry::solid(d, l0, &points, meshes, |_| true);
            Some(&built)
        }
        None => None,
    };
    if let Some(solid) = solid {
        for (i, spec) in d.probes.iter().enumerate() {
            let (Some(_), &[x, y, z]) = (spec.diameter, spec.at.as_slice()) else {
                continue;
            };
            let distance = solid.distance([x, y, z]).0;
            if distance.abs() > l0 {
                return Err(SceneError::Invalid(format!(
                    "probe[{i}] ({:?}) has a face (diameter) but its centre {:?} is {distance:.4} \
                     m from the nearest wall surface: a face lies on a wall, within a spacing \
                     ({l0} m) of it",
                    spec.name, spec.at
                )));
            }
        }
    }
    let normal = |x: [f64; 3]| solid.map_or([0.0, 1.0, 0.0], |s| s.distance(x).1);
    Ok(d.probes
        .iter()
        .map(|spec| Probe::from_spec(spec, l0, normal))
        .collect())
}
