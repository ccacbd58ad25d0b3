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
