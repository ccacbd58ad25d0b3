//! The Courant condition `max|u| dt / l0 <= C`: checked for a fixed step, kept by an adaptive
//! one. Before the run, the speed is estimated as that of a free fall from the fluid's top.

use super::description::SceneDescription;
use crate::error::SceneError;

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStepping {
    /// The fixed step, or the largest adaptive one (s).
    pub dt_max: f64,
    pub courant: Option<f64>,
    pub adaptive: bool,
}

impl TimeStepping {
    pub fn new(d: &SceneDescription, l0: f64) -> Result<Self, SceneError> {
        let t = &d.time;
        let dt_max = match (t.dt, t.courant) {
            (Some(dt), _) => dt,
            (None, Some(c)) if fall_speed(d) > 0.0 => c * l0 / fall_speed(d),
            _ => {
                return Err(SceneError::Invalid(
                    "time.dt is needed: no fluid falls, so the Courant number gives no step".into(),
                ))
            }
        };
        Ok(TimeStepping {
            dt_max,
            courant: t.courant,
            adaptive: t.adaptive,
        })
    }

    /// The step for the next time step, given the largest speed of the last one.
    pub fn next_dt(&self, max_speed: f64, l0: f64) -> f64 {
        match self.courant {
            Some(c) if self.adaptive && max_speed > 0.0 => self.dt_max.min(c * l0 / max_speed),
            _ => self.dt_max,
        }
    }
}

/// `max|u| dt / l0`.
pub fn courant_number(max_speed: f64, dt: f64, l0: f64) -> f64 {
    max_speed * dt / l0
}

/// `sqrt(2 |g| H)`, H the height of the highest fluid above the tank floor.
pub fn fall_speed(d: &SceneDescription) -> f64 {
    let g = d.fluid.gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
    let height = d
        .fluid_boxes
        .iter()
        .map(|b| b.max[1] - d.tank.min[1])
        .fold(0.0, f64::max);
    (2.0 * g * height).sqrt()
}
