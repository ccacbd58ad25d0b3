//! The SGS and multigrid preconditioners: convergence on SPD matrices with every format,
//! backend and precision, the same bits for any thread count, iterations flat in N, refresh
//! and geometric aggregates, a snapshot of iteration counts, and typed setup errors.

mod common;

use common::SetupAndSolve;
use mps_kernels::solvers::WholeSystem;

use common::{
    assemble, cholesky_solve, dense_rounded, mps_poisson, random_spd, with_threads, Rng, TestMatrix,
};
use mps_kernels::formats::{visit_all, Csr, Format, FormatVisitor, Sell};
use mps_kernels::solvers::{Cycle, Multigrid, MultigridOptions, NO_AGGREGATE};
use mps_kernels::synthetic::{block_aggregates, SyntheticMatrix};
use mps_kernels::{
    Backend, BuildOptions, Native, Real, Setup, SetupError, SolveError, SolveOptions, SolveStats,
    SolverKind, SolverWorkspace, Stored,
};

const PRECONDITIONED: [SolverKind; 2] = [SolverKind::SgsPcg, SolverKind::Mgcg];

fn rhs<V: Real>(n: usize, seed: u64) -> Vec<V> {
    let mut rng = Rng::new(seed);
    (0..n).map(|_| V::from_f64(rng.uniform() - 0.3)).collect()
}

fn water(n: usize) -> (TestMatrix, Vec<Option<[u32; 3]>>) {
    SyntheticMatrix::water_block(n, n, n - 1, 5)
}

/// Solves with a fresh workspace (hierarchy in `H`) and returns the solution and stats.
#[allow(clippy::too_many_arguments)]
fn run<F: Format, T: Stored<V>, V: Real, H: Native>(
    m: &TestMatrix,
    backend: Backend,
    kind: SolverKind,
    setup: Setup<'_>,
    multigrid: MultigridOptions,
    tolerance: f64,
) -> Result<(Vec<V>, SolveStats), SolveError> {
    let a: F::Matrix<T> = assemble(m, &BuildOptions::for_backend::<V>(backend));
    let b = rhs::<V>(m.rows(), 21);
    let mut x = vec![V::zero(); m.rows()];
    let options = SolveOptions {
        tolerance,
        ..SolveOptions::default()
    };
    let mut workspace = SolverWorkspace::<V, H>::new(multigrid);
    let stats = workspace.setup_and_solve(kind, setup, backend, &a, &b, &mut x, &options)?;
    Ok((x, stats))
}

fn relative_error(x: &[f64], reference: &[f64]) -> f64 {
    let diff: f64 = x.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum();
    let norm: f64 = reference.iter().map(|b| b * b).sum();
    (diff / norm).sqrt()
}

#[test]
fn sgs_and_multigrid_solve_spd_matrices_to_the_cholesky_solution() {
    // Synthetic MPS matrices (a splashing one, a water block) and random SPD ones: the
    // preconditioners must stay SPD for CG to converge on every one of them.
    let mut problems = vec![mps_poisson(12, 10, 9, 3), water(11).0];
    problems.extend((0..4).map(|seed| random_spd(300 + 100 * seed as usize, 12, 40 + seed)));
    let backend = Backend::detect();
    for m in &problems {
        let b = rhs::<f64>(m.rows(), 21);
        let exact = cholesky_solve(&dense_rounded::<f64>(m), &b);
        for kind in PRECONDITIONED {
            for cycle in [Cycle::K, Cycle::V] {
                let options = MultigridOptions {
                    cycle,
                    coarsest_rows: 32,
                    ..MultigridOptions::default()
                };
                let (x, _) =
                    run::<Csr, f64, f64, f64>(m, backend, kind, Setup::Full, options, 1e-10)
                        .unwrap_or_else(|e| panic!("{} {}: {e}", m.name, kind.name()));
                assert!(
                    relative_error(&x, &exact) < 1e-7,
                    "{} {}",
                    m.name,
                    kind.name()
                );
            }
        }
    }
}

struct EveryCombination;

impl FormatVisitor for EveryCombination {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        let m = mps_poisson(12, 10, 9, 3);
        let options = || MultigridOptions {
            coarsest_rows: 40,
            ..MultigridOptions::default()
        };
        for backend in Backend::available() {
            for kind in PRECONDITIONED {
                let name = |p: &str| format!("{} {} {} {p}", F::NAME, backend, kind.name());
                let full = Setup::Full;
                let check = |r: Result<_, SolveError>, p: &str| {
                    r.unwrap_or_else(|e| panic!("{}: {e}", name(p)));
                };
                check(
                    run::<F, f64, f64, f64>(&m, backend, kind, full, options(), 1e-8).map(|_| ()),
                    "f64/f64",
                );
                check(
                    run::<F, f64, f64, f32>(&m, backend, kind, full, options(), 1e-8).map(|_| ()),
                    "f64/f32",
                );
                check(
                    run::<F, f32, f64, f32>(&m, backend, kind, full, options(), 1e-8).map(|_| ()),
                    "mixed/f32",
                );
                check(
                    run::<F, f32, f32, f32>(&m, backend, kind, full, options(), 1e-4).map(|_| ()),
                    "f32/f32",
                );
            }
        }
    }
}

#[test]
fn every_format_backend_and_precision_converges() {
    visit_all(&mut EveryCombination);
}

#[test]
fn results_are_bit_identical_for_1_2_and_3_threads() {
    // Two matching blocks and many parallel tasks at the fine level.
    let (m, cells) = water(27);
    let aggregates = block_aggregates(&cells, 2);
    let backend = Backend::detect();
    for (kind, setup) in [
        (SolverKind::SgsPcg, Setup::Full),
        (SolverKind::Mgcg, Setup::Full),
        (SolverKind::Mgcg, Setup::Aggregates(&aggregates)),
    ] {
        let solve = |threads| {
            with_threads(threads, || {
                run::<Sell, f64, f64, f32>(
                    &m,
                    backend,
                    kind,
                    setup,
                    MultigridOptions::default(),
                    1e-8,
                )
                .unwrap()
            })
        };
        let (x1, s1) = solve(1);
        for threads in [2, 3] {
            let (x, s) = solve(threads);
            assert_eq!(s, s1, "{} with {threads} threads", kind.name());
            assert!(
                x.iter().zip(&x1).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{}: the solution depends on the thread count",
                kind.name()
            );
        }
    }
}

fn mgcg_iterations(n: usize, geometric: bool) -> usize {
    let (m, cells) = water(n);
    let ids = block_aggregates(&cells, 2);
    let setup = if geometric {
        Setup::Aggregates(&ids)
    } else {
        Setup::Full
    };
    let (_, stats) = run::<Sell, f64, f64, f32>(
        &m,
        Backend::detect(),
        SolverKind::Mgcg,
        setup,
        MultigridOptions::default(),
        1e-8,
    )
    .unwrap();
    stats.iterations
}

#[test]
fn multigrid_iterations_stay_flat_as_n_grows() {
    // The target: at ~200 k unknowns at most 1.5 x the iterations at ~12 k, a 17-fold N.
    // Checked over the same 17-fold step at sizes CI runs quickly: 3.0 k -> 50 k unknowns.
    for geometric in [false, true] {
        let small = mgcg_iterations(15, geometric);
        let large = mgcg_iterations(38, geometric);
        assert!(
            2 * large <= 3 * small,
            "geometric {geometric}: {small} iterations at 3 k unknowns, {large} at 50 k"
        );
    }
}

#[test]
fn refresh_keeps_the_aggregates_and_tracks_new_values() {
    let (m, _) = water(14);
    let backend = Backend::detect();
    let options = BuildOptions::for_backend::<f64>(backend);
    let a: <Csr as Format>::Matrix<f64> = assemble(&m, &options);
    let b = rhs::<f64>(m.rows(), 3);
    let solve_options = SolveOptions::default();
    let mut workspace = SolverWorkspace::<f64, f64>::default();
    let mut x = vec![0.0; m.rows()];
    let full = workspace
        .setup_and_solve(
            SolverKind::Mgcg,
            Setup::Full,
            backend,
            &a,
            &b,
            &mut x,
            &solve_options,
        )
        .unwrap();
    let levels: Vec<_> = workspace.multigrid().level_sizes().collect();
    // The same matrix again: the same hierarchy, so the same iterations.
    x.fill(0.0);
    let again = workspace
        .setup_and_solve(
            SolverKind::Mgcg,
            Setup::Refresh,
            backend,
            &a,
            &b,
            &mut x,
            &solve_options,
        )
        .unwrap();
    assert_eq!(again.iterations, full.iterations);
    assert_eq!(
        workspace.multigrid().level_sizes().collect::<Vec<_>>(),
        levels
    );
    // Moved particles: every weight 10 % different, the rows the same unknowns.
    let mut moved = m.clone();
    let mut rng = Rng::new(9);
    for (_, v) in &mut moved.entries {
        *v *= 0.9 + 0.2 * rng.uniform();
    }
    for i in 0..moved.rows() {
        let sum: f64 = moved.row(i).iter().map(|e| e.1.abs()).sum();
        moved.diagonal[i] = moved.diagonal[i].max(sum * 1.0001);
    }
    let a2: <Csr as Format>::Matrix<f64> = assemble(&moved, &options);
    x.fill(0.0);
    let refreshed = workspace
        .setup_and_solve(
            SolverKind::Mgcg,
            Setup::Refresh,
            backend,
            &a2,
            &b,
            &mut x,
            &solve_options,
        )
        .unwrap();
    assert!(refreshed.relative_residual <= 1e-8);
    // Regression guard, not a target: reusing aggregates costs at most a third more
    // iterations than aggregating the new matrix afresh.
    x.fill(0.0);
    let fresh = workspace
        .setup_and_solve(
            SolverKind::Mgcg,
            Setup::Full,
            backend,
            &a2,
            &b,
            &mut x,
            &solve_options,
        )
        .unwrap();
    assert!(
        3 * refreshed.iterations <= 4 * fresh.iterations,
        "{refreshed:?} vs {fresh:?}"
    );
    // Another row count: the aggregates cannot be reused.
    let (other, _) = water(9);
    let a3: <Csr as Format>::Matrix<f64> = assemble(&other, &options);
    let mut x3 = vec![0.0; other.rows()];
    let err = workspace
        .setup_and_solve(
            SolverKind::Mgcg,
            Setup::Refresh,
            backend,
            &a3,
            &b[..other.rows()],
            &mut x3,
            &solve_options,
        )
        .unwrap_err();
    assert!(
        matches!(err, SolveError::Setup(SetupError::RowsChanged { .. })),
        "{err}"
    );
}

/// Iterations rounded to two significant digits: pins behaviour, not the last bit of noise.
fn rounded(iterations: usize) -> usize {
    let mut scale = 1;
    while iterations >= 100 * scale {
        scale *= 10;
    }
    (iterations + scale / 2) / scale * scale
}

#[test]
fn iteration_counts_are_pinned() {
    let backend = Backend::detect();
    let mut lines = Vec::new();
    for n in [12, 17, 24] {
        let (m, cells) = water(n);
        let ids = block_aggregates(&cells, 2);
        for (kind, setup, label) in [
            (SolverKind::Cg, Setup::Full, "cg"),
            (SolverKind::Pcg, Setup::Full, "pcg"),
            (SolverKind::SgsPcg, Setup::Full, "sgs-pcg"),
            (SolverKind::Mgcg, Setup::Full, "mgcg"),
            (
                SolverKind::Mgcg,
                Setup::Aggregates(&ids),
                "mgcg (2x2x2 cells)",
            ),
        ] {
            let (_, s) = run::<Sell, f64, f64, f32>(
                &m,
                backend,
                kind,
                setup,
                MultigridOptions::default(),
                1e-8,
            )
            .unwrap();
            lines.push(format!(
                "{} unknowns, {label}: {}",
                m.rows(),
                rounded(s.iterations)
            ));
        }
    }
    insta::assert_snapshot!("iterations_water_block", lines.join("\n"));
}

#[test]
fn bad_input_is_a_typed_setup_error() {
    let m = mps_poisson(8, 8, 8, 1);
    let backend = Backend::detect();
    let a: <Csr as Format>::Matrix<f64> = assemble(&m, &BuildOptions::for_backend::<f64>(backend));
    let n = m.rows();
    let mut mg = Multigrid::<f32>::default();
    assert_eq!(
        mg.setup(&a, Some(&vec![0; n - 1])),
        Err(SetupError::AggregatesLength {
            rows: n,
            aggregates: n - 1
        })
    );
    let mut ids = vec![0; n];
    ids[3] = n as u32;
    assert_eq!(
        mg.setup(&a, Some(&ids)),
        Err(SetupError::AggregateOutOfRange {
            row: 3,
            id: n as u32,
            rows: n
        })
    );
    ids[3] = NO_AGGREGATE;
    assert_eq!(mg.setup(&a, Some(&ids)), Ok(()));
    let mut bad = Multigrid::<f32>::new(MultigridOptions {
        smoother_weight: 0.5,
        ..MultigridOptions::default()
    });
    assert!(matches!(
        bad.setup(&a, None),
        Err(SetupError::InvalidOption(_))
    ));

    // Solving with a multigrid that was never set up, or set up for another size.
    let b = rhs::<f64>(n, 1);
    let mut x = vec![0.0; n];
    let fresh = Multigrid::<f64>::default();
    let err = common::solve(backend, &a, &b, &mut x, &fresh, &SolveOptions::default());
    assert_eq!(
        err,
        Err(SolveError::PreconditionerMismatch {
            rows: n,
            preconditioner: 0
        })
    );

    let mut workspace = SolverWorkspace::<f64>::default();
    let mut nan = m.clone();
    nan.entries[10].1 = f64::NAN;
    let mut negative = m.clone();
    negative.diagonal[4] = -1.0;
    for kind in PRECONDITIONED {
        for (broken, want) in [
            (&nan, "NaN"),
            (&negative, "not symmetric positive definite"),
        ] {
            let a: <Csr as Format>::Matrix<f64> =
                assemble(broken, &BuildOptions::for_backend::<f64>(backend));
            let err = workspace
                .setup_and_solve(
                    kind,
                    Setup::Full,
                    backend,
                    &a,
                    &b,
                    &mut x,
                    &SolveOptions::default(),
                )
                .unwrap_err();
            assert!(
                matches!(err, SolveError::Setup(_)),
                "{}: {err}",
                kind.name()
            );
            assert!(err.to_string().contains(want), "{}: {err}", kind.name());
            // A failed setup leaves nothing half-built behind.
            let err = workspace
                .solve(
                    kind,
                    backend,
                    &a,
                    &b,
                    &mut x,
                    &WholeSystem,
                    &SolveOptions::default(),
                )
                .unwrap_err();
            let mismatch = SolveError::PreconditionerMismatch {
                rows: n,
                preconditioner: 0,
            };
            assert_eq!(err, mismatch, "{}", kind.name());
        }
    }
}
