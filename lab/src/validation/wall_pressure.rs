//! Wall pressure of a dam break against Lobovsky et al. (2014), H = 300 mm
//! (the built-in scene `lobovsky-2014-h300`, scenes/lobovsky-2014-h300.toml): the impact peak
//! of each sensor against the per-run peak statistics of their Table 2, and sensor 2
//! (z = 15 mm) against the sample-wise 2.5 % / median / 97.5 % band of the repeated runs:
//! arrival, peak, the quasi-hydrostatic level after the impact, and the fraction of the
//! band's samples the signal lies inside.
//!
//! Times are raw: t = 0 is the start of the run, and in the experiment (believed to be) the
//! start of the gate's motion, which takes about 0.07 s; in `mps validate`'s runs the gate
//! vanishes at once, so the simulation may arrive early ([`gate`] models it as a moving
//! obstacle). The time shift that aligns the arrivals is shown beside
//! the raw numbers, never instead of them.
//!
//! The simulated pressure is the probe's kernel average at the sensor centre on the wall face
//! (`mps::probes`), averaged over 1 ms around each of the data's 1 kHz sample times.

use serde::Serialize;

use super::metrics::interpolate;
use super::record::{at_fixed_courant, build, record, run_header, RunHeader, COURANT};
use super::reference::table;
use mps::error::Error;
use mps::runner::End;
use mps::scene::description::{Motion, Obstacle, ProbeSpec};
use mps::scene::{interior_points, SceneDescription};
use mps::scheme::Preset;
use mps::settings::Settings;

/// The built-in scene of the experiment (scenes/lobovsky-2014-h300.toml).
pub const NAME: &str = "lobovsky-2014-h300";

/// The band of sensor 2 (1 kHz) and the per-run peak statistics of sensors 1-4.
pub const BAND_FILE: &str = "lobovsky2014_H300_sensor2_percentiles_1kHz.csv";
pub const PEAKS_FILE: &str = "lobovsky2014_H300_peak_statistics.csv";

/// Column height H (m), and the rho and g the data's P* = p / (rho g H) used.
pub const H: f64 = 0.3;
pub const RHO: f64 = 997.0;
pub const G: f64 = 9.81;

/// `(name, height above the floor in mm)` of the sensors on the downstream wall.
pub const SENSORS: [(&str, f64); 4] = [
    ("sensor 1", 3.0),
    ("sensor 2", 15.0),
    ("sensor 3", 30.0),
    ("sensor 4", 80.0),
];

/// The sensor compared with the band (index into [`SENSORS`]).
const BAND_SENSOR: usize = 1;

/// The impact peak is the largest P* before this t*.
pub const IMPACT_UNTIL: f64 = 3.5;
/// The quasi-hydrostatic level is the mean P* over this t* window.
pub const PLATEAU: [f64; 2] = [3.5, 5.5];
/// The band fraction counts the band's samples in this t* window (before it the sensor is
/// dry in experiment and simulation alike, which would count as inside).
pub const BAND_WINDOW: [f64; 2] = [1.5, 5.5];
/// The band fraction of the impact target ("Impact loads that converge"): t* 2 to 7.
pub const TARGET_BAND_WINDOW: [f64; 2] = [2.0, 7.0];
/// The t* windows of sensor 2's pressure impulse: the impact (t = 0.437-0.507 s), and the
/// impact with the run-up (to 0.612 s).
pub const IMPULSE_WINDOWS: [[f64; 2]; 2] = [[2.5, 2.9], [2.5, 3.5]];
/// The arrival is the first time P* exceeds this.
pub const ARRIVAL: f64 = 0.1;
/// The simulated signal is averaged over this window around each sample time (s).
pub const AVERAGE: f64 = 1e-3;
/// The acquisition windows (s) each peak is also read at, a sample every window and each the
/// mean over it: how much of a peak is a spike shorter than the sensor's window. The page's
/// peak is the one at [`AVERAGE`].
pub const WINDOWS: [f64; 5] = [0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3];

/// A window (s) in ms, rounded to 0.01 ms as the pages name it.
pub fn window_ms(window: f64) -> f64 {
    (1e5 * window).round() / 100.0
}

/// Simulated time of every run: the end of the plateau window, t* = 5.5.
pub fn end_time() -> f64 {
    PLATEAU[1] * (H / G).sqrt() + 0.005
}

/// Simulated time of a run that measures the impact peaks alone: t* = [`IMPACT_UNTIL`].
pub fn impact_end_time() -> f64 {
    IMPACT_UNTIL * (H / G).sqrt()
}

/// t* of t.
pub fn t_star(t: f64) -> f64 {
    t * (G / H).sqrt()
}

/// The wall-pressure scene as written (spacing 0.01).
pub fn description() -> SceneDescription {
    SceneDescription::load(NAME).expect("the built-in wall-pressure scene")
}

/// The sensor centres on the downstream wall face at spacing `l0`: the wall face l0/2 beyond
/// the last interior lattice point, the floor face l0/2 above the tank's floor, the centre of
/// the width the particles fill.
pub fn sensor_probes(d: &SceneDescription, l0: f64) -> Vec<ProbeSpec> {
    let (lo, hi) = (d.tank.min, d.tank.max);
    let face = lo[0] + (interior_points(lo[0], hi[0], l0) + 0.5) * l0;
    let centre = lo[2] + 0.5 * (interior_points(lo[2], hi[2], l0) + 1.0) * l0;
    SENSORS
        .iter()
        .map(|&(name, z_mm)| ProbeSpec {
            name: name.to_string(),
            kind: "pressure".into(),
            at: vec![face, lo[1] + 0.5 * l0 + 1e-3 * z_mm, centre],
            ..Default::default()
        })
        .collect()
}

/// The scene at spacing `l0`, fixed Courant number, the sensors placed for that spacing.
/// The tank's length is the column's plus the dry bed's 1.01 m, each rounded to whole
/// spacings (so within l0/2 of the experiment's at any spacing; exact at l0 = 0.01).
pub fn scene_at(l0: f64) -> SceneDescription {
    let mut d = at_fixed_courant(&description(), l0, COURANT);
    let column = d.fluid_boxes[0].max[0] - d.tank.min[0];
    let bed = d.tank.max[0] - d.fluid_boxes[0].max[0];
    d.tank.max[0] = d.tank.min[0] + ((column / l0).round() + (bed / l0).round()) * l0;
    d.probes = sensor_probes(&d, l0);
    d
}

/// `d` (a scene of [`scene_at`], its gate included) narrowed to `width` metres, rounded to
/// whole spacings: the tank, the column and every obstacle across the whole width span
/// `width` from the tank's side wall, and the sensors sit on the new centreline. The flow is
/// nearly two-dimensional, so such a slab reaches spacings that the full width cannot afford.
pub fn with_width(mut d: SceneDescription, width: f64, l0: f64) -> SceneDescription {
    let (lo, full) = (d.tank.min[2], d.tank.max[2]);
    let narrow = lo + (width / l0).round() * l0;
    d.tank.max[2] = narrow;
    for fluid in &mut d.fluid_boxes {
        fluid.max[2] = fluid.max[2].min(narrow);
    }
    for obstacle in &mut d.obstacles {
        if let Some(max) = obstacle.max.as_mut().filter(|max| max[2] == full) {
            max[2] = narrow;
        }
    }
    d.probes = sensor_probes(&d, l0);
    d
}

/// The experiment's gate as a moving obstacle (`[[obstacle]] motion`) in `d` at spacing
/// `l0`: a plate four spacings thick (two wall and two dummy layers) at the column's face,
/// 0.36 m high across the width, lifted at the constant speed that takes it 240 mm in
/// [`GATE_LIFT_TIME`] until it is 0.45 m up, clear of the water.
pub fn gate(d: &SceneDescription, l0: f64) -> Obstacle {
    let (column, width) = (d.fluid_boxes[0].max[0], d.tank.max[2]);
    let speed = 0.24 / GATE_LIFT_TIME;
    Obstacle {
        motion: Some(Motion {
            velocity: [0.0, speed, 0.0],
            start: 0.0,
            end: 0.45 / speed,
        }),
        ..Obstacle::cuboid(
            [column, d.tank.min[1], d.tank.min[2]],
            [column + 4.0 * l0, 1.2 * H, width],
        )
    }
}

/// The experiment's median time to lift the gate by 240 mm (s; the header of
/// data/validation/lobovsky2014_H300_peak_statistics.csv, as quoted from the paper's Sec. 4.2).
pub const GATE_LIFT_TIME: f64 = 0.069;

/// The experiment, read from the data files.
#[derive(Clone, Debug, Serialize)]
pub struct Experiment {
    /// `(t, P* 2.5 %, median, 97.5 %)` at 1 kHz.
    #[serde(skip)]
    pub band: Vec<(f64, [f64; 3])>,
    /// Per-run peak P* of sensors 1-4: `[2.5 %, median, 97.5 %]` (Table 2).
    pub peaks: Vec<[f64; 3]>,
    /// When the median of sensor 2 first exceeds [`ARRIVAL`] (s).
    pub arrival_time: f64,
    /// The median curve's peak: P* and time (s).
    pub median_peak: f64,
    pub median_peak_time: f64,
    /// Mean P* over [`PLATEAU`] of the 2.5 %, median and 97.5 % curves.
    pub plateau: [f64; 3],
    /// Sensor 2's impulse over each of [`IMPULSE_WINDOWS`] (Pa s) of the 2.5 %, median and
    /// 97.5 % curves.
    pub impulse: Vec<[f64; 3]>,
}

impl Experiment {
    pub fn load() -> Result<Self, Error> {
        let t = table(BAND_FILE)?;
        let (time, lo, median, hi) = (
            t.column("t_s")?,
            t.column("Pstar_p2_5")?,
            t.column("Pstar_median")?,
            t.column("Pstar_p97_5")?,
        );
        let band: Vec<(f64, [f64; 3])> = (0..time.len())
            .map(|k| (time[k], [lo[k], median[k], hi[k]]))
            .collect();
        let p = table(PEAKS_FILE)?;
        let (plo, pmed, phi) = (
            p.column("peak_p2_5_Pstar")?,
            p.column("peak_median_Pstar")?,
            p.column("peak_p97_5_Pstar")?,
        );
        if pmed.len() != SENSORS.len() {
            return Err(Error::Data(format!(
                "{PEAKS_FILE}: {} sensors, expected {}",
                pmed.len(),
                SENSORS.len()
            )));
        }
        let peaks = (0..pmed.len()).map(|k| [plo[k], pmed[k], phi[k]]).collect();
        let medians: Vec<(f64, f64)> = band.iter().map(|&(t, b)| (t, b[1])).collect();
        let arrival_time = arrival(&medians).unwrap_or(f64::NAN);
        let (median_peak_time, median_peak) = peak(&medians).unwrap_or((f64::NAN, f64::NAN));
        let curve =
            |i: usize| -> Vec<(f64, f64)> { band.iter().map(|&(t, b)| (t, b[i])).collect() };
        let plateau = std::array::from_fn(|i| plateau_mean(&curve(i)));
        let impulse = IMPULSE_WINDOWS
            .iter()
            .map(|&w| std::array::from_fn(|i| RHO * G * H * impulse(&curve(i), w)))
            .collect();
        Ok(Experiment {
            band,
            peaks,
            arrival_time,
            median_peak,
            median_peak_time,
            plateau,
            impulse,
        })
    }
}

impl Experiment {
    /// `(t*, P*)` of the band's curve `k` (0: 2.5 %, 1: median, 2: 97.5 %) up to time
    /// `until` (s), for plots.
    pub fn band_curve(&self, k: usize, until: f64) -> Vec<(f64, f64)> {
        self.band
            .iter()
            .filter(|p| p.0 <= until)
            .map(|&(t, b)| (t_star(t), b[k]))
            .collect()
    }
}

/// The first time of `signal` (`(t, P*)`) above [`ARRIVAL`].
pub fn arrival(signal: &[(f64, f64)]) -> Option<f64> {
    signal.iter().find(|p| p.1 > ARRIVAL).map(|p| p.0)
}

/// The largest P* of `signal` before t* = [`IMPACT_UNTIL`]: `(t, P*)`.
pub fn peak(signal: &[(f64, f64)]) -> Option<(f64, f64)> {
    signal
        .iter()
        .filter(|p| t_star(p.0) <= IMPACT_UNTIL)
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// Mean P* of `signal` over the samples with t* in [`PLATEAU`]; NaN unless its samples reach
/// the window's end (within one [`AVERAGE`]), so that a run stopped at the window's start, a
/// step past it, gives no plateau from its last sample or two.
pub fn plateau_mean(signal: &[(f64, f64)]) -> f64 {
    let reaches_end = signal
        .last()
        .is_some_and(|p| t_star(p.0) >= PLATEAU[1] - t_star(AVERAGE));
    if !reaches_end {
        return f64::NAN;
    }
    let (sum, n) = signal
        .iter()
        .filter(|p| (PLATEAU[0]..=PLATEAU[1]).contains(&t_star(p.0)))
        .fold((0.0, 0usize), |(s, n), p| (s + p.1, n + 1));
    if n > 0 {
        sum / n as f64
    } else {
        f64::NAN
    }
}

/// The mean of the piecewise-linear `signal` over `[t - AVERAGE/2, t + AVERAGE/2]` (eleven
/// samples), or `None` where the window leaves the signal.
pub fn averaged(signal: &[(f64, f64)], t: f64) -> Option<f64> {
    averaged_over(signal, t, AVERAGE)
}

/// The mean of the piecewise-linear `signal` over `[t - window/2, t + window/2]`, read at
/// least every `AVERAGE / 10` (eleven samples for [`AVERAGE`]), or `None` where the window
/// leaves the signal.
pub fn averaged_over(signal: &[(f64, f64)], t: f64, window: f64) -> Option<f64> {
    let intervals = ((window / (0.1 * AVERAGE)).round() as usize).max(10);
    let mut sum = 0.0;
    for k in 0..=intervals {
        let s = t - 0.5 * window + window * k as f64 / intervals as f64;
        sum += interpolate(signal, s.max(0.0))?;
    }
    Some(sum / (intervals + 1) as f64)
}

/// The largest P* before t* = [`IMPACT_UNTIL`] of `signal` acquired with `window`: a sample
/// every `window` up to `end`, each the mean over it; `(t, P*)`.
pub fn peak_acquired(signal: &[(f64, f64)], window: f64, end: f64) -> Option<(f64, f64)> {
    let sampled: Vec<(f64, f64)> = (0..)
        .map(|k| k as f64 * window)
        .take_while(|&t| t <= end)
        .map_while(|t| averaged_over(signal, t, window).map(|v| (t, v)))
        .collect();
    peak(&sampled)
}

/// `signal` at the sample times `times` (averaged), as far as it reaches.
pub fn resample(signal: &[(f64, f64)], times: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
    times
        .map_while(|t| averaged(signal, t).map(|v| (t, v)))
        .collect()
}

/// The fraction of the band's samples with t* in [`BAND_WINDOW`] at which `signal`, read at
/// `t - shift`, lies inside the 2.5-97.5 % band; NaN if the signal covers none of them, and
/// only samples the signal covers count.
pub fn inside_fraction(signal: &[(f64, f64)], band: &[(f64, [f64; 3])], shift: f64) -> f64 {
    inside_fraction_over(signal, band, shift, BAND_WINDOW)
}

/// [`inside_fraction`] over the t* window `window`.
pub fn inside_fraction_over(
    signal: &[(f64, f64)],
    band: &[(f64, [f64; 3])],
    shift: f64,
    window: [f64; 2],
) -> f64 {
    let (inside, n) = band
        .iter()
        .filter(|(t, _)| (window[0]..=window[1]).contains(&t_star(*t)))
        .filter_map(|&(t, b)| averaged(signal, t - shift).map(|v| (v, b)))
        .fold((0usize, 0usize), |(i, n), (v, b)| {
            (i + usize::from(v >= b[0] && v <= b[2]), n + 1)
        });
    if n > 0 {
        inside as f64 / n as f64
    } else {
        f64::NAN
    }
}

/// `int P* dt` (s) over the t* window `window` of `signal` (`(t, P*)`), each sample's value
/// held over the interval since the one before (so a step's pressure over the step it was
/// solved for); NaN where the signal ends before the window does.
pub fn impulse(signal: &[(f64, f64)], window: [f64; 2]) -> f64 {
    let (from, to) = (window[0], window[1]);
    if signal.last().is_none_or(|p| t_star(p.0) < to) {
        return f64::NAN;
    }
    signal
        .windows(2)
        .map(|w| {
            let (a, b) = (t_star(w[0].0).max(from), t_star(w[1].0).min(to));
            if b > a {
                w[1].1 * (b - a)
            } else {
                0.0
            }
        })
        .sum::<f64>()
        / (G / H).sqrt()
}

/// One sensor's impact peak against Table 2.
#[derive(Clone, Debug, Serialize)]
pub struct SensorPeak {
    pub sensor: &'static str,
    pub z_mm: f64,
    /// The simulated peak P* and its raw time (s).
    pub peak: f64,
    pub peak_time: f64,
    /// Table 2: `[2.5 %, median, 97.5 %]` of the per-run peaks (P*).
    pub experiment: [f64; 3],
    /// Simulated over median peak.
    pub ratio: f64,
    pub inside: bool,
    /// The peak acquired with each of [`WINDOWS`].
    pub windows: Vec<WindowPeak>,
}

/// One sensor's peak acquired with one window.
#[derive(Clone, Debug, Serialize)]
pub struct WindowPeak {
    /// The window (and the interval between samples), ms.
    pub window_ms: f64,
    /// The peak P* and its raw time (s), the peak over the Table 2 median, and whether it
    /// lies inside the Table 2 band.
    pub peak: f64,
    pub peak_time: f64,
    pub ratio: f64,
    pub inside: bool,
}

/// Sensor 2 against the band.
#[derive(Clone, Debug, Serialize)]
pub struct BandComparison {
    /// Raw arrival time (first P* > 0.1) and the experiment's (median curve), s.
    pub arrival_time: f64,
    pub experiment_arrival_time: f64,
    /// The shift that aligns the arrivals: the experiment's arrival minus the simulation's (s).
    pub shift: f64,
    /// Raw time of the simulated peak and of the median curve's peak (s).
    pub peak_time: f64,
    pub experiment_peak_time: f64,
    /// Mean P* over the plateau window, simulated and the experiment's `[2.5 %, median,
    /// 97.5 %]` curves.
    pub plateau: f64,
    pub experiment_plateau: [f64; 3],
    pub plateau_inside: bool,
    /// Fraction of the band's samples in the window that the signal lies inside: raw, and
    /// with the arrival aligned.
    pub inside_fraction: f64,
    pub inside_fraction_shifted: f64,
    /// The raw fraction over [`TARGET_BAND_WINDOW`] (as far as the run reaches).
    pub inside_fraction_target: f64,
    /// `int p dt` (Pa s) over each of [`IMPULSE_WINDOWS`], the step values held.
    pub impulse: Vec<f64>,
}

/// One scheme at one resolution.
#[derive(Clone, Debug, Serialize)]
pub struct WallPressureRun {
    #[serde(flatten)]
    pub header: RunHeader,
    /// Where the probes sat: `[x, y, z]` per sensor.
    pub probes: Vec<Vec<f64>>,
    pub peaks: Vec<SensorPeak>,
    pub band: BandComparison,
    /// `(t*, P*)` of sensor 2 at the band's sample times.
    #[serde(skip)]
    pub signal: Vec<(f64, f64)>,
}

run_header!(WallPressureRun);

/// Runs the wall-pressure case `d` (from [`scene_at`] at spacing `l0`) under `scheme` to
/// time `end` and compares it with `experiment`.
pub fn run_wall_pressure(
    d: SceneDescription,
    scheme: Preset,
    l0: f64,
    end: f64,
    experiment: &Experiment,
    settings: Settings,
) -> Result<WallPressureRun, Error> {
    let probes: Vec<Vec<f64>> = d.probes.iter().map(|p| p.at.clone()).collect();
    let run = record(build(&d, scheme)?, settings, End::Time(end))?;
    let scale = 1.0 / (RHO * G * H);
    // (t, P*) of every sensor from t = 0, dry before the first step.
    let signals: Vec<Vec<(f64, f64)>> = (0..SENSORS.len())
        .map(|k| {
            std::iter::once((0.0, 0.0))
                .chain(run.probes.iter().map(|(t, v)| (*t, v[k] * scale)))
                .collect()
        })
        .collect();
    let acquired = |k: usize, window: f64| {
        peak_acquired(&signals[k], window, end).unwrap_or((f64::NAN, f64::NAN))
    };
    let mut peaks: Vec<SensorPeak> = SENSORS
        .iter()
        .enumerate()
        .map(|(k, &(sensor, z_mm))| {
            let (peak_time, peak) = acquired(k, AVERAGE);
            let e = experiment.peaks[k];
            let windows = WINDOWS
                .iter()
                .map(|&window| {
                    let (peak_time, peak) = acquired(k, window);
                    WindowPeak {
                        window_ms: window_ms(window),
                        peak,
                        peak_time,
                        ratio: peak / e[1],
                        inside: peak >= e[0] && peak <= e[2],
                    }
                })
                .collect();
            SensorPeak {
                sensor,
                z_mm,
                peak,
                peak_time,
                experiment: e,
                ratio: peak / e[1],
                inside: peak >= e[0] && peak <= e[2],
                windows,
            }
        })
        .collect();
    let failed = run.failure.is_some();
    let sensor = &signals[BAND_SENSOR];
    let sampled = resample(sensor, experiment.band.iter().map(|b| b.0));
    let arrival_time = arrival(&sampled).unwrap_or(f64::NAN);
    let shift = experiment.arrival_time - arrival_time;
    let plateau = plateau_mean(&sampled);
    let e = experiment.plateau;
    let mut band = BandComparison {
        arrival_time,
        experiment_arrival_time: experiment.arrival_time,
        shift,
        peak_time: peak(&sampled).map_or(f64::NAN, |p| p.0),
        experiment_peak_time: experiment.median_peak_time,
        plateau,
        experiment_plateau: e,
        plateau_inside: plateau >= e[0] && plateau <= e[2],
        inside_fraction: inside_fraction(sensor, &experiment.band, 0.0),
        inside_fraction_shifted: if shift.is_finite() {
            inside_fraction(sensor, &experiment.band, shift)
        } else {
            f64::NAN
        },
        inside_fraction_target: inside_fraction_over(
            sensor,
            &experiment.band,
            0.0,
            TARGET_BAND_WINDOW,
        ),
        impulse: IMPULSE_WINDOWS
            .iter()
            .map(|&w| RHO * G * H * impulse(sensor, w))
            .collect(),
    };
    if failed {
        // A diverged signal has no meaning: every number of a failed run is NaN (null).
        for p in &mut peaks {
            (p.peak, p.peak_time, p.ratio, p.inside) = (f64::NAN, f64::NAN, f64::NAN, false);
            for w in &mut p.windows {
                (w.peak, w.peak_time, w.ratio, w.inside) = (f64::NAN, f64::NAN, f64::NAN, false);
            }
        }
        band.arrival_time = f64::NAN;
        band.shift = f64::NAN;
        band.peak_time = f64::NAN;
        band.plateau = f64::NAN;
        band.plateau_inside = false;
        band.inside_fraction = f64::NAN;
        band.inside_fraction_shifted = f64::NAN;
        band.inside_fraction_target = f64::NAN;
        band.impulse.iter_mut().for_each(|v| *v = f64::NAN);
    }
    Ok(WallPressureRun {
        header: run.header(scheme, l0, end),
        probes,
        peaks,
        band,
        signal: sampled.iter().map(|&(t, p)| (t_star(t), p)).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plateau of P* 1 from t = 0.40 s with a spike to P* 21 for one 0.5 ms step at
    /// 0.448 s (a sample time of every window), sampled every 0.5 ms as a run's probe is at every step.
    fn spike() -> Vec<(f64, f64)> {
        (0..=1200)
            .map(|k| {
                let t = k as f64 * 0.5e-3;
                let p = if (t - 0.448).abs() < 1e-9 {
                    21.0
                } else if t >= 0.40 {
                    1.0
                } else {
                    0.0
                };
                (t, p)
            })
            .collect()
    }

    #[test]
    fn a_window_spreads_a_spike_shorter_than_itself_over_its_length() {
        let signal = spike();
        let end = impact_end_time();
        // The piecewise-linear spike's excess is a triangle of height 20 and base 1 ms, whose
        // readings every 0.1 ms sum to 100: a window of n such intervals wholly over it reads
        // 1 + 100 / (n + 1) (the integral's 1 + 10 / w, w in ms, to within 1 / n).
        for (window, expected) in [(2e-3, 1.0 + 100.0 / 21.0), (4e-3, 1.0 + 100.0 / 41.0)] {
            let (t, p) = peak_acquired(&signal, window, end).unwrap();
            approx::assert_relative_eq!(p, expected, max_relative = 1e-9);
            assert!((t - 0.448).abs() < 1e-9, "{t}");
        }
        // A window shorter than the spike's base reads most of its height.
        let (_, short) = peak_acquired(&signal, 0.25e-3, end).unwrap();
        assert!(short > 15.0, "{short}");
        // The page's 1 ms reading is the one `averaged` gives at 1 kHz.
        let page = peak(&resample(
            &signal,
            (0..).map(|k| k as f64 * 1e-3).take_while(|&t| t <= end),
        ));
        assert_eq!(peak_acquired(&signal, AVERAGE, end), page);
    }
}
