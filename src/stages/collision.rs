//! Step 4: inelastic collisions of fluid particles with the particles closer than a
//! collision distance, which keeps particles from clustering: the textbook's `collision`, or
//! the collision term of the dynamic particle collision (`CollisionModel::Dynamic`).

use mps_kernels::Real;
use rayon::prelude::*;

use super::movement::for_each_fluid;
use super::{norm2, sub, Coefficients, MIN_PARTICLES_PER_TASK};
use crate::neighbours::NeighbourList;
use crate::particles::{ParticleType, Particles};
use crate::scene::Parameters;
use crate::scheme::CollisionModel;
use crate::walls::WallGeometry;

/// How far the collision stage reaches under `model` (m): the scene's collision distance
/// (textbook) or l0 (dynamic); `None` where the stage does not run (a textbook scene without
/// collisions).
pub fn reach(model: CollisionModel, p: &Parameters) -> Option<f64> {
    match model {
        CollisionModel::Textbook => (p.collision_ratio > 0.0).then(|| p.collision_distance()),
        CollisionModel::Dynamic => Some(p.l0),
    }
}

/// The share of the normal approach speed that `i` loses to a neighbour at distance `r`.
fn share<R: Real>(model: CollisionModel, c: &Coefficients<R>) -> impl Fn(R) -> R {
    let half = <R as Real>::from_f64(0.5);
    let textbook = (R::one() + c.restitution) * half;
    let l0 = c.l0;
    move |r: R| match model {
        CollisionModel::Textbook => textbook,
        // k_ij / 2 with k_ij = sqrt(w(r) / w(l0 / 2)) for the weight w = l0 / r - 1.
        CollisionModel::Dynamic => half * (l0 / r - R::one()).min(R::one()).sqrt(),
    }
}

/// For each fluid `i` and each approaching `j` closer than `reach` ([`reach`]), removes a share
/// of the normal relative velocity from `i`, using `j`'s velocity from before the pass; then
/// `x_i += du dt`. The textbook's share is `(1 + e) m_j / (m_i + m_j)` (equal masses here, so
/// half of `(1 + e)`). Against geometry `walls` a particle collides with its mirror image
/// behind the wall, at twice its distance and with the mirrored normal velocity relative to
/// the wall's, so it loses twice the share of its approach. `after` is scratch for the new
/// velocities.
pub fn collision<R: Real>(
    particles: &mut Particles<R>,
    list: &NeighbourList,
    c: &Coefficients<R>,
    model: CollisionModel,
    reach: f64,
    walls: Option<&WallGeometry>,
    after: &mut Vec<[R; 3]>,
) {
    let reach2 = <R as Real>::from_f64(reach.powi(2));
    // A particle meets its mirror image only within half the reach of a wall (a margin
    // beyond it for the working precision's rounding of the distance).
    let mirror_reach = 0.5 * reach * (1.0 + 1e-6);
    let share = share(model, c);
    let pos = &particles.position;
    let vel = &particles.velocity;
    after.clear();
    after.par_extend(
        (0..particles.len())
            .into_par_iter()
            .with_min_len(MIN_PARTICLES_PER_TASK)
            .map(|i| {
                let mut ui = vel[i];
                if particles.kind[i] != ParticleType::Fluid {
                    return ui;
                }
                for &j in list.neighbours(i) {
                    let j = j as usize;
                    let d = sub(&pos[j], &pos[i]);
                    let r2 = norm2(&d);
                    if r2 >= reach2 {
                        continue;
                    }
                    let r = r2.sqrt();
                    let n = d.map(|x| x / r);
                    let approach = (ui[0] - vel[j][0]) * n[0]
                        + (ui[1] - vel[j][1]) * n[1]
                        + (ui[2] - vel[j][2]) * n[2];
                    if approach > R::zero() {
                        let lost = share(r) * approach;
                        for k in 0..3 {
                            ui[k] -= lost * n[k];
                        }
                    }
                }
                if let Some(walls) = walls.filter(|w| !w.is_farther_than(&pos[i], mirror_reach)) {
                    let (distance, n, wall) = walls.surface(&pos[i]);
                    let gap = distance + distance;
                    let approach = -(0..3).fold(R::zero(), |s, k| s + (ui[k] - wall[k]) * n[k]);
                    if gap > R::zero() && gap * gap < reach2 && approach > R::zero() {
                        let lost = share(gap) * (approach + approach);
                        for k in 0..3 {
                            ui[k] += lost * n[k];
                        }
                    }
                }
                ui
            }),
    );
    let dt = c.dt;
    for_each_fluid(particles, after, |x, u, new| {
        for k in 0..3 {
            x[k] += (new[k] - u[k]) * dt;
        }
        *u = *new;
    });
}
