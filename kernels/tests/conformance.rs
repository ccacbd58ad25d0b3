//! Every registered format x every backend this CPU has x every precision computes the same
//! `y = A x` as the dense reference, also as two row ranges; the registry drives it, so a
//! new format is covered by registering it.

mod common;

use common::{assemble, mps_poisson, random_spd, reference_spmv, with_threads, Rng, TestMatrix};
use mps_kernels::formats::{format_descriptions, visit_all, Format, FormatVisitor};
use mps_kernels::{Backend, BuildOptions, Real, RowLayout, SparseMatrix, Stored, FORMAT_NAMES};

fn test_matrices() -> Vec<TestMatrix> {
    vec![
        random_spd(700, 40, 1),
        random_spd(37, 9, 2),
        mps_poisson(14, 12, 11, 3),
    ]
}

fn random_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    (0..n).map(|_| rng.uniform() * 2.0 - 1.0).collect()
}

/// Checks `|y_i - ref_i| <= tol * sum_j |a_ij x_j|` for one format, backend and precision.
fn check_spmv<F: Format, T: Stored<V>, V: Real>(
    m: &TestMatrix,
    backend: Backend,
    build: Backend,
    tol: f64,
) {
    let matrix: F::Matrix<T> = assemble(m, &BuildOptions::for_backend::<V>(build));
    let x64 = random_vector(m.rows(), 7);
    let x: Vec<V> = x64.iter().map(|&v| V::from_f64(v)).collect();
    let x_rounded: Vec<f64> = x.iter().map(|v| v.as_f64()).collect();
    let (reference, scale) = reference_spmv::<T>(m, &x_rounded);
    let mut y = vec![V::nan(); m.rows()];
    matrix.spmv(backend, &x, &mut y);
    for i in 0..m.rows() {
        let err = (y[i].as_f64() - reference[i]).abs();
        assert!(
            err <= tol * scale[i].max(f64::MIN_POSITIVE),
            "{} {} {}/{} ({}, built for {}): row {i}: {} vs {} (err {err:e}, scale {:e})",
            F::NAME,
            m.name,
            T::NAME,
            V::NAME,
            backend,
            build,
            y[i],
            reference[i],
            scale[i]
        );
    }
    // The same bits for any thread count.
    for threads in [1, 3] {
        let mut y_t = vec![V::nan(); m.rows()];
        with_threads(threads, || matrix.spmv(backend, &x, &mut y_t));
        assert!(
            bytemuck::cast_slice::<V, u8>(&y) == bytemuck::cast_slice::<V, u8>(&y_t),
            "{} on {backend}: result depends on the thread count",
            F::NAME
        );
    }
    // Two ranges split where the format allows: the same bits as one product.
    for at in [m.rows() / 3, m.rows() / 2 + 1] {
        let split = matrix.range_start(at);
        assert!(split <= at, "{}: range_start({at}) = {split}", F::NAME);
        let mut y_split = vec![V::nan(); m.rows()];
        matrix.spmv_range(backend, &x, &mut y_split, 0..split);
        assert!(
            y_split[split..].iter().all(|v| v.is_nan()),
            "rows past the range written"
        );
        matrix.spmv_range(backend, &x, &mut y_split, split..m.rows());
        assert!(
            bytemuck::cast_slice::<V, u8>(&y) == bytemuck::cast_slice::<V, u8>(&y_split),
            "{} on {backend}: rows 0..{split} and {split}.. differ from one product",
            F::NAME
        );
    }
    // The diagonal, exactly as stored.
    let diagonal = matrix.diagonal();
    for (i, &d) in m.diagonal.iter().enumerate() {
        assert_eq!(
            diagonal[i].as_f64(),
            T::from_f64(d).as_f64(),
            "{} diagonal row {i}",
            F::NAME
        );
    }
    assert_eq!(matrix.nnz(), m.nnz());
    check_copy_row::<T, _>(m, &matrix);
}

/// `copy_row` gives each row's entries, diagonal first, padding left out, converted to f64;
/// empty slices only measure the row, short ones receive its first entries.
fn check_copy_row<T: Real, M: SparseMatrix<T>>(m: &TestMatrix, matrix: &M) {
    let width = (0..m.rows()).map(|i| 1 + m.row(i).len()).max().unwrap_or(1);
    let (mut cols, mut vals) = (vec![0u32; width], vec![0.0f64; width]);
    for i in 0..m.rows() {
        let len = matrix.copy_row(i, &mut cols, &mut vals);
        assert_eq!(len, 1 + m.row(i).len(), "row {i} length");
        assert_eq!(matrix.copy_row(i, &mut [], &mut [] as &mut [f64]), len);
        assert_eq!(
            (cols[0] as usize, vals[0]),
            (i, T::from_f64(m.diagonal[i]).as_f64()),
            "row {i} diagonal"
        );
        let mut got: Vec<(u32, u64)> = cols[1..len]
            .iter()
            .zip(&vals[1..len])
            .map(|(&c, &v)| (c, v.to_bits()))
            .collect();
        let mut want: Vec<(u32, u64)> = m
            .row(i)
            .iter()
            .map(|&(c, v)| (c, T::from_f64(v).as_f64().to_bits()))
            .collect();
        got.sort_unstable();
        want.sort_unstable();
        assert_eq!(got, want, "row {i} entries");
        let (mut c1, mut v1) = ([7u32; 1], [0.0f64; 1]);
        assert_eq!(matrix.copy_row(i, &mut c1, &mut v1), len);
        assert_eq!((c1[0] as usize, v1[0]), (i, vals[0]));
    }
}

struct SpmvConformance;

impl FormatVisitor for SpmvConformance {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        for m in test_matrices() {
            for backend in Backend::available() {
                // SELL slices are built for one register width; run them on every backend,
                // including narrower and wider ones than they were built for.
                for build in Backend::available() {
                    check_spmv::<F, f64, f64>(&m, backend, build, 1e-12);
                    check_spmv::<F, f32, f32>(&m, backend, build, 1e-5);
                    check_spmv::<F, f32, f64>(&m, backend, build, 1e-12);
                }
            }
        }
    }
}

#[test]
fn every_format_backend_and_precision_matches_the_dense_reference() {
    visit_all(&mut SpmvConformance);
}

#[test]
fn mps_matrix_has_rows_from_1_to_123_entries() {
    let m = mps_poisson(14, 12, 11, 3);
    let lengths: Vec<usize> = (0..m.rows()).map(|i| 1 + m.row(i).len()).collect();
    assert_eq!(lengths.iter().min(), Some(&1));
    assert_eq!(lengths.iter().max(), Some(&123));
}

struct SameBitsAsCsr;

impl FormatVisitor for SameBitsAsCsr {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        if F::NAME != "ext-ell" {
            return;
        }
        // Every row the same length: CSR and extended ELL hold the same entries in the same
        // order, so the same kernel must give the same bits.
        let n = 300;
        let m = TestMatrix {
            name: "uniform",
            diagonal: (0..n).map(|i| 30.0 + i as f64 * 1e-3).collect(),
            offsets: (0..=n).map(|i| 20 * i).collect(),
            entries: (0..n)
                .flat_map(|i| (1..=20).map(move |k| (((i + 7 * k) % n) as u32, -1.0 / k as f64)))
                .collect(),
        };
        let x: Vec<f64> = random_vector(n, 9);
        for backend in Backend::available() {
            let options = BuildOptions::for_backend::<f64>(backend);
            let csr: <mps_kernels::formats::Csr as Format>::Matrix<f64> = assemble(&m, &options);
            let ell: F::Matrix<f64> = assemble(&m, &options);
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            csr.spmv(backend, &x, &mut a);
            ell.spmv(backend, &x, &mut b);
            assert!(a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
    }
}

#[test]
fn extended_ell_and_csr_agree_bit_for_bit_on_equal_rows() {
    visit_all(&mut SameBitsAsCsr);
}

struct Footprint(Vec<(&'static str, usize, usize)>);

impl FormatVisitor for Footprint {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        let m = mps_poisson(14, 12, 11, 3);
        let matrix: F::Matrix<f64> =
            assemble(&m, &BuildOptions::for_backend::<f64>(Backend::detect()));
        let mem = matrix.memory();
        assert!(mem.padding <= mem.total());
        self.0.push((F::NAME, mem.total(), mem.padding));
    }
}

#[test]
fn memory_footprints_order_as_expected() {
    let mut footprint = Footprint(Vec::new());
    visit_all(&mut footprint);
    let get = |name: &str| {
        footprint
            .0
            .iter()
            .find(|f| f.0 == name)
            .map(|f| f.1)
            .unwrap()
    };
    let n = mps_poisson(14, 12, 11, 3).rows();
    // Extended ELL saves exactly the diagonal-index array.
    assert_eq!(get("ell") - get("ext-ell"), n * 4);
    // SELL pads per slice, so it is much closer to CSR than ELL is.
    assert!(get("sell") < get("ext-ell"));
    assert!((get("sell") as f64) < 1.3 * get("csr") as f64);
    assert!(get("dense") > get("ell"));
}

struct BadRows;

impl FormatVisitor for BadRows {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        let options = BuildOptions::for_backend::<f64>(Backend::Scalar);
        let layout = RowLayout::uniform(4, 2);
        let overflow = F::Matrix::<f64>::assemble(&layout, &options, |row, w| {
            w.set_diagonal(1.0);
            for c in 0..4 {
                if c != row {
                    w.push(c, -0.1);
                }
            }
        });
        assert!(
            matches!(
                overflow.err(),
                Some(mps_kernels::FormatError::RowOverflow { capacity: 2, .. })
            ),
            "{}",
            F::NAME
        );
        let out_of_range = F::Matrix::<f64>::assemble(&layout, &options, |_, w| {
            w.set_diagonal(1.0);
            w.push(9, -0.1);
        });
        assert!(
            matches!(
                out_of_range.err(),
                Some(mps_kernels::FormatError::ColumnOutOfRange { col: 9, .. })
            ),
            "{}",
            F::NAME
        );
        let duplicate = F::Matrix::<f64>::assemble(&layout, &options, |row, w| {
            w.push(row, 1.0);
        });
        assert!(
            matches!(
                duplicate.err(),
                Some(mps_kernels::FormatError::DuplicateDiagonal { .. })
            ),
            "{}",
            F::NAME
        );
    }
}

#[test]
fn malformed_rows_are_errors_not_panics() {
    visit_all(&mut BadRows);
}

#[test]
fn empty_and_single_row_matrices_work() {
    struct Tiny;
    impl FormatVisitor for Tiny {
        type Output = ();
        fn visit<F: Format>(&mut self) {
            for backend in Backend::available() {
                let options = BuildOptions::for_backend::<f64>(backend);
                let empty =
                    F::Matrix::<f64>::assemble(&RowLayout::uniform(0, 1), &options, |_, _| {})
                        .unwrap();
                let mut y: Vec<f64> = Vec::new();
                empty.spmv(backend, &[], &mut y);
                let one =
                    F::Matrix::<f64>::assemble(&RowLayout::uniform(1, 1), &options, |_, w| {
                        w.set_diagonal(2.5)
                    })
                    .unwrap();
                let mut y = [0.0];
                one.spmv(backend, &[2.0], &mut y);
                assert_eq!(y, [5.0], "{}", F::NAME);
            }
        }
    }
    visit_all(&mut Tiny);
}

#[test]
fn dense_refuses_a_matrix_that_cannot_fit_in_memory() {
    let options = BuildOptions::for_backend::<f64>(Backend::Scalar);
    let result = <mps_kernels::formats::Dense as Format>::Matrix::<f64>::assemble(
        &RowLayout::uniform(50_000_000, 1),
        &options,
        |_, w| w.set_diagonal(1.0),
    );
    let err = result.err().expect("a 2e16-byte matrix must be refused");
    assert!(err.to_string().contains("GB"), "{err}");
}

#[test]
fn registry_lists_every_format_once() {
    let names: Vec<&str> = format_descriptions().iter().map(|d| d.0).collect();
    assert_eq!(names, FORMAT_NAMES);
    assert_eq!(names, ["dense", "csr", "ell", "ext-ell", "sell"]);
}

/// Reassembling a matrix into the storage of another (larger, then smaller) one gives the
/// same matrix as a fresh assembly: the same entries and the same `A x`.
struct Reassembly;

impl FormatVisitor for Reassembly {
    type Output = ();
    fn visit<F: Format>(&mut self) {
        let matrices = test_matrices();
        let options = BuildOptions::for_backend::<f64>(Backend::Scalar);
        for (first, then) in [(0, 2), (2, 1), (1, 0)] {
            let (a, b) = (&matrices[first], &matrices[then]);
            let mut reused: F::Matrix<f64> = assemble(a, &options);
            reassemble_from(b, &options, &mut reused);
            let fresh: F::Matrix<f64> = assemble(b, &options);
            assert_eq!(reused.rows(), fresh.rows(), "{}", F::NAME);
            assert_eq!(reused.nnz(), fresh.nnz(), "{}", F::NAME);
            assert_eq!(reused.diagonal(), fresh.diagonal(), "{}", F::NAME);
            let x = random_vector(b.rows(), 9);
            let (mut y1, mut y2) = (vec![0.0; b.rows()], vec![0.0; b.rows()]);
            reused.spmv(Backend::Scalar, &x, &mut y1);
            fresh.spmv(Backend::Scalar, &x, &mut y2);
            assert_eq!(y1, y2, "{}", F::NAME);
            check_copy_row(b, &reused);
        }
    }
}

fn reassemble_from<M: SparseMatrix<f64>>(m: &TestMatrix, options: &BuildOptions, into: &mut M) {
    into.reassemble(&m.layout(), options, |i, w| {
        w.set_diagonal(m.diagonal[i]);
        for &(c, v) in m.row(i) {
            w.push(c as usize, v);
        }
    })
    .expect("test matrices are well formed");
}

#[test]
fn reassembly_into_used_storage_equals_a_fresh_assembly() {
    visit_all(&mut Reassembly);
}
