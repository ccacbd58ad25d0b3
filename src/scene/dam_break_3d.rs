//! The textbook 3D dam break: a 0.25 x 0.5 x 0.3 m water column at the back of an open-top
//! 1.0 x 0.6 x 0.3 m tank, walls two layers thick, backed by two layers of dummy particles.

use super::{Aabb, InitialParticle, Scene};
use crate::particles::ParticleType;
use crate::scene::Parameters;

pub const NAME: &str = "dam-break-3d";

const TANK: [f64; 3] = [1.0, 0.6, 0.3];
const WATER: [f64; 3] = [0.25, 0.5, 0.3];
/// The textbook's default spacing.
pub const L0: f64 = 0.075;
/// Headroom above the tank before a splash counts as having left the domain.
const HEADROOM: f64 = 0.6;

/// `(particle total, l0)` of the `--particles` presets: the textbook's l0 refined 1, 4, 12 x.
/// The spacing is computed in f64 as `0.075 / k`, which is what makes the counts exact.
pub fn presets() -> [(usize, f64); 3] {
    [(2_680, L0), (30_976, L0 / 4.0), (357_120, L0 / 12.0)]
}

/// The scene at spacing `l0`, with the textbook's parameters.
pub fn scene(l0: f64) -> Scene {
    let parameters = Parameters::textbook(l0);
    let particles = particles(l0);
    let margin = 4.0 * l0;
    let domain = Aabb {
        min: [-4.0 * l0 - margin, -4.0 * l0 - margin, -4.0 * l0 - margin],
        max: [
            TANK[0] + 4.0 * l0 + margin,
            TANK[1] + HEADROOM,
            TANK[2] + 4.0 * l0 + margin,
        ],
    };
    Scene::new(NAME, parameters, particles, domain)
}

/// The lattice, classified exactly as the textbook does it (later rules override earlier
/// ones), with its EPS margins.
pub fn particles(l0: f64) -> Vec<InitialParticle> {
    let eps = 0.01 * l0;
    // Half-open interval (lo, hi] with the textbook's margins.
    let within = |v: f64, lo: f64, hi: f64| v > lo + eps && v <= hi + eps;
    let counts = TANK.map(|extent| (extent / l0) as i64 + 4);
    let mut out = Vec::new();
    for ix in -4..=counts[0] {
        for iy in -4..=counts[1] {
            for iz in -4..=counts[2] {
                let p = [ix as f64 * l0, iy as f64 * l0, iz as f64 * l0];
                let box_of = |layers: f64| {
                    within(p[0], -layers * l0, TANK[0] + layers * l0)
                        && within(p[1], -layers * l0, TANK[1])
                        && within(p[2], -layers * l0, TANK[2] + layers * l0)
                };
                let mut kind = None;
                if box_of(4.0) {
                    kind = Some(ParticleType::Dummy);
                }
                if box_of(2.0) {
                    kind = Some(ParticleType::Wall);
                }
                // The top rim of the whole footprint is wall.
                if within(p[0], -4.0 * l0, TANK[0] + 4.0 * l0)
                    && within(p[1], TANK[1] - 2.0 * l0, TANK[1])
                    && within(p[2], -4.0 * l0, TANK[2] + 4.0 * l0)
                {
                    kind = Some(ParticleType::Wall);
                }
                // The tank interior is empty.
                if within(p[0], 0.0, TANK[0]) && p[1] > eps && within(p[2], 0.0, TANK[2]) {
                    kind = None;
                }
                if within(p[0], 0.0, WATER[0])
                    && p[1] > eps
                    && p[1] < WATER[1] + eps
                    && within(p[2], 0.0, WATER[2])
                {
                    kind = Some(ParticleType::Fluid);
                }
                if let Some(kind) = kind {
                    out.push(InitialParticle { position: p, kind });
                }
            }
        }
    }
    out
}
