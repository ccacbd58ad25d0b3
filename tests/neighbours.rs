//! The cell-grid search finds exactly the pairs of the all-pairs baseline within the radius
//! (its f32 test may list a few more within `LIST_TOLERANCE` beyond it, never fewer).

use mps::neighbours::{all_pairs, distance2, CellGrid, NeighbourList, LIST_TOLERANCE};
use mps::particles::{ParticleType, Particles};
use mps::scene::{dam_break_3d, Aabb};
use mps_kernels::Real;

/// A small deterministic generator (no dependency needed for test data).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Sorts the positions by cell and checks the grid list against all pairs on that order.
fn assert_same_neighbours<R: Real>(
    positions: Vec<[f64; 3]>,
    domain: Aabb,
    radius: f64,
    has_row: impl Fn(usize) -> bool + Sync,
) {
    let positions: Vec<[R; 3]> = positions.iter().map(|p| p.map(R::from_f64)).collect();
    let mut grid = CellGrid::new(&domain, radius);
    let order = grid.sort(&positions, |_| true).to_vec();
    assert_eq!(order.len(), positions.len());
    let sorted: Vec<[R; 3]> = order.iter().map(|&i| positions[i as usize]).collect();
    let row = |i: usize| has_row(order[i] as usize);
    let grid_list = grid.neighbour_list(&sorted, row, radius);
    let reference = all_pairs(&sorted, row, radius);
    assert_same_pairs(&grid_list, &reference, &sorted, radius);
    assert!(reference.pairs() > 0);
}

/// `grid` lists the pairs of the all-pairs `reference` within `radius`, in the same order,
/// and no pair beyond `LIST_TOLERANCE` of it.
fn assert_same_pairs<R: Real>(
    grid: &NeighbourList,
    reference: &NeighbourList,
    positions: &[[R; 3]],
    radius: f64,
) {
    assert_eq!(grid.len(), reference.len());
    let distance = |i: usize, j: u32| distance2(&positions[i], &positions[j as usize]);
    let radius2 = R::from_f64(radius * radius);
    let tolerance2 = R::from_f64((radius * (1.0 + LIST_TOLERANCE)).powi(2));
    for i in 0..grid.len() {
        let within: Vec<u32> = (grid.neighbours(i).iter().copied())
            .filter(|&j| distance(i, j) < radius2)
            .collect();
        assert_eq!(within, reference.neighbours(i), "row {i}");
        for &j in grid.neighbours(i) {
            assert!(
                distance(i, j) < tolerance2,
                "row {i}: {j} beyond the tolerance"
            );
        }
    }
}

fn unit_box() -> Aabb {
    Aabb {
        min: [0.0; 3],
        max: [1.0; 3],
    }
}

#[test]
fn random_points_f64_and_f32() {
    let mut rng = Lcg(7);
    let points: Vec<[f64; 3]> = (0..3000)
        .map(|_| [rng.next(), rng.next(), rng.next()])
        .collect();
    for radius in [0.05, 0.08, 0.13] {
        assert_same_neighbours::<f64>(points.clone(), unit_box(), radius, |_| true);
        assert_same_neighbours::<f32>(points.clone(), unit_box(), radius, |i| i % 3 != 0);
    }
}

#[test]
fn jittered_lattice_with_pairs_at_the_radius() {
    // Exact lattice distances land on the radius boundary; jitter a copy as well.
    let l0 = 0.05;
    let mut rng = Lcg(11);
    let mut exact = Vec::new();
    let mut jittered = Vec::new();
    for ix in 0..16 {
        for iy in 0..12 {
            for iz in 0..8 {
                let p = [ix as f64 * l0, iy as f64 * l0, iz as f64 * l0];
                exact.push(p);
                jittered.push(p.map(|x| x + 0.2 * l0 * (rng.next() - 0.5)));
            }
        }
    }
    let domain = Aabb {
        min: [-l0; 3],
        max: [16.0 * l0, 12.0 * l0, 8.0 * l0],
    };
    for radius in [2.0 * l0, 2.1 * l0, 3.1 * l0] {
        assert_same_neighbours::<f64>(exact.clone(), domain, radius, |_| true);
        assert_same_neighbours::<f64>(jittered.clone(), domain, radius, |_| true);
        assert_same_neighbours::<f32>(jittered.clone(), domain, radius, |_| true);
    }
}

#[test]
fn dam_break_rebuild_keeps_ids_and_matches_all_pairs() {
    let scene = dam_break_3d::scene(0.075);
    let mut particles = Particles::<f64>::from_initial(&scene.particles);
    let radius = 3.2 * 0.075;
    let mut hood = mps::neighbours::Neighbourhood::new(
        scene.domain,
        radius,
        Default::default(),
        mps::neighbours::Rows::PressureParticles,
    );
    let rebuild = hood.rebuild(&mut particles);
    assert_eq!(rebuild.escaped, 0);
    let mut ids = particles.id.clone();
    ids.sort_unstable();
    assert_eq!(ids, (0..scene.particles.len() as u32).collect::<Vec<_>>());
    for (i, &id) in particles.id.iter().enumerate() {
        assert_eq!(particles.position[i], scene.particles[id as usize].position);
        assert_eq!(particles.kind[i], scene.particles[id as usize].kind);
    }
    let kinds = &particles.kind;
    let reference = all_pairs(&particles.position, |i| kinds[i].has_pressure(), radius);
    assert_same_pairs(hood.list(), &reference, &particles.position, radius);
    assert!(hood.covers(&particles, 3.1 * 0.075));
    assert!(particles.kind.iter().all(|&k| k != ParticleType::Escaped));
}

#[test]
fn particles_leaving_the_domain_escape_and_are_removed() {
    let scene = dam_break_3d::scene(0.075);
    let mut particles = Particles::<f64>::from_initial(&scene.particles);
    let fluid = particles
        .kind
        .iter()
        .position(|&k| k == ParticleType::Fluid)
        .unwrap();
    let lost_id = particles.id[fluid];
    particles.position[fluid][1] = -10.0;
    let mut hood = mps::neighbours::Neighbourhood::new(
        scene.domain,
        0.24,
        Default::default(),
        mps::neighbours::Rows::PressureParticles,
    );
    assert_eq!(hood.rebuild(&mut particles).escaped, 1);
    assert_eq!(particles.len(), scene.particles.len() - 1);
    assert!(!particles.id.contains(&lost_id));
    assert!(particles
        .position
        .iter()
        .all(|p| p.iter().all(|x| x.is_finite())));
}
