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
    /// The preconditioner was set up for a matrix of another size.
    PreconditionerMismatch { rows: usize, preconditioner: usize },
    /// The preconditioner could not be set up for this matrix.
    Setup(SetupError),
    /// Over several processes: another process's share of the solve failed (its own error
    /// says why), so this one stops too instead of waiting for it.
    OtherProcess,
}

/// Why a preconditioner could not be set up.
#[derive(Clone, Debug, PartialEq)]
pub enum SetupError {
    /// Caller-given aggregates must name one aggregate per row.
    AggregatesLength { rows: usize, aggregates: usize },
    /// Aggregate ids are below the row count (or `NO_AGGREGATE`).
    AggregateOutOfRange { row: usize, id: u32, rows: usize },
    /// A refresh keeps the rows of the last setup; the matrix has another row count.
    RowsChanged { setup: usize, now: usize },
    /// A row whose diagonal is not positive, or whose entries sum to zero: not SPD.
    NotPositiveDefinite { level: usize, row: usize },
    /// A NaN or infinity among the entries of a row.
    NonFinite { level: usize, row: usize },
    /// A preconditioner option outside its range.
    InvalidOption(&'static str),
    /// Over several processes: another process's share of the setup failed (its own error
    /// says why), so this one stops too instead of waiting for it.
    OtherProcess,
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::AggregatesLength { rows, aggregates } => write!(
                f,
                "preconditioner setup: {aggregates} aggregate ids given for {rows} rows"
            ),
            SetupError::AggregateOutOfRange { row, id, rows } => write!(
                f,
                "preconditioner setup: row {row} has aggregate id {id}, outside 0..{rows}"
            ),
            SetupError::RowsChanged { setup, now } => write!(
                f,
                "preconditioner refresh: set up for {setup} rows but the matrix has {now}; \
                 run a full setup"
            ),
            SetupError::NotPositiveDefinite { level, row } => write!(
                f,
                "preconditioner setup: row {row} of level {level} has a non-positive pivot, \
                 the matrix is not symmetric positive definite"
            ),
            SetupError::NonFinite { level, row } => write!(
                f,
                "preconditioner setup: NaN or infinity in row {row} of level {level}"
            ),
            SetupError::InvalidOption(problem) => write!(f, "preconditioner options: {problem}"),
            SetupError::OtherProcess => {
                write!(f, "the preconditioner setup failed on another process")
            }
        }
    }
}

impl std::error::Error for SetupError {}

impl From<SetupError> for SolveError {
    fn from(e: SetupError) -> Self {
        match e {
            SetupError::OtherProcess => SolveError::OtherProcess,
            e => SolveError::Setup(e),
        }
    }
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
            SolveError::PreconditionerMismatch {
                rows,
                preconditioner,
            } => write!(
                f,
                "solve: matrix has {rows} rows but the preconditioner was set up for \
                 {preconditioner}"
            ),
            SolveError::Setup(e) => e.fmt(f),
            SolveError::OtherProcess => write!(f, "the solve failed on another process"),
        }
    }
}

impl std::error::Error for SolveError {}
