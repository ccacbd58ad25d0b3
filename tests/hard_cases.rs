//! The hard cases at small sizes (`mps hard-cases` runs them at full size).

use mps::cli::hard_cases::{cases, run_case, verdict};
use mps_kernels::Backend;

#[test]
fn every_hard_case_survives_or_explains() {
    let backend = Backend::select(mps_kernels::SimdRequest::Auto).unwrap();
    let failures: Vec<String> = cases(true)
        .iter()
        .filter_map(|case| verdict(case, &run_case(case, backend)).err())
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}
