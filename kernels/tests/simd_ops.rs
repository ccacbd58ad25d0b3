//! The operations a backend specialises with `core::arch` (gathers, the f32 -> f64 load) agree
//! with their portable fallbacks, and the BLAS-1 kernels are reproducible.

mod common;

use common::{with_threads, Rng};
use mps_kernels::backend::{Cpu, SimdRequest};
use mps_kernels::real::widen_generic;
use mps_kernels::{vector, Backend, BackendError, Real, Stored};
use pulp::{Simd, WithSimd};

struct GatherAgrees<'a, V> {
    base: &'a [V],
    idx: &'a [u32],
}

impl<V: Real> WithSimd for GatherAgrees<'_, V> {
    type Output = bool;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> bool {
        let lanes = V::lanes::<S>();
        let full = self.idx.chunks_exact(lanes).all(|idx| {
            // SAFETY: every index was drawn below base.len().
            let hardware = unsafe { V::gather(simd, self.base, idx) };
            let generic = V::gather_generic(simd, self.base, idx);
            bytemuck::bytes_of(&hardware) == bytemuck::bytes_of(&generic)
        });
        let partial = (0..lanes).all(|len| {
            let idx = &self.idx[..len];
            // SAFETY: as above, and len < lanes.
            let hardware = unsafe { V::gather_partial(simd, self.base, idx) };
            let generic = V::gather_generic(simd, self.base, idx);
            bytemuck::bytes_of(&hardware) == bytemuck::bytes_of(&generic)
        });
        full && partial
    }
}

struct WidenAgrees<'a> {
    src: &'a [f32],
}

impl WithSimd for WidenAgrees<'_> {
    type Output = bool;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> bool {
        let lanes = <f64 as Real>::lanes::<S>();
        let full = self.src.chunks_exact(lanes).all(|src| {
            let hardware = <f32 as Stored<f64>>::load_widened(simd, src);
            let generic = widen_generic(simd, src);
            bytemuck::bytes_of(&hardware) == bytemuck::bytes_of(&generic)
        });
        let partial = (0..lanes).all(|len| {
            let src = &self.src[..len];
            let hardware = <f32 as Stored<f64>>::load_widened_partial(simd, src);
            let generic = widen_generic(simd, src);
            bytemuck::bytes_of(&hardware) == bytemuck::bytes_of(&generic)
        });
        full && partial
    }
}

#[test]
fn hardware_gathers_and_widening_equal_the_generic_versions() {
    let mut rng = Rng::new(5);
    let base64: Vec<f64> = (0..1000).map(|_| rng.uniform()).collect();
    let base32: Vec<f32> = base64.iter().map(|&v| v as f32).collect();
    let idx: Vec<u32> = (0..1024).map(|_| (rng.next_u64() % 1000) as u32).collect();
    for backend in Backend::available() {
        assert!(
            backend.run(GatherAgrees {
                base: &base64,
                idx: &idx
            }),
            "{backend} f64"
        );
        assert!(
            backend.run(GatherAgrees {
                base: &base32,
                idx: &idx
            }),
            "{backend} f32"
        );
        assert!(backend.run(WidenAgrees { src: &base32 }), "{backend} widen");
    }
}

fn vectors(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(11);
    (
        (0..n).map(|_| rng.uniform() - 0.5).collect(),
        (0..n).map(|_| rng.uniform() - 0.5).collect(),
    )
}

#[test]
fn reductions_give_the_same_bits_for_any_thread_count() {
    let (x, y) = vectors(100_003);
    for backend in Backend::available() {
        let one = with_threads(1, || vector::dot(backend, &x, &y));
        for threads in [2, 3, 4, 7] {
            assert_eq!(
                one.to_bits(),
                with_threads(threads, || vector::dot(backend, &x, &y)).to_bits(),
                "{backend} with {threads} threads"
            );
        }
        let exact: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        approx::assert_relative_eq!(one, exact, max_relative = 1e-12);
    }
}

#[test]
fn blas1_kernels_match_scalar_loops() {
    for n in [0, 1, 7, 31, 4096, 4097, 20_000] {
        let (x, y0) = vectors(n);
        for backend in Backend::available() {
            let mut y = y0.clone();
            vector::axpy(backend, 0.5, &x, &mut y);
            for i in 0..n {
                approx::assert_relative_eq!(y[i], y0[i] + 0.5 * x[i], max_relative = 1e-15);
            }
            let mut y = y0.clone();
            vector::xpay(backend, &x, -2.0, &mut y);
            for i in 0..n {
                approx::assert_relative_eq!(y[i], x[i] - 2.0 * y0[i], max_relative = 1e-15);
            }
            let mut y = y0.clone();
            vector::scale(backend, 3.0, &mut y);
            assert!(y.iter().zip(&y0).all(|(a, b)| *a == 3.0 * b));
            let (mut xx, mut r) = (x.clone(), y0.clone());
            let rr = vector::cg_update(backend, 0.25, &x, &y0, &mut xx, &mut r);
            for i in 0..n {
                approx::assert_relative_eq!(xx[i], 1.25 * x[i], max_relative = 1e-15);
                approx::assert_relative_eq!(r[i], 0.75 * y0[i], max_relative = 1e-15);
            }
            approx::assert_relative_eq!(rr, vector::dot(backend, &r, &r), max_relative = 1e-12);
            let mut z = vec![0.0; n];
            let rz = vector::mul_dot(backend, &x, &y0, &mut z);
            for i in 0..n {
                assert_eq!(z[i], x[i] * y0[i]);
            }
            approx::assert_relative_eq!(rz, vector::dot(backend, &y0, &z), max_relative = 1e-12);
            let n2 = vector::norm2(backend, &x);
            approx::assert_relative_eq!(
                n2 * n2,
                vector::dot(backend, &x, &x),
                max_relative = 1e-12
            );
        }
    }
}

#[test]
fn f32_kernels_work_on_every_backend() {
    let (x, y) = vectors(10_001);
    let x: Vec<f32> = x.iter().map(|&v| v as f32).collect();
    let y: Vec<f32> = y.iter().map(|&v| v as f32).collect();
    let exact: f64 = x.iter().zip(&y).map(|(a, b)| *a as f64 * *b as f64).sum();
    for backend in Backend::available() {
        let d = vector::dot(backend, &x, &y) as f64;
        assert!((d - exact).abs() < 1e-4, "{backend}: {d} vs {exact}");
    }
}

#[test]
fn forcing_a_backend_the_cpu_lacks_is_an_error() {
    let cpu = Cpu::scalar_only();
    for request in [SimdRequest::Avx2, SimdRequest::Avx512] {
        let err = cpu.select(request).unwrap_err();
        assert!(matches!(err, BackendError::Unsupported { .. }));
        assert!(err.to_string().contains("lacks"), "{err}");
    }
    assert_eq!(cpu.select(SimdRequest::Auto).unwrap().name(), "scalar");
    assert_eq!(cpu.select(SimdRequest::Scalar).unwrap().name(), "scalar");
    assert!("avx1024".parse::<SimdRequest>().is_err());
    assert_eq!("AVX512".parse::<SimdRequest>(), Ok(SimdRequest::Avx512));
}

#[test]
fn auto_picks_the_widest_available_backend() {
    let auto = Backend::select(SimdRequest::Auto).unwrap();
    let widest = *Backend::available().last().unwrap();
    assert_eq!(auto.name(), widest.name());
    assert_eq!(widest.lanes::<f32>(), 2 * widest.lanes::<f64>());
}
