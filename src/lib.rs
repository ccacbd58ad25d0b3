//! Moving Particle Semi-implicit (MPS) simulation of incompressible free-surface flow: the
//! textbook 3D dam break and other scenes, O(N), parallel, with the precision, the matrix
//! format and the solver chosen at run time.
//!
//! Run a scene to an end time and read the fluid back:
//!
//! ```
//! use mps::prelude::*;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A built-in scene by name, or a TOML file (`mps scene NAME` prints one to start from).
//! let scene = Scene::load("dam-break-3d")?.with_spacing(0.075)?;
//! let settings = Settings {
//!     precision: Precision::Mixed,
//!     format: "sell".into(),
//!     ..Settings::default()
//! };
//! let mut runner = Runner::new(scene, settings)?;
//! let summary = runner.run(&RunPlan::new(End::Time(0.1)), Hooks::default())?;
//! assert_eq!(summary.status, "completed");
//! assert!(summary.simulated_time >= 0.1);
//!
//! let fluid = runner.fluid();
//! assert_eq!(fluid.len(), summary.fluid_particles);
//! for (id, [x, y, z], pressure) in &fluid {
//!     assert!(x.is_finite() && y.is_finite() && z.is_finite(), "particle {id}");
//!     assert!(*pressure >= 0.0);
//! }
//! # Ok(())
//! # }
//! ```
//!
//! This crate is the core: [`scene`] (what is simulated), [`particles`] and
//! [`particle_set`] (storage and the neighbour grid they own), [`neighbours`], `stages`
//! (one step of the algorithm per file), [`simulation`] (one time step as named stages),
//! [`settings`] and [`stepper`] (the run-time choice of precision x format x solver),
//! [`runner`] (the time loop, outputs, checkpoints), [`output`], [`checkpoint`],
//! [`decomposition`] (MPI ranks). It builds on `mps-kernels` and pulls no command-line or
//! plotting crate; the experiments (`mps-lab`: benchmarks, validation, the study, the hard
//! cases, the results pages) and the `mps` command line (`mps-cli`) are crates on top of it.

pub mod checkpoint;
pub mod chunked_rows;
pub(crate) mod compaction;
pub mod decomposition;
pub mod error;
pub mod neighbours;
pub mod output;
pub mod particle_set;
pub mod particles;
pub mod probes;
pub mod runner;
pub mod scene;
pub mod scheme;
pub mod settings;
pub mod simulation;
pub(crate) mod stages;
pub mod stepper;
pub mod timers;
pub mod walls;
pub mod weight;

pub use error::Error;

/// What a program that runs simulations needs, in one import.
pub mod prelude {
    pub use crate::error::Error;
    pub use crate::output::summary::Summary;
    pub use crate::particles::{ParticleType, Particles};
    pub use crate::runner::{End, Event, Failure, Frames, Hooks, RunPlan, Runner};
    pub use crate::scene::{Scene, SceneDescription, SCENE_NAMES};
    pub use crate::settings::Settings;
    pub use crate::simulation::StepReport;
    pub use mps_kernels::{Backend, Precision, SimdRequest, SolverKind};
}
