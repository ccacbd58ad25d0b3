//! Failures of a time step, with the step and phase where they happened.

use std::fmt;

use mps_kernels::{FormatError, SolveError};

#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    Assembly(FormatError),
    Solve(SolveError),
    /// A NaN or infinity in a particle field.
    NonFinite {
        quantity: &'static str,
        particle: u32,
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
