//! CG and PCG against a direct Cholesky solve, snapshots of their iteration counts, and every
//! failure returned as a typed error.

mod common;

use common::SetupAndSolve;
use mps_kernels::Setup;

use common::solve;
use common::{
    assemble, cholesky_solve, dense_rounded, mps_poisson, random_spd, with_threads, Rng, TestMatrix,
};
use mps_kernels::formats::{Csr, ExtEll, Format, Sell};
use mps_kernels::solvers::{Identity, Jacobi, SolveError, SolveOptions};
use mps_kernels::{Backend, BuildOptions, Real, SolverKind, SolverWorkspace, Stored};

fn rhs(n: usize) -> Vec<f64> {
    let mut rng = Rng::new(21);
    (0..n).map(|_| rng.uniform() - 0.3).collect()
}

/// Solves with format `F`, values `T`, vectors `V`; returns (solution, iterations, residual).
fn run<F: Format, T: Stored<V>, V: Real>(
    m: &TestMatrix,
    backend: Backend,
    solver: SolverKind,
    tolerance: f64,
) -> (Vec<f64>, usize, f64) {
    let a: F::Matrix<T> = assemble(m, &BuildOptions::for_backend::<V>(backend));
    let b: Vec<V> = rhs(m.rows()).iter().map(|&v| V::from_f64(v)).collect();
    let mut x = vec![V::zero(); m.rows()];
    let options = SolveOptions {
        tolerance,
        ..SolveOptions::default()
    };
    let stats = SolverWorkspace::<V>::default()
        .setup_and_solve(solver, Setup::Full, backend, &a, &b, &mut x, &options)
        .unwrap_or_else(|e| panic!("{} {}: {e}", m.name, solver.name()));
    assert!(stats.relative_residual <= tolerance);
    (
        x.iter().map(|v| v.as_f64()).collect(),
        stats.iterations,
        stats.relative_residual,
    )
}

fn relative_error(x: &[f64], reference: &[f64]) -> f64 {
    let diff: f64 = x.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum();
    let norm: f64 = reference.iter().map(|b| b * b).sum();
    (diff / norm).sqrt()
}

fn problems() -> Vec<TestMatrix> {
    vec![mps_poisson(12, 10, 9, 3), random_spd(400, 30, 4)]
}

#[test]
fn cg_and_pcg_agree_with_cholesky_in_every_precision() {
    for m in problems() {
        let b = rhs(m.rows());
        let exact64 = cholesky_solve(&dense_rounded::<f64>(&m), &b);
        let exact32 = cholesky_solve(&dense_rounded::<f32>(&m), &b);
        for backend in Backend::available() {
            for solver in [SolverKind::Cg, SolverKind::Pcg] {
                let (x, _, _) = run::<ExtEll, f64, f64>(&m, backend, solver, 1e-10);
                assert!(relative_error(&x, &exact64) < 1e-7, "{} f64", m.name);
                let (x, _, _) = run::<ExtEll, f32, f64>(&m, backend, solver, 1e-10);
                assert!(relative_error(&x, &exact32) < 1e-7, "{} mixed", m.name);
                let (x, _, _) = run::<ExtEll, f32, f32>(&m, backend, solver, 1e-5);
                assert!(relative_error(&x, &exact32) < 1e-3, "{} f32", m.name);
            }
        }
    }
}

/// "problem precision solver: iterations, residual" with the residual rounded to one digit,
/// computed on every backend and several thread counts, which must all agree.
fn summary<F: Format>() -> String {
    let mut lines = Vec::new();
    for m in problems() {
        for solver in [SolverKind::Cg, SolverKind::Pcg] {
            let cases: [(&str, f64); 3] = [("f64", 1e-8), ("mixed", 1e-8), ("f32", 1e-4)];
            for (precision, tol) in cases {
                let mut seen = Vec::new();
                for backend in Backend::available() {
                    for threads in [1, 2, 3] {
                        let (_, it, res) = with_threads(threads, || match precision {
                            "f64" => run::<F, f64, f64>(&m, backend, solver, tol),
                            "mixed" => run::<F, f32, f64>(&m, backend, solver, tol),
                            _ => run::<F, f32, f32>(&m, backend, solver, tol),
                        });
                        seen.push((backend.name(), threads, it, format!("{res:.0e}")));
                    }
                }
                let (_, _, it, res) = &seen[0];
                assert!(
                    seen.iter().all(|s| (&s.2, &s.3) == (it, res)),
                    "{} {precision} {}: backends or thread counts disagree: {seen:?}",
                    m.name,
                    solver.name()
                );
                lines.push(format!(
                    "{} {precision} {}: iterations {it}, residual {res}",
                    m.name,
                    solver.name()
                ));
            }
        }
    }
    lines.join("\n")
}

#[test]
fn iteration_counts_are_pinned_and_backend_independent() {
    insta::assert_snapshot!("cg_pcg_ext_ell", summary::<ExtEll>());
}

#[test]
fn formats_do_not_change_the_iteration_counts() {
    // Different summation orders may move a residual slightly, never the iteration count of
    // these well-separated problems.
    let reference = summary::<ExtEll>();
    let strip = |s: &str| -> Vec<String> {
        s.lines()
            .map(|l| l.split(", residual").next().unwrap().to_string())
            .collect()
    };
    assert_eq!(strip(&summary::<Csr>()), strip(&reference));
    assert_eq!(strip(&summary::<Sell>()), strip(&reference));
}

fn csr(m: &TestMatrix) -> <Csr as Format>::Matrix<f64> {
    assemble(m, &BuildOptions::for_backend::<f64>(Backend::detect()))
}

#[test]
fn a_matrix_that_is_not_positive_definite_is_a_breakdown() {
    let mut m = random_spd(50, 5, 8);
    for d in &mut m.diagonal {
        *d = -*d;
    }
    let a = csr(&m);
    let b = rhs(50);
    let mut x = vec![0.0; 50];
    let err = solve(
        Backend::detect(),
        &a,
        &b,
        &mut x,
        &Identity,
        &SolveOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, SolveError::Breakdown { iteration: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("not symmetric positive definite"));
}

#[test]
fn nan_in_the_right_hand_side_is_reported_at_iteration_0() {
    let m = random_spd(50, 5, 8);
    let a = csr(&m);
    let mut b = rhs(50);
    b[17] = f64::NAN;
    let mut x = vec![0.0; 50];
    let err = solve(
        Backend::detect(),
        &a,
        &b,
        &mut x,
        &Identity,
        &SolveOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        err,
        SolveError::NonFinite {
            iteration: 0,
            quantity: "the right-hand side b"
        }
    );
}

#[test]
fn the_iteration_limit_is_not_converged_with_the_residual() {
    let m = mps_poisson(8, 8, 8, 1);
    let a = csr(&m);
    let b = rhs(m.rows());
    let mut x = vec![0.0; m.rows()];
    let options = SolveOptions {
        max_iterations: 3,
        ..SolveOptions::default()
    };
    match solve(Backend::detect(), &a, &b, &mut x, &Identity, &options) {
        Err(SolveError::NotConverged {
            iterations: 3,
            relative_residual,
            ..
        }) => assert!(relative_residual > 1e-8 && relative_residual.is_finite()),
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn f32_below_its_precision_floor_stops_and_says_so() {
    let m = mps_poisson(10, 10, 10, 2);
    let a: <ExtEll as Format>::Matrix<f32> =
        assemble(&m, &BuildOptions::for_backend::<f32>(Backend::detect()));
    let b: Vec<f32> = rhs(m.rows()).iter().map(|&v| v as f32).collect();
    let mut x = vec![0.0f32; m.rows()];
    let options = SolveOptions {
        tolerance: 1e-12,
        ..SolveOptions::default()
    };
    let err = solve(Backend::detect(), &a, &b, &mut x, &Identity, &options).unwrap_err();
    assert!(matches!(err, SolveError::Stagnated { .. }), "{err}");
    assert!(err.to_string().contains("floor of f32"), "{err}");
    if let SolveError::Stagnated { iteration, .. } = err {
        assert!(
            iteration < 1000,
            "stopped only after {iteration} iterations"
        );
    }
}

#[test]
fn zero_rhs_and_exact_warm_start_take_no_iterations() {
    let m = random_spd(60, 6, 3);
    let a = csr(&m);
    let backend = Backend::detect();
    let mut x = vec![1.0; 60];
    let stats = solve(
        backend,
        &a,
        &vec![0.0; 60],
        &mut x,
        &Identity,
        &SolveOptions::default(),
    )
    .unwrap();
    assert_eq!(stats.iterations, 0);
    assert!(x.iter().all(|&v| v == 0.0));

    let b = rhs(60);
    let mut x = vec![0.0; 60];
    let tight = SolveOptions {
        tolerance: 1e-12,
        record_history: true,
        ..SolveOptions::default()
    };
    let first = solve(backend, &a, &b, &mut x, &Identity, &tight).unwrap();
    assert_eq!(first.history.len(), first.iterations + 1);
    assert!(first.history.windows(2).any(|w| w[1] < w[0]));
    let warm = solve(backend, &a, &b, &mut x, &Identity, &SolveOptions::default()).unwrap();
    assert_eq!(warm.iterations, 0);
}

#[test]
fn mismatched_lengths_are_an_error() {
    let m = random_spd(10, 3, 3);
    let a = csr(&m);
    let mut x = vec![0.0; 9];
    let err = solve(
        Backend::detect(),
        &a,
        &rhs(10),
        &mut x,
        &Identity,
        &SolveOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        err,
        SolveError::DimensionMismatch {
            rows: 10,
            b: 10,
            x: 9
        }
    );
}

#[test]
fn the_workspace_solves_exactly_as_solve_does() {
    // The workspace runs the same CG loop, with Jacobi refilled in place of Jacobi::new.
    let m = mps_poisson(12, 10, 9, 3);
    let backend = Backend::detect();
    let a = csr(&m);
    let b = rhs(m.rows());
    let mut workspace = SolverWorkspace::<f64>::default();
    for (kind, jacobi) in [(SolverKind::Cg, false), (SolverKind::Pcg, true)] {
        let (mut x1, mut x2) = (vec![0.0; m.rows()], vec![0.0; m.rows()]);
        let options = SolveOptions::default();
        let s1 = if jacobi {
            solve(backend, &a, &b, &mut x1, &Jacobi::new(&a), &options)
        } else {
            solve(backend, &a, &b, &mut x1, &Identity, &options)
        }
        .unwrap();
        let s2 = workspace
            .setup_and_solve(kind, Setup::Full, backend, &a, &b, &mut x2, &options)
            .unwrap();
        assert_eq!(s1, s2);
        assert!(x1.iter().zip(&x2).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}

#[test]
fn solver_names_round_trip() {
    for kind in SolverKind::ALL {
        assert_eq!(kind.name().parse::<SolverKind>(), Ok(kind));
    }
    assert_eq!(SolverKind::NAMES, ["cg", "pcg", "sgs-pcg", "mgcg"]);
    let err = "amg".parse::<SolverKind>().unwrap_err();
    assert!(err.contains("cg, pcg, sgs-pcg, mgcg"), "{err}");
}
