//! The pressure system is the same matrix in every registered format, and it is symmetric
//! with a positive diagonal.

use super::classify;
use super::{runner, settings, textbook};
use crate::neighbours::{Neighbourhood, Rows};
use crate::scheme::Scheme;
use crate::stages::boundary::Unknowns;
use crate::stages::pairs::Pairs;
use crate::stages::pressure_system::LaplacianRows;
use crate::stages::{number_density, pressure_system, Coefficients};
use approx::assert_relative_eq;
use mps_kernels::formats::visit_all;
use mps_kernels::{Backend, BuildOptions, Format, FormatVisitor, SparseMatrix};

/// The textbook case after a few steps (particles off the lattice), with a fresh list.
struct System {
    unknowns: Unknowns,
    rows: LaplacianRows<f64>,
}

fn system() -> System {
    let scene = textbook();
    let mut sim = runner(scene.clone(), settings());
    for _ in 0..15 {
        sim.step().unwrap();
    }
    let mut particles = sim.particles();
    let mut hood = Neighbourhood::new(
        scene.domain,
        3.2 * scene.parameters.l0,
        Default::default(),
        Rows::PressureParticles,
    );
    hood.rebuild(&mut particles);
    let c = Coefficients::new(&scene.parameters, &scene.constants);
    let mut pairs = Pairs::default();
    pairs.rebuild(&particles, &hood, &c, None);
    number_density::number_density(&mut particles, &pairs);
    let scheme = Scheme::TEXTBOOK;
    let mut dirichlet = Vec::new();
    let mut unknowns = Unknowns::default();
    classify(
        &particles,
        &pairs,
        &c,
        &scheme,
        &mut unknowns,
        &mut dirichlet,
    );
    let mut rows = LaplacianRows::default();
    rows.rebuild(&particles, &pairs, &unknowns, &dirichlet, &c, &scheme);
    System { unknowns, rows }
}

/// `(nnz, diagonal, A x, A y, x.Ay - y.Ax)` of one format.
struct Probe<'a> {
    system: &'a System,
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
