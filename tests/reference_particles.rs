//! Both schemes keep their reference runs: after 30 steps of the textbook case every fluid
//! particle is where the reference run put it (within 1e-9 l0) and carries its pressure
//! (within 1e-6 relative). The textbook scheme (ext-ELL, CG) stays the textbook code's
//! algorithm; the improved preset (SELL, multigrid CG, the defaults) stays what it computed
//! at 225441f until a commit that changes its result says why.

mod common;

use std::collections::HashMap;

use common::{default_settings, improved, runner, settings, textbook};
use mps::prelude::*;

/// `id -> (position, pressure)` of a reference file (`id,x,y,z,p`, `#` comments).
fn parse(text: &str) -> HashMap<u32, ([f64; 3], f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (f[0] as u32, ([f[1], f[2], f[3]], f[4]))
        })
        .collect()
}

fn thirty_steps_reproduce(scene: Scene, settings: Settings, reference: &str) {
    let reference = parse(reference);
    let l0 = scene.parameters.l0;
    let mut run = runner(scene, settings);
    while !run.reached(End::Steps(30)) {
        run.step().unwrap();
    }
    let fluid = run.fluid();
    assert_eq!(fluid.len(), reference.len());
    for (id, position, pressure) in fluid {
        let (expected, expected_pressure) = reference[&id];
        for k in 0..3 {
            assert!(
                (position[k] - expected[k]).abs() <= 1e-9 * l0,
                "particle {id}: {position:?} vs {expected:?}"
            );
        }
        assert!(
            (pressure - expected_pressure).abs() <= 1e-6 * expected_pressure.abs().max(1.0),
            "particle {id}: p = {pressure} vs {expected_pressure}"
        );
    }
}

#[test]
fn thirty_textbook_steps_reproduce_the_reference_particles() {
    thirty_steps_reproduce(
        textbook(),
        settings(),
        include_str!("data/textbook-l0-0.075-step30.csv"),
    );
}

#[test]
fn thirty_improved_steps_reproduce_the_reference_particles() {
    thirty_steps_reproduce(
        improved(),
        default_settings(),
        include_str!("data/improved-l0-0.075-step30.csv"),
    );
}
