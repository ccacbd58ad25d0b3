//! The textbook dam break against Martin & Moyce (1952) and Koshizuka & Oka (1996): surge
//! front and residual height in the experiments' dimensionless variables, per resolution.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::experiment::{curve, read, Curve};
use super::metrics::{best_shift, rms_relative_error, Fit};
use super::records::{read_fluid, read_log, LogRow};
use crate::child::{run_child, Measured};
use crate::cli::CliError;

/// Gravity of the scenes (m/s^2).
pub const G: f64 = 9.8;

/// Largest gate-release offset fitted, in units of the front's dimensionless time.
const MAX_SHIFT: f64 = 0.5;

/// A water column of width `a` and height `n2 * a` against the reference data for it.
#[derive(Clone, Debug)]
pub struct ColumnCase {
    pub name: &'static str,
    /// `mps run` arguments selecting the scene (the resolution is added per run).
    pub scene_args: Vec<String>,
    /// Height over width (n^2 of Martin & Moyce).
    pub n2: f64,
    /// Front reference file and the factor k of its time scale T = t sqrt(k g / a).
    pub front_file: &'static str,
    pub front_time_factor: f64,
    /// Residual-height reference (time scale tau = t sqrt(g / a)), if the case has one.
    pub height_file: Option<&'static str>,
}

impl ColumnCase {
    /// The textbook column: 0.25 m wide, 0.5 m high (n^2 = 2).
    pub fn textbook() -> Self {
        ColumnCase {
            name: "dam-break-3d",
            scene_args: Vec::new(),
            n2: 2.0,
            front_file: "martin_moyce_1952_n2_2_front_table2.csv",
            front_time_factor: 2.0,
            height_file: Some("martin_moyce_1952_n2_2_height_table6.csv"),
        }
    }

    /// Dimensionless front time T of physical time t for a column of width `a`.
    pub fn front_time(&self, a: f64, t: f64) -> f64 {
        t * (self.front_time_factor * G / a).sqrt()
    }

    /// Dimensionless height time tau of physical time t.
    pub fn height_time(&self, a: f64, t: f64) -> f64 {
        t * (G / a).sqrt()
    }
}

/// The water column as the particles discretise it: each particle stands for a cube of side
/// l0 around its centre, so the back-wall face lies l0/2 behind the first fluid layer and the
/// column is (layers x l0) wide and high. Z = 1 and H = 1 at t = 0 at every resolution; the
/// discrete width tends to the nominal one as l0 -> 0.
#[derive(Clone, Copy, Debug)]
struct Column {
    wall_face: f64,
    floor_face: f64,
    width: f64,
    height: f64,
    half_l0: f64,
}

impl Column {
    fn from_frame(path: &Path, l0: f64) -> Result<Self, CliError> {
        let fluid =
            read_fluid(path).map_err(CliError::io(format!("reading {}", path.display())))?;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in fluid.values() {
            for k in 0..2 {
                lo[k] = lo[k].min(p.position[k]);
                hi[k] = hi[k].max(p.position[k]);
            }
        }
        if fluid.is_empty() {
            return Err(CliError::Usage(format!(
                "{}: no fluid particles",
                path.display()
            )));
        }
        Ok(Column {
            wall_face: lo[0] - 0.5 * l0,
            floor_face: lo[1] - 0.5 * l0,
            width: hi[0] - lo[0] + l0,
            height: hi[1] - lo[1] + l0,
            half_l0: 0.5 * l0,
        })
    }

    /// Z: the front edge's distance from the back wall over the column width.
    fn front(&self, front_x: f64) -> f64 {
        (front_x + self.half_l0 - self.wall_face) / self.width
    }

    /// H: the residual height (top edge above the floor) over the initial height.
    fn height(&self, back_height: f64) -> f64 {
        (back_height + self.half_l0 - self.floor_face) / self.height
    }
}

/// One resolution of a column case: its curves and errors.
#[derive(Clone, Debug, Serialize)]
pub struct ColumnRun {
    pub l0: f64,
    pub particles: usize,
    pub steps: usize,
    pub wall_seconds: f64,
    /// (T, Z) of the simulation.
    #[serde(skip)]
    pub front: Vec<(f64, f64)>,
    /// (tau, H) of the simulation.
    #[serde(skip)]
    pub height: Vec<(f64, f64)>,
    pub front_error: FitPair,
    pub height_error: Option<FitPair>,
    /// Against Koshizuka & Oka's experiment (n^2 = 2 only).
    pub ko_front_error: Option<FitPair>,
}

/// An error without and with the fitted time shift.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FitPair {
    pub rms_relative: f64,
    pub points: usize,
    pub shifted_rms_relative: f64,
    /// The fitted shift in the reference's dimensionless time (simulation read at T - shift).
    pub shift: f64,
}

impl FitPair {
    fn new(simulated: &[(f64, f64)], reference: &[(f64, f64)]) -> Self {
        let raw: Fit = rms_relative_error(simulated, reference, 0.0);
        let shifted = best_shift(simulated, reference, MAX_SHIFT);
        FitPair {
            rms_relative: raw.rms_relative,
            points: raw.points,
            shifted_rms_relative: shifted.rms_relative,
            shift: shifted.shift,
        }
    }
}

/// Where the reference data live: `MPS_VALIDATION_DATA`, else `../shared/validation` next to
/// the checkout this binary was built from.
pub fn data_dir() -> PathBuf {
    std::env::var_os("MPS_VALIDATION_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/validation"))
}

pub fn reference(file: &str, series: Option<&str>) -> Result<Curve, CliError> {
    let path = data_dir().join(file);
    let curves = read(&path).map_err(|e| {
        CliError::Usage(format!(
            "reference data {}: {e} (set MPS_VALIDATION_DATA to the folder holding it)",
            path.display()
        ))
    })?;
    curve(&curves, series)
        .cloned()
        .ok_or_else(|| CliError::Usage(format!("{}: no series {series:?}", path.display())))
}

/// `mps run` arguments for a validation run: the scene, spacing and end time, the log, and
/// particle CSVs of the first and last frames only, into `dir`.
pub fn frames_run_args(scene_args: &[String], l0: f64, end_time: f64, dir: &Path) -> Vec<String> {
    let mut args: Vec<String> = vec!["run".into()];
    args.extend(scene_args.iter().cloned());
    args.extend(
        [
            "--l0",
            &l0.to_string(),
            "--end-time",
            &end_time.to_string(),
            "--output-every",
            "1000000",
            "--particles-csv",
            "--output",
            &dir.display().to_string(),
        ]
        .map(String::from),
    );
    args
}

/// Runs `case` at spacing `l0` until `end_time` and measures it against its references,
/// comparing fronts only up to the dimensionless time `front_until`.
pub fn run_column(
    case: &ColumnCase,
    l0: f64,
    end_time: f64,
    front_until: f64,
    scratch: &Path,
) -> Result<ColumnRun, CliError> {
    let dir = scratch.join(format!("{}-l0-{l0}", case.name));
    let args = frames_run_args(&case.scene_args, l0, end_time, &dir);
    let measured: Measured = run_child(&args, scratch, &format!("{}-{l0}", case.name))?;
    let errors = measure_column(case, &dir, l0, front_until)?;
    Ok(ColumnRun {
        l0,
        particles: measured.particles,
        steps: measured.steps,
        wall_seconds: measured.wall_seconds,
        front: errors.front,
        height: errors.height,
        front_error: errors.front_error,
        height_error: errors.height_error,
        ko_front_error: errors.ko_front_error,
    })
}

/// The curves and errors of a column run whose outputs (log.csv and the first frame's
/// particle CSV) are in `dir`.
pub struct ColumnErrors {
    pub front: Vec<(f64, f64)>,
    pub height: Vec<(f64, f64)>,
    pub front_error: FitPair,
    pub height_error: Option<FitPair>,
    pub ko_front_error: Option<FitPair>,
}

pub fn measure_column(
    case: &ColumnCase,
    dir: &Path,
    l0: f64,
    front_until: f64,
) -> Result<ColumnErrors, CliError> {
    let log: Vec<LogRow> = read_log(&dir.join("log.csv"))
        .map_err(CliError::io(format!("reading {}", dir.display())))?;
    let column = Column::from_frame(&dir.join("particles_000000.csv"), l0)?;
    let mut front = vec![(0.0, 1.0)];
    front.extend(log.iter().map(|r| {
        (
            case.front_time(column.width, r.time),
            column.front(r.front_x),
        )
    }));
    let mut height = vec![(0.0, 1.0)];
    height.extend(log.iter().map(|r| {
        (
            case.height_time(column.width, r.time),
            column.height(r.back_height),
        )
    }));
    let until = |c: Curve| -> Vec<(f64, f64)> {
        c.points
            .into_iter()
            .filter(|p| p.0 <= front_until)
            .collect()
    };
    let front_ref = until(reference(case.front_file, None)?);
    let front_error = FitPair::new(&front, &front_ref);
    let height_error = match case.height_file {
        Some(file) => Some(FitPair::new(&height, &reference(file, None)?.points)),
        None => None,
    };
    let ko_front_error = if case.n2 == 2.0 {
        let ko = until(reference(
            "koshizuka_oka_1996_front.csv",
            Some("experiment_as_plotted_in_KO1996"),
        )?);
        Some(FitPair::new(&front, &ko))
    } else {
        None
    };
    Ok(ColumnErrors {
        front,
        height,
        front_error,
        height_error,
        ko_front_error,
    })
}
