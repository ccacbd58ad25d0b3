//! Fluid particles that enter the walls of an open-top tank, watched at every step. A
//! particle counts once it lies more than l0/2 past the centres of a wall's outermost layer
//! on either side (so between the layers of the wall body, the floor or the rim), or once it
//! is found beyond the walls below the rim without ever having been above the rim: it can
//! only have got there through a wall. Splash thrown over the rim that falls down outside
//! the tank is not through a wall; it is counted apart.

use std::collections::HashSet;

use mps::particles::{ParticleType, Particles};
use mps::scene::{interior_points, SceneDescription, SOLID_LAYERS};

/// The tank's wall body at one spacing, and what the particles did with it so far.
#[derive(Clone, Debug)]
pub struct WallCrossings {
    /// Centres of the first wall layer: the interior's lattice spans `(inner_lo, inner_hi)`.
    inner_lo: [f64; 3],
    inner_hi: [f64; 3],
    /// Centres of the outermost solid layer (x and z; in y the floor's bottom layer).
    outer_lo: [f64; 3],
    outer_hi: [f64; 3],
    /// The rim's top layer.
    rim: f64,
    half_l0: f64,
    over_rim: HashSet<u32>,
    through: HashSet<u32>,
}

impl WallCrossings {
    /// The walls of `d`'s tank as the geometry builds them at spacing `l0`.
    pub fn new(d: &SceneDescription, l0: f64) -> Self {
        let (lo, hi) = (d.tank.min, d.tank.max);
        // The first wall layer on the high sides: one spacing past the last interior point.
        let far = |k: usize| lo[k] + (interior_points(lo[k], hi[k], l0) + 1.0) * l0;
        let depth = (SOLID_LAYERS - 1.0) * l0;
        WallCrossings {
            inner_lo: lo,
            inner_hi: [far(0), hi[1], far(2)],
            outer_lo: [lo[0] - depth, lo[1] - depth, lo[2] - depth],
            outer_hi: [far(0) + depth, hi[1], far(2) + depth],
            rim: hi[1],
            half_l0: 0.5 * l0,
            over_rim: HashSet::new(),
            through: HashSet::new(),
        }
    }

    /// Looks at the fluid particles after one step.
    pub fn observe(&mut self, p: &Particles<f64>) {
        for i in p.indices_of(ParticleType::Fluid) {
            let x = p.position[i];
            if x[1] > self.rim + self.half_l0 {
                self.over_rim.insert(p.id[i]);
            } else if self.inside_body(x) || (self.beyond(x) && !self.over_rim.contains(&p.id[i])) {
                self.through.insert(p.id[i]);
            }
        }
    }

    /// More than l0/2 inside the wall body: past the first layer's centres on the fluid
    /// side and short of the outermost layer's (or the rim's top layer's) by as much.
    fn inside_body(&self, x: [f64; 3]) -> bool {
        let past_inner = (x[0] - self.inner_hi[0])
            .max(self.inner_lo[0] - x[0])
            .max(self.inner_lo[1] - x[1])
            .max(x[2] - self.inner_hi[2])
            .max(self.inner_lo[2] - x[2]);
        let within_outer = (0..3)
            .map(|k| (x[k] - self.outer_lo[k]).min(self.outer_hi[k] - x[k]))
            .fold(f64::INFINITY, f64::min);
        past_inner.min(within_outer) > self.half_l0
    }

    /// Outside the walls altogether, below the rim.
    fn beyond(&self, x: [f64; 3]) -> bool {
        x[1] <= self.rim
            && (0..3).any(|k| {
                x[k] < self.outer_lo[k] - self.half_l0
                    || (k != 1 && x[k] > self.outer_hi[k] + self.half_l0)
            })
    }

    /// Distinct fluid particles that went through or into a wall.
    pub fn through_walls(&self) -> usize {
        self.through.len()
    }

    /// Distinct fluid particles that rose above the rim (splash out of the open top).
    pub fn over_rim(&self) -> usize {
        self.over_rim.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walls() -> WallCrossings {
        let d = SceneDescription::load("dam-break-3d").unwrap();
        WallCrossings::new(&d, 0.05)
    }

    fn one(x: [f64; 3]) -> Particles<f64> {
        Particles::from_initial(&[mps::particles::InitialParticle {
            position: x,
            kind: ParticleType::Fluid,
        }])
    }

    #[test]
    fn fluid_in_the_tank_or_on_the_rim_is_not_through() {
        let mut w = walls();
        // The tank spans (0, 1.05) in x at l0 = 0.05: its first far-wall layer is at 1.05.
        for x in [
            [0.5, 0.2, 0.1],
            [1.07, 0.3, 0.1],
            [1.1, 0.58, 0.1],
            [-0.02, 0.1, 0.1],
        ] {
            w.observe(&one(x));
        }
        assert_eq!(w.through_walls(), 0);
    }

    #[test]
    fn fluid_between_wall_layers_is_through() {
        for x in [
            [1.09, 0.3, 0.1],
            [0.5, -0.03, 0.1],
            [0.5, 0.2, -0.1],
            [1.12, 0.5, 0.1],
        ] {
            let mut w = walls();
            w.observe(&one(x));
            assert_eq!(w.through_walls(), 1, "{x:?}");
        }
    }

    #[test]
    fn splash_over_the_rim_falling_outside_is_not_through() {
        let mut w = walls();
        w.observe(&one([0.9, 0.7, 0.1]));
        w.observe(&one([1.3, 0.3, 0.1]));
        assert_eq!((w.through_walls(), w.over_rim()), (0, 1));
        // Without having been above the rim, the same place outside is through a wall.
        let mut w = walls();
        w.observe(&one([1.3, 0.3, 0.1]));
        assert_eq!(w.through_walls(), 1);
    }
}
