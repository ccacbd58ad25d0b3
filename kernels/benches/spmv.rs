//! SpMV of every registered format x backend x precision x {1, 2} threads on two matrices
//! shaped like the dam-break pressure matrices, next to a STREAM-triad bandwidth figure.
//!
//! `cargo bench -p mps-kernels --bench spmv` runs it with criterion (statistics and
//! comparisons between runs under target/criterion); the result page docs/results/spmv.md is
//! written by `mps bench spmv`. `MPS_BENCH_SIZES=small` skips the 357 k-row matrix.

use std::path::PathBuf;
use std::time::Duration;

use criterion::Criterion;
use mps_kernels::spmv_cases::{for_each_spmv_case, stream_triad};
use mps_kernels::synthetic::benchmark_matrices;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

fn main() {
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut criterion = Criterion::default()
        .output_directory(&workspace.join("target").join("criterion"))
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(15)
        .configure_from_args();
    let pools = [(1, pool(1)), (2, pool(2))];
    for (n, label) in [(1usize << 19, "L3"), (1 << 24, "DRAM")] {
        let (b, c, mut a) = (vec![1.0f64; n], vec![2.0f64; n], vec![0.0f64; n]);
        for (threads, pool) in &pools {
            criterion
                .benchmark_group("stream_triad")
                .bench_function(format!("{label}.t{threads}"), |bench| {
                    pool.install(|| bench.iter(|| stream_triad(&mut a, &b, &c)))
                });
        }
    }
    let large = std::env::var("MPS_BENCH_SIZES").as_deref() != Ok("small");
    for (label, matrix) in benchmark_matrices(large) {
        for_each_spmv_case(&matrix, &mut |case| {
            for (threads, pool) in &pools {
                let id = format!(
                    "{}.{}.{}.t{threads}",
                    case.format,
                    case.backend.name(),
                    case.precision
                );
                let spmv = &mut *case.spmv;
                criterion
                    .benchmark_group(format!("spmv_{label}"))
                    .bench_function(&id, |b| pool.install(|| b.iter(&mut *spmv)));
            }
        });
    }
    criterion.final_summary();
}
