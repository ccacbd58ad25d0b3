//! The first 20 steps of the textbook case (l0 = 0.075), pinned by a snapshot: under the
//! textbook scheme with the paper's ext-ELL + CG, and under the improved preset with the
//! defaults (SELL + multigrid CG), with wall particles and with geometry walls; identical for
//! every SIMD backend and thread count in f64.

mod common;

use common::{backend, default_settings, improved, runner, settings, textbook};
use mps::prelude::*;
use serde::Serialize;

#[derive(Debug, PartialEq, Serialize)]
struct Step {
    step: usize,
    cg_iterations: usize,
    /// Pa, rounded to 1 Pa.
    max_pressure: i64,
    /// m/s, to 4 decimals.
    max_speed: String,
    /// m, to 4 decimals.
    front_x: String,
}

fn first_steps(
    scene: &Scene,
    settings: &Settings,
    backend: Backend,
    threads: usize,
    steps: usize,
) -> Vec<Step> {
    let mut run = runner(
        scene.clone(),
        Settings {
            backend,
            threads,
            ..settings.clone()
        },
    );
    (0..steps)
        .map(|_| {
            let r = run.step().expect("the textbook case runs");
            let d = r.diagnostics;
            Step {
                step: r.step,
                cg_iterations: r.pressure.cg_iterations,
                max_pressure: d.max_pressure.round() as i64,
                max_speed: format!("{:.4}", d.max_speed),
                front_x: format!("{:.4}", d.front_x),
            }
        })
        .collect()
}

/// The steps on the scalar backend with one thread, checked equal on every other backend
/// and at two threads.
fn same_everywhere(scene: &Scene, settings: &Settings) -> Vec<Step> {
    let reference = first_steps(scene, settings, Backend::Scalar, 1, 20);
    for backend in Backend::available() {
        for threads in [1, 2] {
            assert_eq!(
                first_steps(scene, settings, backend, threads, 20),
                reference,
                "{backend}, {threads} threads"
            );
        }
    }
    reference
}

#[test]
fn first_20_steps_of_the_textbook_case() {
    let reference = same_everywhere(&textbook(), &settings());
    // Physics: the solver works, the pressure is hydrostatic-sized (rho g H = 4,900 Pa for the
    // 0.5 m column; the impact has not happened yet), the front moves.
    assert!(reference.iter().all(|s| s.cg_iterations > 0));
    let last = reference.last().unwrap();
    assert!((1_000..20_000).contains(&last.max_pressure), "{last:?}");
    assert!(last.front_x.parse::<f64>().unwrap() > reference[0].front_x.parse::<f64>().unwrap());
    insta::assert_yaml_snapshot!(reference);
}

#[test]
fn first_20_steps_of_the_textbook_case_under_the_improved_scheme() {
    let reference = same_everywhere(&improved(), &default_settings());
    // Physics as above: multigrid CG converges in a few iterations, the pressure is
    // hydrostatic-sized, the front moves.
    assert!(reference.iter().all(|s| (1..50).contains(&s.cg_iterations)));
    let last = reference.last().unwrap();
    assert!((1_000..20_000).contains(&last.max_pressure), "{last:?}");
    assert!(last.front_x.parse::<f64>().unwrap() > reference[0].front_x.parse::<f64>().unwrap());
    insta::assert_yaml_snapshot!(reference);
}

#[test]
fn first_20_steps_of_the_textbook_case_under_the_improved_scheme_with_geometry_walls() {
    let mut d = improved().description;
    d.mps.wall_model = Some(mps::walls::WallModel::Geometry);
    let scene = Scene::new(d).expect("the built-in scene is valid");
    let reference = same_everywhere(&scene, &default_settings());
    // Physics as above, and the same front as with wall particles to a few millimetres: the
    // walls' sums are the same sums. (The largest pressure is the fluid's alone here; with
    // wall particles it is often a floor particle's, extrapolated below the fluid.)
    assert!(reference.iter().all(|s| (1..50).contains(&s.cg_iterations)));
    let last = reference.last().unwrap();
    assert!((1_000..20_000).contains(&last.max_pressure), "{last:?}");
    let with_particles = first_steps(&improved(), &default_settings(), backend(), 0, 20);
    let front = |s: &Step| s.front_x.parse::<f64>().unwrap();
    assert!((front(last) - front(with_particles.last().unwrap())).abs() < 0.005);
    insta::assert_yaml_snapshot!(reference);
}
