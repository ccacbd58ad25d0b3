//! A scene as users write it in TOML: spacing, time stepping, outputs, solver, fluid and MPS
//! parameters, and the geometry as boxes. Unknown keys are errors, so a typo never goes
//! unnoticed; optional sections switch their stage off when left out.

use serde::{Deserialize, Serialize};

use super::builtin::{builtin, SCENE_NAMES};
use crate::error::{Error, SceneError};
use mps_kernels::SolverKind;

use crate::scheme::{
    CollisionModel, Gradient, Laplacian, NegativePressure, Preset as SchemePreset, Regularisation,
    Scheme, Source, Surface, SurfacePressure, WallArrival, WallPressure, WallVelocity,
};
use crate::walls::WallModel;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDescription {
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    pub particles: Spacing,
    pub time: Time,
    #[serde(default)]
    pub output: Output,
    #[serde(default)]
    pub solver: Solver,
    pub fluid: Fluid,
    pub mps: Mps,
    pub tank: Tank,
    /// Solids inside the tank, boxes or meshes: two wall layers at their faces, two dummy
    /// layers inside.
    #[serde(default, rename = "obstacle", skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Obstacle>,
    /// Boxes filled with fluid at rest.
    #[serde(default, rename = "fluid_box", skip_serializing_if = "Vec::is_empty")]
    pub fluid_boxes: Vec<Block>,
    /// Pressure sensors and level gauges, sampled every step into `probes.csv`.
    #[serde(default, rename = "probe", skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeSpec>,
}

/// A `[[probe]]`: `kind = "pressure"` at `[x, y, z]`, or `kind = "level"` over `[x, z]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// The column name in `probes.csv`.
    pub name: String,
    pub kind: String,
    pub at: Vec<f64>,
    /// A pressure probe on a wall: the diameter (m) of its face, a disc in the wall over
    /// which the pressure is averaged; a point where absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    /// The acquisition rate (Hz): `probes.csv` gets one row per sample, each the mean over
    /// its interval; one row per step where absent. Probes that give one give the same.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spacing {
    /// Initial particle spacing l0 (m).
    pub spacing: f64,
    /// `--particles N` picks the spacing that gives exactly N particles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub presets: Vec<Preset>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    pub count: usize,
    pub spacing: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Time step (s); with `adaptive`, the largest step allowed.
    pub dt: Option<f64>,
    /// Simulated end time (s).
    pub end: f64,
    /// Courant number `max|u| dt / l0`: the limit reported when a fixed step breaks it, or the
    /// one an adaptive step keeps.
    pub courant: Option<f64>,
    #[serde(default)]
    pub adaptive: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// A frame every this many steps (and at the first and last).
    pub every: u64,
}

impl Default for Output {
    fn default() -> Self {
        Output { every: 20 }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// "cg", "pcg", "sgs-pcg" or "mgcg"; left out, chosen by the scene
    /// ([`crate::settings::default_solver`]: mgcg, whose iterations stay flat in N, but for
    /// small systems under geometry walls).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<SolverKind>,
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            kind: None,
            tolerance: 1e-8,
            max_iterations: 10_000,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// rho (kg/m3).
    pub density: f64,
    /// Kinematic viscosity nu (m2/s); left out, the viscosity stage is skipped.
    pub viscosity: Option<f64>,
    /// m/s2.
    pub gravity: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mps {
    /// Number-density and gradient radius, in l0.
    pub density_radius: f64,
    /// Laplacian radius, in l0; left out, [`Mps::laplacian_radius`] picks it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub laplacian_radius: Option<f64>,
    /// beta: `n < beta n0` is free surface.
    pub surface_threshold: f64,
    /// gamma of the source term.
    pub relaxation: f64,
    /// kappa (1/Pa); left out, 0 (the pure Laplacian).
    pub compressibility: Option<f64>,
    /// Left out, the collision stage is skipped.
    pub collision: Option<Collision>,
    /// The operator preset: textbook (left out) or improved (`crate::scheme`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scheme: Option<SchemePreset>,
    /// Single operators over the preset's (`crate::scheme` lists the names).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<Source>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gradient: Option<Gradient>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub laplacian: Option<Laplacian>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<Surface>,
    /// Wall and dummy particles (left out) or walls as geometry (`crate::walls`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_model: Option<WallModel>,
    /// The pressure condition of wall particles: solved, neumann or hydrostatic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<WallPressure>,
    /// What the source's velocity terms take for walls (rest or ignored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_velocity: Option<WallVelocity>,
    /// How water arriving at a wall is stopped (step or crossing-time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_arrival: Option<WallArrival>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub negative_pressure: Option<NegativePressure>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regularisation: Option<Regularisation>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_pressure: Option<SurfacePressure>,
    /// The collision stage's model (the scheme's `collision`; `collision` above holds the
    /// textbook model's distance and restitution).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision_model: Option<CollisionModel>,
    /// gamma of the density-deviation part of the mixed source (left out: 0.1, the largest
    /// value that keeps still water quiet at half the validation step, docs/schemes.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mixed_relaxation: Option<f64>,
    /// A bound on the mixed source's density deviation, `|n* - n0| <= limit n0`, so that the
    /// term corrects the slow drift still water needs it for but not an impact's fast
    /// compression (docs/schemes.md); left out, none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_deviation_limit: Option<f64>,
    /// A of the shifting diffusion `D = A l0^2 dt / sqrt(l0 / |g|)` of one step (left out:
    /// 0.15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shifting_coefficient: Option<f64>,
    /// An artificial sound speed c (m/s) in rate form: the continuity equation gains
    /// `(1 / (rho c^2)) dp/dt`, so that pressure can change at most at the rate
    /// `rho c^2 div u` while a steady pressure needs no compression (docs/schemes.md); left
    /// out, none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sound_speed: Option<f64>,
}

/// The Laplacian radius of the textbook (3D), in l0.
pub const TEXTBOOK_LAPLACIAN_RADIUS: f64 = 3.1;

impl Mps {
    /// The Laplacian radius in l0: the scene's, or where it names none, the number-density
    /// radius for the improved operators under geometry walls (2.1 l0 in the built-in
    /// scenes) and the textbook's [`TEXTBOOK_LAPLACIAN_RADIUS`] otherwise. Measured against
    /// 3.1 (docs/walls.md, "The Laplacian's radius"): still water, the dam-break front and
    /// the walls hold their targets, a run takes 0.5-0.65 of the time, and the impact spike
    /// is a third to a half. Particle walls keep 3.1: every page and snapshot of them was
    /// measured with it, and the textbook stays exact.
    pub fn laplacian_radius(&self) -> f64 {
        self.laplacian_radius.unwrap_or_else(|| {
            let improved = self.scheme == Some(SchemePreset::Improved);
            if improved && self.wall_model == Some(WallModel::Geometry) {
                self.density_radius
            } else {
                TEXTBOOK_LAPLACIAN_RADIUS
            }
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Collision {
    /// In l0.
    pub distance: f64,
    pub restitution: f64,
}

/// The open-top tank: `min..max` is its interior; the walls are generated around it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// Room above the rim (m) before a splash counts as having left the domain.
    pub headroom: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// An `[[obstacle]]`: a box (`min`, `max`), or a closed triangle mesh from an STL file
/// (`mesh`, relative to the scene file) scaled by `scale` about the origin, then moved by
/// `offset`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// A prescribed path: at rest where absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<Motion>,
}

/// An obstacle's prescribed motion: `velocity` (m/s) from `start` (s, default 0) to `end`
/// (s), at rest before and after (a gate lifted, a piston pushed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    pub velocity: [f64; 3],
    #[serde(default)]
    pub start: f64,
    pub end: f64,
}

impl Motion {
    /// How far the obstacle has moved from its place in the scene at time `t`.
    pub fn displacement(&self, t: f64) -> [f64; 3] {
        let moving = t.clamp(self.start, self.end) - self.start;
        self.velocity.map(|v| v * moving)
    }

    /// The displacement over the step `(from, to]` and the mean velocity over it.
    pub fn step(&self, from: f64, to: f64) -> ([f64; 3], [f64; 3]) {
        let (a, b) = (self.displacement(from), self.displacement(to));
        let d: [f64; 3] = std::array::from_fn(|k| b[k] - a[k]);
        (d, d.map(|x| x / (to - from)))
    }
}

impl Obstacle {
    /// A box obstacle.
    pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> Self {
        Obstacle {
            min: Some(min),
            max: Some(max),
            ..Obstacle::default()
        }
    }

    /// Its box, if it is one.
    pub fn as_box(&self) -> Option<Block> {
        Some(Block {
            min: self.min?,
            max: self.max?,
        })
    }
}

/// `[mps] mixed_relaxation` when the scene leaves it out (docs/schemes.md says why).
pub const MIXED_RELAXATION: f64 = 0.1;
/// `[mps] shifting_coefficient` when the scene leaves it out.
pub const SHIFTING_COEFFICIENT: f64 = 0.15;

impl Mps {
    /// The operators these keys select: the preset, then each key given over it.
    pub fn scheme(&self) -> Scheme {
        let preset = Scheme::preset(self.scheme.unwrap_or(SchemePreset::Textbook));
        Scheme {
            source: self.source.unwrap_or(preset.source),
            gradient: self.gradient.unwrap_or(preset.gradient),
            laplacian: self.laplacian.unwrap_or(preset.laplacian),
            surface: self.surface.unwrap_or(preset.surface),
            walls: self.walls.unwrap_or(preset.walls),
            wall_velocity: self.wall_velocity.unwrap_or(preset.wall_velocity),
            wall_arrival: self.wall_arrival.unwrap_or(preset.wall_arrival),
            negative_pressure: self.negative_pressure.unwrap_or(preset.negative_pressure),
            regularisation: self.regularisation.unwrap_or(preset.regularisation),
            surface_pressure: self.surface_pressure.unwrap_or(preset.surface_pressure),
            collision: self.collision_model.unwrap_or(preset.collision),
        }
    }

    /// These keys with every operator and operator coefficient they select written out, so
    /// that a record of a run (the scene a checkpoint resumes) selects the same operators
    /// under a later build whose presets or defaults differ.
    pub fn explicit(&self) -> Mps {
        let s = self.scheme();
        Mps {
            source: Some(s.source),
            gradient: Some(s.gradient),
            laplacian: Some(s.laplacian),
            surface: Some(s.surface),
            walls: Some(s.walls),
            wall_velocity: Some(s.wall_velocity),
            wall_arrival: Some(s.wall_arrival),
            negative_pressure: Some(s.negative_pressure),
            regularisation: Some(s.regularisation),
            surface_pressure: Some(s.surface_pressure),
            collision_model: Some(s.collision),
            mixed_relaxation: Some(self.mixed_relaxation.unwrap_or(MIXED_RELAXATION)),
            shifting_coefficient: Some(self.shifting_coefficient.unwrap_or(SHIFTING_COEFFICIENT)),
            ..self.clone()
        }
    }
}

impl SceneDescription {
    /// Parses TOML; syntax and schema errors carry the line and column.
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            line: e.span().map(|span| line_column(text, span.start)),
            message: e.message().trim_end().to_string(),
        })
    }

    /// A built-in scene by name, else a TOML file.
    pub fn load(name_or_path: &str) -> Result<Self, Error> {
        let text = match builtin(name_or_path) {
            Some(text) => text.to_string(),
            None => std::fs::read_to_string(name_or_path).map_err(Error::io(format!(
                "cannot read the scene file {name_or_path} (built-in scenes: {})",
                SCENE_NAMES.join(", ")
            )))?,
        };
        let mut d = SceneDescription::from_toml(&text).map_err(Error::scene(name_or_path))?;
        // Mesh files are named relative to the scene file; the description keeps their
        // absolute paths, so that a record of it (a checkpoint) finds them from anywhere.
        if builtin(name_or_path).is_none() {
            let directory = std::path::Path::new(name_or_path).parent();
            for o in &mut d.obstacles {
                if let (Some(mesh), Some(directory)) = (&mut o.mesh, directory) {
                    let path = directory.join(&*mesh);
                    let path = std::path::absolute(&path).unwrap_or(path);
                    *mesh = path.to_string_lossy().into_owned();
                }
            }
        }
        Ok(d)
    }

    /// A fixed step `dt` (`Some`) or the scene's stepping (`None`), and the Courant number
    /// `courant` if given.
    pub fn set_time_step(&mut self, dt: Option<f64>, courant: Option<f64>) {
        if let Some(dt) = dt {
            self.time.dt = Some(dt);
            self.time.adaptive = false;
        }
        if let Some(c) = courant {
            self.time.courant = Some(c);
        }
    }

    /// This description with its operators written out ([`Mps::explicit`]).
    pub fn with_explicit_operators(&self) -> Self {
        SceneDescription {
            mps: self.mps.explicit(),
            ..self.clone()
        }
    }

    /// TOML that parses back to exactly this description (floats round-trip).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene description always serialises")
    }
}

/// 1-based line and column of byte `offset`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, column)
}
