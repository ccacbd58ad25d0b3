//! The hard cases at small sizes (`mps hard-cases` runs them at full size), under both
//! schemes; and the still-water target of the improved scheme. All in the slow group
//! (`cargo test --release --workspace -- --ignored`).

mod common;

use mps::scheme::Preset;
use mps_lab::hard_cases::{cases, run_case, still_water_target, verdict, Expect};
use mps_lab::validation::still_water::TARGET;

/// `(case name, failure)` of every case of `scheme` that does not show what it must.
fn failures(scheme: Preset) -> Vec<(&'static str, String)> {
    let backend = common::backend();
    cases(true)
        .iter()
        .filter(|case| case.scheme == scheme && !matches!(case.expect, Expect::Hydrostatic(_)))
        .filter_map(|case| {
            verdict(case, &run_case(case, backend))
                .err()
                .map(|e| (case.name, e))
        })
        .collect()
}

#[test]
#[ignore = "slow group (`-- --ignored`): the hard cases run for about 95 s"]
fn every_hard_case_shows_what_it_must_under_the_textbook_scheme() {
    let failures = failures(Preset::Textbook);
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
#[ignore = "slow group (`-- --ignored`): the hard cases run for about 95 s"]
fn every_hard_case_shows_what_it_must_under_the_improved_scheme() {
    let failures = failures(Preset::Improved);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The target, with its own bounds (0.5 m deep, 2 s: pressure L2 <= 1 %, largest
/// speed over the second second <= 0.02 m/s), at the target's own l0 = 0.02 and the
/// fixed-Courant step of `mps validate` (1.3 ms; about 45 s): a coarser run would not test
/// the target.
#[test]
#[ignore = "slow group (`-- --ignored`): the hard cases run for about 95 s"]
fn still_water_under_the_improved_scheme_meets_its_target() {
    let case = still_water_target(false);
    assert_eq!(case.scheme, Preset::Improved);
    assert_eq!(case.expect, Expect::Hydrostatic(TARGET));
    let outcome = run_case(&case, common::backend());
    verdict(&case, &outcome).unwrap();
}
