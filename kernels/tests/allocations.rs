//! A time loop solving with one `SolverWorkspace` allocates nothing after its first solve:
//! the same matrix again, or a smaller one, for every solver kind and setup path. A counting
//! global allocator sees every thread's allocations (this binary holds this one test only,
//! so nothing else runs beside it).

mod common;

use common::SetupAndSolve;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::{assemble, Rng};
use mps_kernels::formats::{Format, Sell};
use mps_kernels::synthetic::{block_aggregates, SyntheticMatrix};
use mps_kernels::{Backend, BuildOptions, Setup, SolveOptions, SolverKind, SolverWorkspace};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.realloc(ptr, layout, size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

type Matrix = <Sell as Format>::Matrix<f64>;

struct Problem {
    a: Matrix,
    b: Vec<f64>,
    x: Vec<f64>,
    aggregates: Vec<u32>,
}

fn problem(n: usize, seed: u64) -> Problem {
    // Big enough for several matching blocks and parallel tasks, three or more levels.
    let (m, cells) = SyntheticMatrix::water_block(n, n, n, seed);
    let backend = Backend::detect();
    let mut rng = Rng::new(seed);
    Problem {
        a: assemble(&m, &BuildOptions::for_backend::<f64>(backend)),
        b: (0..m.rows()).map(|_| rng.uniform() - 0.3).collect(),
        x: vec![0.0; m.rows()],
        aggregates: block_aggregates(&cells, 2),
    }
}

fn solve_all(workspace: &mut SolverWorkspace<f64>, p: &mut Problem) {
    let backend = Backend::detect();
    let options = SolveOptions::default();
    let setups = [
        (SolverKind::Cg, Setup::Full),
        (SolverKind::Pcg, Setup::Full),
        (SolverKind::SgsPcg, Setup::Full),
        (SolverKind::Mgcg, Setup::Full),
        (SolverKind::Mgcg, Setup::Refresh),
        (SolverKind::Mgcg, Setup::Aggregates(&p.aggregates)),
    ];
    for (kind, setup) in setups {
        p.x.fill(0.0);
        workspace
            .setup_and_solve(kind, setup, backend, &p.a, &p.b, &mut p.x, &options)
            .unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
    }
}

/// Runs inside a rayon pool, as the pipeline's time loop does (`mps run` installs its pool
/// around the whole simulation): parallel loops started from outside a pool go through
/// rayon's global injector queue, which allocates a block every 64 or so jobs.
#[test]
fn repeated_solves_with_a_workspace_allocate_nothing() {
    common::with_threads(2, in_a_pool);
}

fn in_a_pool() {
    let mut large = problem(30, 1);
    let mut small = problem(22, 2);
    let mut workspace = SolverWorkspace::<f64>::default();
    solve_all(&mut workspace, &mut large);
    for (name, use_small) in [
        ("same size", false),
        ("smaller", true),
        ("same size again", false),
    ] {
        let p = if use_small { &mut small } else { &mut large };
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        solve_all(&mut workspace, p);
        let allocated = ALLOCATIONS.load(Ordering::SeqCst) - before;
        assert_eq!(allocated, 0, "{name}: {allocated} allocations");
    }
}
