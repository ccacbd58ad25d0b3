//! The core's test helpers, plus the `mps` binary that only this crate's tests can name.
#![allow(dead_code, unused_imports)]

#[path = "../../../tests/common/mod.rs"]
mod core;

pub use core::*;

use std::process::Command;

/// The `mps` binary; it reads `MPS_SIMD` like any user's shell would pass it.
pub fn mps() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mps"))
}
