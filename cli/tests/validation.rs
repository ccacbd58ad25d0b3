//! Fast versions of `mps validate` and `mps study`. Bounds come from physics, an exact
//! solution or the targets; a bound that only guards against regressions near
//! today's value is a constant named `*_GUARD`, its comment giving the target it stands in
//! for (the targets are measured and reported by `mps validate`, docs/results/validation.md).

mod common;

use common::mps;
use std::path::Path;

use mps_lab::validation::still_water::TARGET;
use mps_lab::validation::wall_pressure;

/// Gravity of the built-in and still-water scenes (m/s^2).
const G: f64 = 9.8;

/// Front RMS against Martin & Moyce Table 2, raw, at l0 = 0.0375 (textbook today 9.7 %).
/// GUARD: the target is 5 % raw at the 30,976-particle default run (l0 = 0.01875), which the
/// quick size does not run.
const FRONT_RMS_GUARD: f64 = 0.12;
/// The same with the fitted gate-release shift (today 2.8 %). GUARD, as above.
const FRONT_SHIFTED_GUARD: f64 = 0.05;
/// Residual height against Martin & Moyce Table 6, raw, up to the front's T = 3 (textbook
/// today 2.6 %, the level gauge by the back wall). GUARD; no target is set for the height.
const HEIGHT_RMS_GUARD: f64 = 0.06;
/// Table 6's times up to tau = 3 / sqrt(2), the front's T = 3: 0.56 to 2.00.
const HEIGHT_POINTS: u64 = 9;
/// Particles through a wall or out of the domain by t = 0.4 s at l0 = 0.0375 (textbook today
/// 2: two front particles at 5.4 m/s cross the downstream wall). GUARD: walls are
/// impermeable, and the target, no particle through a wall, is set for the 30,976-particle
/// default run.
const THROUGH_WALLS_GUARD: u64 = 4;
/// Still-water pressure L2 of the textbook scheme at l0 = 0.04 after 1 s. GUARD: the target,
/// 1 % at l0 = 0.02 after 2 s, is the improved scheme's.
const STILL_L2_GUARD: f64 = 0.12;
/// Rise of the highest fluid particle in still water at l0 = 0.04 after 1 s, in spacings
/// (textbook today 1.3: surface particles pushed up by the noisy pressure). GUARD: the target
/// is no motion at all.
const SURFACE_DRIFT_GUARD: f64 = 2.0;
/// Sensor 2's impact peak over the median of Table 2's per-run peaks at l0 = 0.03 (textbook
/// today 1.44). GUARD for "inside the Table 2 band" (ratio 0.93-1.10), not met at this size.
const WALL_PEAK_RATIO_GUARD: [f64; 2] = [0.5, 2.0];
/// Sensor 2's quasi-hydrostatic level (mean P* over t* in [3.5, 5.5]) from the median's
/// (0.59; textbook today 0.71). GUARD for "inside the band" (0.47-0.70).
const WALL_PLATEAU_GUARD: f64 = 0.25;
/// Fraction of the band's samples sensor 2 lies inside (textbook today 49 %). GUARD: no
/// target is set; 100 % would be a signal as repeatable as the experiment's.
const WALL_INSIDE_GUARD: f64 = 0.3;
/// Latest arrival of the pressure at sensor 2, raw (textbook today 0.430 s, the experiment's
/// median 0.431 s with the gate's 0.07 s lift). GUARD; the earliest comes from energy.
const WALL_ARRIVAL_GUARD: f64 = 0.6;

fn run_quick(args: &[&str], out: &Path, files: &[&str]) -> serde_json::Value {
    let output = mps().args(args).arg("--out-dir").arg(out).output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let name = match args {
        ["validate", "--impact", ..] => "impact-quick",
        ["validate", ..] => "validation-quick",
        _ => "accuracy-quick",
    };
    for file in files {
        assert!(out.join(file).exists(), "{file} not written");
    }
    let md = std::fs::read_to_string(out.join(format!("{name}.md"))).unwrap();
    assert!(md.contains("raw") && md.contains("Produced by"), "{md}");
    serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap())
        .unwrap()
}

fn find<'a>(runs: &'a serde_json::Value, scheme: &str) -> &'a serde_json::Value {
    runs.as_array()
        .unwrap()
        .iter()
        .find(|r| r["scheme"] == scheme)
        .unwrap_or_else(|| panic!("no {scheme} run in {runs}"))
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
#[ignore = "slow group (`-- --ignored`): the quick experiments run for about 35 s"]
fn quick_validation_measures_both_schemes_against_experiment_and_exact_solutions() {
    let dir = tempfile::tempdir().unwrap();
    let v = run_quick(
        &["validate", "--quick"],
        dir.path(),
        &[
            "validation-quick.md",
            "validation-quick_front_textbook.png",
            "validation-quick_front_improved.png",
            "validation-quick_still_speed.png",
            "validation-quick_still_pressure.png",
            "validation-quick_wall_pressure_textbook.png",
            "validation-quick_wall_pressure_improved.png",
        ],
    );
    assert_eq!(v["courant"], 0.2);
    // Every study ran both schemes; every run completed or says why not.
    for key in ["dam_break_n2_2", "still_water", "wall_pressure"] {
        let runs = if key == "dam_break_n2_2" {
            &v[key]
        } else {
            &v[key]["runs"]
        };
        for scheme in ["textbook", "improved"] {
            let run = find(runs, scheme);
            assert!(
                run["failure"].is_null() || run["failure"].as_str().unwrap().contains("step"),
                "{run}"
            );
        }
    }

    // The dam break (textbook) against Martin & Moyce, raw.
    let run = find(&v["dam_break_n2_2"], "textbook");
    assert_eq!(run["l0"], 0.0375);
    assert!(run["failure"].is_null(), "{run}");
    let front = &run["front_error"];
    let rms = f(&front["rms_relative"]);
    assert!(front["points"].as_u64().unwrap() >= 12);
    assert!(
        rms < FRONT_RMS_GUARD,
        "front RMS relative error {rms} by T = 3"
    );
    let shifted = f(&front["shifted_rms_relative"]);
    assert!(
        shifted < FRONT_SHIFTED_GUARD,
        "front RMS with time shift {shifted}"
    );
    let height = f(&run["height_error"]["rms_relative"]);
    assert!(height < HEIGHT_RMS_GUARD, "residual height RMS {height}");
    assert_eq!(run["height_error"]["points"], HEIGHT_POINTS);
    let through = run["through_walls"].as_u64().unwrap() + run["escaped"].as_u64().unwrap();
    assert!(
        through <= THROUGH_WALLS_GUARD,
        "{through} particles through walls"
    );

    // Still water (textbook): energy bounds every speed by the free fall from the surface.
    let still = find(&v["still_water"]["runs"], "textbook");
    assert!(still["failure"].is_null(), "{still}");
    assert!(f(&still["end_time"]) <= TARGET.end_time);
    let depth = f(&still["depth"]);
    assert!((depth - 0.48).abs() < 1e-9, "12 layers of 0.04 m: {depth}");
    let free_fall = (2.0 * G * depth).sqrt();
    let speed = f(&still["max_speed"]);
    assert!(speed < free_fall, "still water moved at {speed} m/s");
    let l2 = f(&still["pressure_l2"]);
    assert!(l2 < STILL_L2_GUARD, "still-water pressure L2 {l2}");
    let drift = f(&still["surface_drift"]);
    assert!(
        drift.abs() < SURFACE_DRIFT_GUARD * 0.04,
        "the highest particle moved {drift} m"
    );

    // Wall pressure (textbook) against Lobovsky et al.
    let e = &v["wall_pressure"]["experiment"];
    assert!((f(&e["median_peak"]) - 1.87).abs() < 0.01, "{e}");
    let wall = find(&v["wall_pressure"]["runs"], "textbook");
    assert!(wall["failure"].is_null(), "{wall}");
    assert_eq!(wall["l0"], 0.0375);
    let sensor2 = &wall["peaks"][1];
    assert_eq!(sensor2["z_mm"], 15.0);
    let ratio = f(&sensor2["ratio"]);
    assert!(
        ratio > WALL_PEAK_RATIO_GUARD[0] && ratio < WALL_PEAK_RATIO_GUARD[1],
        "peak over Table 2 median {ratio}"
    );
    let band = &wall["band"];
    // Energy: no particle moves faster than a free fall from the column's top edge to the
    // floor, and the probe sees pressure only with fluid within its kernel radius (2.1 l0),
    // so the pressure cannot arrive before the front has covered the 1.01 m of dry bed less
    // that radius (and a spacing for the lattice's half-spacing offsets) at that speed.
    let l0 = 0.0375;
    let arrival = f(&band["arrival_time"]);
    let fastest = (2.0 * wall_pressure::G * (wall_pressure::H + l0)).sqrt();
    let earliest = (1.01 - 3.1 * l0) / fastest;
    assert!(
        arrival > earliest && arrival < WALL_ARRIVAL_GUARD,
        "arrival at {arrival} s, earliest {earliest} s"
    );
    let plateau = f(&band["plateau"]);
    let median = f(&band["experiment_plateau"][1]);
    assert!(
        (plateau - median).abs() < WALL_PLATEAU_GUARD,
        "plateau {plateau} against {median}"
    );
    let inside = f(&band["inside_fraction"]);
    assert!(inside > WALL_INSIDE_GUARD, "inside the band {inside}");
}

#[test]
#[ignore = "slow group (`-- --ignored`): the quick experiments run for about 35 s"]
fn study_sweeps_precisions_and_reports_the_f32_floor_and_the_scheme_axes() {
    let dir = tempfile::tempdir().unwrap();
    let v = run_quick(
        &["study", "--quick"],
        dir.path(),
        &["accuracy-quick.png", "accuracy-quick_schemes.png"],
    );
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 3 * 4 * 2);
    let find = |precision: &str, tol: f64, solver: &str| {
        points
            .iter()
            .find(|p| p["precision"] == precision && p["tolerance"] == tol && p["solver"] == solver)
            .unwrap()
    };
    // f64 at 1e-8 reproduces the 1e-12 reference closely; a loose tolerance does not.
    let tight = f(&find("f64", 1e-8, "cg")["pressure_error"][1]);
    let loose = f(&find("f64", 1e-2, "cg")["pressure_error"][1]);
    assert!(tight < 1e-6 && loose > 1e-3, "{tight} {loose}");
    // f32 below its floor stops and says so; mixed reaches it.
    let floor = find("f32", 1e-8, "cg")["failure"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(floor.contains("floor of f32"), "{floor}");
    assert!(find("mixed", 1e-8, "cg")["failure"].is_null());
    assert!(points.iter().any(|p| p["pareto"] == true));

    // Scheme x resolution: both schemes with wall particles and the improved one with
    // geometry walls, the dam break at two spacings, still water and the gated impact at one.
    assert_eq!(v["scheme_courant"], 0.2);
    let schemes = v["scheme_points"].as_array().unwrap();
    assert_eq!(schemes.len(), 3 * (2 + 1 + 1));
    assert_eq!(
        schemes.iter().filter(|p| p["walls"] == "geometry").count(),
        2 + 1 + 1
    );
    assert_eq!(
        schemes
            .iter()
            .filter(|p| p["case"].as_str().unwrap().contains("impact"))
            .count(),
        3
    );
    for p in schemes {
        // A failed run has no error and is on no front; a completed one has its error.
        assert_eq!(p["failure"].is_null(), p["error"].is_number(), "{p}");
        assert!(p["failure"].is_null() || p["pareto"] == false, "{p}");
    }
    let textbook_front = schemes
        .iter()
        .find(|p| {
            p["scheme"] == "textbook"
                && p["l0"] == 0.075
                && p["case"].as_str().unwrap().contains("front")
        })
        .unwrap();
    let e = f(&textbook_front["error"]);
    assert!(e < FRONT_RMS_GUARD, "textbook front at l0 = 0.075: {e}");
    // Within each case, the fastest completed run is always on its front.
    for case in ["front", "still", "impact"] {
        let done: Vec<&serde_json::Value> = schemes
            .iter()
            .filter(|p| p["case"].as_str().unwrap().contains(case) && p["failure"].is_null())
            .collect();
        if let Some(fastest) = done
            .iter()
            .min_by(|a, b| f(&a["wall_seconds"]).total_cmp(&f(&b["wall_seconds"])))
        {
            assert_eq!(fastest["pareto"], true, "{fastest}");
        }
    }
}

/// Sensor 2's impulse over the impact and run-up (t* 2.5-3.5) over the experiment median
/// curve's (554 Pa s), improved scheme at l0 = 0.03 with the gate (today 0.43-1.35, the
/// lowest under geometry walls at Courant 0.1). GUARD:
/// the targets are on the peaks at l0 = 0.01 (docs/results/impact.md); the impulse is
/// the quantity these runs converge in (docs/schemes.md).
const IMPULSE_RATIO_GUARD: [f64; 2] = [0.3, 2.0];

#[test]
#[ignore = "slow group (`-- --ignored`): twelve runs at l0 = 0.03, about 2.5 minutes"]
fn quick_impact_study_runs_both_schemes_and_wall_models_at_three_steps() {
    let dir = tempfile::tempdir().unwrap();
    let v = run_quick(
        &["validate", "--impact", "--quick"],
        dir.path(),
        &[
            "impact-quick.md",
            "impact-quick_improved_geometry_step.png",
            "impact-quick_textbook_particles_spacing.png",
        ],
    );
    // The targets read l0 = 0.01, which the quick study does not run.
    let md = std::fs::read_to_string(dir.path().join("impact-quick.md")).unwrap();
    assert!(md.contains("not run"), "{md}");
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    let median = f(&v["experiment"]["impulse"][1][1]);
    // The experiment's median curve over t* 2.5-3.5: P* about 1 over 0.175 s.
    assert!(median > 300.0 && median < 900.0, "{median}");
    let fall = (wall_pressure::G * wall_pressure::H).sqrt();
    for run in runs {
        assert_eq!(run["l0"], 0.03);
        if !run["failure"].is_null() {
            // A diverged run is reported with its step, and its metrics are null.
            assert!(run["failure"].as_str().unwrap().contains("step"), "{run}");
            assert!(run["band"]["impulse"][1].is_null(), "{run}");
            continue;
        }
        // No front outruns Ritter's dam-break solution, 2 sqrt(g H), over the dry bed's
        // 1.01 m from the gate to the sensor wall.
        let arrival = f(&run["band"]["arrival_time"]);
        assert!(arrival >= 1.01 / (2.0 * fall), "{run}");
        if run["scheme"] == "improved" {
            let ratio = f(&run["band"]["impulse"][1]) / median;
            assert!(
                (IMPULSE_RATIO_GUARD[0]..=IMPULSE_RATIO_GUARD[1]).contains(&ratio),
                "impulse {ratio} x the median curve's: {run}"
            );
        }
    }
}

/// `mps validate --impact-spread` with a candidate key: the runs named, the key in each run's
/// scene, the stamp naming the flags; l0 = 0.03 at Courant 0.4, two runs, a few seconds.
#[test]
fn impact_spread_judges_a_candidate_key_over_the_cases_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let output = mps()
        .args([
            "validate",
            "--impact-spread",
            "--runs",
            "2",
            "--scheme",
            "improved",
        ])
        .args(["--courant", "0.4", "--l0", "0.03"])
        .args(["--set", "density_deviation_limit=0.03", "--out-dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let md = std::fs::read_to_string(dir.path().join("impact-spread.md")).unwrap();
    assert!(
        md.contains(
            "`mps validate --impact-spread --runs 2 --scheme improved --courant 0.4 --l0 0.03 \
             --set density_deviation_limit=0.03`"
        ),
        "{md}"
    );
    assert!(md.contains("`density_deviation_limit = 0.03`"), "{md}");
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("impact-spread.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(v["mps_set"][0], "density_deviation_limit = 0.03");
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for run in runs {
        assert_eq!(run["scheme"], "improved");
        assert_eq!(run["courant"], 0.4);
        assert_eq!(run["l0"], 0.03);
        assert!(run["failure"].is_null(), "{run}");
    }
}

#[test]
fn impact_spread_refuses_an_unknown_key_before_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let output = mps()
        .args([
            "validate",
            "--impact-spread",
            "--set",
            "regularization=none",
        ])
        .arg("--out-dir")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("unknown field `regularization`"),
        "{stderr}"
    );
    assert!(!dir.path().join("impact-spread.md").exists());
    // The candidate flags belong to --impact-spread: beside --quick too, where clap's own
    // check lets them through, they are a configuration error, not ignored.
    for flag in [["--set", "regularisation=none"], ["--runs", "3"]] {
        let output = mps()
            .args(["validate", "--quick"])
            .args(flag)
            .arg("--out-dir")
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{flag:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains("belong to --impact-spread"), "{stderr}");
    }
}
