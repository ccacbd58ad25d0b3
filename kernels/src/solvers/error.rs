//! What can go wrong in a solve, with the iteration where it happened.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// The iteration limit was reached first.
    NotConverged {
        iterations: usize,
        relative_residual: f64,
        tolerance: f64,
    },
    /// `p^T A p <= 0`: the matrix is not positive definite (or has lost it to round-off).
    Breakdown { iteration: usize, curvature: f64 },
    /// A NaN or infinity appeared in `quantity`.
    NonFinite {
        iteration: usize,
        quantity: &'static str,
    },
    /// The precision floor of the working type was reached above the requested tolerance:
    /// no new smallest residual for `window` iterations (`Some`), or the true residual stayed
    /// above the tolerance after the recursive one met it, and restarting from the true
    /// residual no longer helped (`None`).
    Stagnated {
        iteration: usize,
        relative_residual: f64,
        tolerance: f64,
        window: Option<usize>,
        precision: &'static str,
    },
    /// Vector lengths disagree with the matrix.
    DimensionMismatch { rows: usize, b: usize, x: usize },
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::NotConverged {
                iterations,
                relative_residual,
                tolerance,
            } => write!(
                f,
                "CG did not converge in {iterations} iterations: relative residual \
                 {relative_residual:.3e} > tolerance {tolerance:.1e}"
            ),
            SolveError::Breakdown {
                iteration,
                curvature,
            } => write!(
                f,
                "CG broke down at iteration {iteration}: p^T A p = {curvature:.3e} <= 0, \
                 the matrix is not symmetric positive definite"
            ),
            SolveError::NonFinite {
                iteration,
                quantity,
            } => write!(
                f,
                "NaN or infinity in {quantity} at CG iteration {iteration}"
            ),
            SolveError::Stagnated {
                iteration,
                relative_residual,
                tolerance,
                window,
                precision,
            } => {
                write!(
                    f,
                    "CG stagnated at iteration {iteration}: relative residual \
                     {relative_residual:.3e} "
                )?;
                match window {
                    Some(w) => write!(f, "has not improved for {w} iterations")?,
                    None => write!(f, "(true residual) no longer improves on restarts")?,
                }
                write!(
                    f,
                    ", above the tolerance {tolerance:.1e}; this is the floor of {precision} \
                     arithmetic, use a larger tolerance or f64"
                )
            }
            SolveError::DimensionMismatch { rows, b, x } => write!(
                f,
                "solve: matrix has {rows} rows but b has {b} and x has {x} entries"
            ),
        }
    }
}

impl std::error::Error for SolveError {}
