//! Helpers shared by the tests that drive the `mps` binary.
#![allow(dead_code)]

use std::process::Command;

/// The `mps` binary, with the backend left to detection whatever the caller's `MPS_SIMD`.
pub fn mps() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mps"));
    cmd.env_remove("MPS_SIMD");
    cmd
}
