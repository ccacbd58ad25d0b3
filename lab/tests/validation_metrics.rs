//! The reference-data reader and the error metrics, on the shipped data and on exact cases.

use mps::particles::{ParticleType, Particles};
use mps::scene::{ProbeKind, Scene};
use mps_lab::validation::dam_break::PublishedMps;
use mps_lab::validation::impact;
use mps_lab::validation::metrics::{best_shift, interpolate, relative_norms, rms_relative_error};
use mps_lab::validation::record::trend;
use mps_lab::validation::reference::{curve, parse, parse_table, table, Curve, FILES};
use mps_lab::validation::still_water::hydrostatic_error;
use mps_lab::validation::wall_pressure::{
    self, arrival, impulse, inside_fraction, peak, plateau_mean, resample, Experiment,
};

/// The curves of the built-in reference file `name`.
fn read(name: &str) -> Vec<Curve> {
    let (_, text) = FILES.iter().find(|(n, _)| *n == name).unwrap();
    parse(text).unwrap()
}

#[test]
fn every_shipped_reference_file_parses() {
    let table2 = read("martin_moyce_1952_n2_2_front_table2.csv");
    assert_eq!(table2.len(), 1);
    assert_eq!(table2[0].points.len(), 15);
    assert_eq!(table2[0].points[0], (0.41, 1.11));
    let table6 = read("martin_moyce_1952_n2_2_height_table6.csv");
    assert_eq!(table6[0].points.len(), 17);
    let table1 = read("martin_moyce_1952_n2_1_front_table1.csv");
    assert_eq!(table1[0].points.len(), 11);
    let ko = read("koshizuka_oka_1996_front.csv");
    let experiment = curve(&ko, Some("experiment_as_plotted_in_KO1996")).unwrap();
    let mps = curve(&ko, Some("MPS_KO1996")).unwrap();
    assert_eq!(experiment.points.len() + mps.points.len(), 27);
}

#[test]
fn malformed_reference_data_is_an_error_with_its_line() {
    let err = parse("# c\nT,Z\n0.1,1.0\n0.2,abc\n").unwrap_err();
    assert!(err.to_string().starts_with("line 4"), "{err}");
    assert!(parse("").is_err());
    assert!(parse("a,b,c,d\n").is_err());
    let err = parse_table("# c\na,b,c\n1,2,3\n4,5\n").unwrap_err();
    assert!(err.to_string().starts_with("line 4"), "{err}");
    let t = parse_table("a,b,c\n1,2,3\n4,5,6\n").unwrap();
    assert_eq!(t.column("b").unwrap(), vec![2.0, 5.0]);
    assert!(t.column("d").is_err());
}

#[test]
fn interpolation_and_errors_are_exact_on_lines() {
    let sim: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, 2.0 * i as f64 + 1.0)).collect();
    assert_eq!(interpolate(&sim, 2.5), Some(6.0));
    assert_eq!(interpolate(&sim, 0.0), Some(1.0));
    assert_eq!(interpolate(&sim, 11.0), None);
    let exact: Vec<(f64, f64)> = [1.5, 4.0, 7.25]
        .iter()
        .map(|&x| (x, 2.0 * x + 1.0))
        .collect();
    assert_eq!(rms_relative_error(&sim, &exact, 0.0).rms_relative, 0.0);
    // A reference delayed by 0.5 is recovered by the fitted shift.
    let delayed: Vec<(f64, f64)> = [2.0, 4.0, 6.0]
        .iter()
        .map(|&x| (x, 2.0 * (x - 0.5) + 1.0))
        .collect();
    assert!(rms_relative_error(&sim, &delayed, 0.0).rms_relative > 0.05);
    let fit = best_shift(&sim, &delayed, 1.0);
    approx::assert_abs_diff_eq!(fit.shift, 0.5, epsilon = 1e-9);
    assert!(fit.rms_relative < 1e-12);
    let (l2, linf) = relative_norms(&[1.0, 2.0, 3.3], &[1.0, 2.0, 3.0]);
    approx::assert_relative_eq!(linf, 0.1, max_relative = 1e-12);
    assert!(l2 > 0.0 && l2 < linf);
}

#[test]
fn lobovsky_data_parse_as_tables_and_give_the_published_key_numbers() {
    let band = table(wall_pressure::BAND_FILE).unwrap();
    assert_eq!(band.rows.len(), 1250);
    let peaks = table(wall_pressure::PEAKS_FILE).unwrap();
    assert_eq!(peaks.column("z_mm").unwrap(), vec![3.0, 15.0, 30.0, 80.0]);
    let e = Experiment::load().unwrap();
    // Sensor 2's Table 2 median peak is 57.49 mbar = P* 1.959 (rho g H = 2934.171 Pa).
    approx::assert_relative_eq!(e.peaks[1][1], 5749.0 / 2934.171, max_relative = 1e-9);
    // The sample-wise median (1 kHz): it first exceeds P* 0.1 at t* = 2.46, peaks at
    // P* = 1.87 at t* = 2.60, and its quasi-hydrostatic level is 0.59 (0.47-0.70).
    approx::assert_abs_diff_eq!(wall_pressure::t_star(e.arrival_time), 2.46, epsilon = 0.01);
    approx::assert_abs_diff_eq!(e.median_peak, 1.87, epsilon = 0.01);
    approx::assert_abs_diff_eq!(
        wall_pressure::t_star(e.median_peak_time),
        2.6,
        epsilon = 0.01
    );
    approx::assert_abs_diff_eq!(e.plateau[1], 0.5895, epsilon = 0.002);
    approx::assert_abs_diff_eq!(e.plateau[0], 0.471, epsilon = 0.002);
    approx::assert_abs_diff_eq!(e.plateau[2], 0.704, epsilon = 0.002);
    // The median lies inside its own band everywhere; zero does not after the impact.
    let median: Vec<(f64, f64)> = e.band.iter().map(|&(t, b)| (t, b[1])).collect();
    assert_eq!(inside_fraction(&median, &e.band, 0.0), 1.0);
    let dry = vec![(0.0, 0.0), (2.0, 0.0)];
    // (Before the arrival, t* < 2.46, the band holds zero.)
    assert!(inside_fraction(&dry, &e.band, 0.0) < 0.3);
}

#[test]
fn signal_metrics_are_exact_on_simple_signals() {
    let h = wall_pressure::H / wall_pressure::G;
    let t = |t_star: f64| t_star * h.sqrt();
    // A ramp from t* = 2 to a peak of 2 at t* = 2.5, then 0.6 from t* = 3.
    let signal = vec![
        (0.0, 0.0),
        (t(2.0), 0.0),
        (t(2.5), 2.0),
        (t(3.0), 0.6),
        (t(6.0), 0.6),
    ];
    let sampled = resample(&signal, (0..1000).map(|k| k as f64 * 1e-3));
    assert_eq!(sampled.len(), 1000);
    let (when, value) = peak(&sampled).unwrap();
    approx::assert_abs_diff_eq!(wall_pressure::t_star(when), 2.5, epsilon = 0.01);
    // The 1 ms average rounds the corner a little.
    assert!(value < 2.0 && value > 1.95, "{value}");
    // P* = 0.1 is reached 1/20 of the way up the ramp.
    approx::assert_abs_diff_eq!(
        wall_pressure::t_star(arrival(&sampled).unwrap()),
        2.025,
        epsilon = 0.01
    );
    approx::assert_abs_diff_eq!(plateau_mean(&sampled), 0.6, epsilon = 1e-9);
    // A run stopped a step past the window's start has no plateau, nor one stopped short of
    // its end.
    for end in [3.51, 5.3] {
        let stopped: Vec<_> = sampled
            .iter()
            .copied()
            .filter(|p| wall_pressure::t_star(p.0) <= end)
            .collect();
        assert!(plateau_mean(&stopped).is_nan(), "to t* = {end}");
    }
    // A signal 0.1 s late is back inside a band around the original when read with the shift
    // that aligns the arrivals (the original's arrival minus the late one's: -0.1 s).
    let band: Vec<(f64, [f64; 3])> = (1..1000)
        .map(|k| k as f64 * 1e-3)
        .map(|s| {
            let v = interpolate(&signal, s).unwrap();
            (s, [v - 0.05, v, v + 0.05])
        })
        .collect();
    let late: Vec<(f64, f64)> = signal.iter().map(|&(s, v)| (s + 0.1, v)).collect();
    let late = [vec![(0.0, 0.0)], late].concat();
    assert!(inside_fraction(&late, &band, 0.0) < 0.9);
    assert!(inside_fraction(&late, &band, -0.1) > 0.99);
    // The impulse holds each sample over the interval before it: the ramp's samples at t* =
    // 2.5 (P* 2) and 3.0 (0.6) cover t* 2.0-2.5 and 2.5-3.0, then 0.6 to t* 3.5.
    let seconds = |t_star: f64| t_star * h.sqrt();
    approx::assert_relative_eq!(
        impulse(&signal, [2.0, 3.5]),
        seconds(0.5 * 2.0 + 0.5 * 0.6 + 0.5 * 0.6),
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        impulse(&signal, [2.25, 2.75]),
        seconds(0.25 * 2.0 + 0.25 * 0.6),
        max_relative = 1e-12
    );
    // A window the signal does not reach has no impulse.
    assert!(impulse(&signal, [5.0, 7.0]).is_nan());
}

#[test]
fn the_impact_study_runs_every_step_but_at_the_finest_spacing_only_the_targets_one() {
    let default = impact::plan(false, false);
    assert_eq!(default.len(), 7);
    for l0 in [0.03, 0.015] {
        for c in impact::COURANTS {
            assert!(default.contains(&(l0, c)));
        }
    }
    assert!(default.contains(&(impact::TARGET_L0, impact::TARGET_COURANT)));
    assert_eq!(impact::plan(false, true).len(), 9);
    let quick = impact::plan(true, false);
    assert_eq!(quick.len(), 3);
    assert!(quick.iter().all(|c| c.0 == impact::SPACINGS[0]));
}

#[test]
fn the_impact_study_scenes_build_with_the_gate_under_both_wall_models() {
    for walls in impact::WALL_MODELS {
        for courant in impact::COURANTS {
            let l0 = 0.03;
            let d = impact::scene(l0, courant, walls);
            assert_eq!(d.obstacles.len(), 1);
            assert!(d.obstacles[0].motion.is_some());
            let scene = Scene::new(d).unwrap();
            let fall = (2.0 * wall_pressure::G * 0.3).sqrt();
            approx::assert_relative_eq!(
                scene.time.dt_max,
                courant * l0 / fall,
                max_relative = 1e-12
            );
            assert_eq!(scene.wall_model(), walls);
        }
    }
}

#[test]
fn the_sensors_sit_on_the_downstream_wall_face_at_every_spacing() {
    let d = wall_pressure::description();
    // At the scene file's own spacing the placed probes are the file's.
    let placed = wall_pressure::sensor_probes(&d, d.particles.spacing);
    assert_eq!(placed.len(), d.probes.len());
    for (a, b) in placed.iter().zip(&d.probes) {
        assert_eq!(a.name, b.name);
        for k in 0..3 {
            approx::assert_abs_diff_eq!(a.at[k], b.at[k], epsilon = 1e-12);
        }
    }
    for l0 in [0.03, 0.015, 0.01] {
        let scene = Scene::new(wall_pressure::scene_at(l0)).unwrap();
        let p = &scene.particles;
        let fluid = || p.iter().filter(|q| q.kind == ParticleType::Fluid);
        let (zlo, zhi) = fluid().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
            (a.min(q.position[2]), b.max(q.position[2]))
        });
        // The wall face: half a spacing before the downstream wall's first layer.
        let wall = p
            .iter()
            .filter(|q| q.kind == ParticleType::Wall && q.position[0] > 1.0)
            .filter(|q| q.position[1] > 0.05 && q.position[2] > zlo && q.position[2] < zhi)
            .map(|q| q.position[0])
            .fold(f64::INFINITY, f64::min);
        let floor = fluid().map(|q| q.position[1]).fold(f64::INFINITY, f64::min) - 0.5 * l0;
        for (probe, (_, z_mm)) in scene.probes.iter().zip(wall_pressure::SENSORS) {
            let ProbeKind::Pressure(at) = probe.kind else {
                panic!("{probe:?}")
            };
            approx::assert_abs_diff_eq!(at[0], wall - 0.5 * l0, epsilon = 1e-9);
            approx::assert_abs_diff_eq!(at[1] - floor, 1e-3 * z_mm, epsilon = 1e-9);
            approx::assert_abs_diff_eq!(at[2], 0.5 * (zlo + zhi), epsilon = 1e-9);
        }
        // A fixed Courant number: the step scales with the spacing.
        let fall = (2.0 * wall_pressure::G * 0.3).sqrt();
        approx::assert_relative_eq!(scene.time.dt_max, 0.2 * l0 / fall, max_relative = 1e-12);
    }
}

#[test]
fn the_hydrostatic_error_is_zero_for_the_exact_pressure() {
    let d = mps_lab::validation::still_water::description();
    let l0 = 0.05;
    let mut d2 = d.clone();
    d2.particles.spacing = l0;
    let scene = Scene::new(d2).unwrap();
    let mut p: mps::particles::Particles<f64> = Particles::from_initial(&scene.particles);
    let top = p
        .indices_of(ParticleType::Fluid)
        .map(|i| p.position[i][1])
        .fold(f64::NEG_INFINITY, f64::max);
    for i in 0..p.len() {
        p.pressure[i] = 1000.0 * 9.8 * (top + 0.5 * l0 - p.position[i][1]);
    }
    let e = hydrostatic_error(&p, &p, 1000.0, 9.8, l0);
    assert!(
        e.pressure_l2 < 1e-14 && e.pressure_linf < 1e-14,
        "{}",
        e.pressure_l2
    );
    assert_eq!(e.surface_drift, 0.0);
    // 10 layers of 0.05 m: H = 0.5 m from the floor face to the top edge.
    approx::assert_abs_diff_eq!(e.depth, 0.5, epsilon = 1e-12);
}

#[test]
fn trends_say_whether_errors_fall_hold_or_rise() {
    assert_eq!(
        trend(&[(0.04, 0.10), (0.02, 0.05), (0.01, 0.054), (0.005, 0.07)]),
        vec!["falls", "holds", "rises"]
    );
    assert_eq!(trend(&[(0.04, f64::NAN), (0.02, 0.05)]), vec!["-"]);
    assert!(trend(&[(0.04, 0.1)]).is_empty());
}

#[test]
fn the_methods_published_front_leads_martin_and_moyce_by_a_time_shift() {
    // Koshizuka & Oka's own MPS curve, measured as the runs are: far off the 5 % target raw,
    // within it once read a quarter of a unit of T earlier. So a raw miss of the target is
    // what the textbook method gave its authors, and the lead is a time offset.
    let p = PublishedMps::measure(3.0).unwrap();
    let f = p.front_error;
    assert_eq!(
        f.points, 12,
        "Table 2's times up to the curve's end, T = 2.94"
    );
    assert!(f.rms_relative > 0.10, "raw {}", f.rms_relative);
    assert!(
        f.shifted_rms_relative < 0.05,
        "shifted {}",
        f.shifted_rms_relative
    );
    assert!((0.2..0.35).contains(&f.shift), "shift {}", f.shift);
}
