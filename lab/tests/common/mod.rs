//! The core's test helpers.
#![allow(dead_code, unused_imports)]

#[path = "../../../tests/common/mod.rs"]
mod core;

pub use core::*;
