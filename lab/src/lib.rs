//! The experiments: benchmarks, validation, the speed-versus-error study and the hard cases.
//! Each runs its configurations in-process through [`mps::runner`] and writes its pages
//! under docs/results/ ([`results`] regenerates them all).

pub mod bench;
pub mod fresh_process;
pub mod hard_cases;
pub mod pages;
pub mod plot;
pub mod results;
pub mod study;
pub mod trial;
pub mod validation;
