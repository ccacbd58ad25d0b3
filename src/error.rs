//! What can go wrong: in a time step (with its step and phase), in a scene, and in a run.

use std::fmt;
use std::path::PathBuf;

use mps_kernels::{BackendError, FormatError, SolveError};

#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    Assembly(FormatError),
    Solve(SolveError),
    /// A NaN or infinity in a particle field.
    NonFinite {
        quantity: &'static str,
        particle: u32,
    },
    /// A fluid speed no gravity-driven flow of this scene can reach: the scheme diverged.
    Diverged {
        speed: f64,
        bound: f64,
    },
    /// In a run over several ranks: another rank failed at this point (its own error says
    /// why), so this one stops too instead of waiting for it.
    OtherRank {
        rank: Option<usize>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct SimulationError {
    pub step: usize,
    pub phase: &'static str,
    pub cause: Cause,
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "step {}, {}: ", self.step, self.phase)?;
        match &self.cause {
            Cause::Assembly(e) => write!(f, "{e}"),
            Cause::Solve(e) => write!(f, "{e}"),
            Cause::NonFinite { quantity, particle } => {
                write!(
                    f,
                    "NaN or infinity in the {quantity} of particle id {particle}"
                )
            }
            Cause::Diverged { speed, bound } => write!(
                f,
                "the flow diverged: max|u| = {speed:.3e} m/s exceeds {bound:.1} m/s, ten times \
                 the speed of a fall through the whole domain"
            ),
            Cause::OtherRank { rank: Some(rank) } => write!(f, "rank {rank} failed here"),
            Cause::OtherRank { rank: None } => write!(f, "another rank failed here"),
        }
    }
}

impl std::error::Error for SimulationError {}

/// Why a scene file was rejected: every message names the key (and the line for syntax).
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// Malformed TOML, an unknown key, a missing key or a value of the wrong type.
    Parse {
        /// 1-based line and column of the offending text, when known.
        line: Option<(usize, usize)>,
        message: String,
    },
    /// A value out of range or an inconsistent geometry.
    Invalid(String),
    /// More particles than this machine's memory holds (estimated before allocating).
    TooLarge {
        particles: f64,
        bytes: f64,
        available: f64,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Parse {
                line: Some((line, column)),
                message,
            } => write!(f, "line {line}, column {column}: {message}"),
            SceneError::Parse {
                line: None,
                message,
            } => f.write_str(message),
            SceneError::Invalid(message) => f.write_str(message),
            SceneError::TooLarge {
                particles,
                bytes,
                available,
            } => write!(
                f,
                "the scene would have about {particles:.3e} particles and need about {:.1} GB, \
                 but only {:.1} GB of memory is available: use a larger spacing",
                bytes / 1e9,
                available / 1e9
            ),
        }
    }
}

impl std::error::Error for SceneError {}

/// Why a run, an experiment or a command did not complete.
#[derive(Debug)]
pub enum Error {
    /// A setting or argument that no run can use.
    Config(String),
    Backend(BackendError),
    /// A scene file (or built-in) that was rejected; `origin` names it.
    Scene {
        origin: String,
        error: SceneError,
    },
    Simulation(SimulationError),
    Io {
        what: String,
        error: std::io::Error,
    },
    /// Reference data or a result file that could not be used.
    Data(String),
    /// The cancel hook stopped the run after `step`; the checkpoint written, if any.
    Cancelled {
        step: usize,
        checkpoint: Option<PathBuf>,
    },
}

impl Error {
    /// `map_err(Error::io("reading x"))`.
    pub fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> Error {
        let what = what.into();
        move |error| Error::Io { what, error }
    }

    pub fn scene(origin: impl Into<String>) -> impl FnOnce(SceneError) -> Error {
        let origin = origin.into();
        move |error| Error::Scene { origin, error }
    }

    /// Whether the mistake is in the configuration (the command line's exit code 2).
    pub fn is_configuration(&self) -> bool {
        matches!(
            self,
            Error::Config(_) | Error::Backend(_) | Error::Scene { .. }
        )
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config(message) | Error::Data(message) => f.write_str(message),
            Error::Backend(e) => write!(f, "{e}"),
            Error::Scene { origin, error } if origin.is_empty() => write!(f, "scene: {error}"),
            Error::Scene { origin, error } => write!(f, "scene {origin}: {error}"),
            Error::Simulation(e) => write!(f, "{e}"),
            Error::Io { what, error } => write!(f, "{what}: {error}"),
            Error::Cancelled {
                step,
                checkpoint: Some(path),
            } => write!(
                f,
                "interrupted after step {step}; checkpoint written, continue with \
                 `mps resume {}`",
                path.parent().unwrap_or(path).display()
            ),
            Error::Cancelled {
                step,
                checkpoint: None,
            } => write!(f, "interrupted after step {step}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<SimulationError> for Error {
    fn from(e: SimulationError) -> Self {
        Error::Simulation(e)
    }
}

impl From<BackendError> for Error {
    fn from(e: BackendError) -> Self {
        Error::Backend(e)
    }
}
