//! Accuracy against experiments and reference solutions (`mps validate`, `mps study`).

pub mod dam_break;
pub mod experiment;
pub mod hydrostatic;
pub mod metrics;
pub mod records;
pub mod study;
pub mod validate;
