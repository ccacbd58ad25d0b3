//! The pressure system is the same matrix in every registered format, and it is symmetric
//! with a positive diagonal.

use super::{build_pressure_system, runner, settings, textbook, PressureSystem};
use crate::scheme::Scheme;
use crate::stages::pressure_system;
use approx::assert_relative_eq;
use mps_kernels::formats::visit_all;
use mps_kernels::{Backend, BuildOptions, Format, FormatVisitor, SparseMatrix};

/// The textbook case after a few steps (particles off the lattice), with a fresh list.
fn system() -> PressureSystem {
    let scene = textbook();
    let mut sim = runner(scene.clone(), settings());
    for _ in 0..15 {
        sim.step().unwrap();
    }
    let mut particles = sim.particles();
    let l0 = scene.parameters.l0;
    build_pressure_system(&scene, &mut particles, 3.2 * l0, &Scheme::TEXTBOOK, None)
}

/// `(nnz, diagonal, A x, A y, x.Ay - y.Ax)` of one format.
struct Probe<'a> {
    system: &'a PressureSystem,
}

type Fingerprint = (&'static str, usize, Vec<f64>, Vec<f64>, f64);

impl FormatVisitor for Probe<'_> {
    type Output = Fingerprint;
    fn visit<F: Format>(&mut self) -> Fingerprint {
        let s = self.system;
        let backend = Backend::Scalar;
        let options = BuildOptions::for_backend::<f64>(backend);
        let m: F::Matrix<f64> = pressure_system::assemble(&s.rows, &options).unwrap();
        let n = m.rows();
        let x: Vec<f64> = (0..n)
            .map(|i| ((i * 37 % 101) as f64 - 50.0) / 50.0)
            .collect();
        let y: Vec<f64> = (0..n).map(|i| ((i * 53 % 89) as f64) / 89.0).collect();
        let (mut ax, mut ay) = (vec![0.0; n], vec![0.0; n]);
        m.spmv(backend, &x, &mut ax);
        m.spmv(backend, &y, &mut ay);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
        let asymmetry = (dot(&x, &ay) - dot(&y, &ax)) / dot(&x, &ay).abs().max(1.0);
        (F::NAME, m.nnz(), m.diagonal(), ax, asymmetry)
    }
}

#[test]
fn every_format_assembles_the_same_symmetric_matrix() {
    let system = system();
    assert!(system.unknowns.rows() > 100);
    let prints = visit_all(&mut Probe { system: &system });
    let (_, nnz, diagonal, ax, _) = &prints[0];
    assert!(diagonal.iter().all(|&d| d > 0.0));
    assert_eq!(
        *nnz,
        system.rows.layout().total_capacity(),
        "capacities are exact"
    );
    for (name, other_nnz, other_diagonal, other_ax, asymmetry) in &prints {
        assert_eq!(other_nnz, nnz, "{name}");
        assert_eq!(other_diagonal, diagonal, "{name}");
        for (a, b) in other_ax.iter().zip(ax) {
            assert_relative_eq!(a, b, epsilon = 1e-9, max_relative = 1e-11);
        }
        assert!(asymmetry.abs() < 1e-12, "{name}: {asymmetry}");
    }
}
