//! Result pages under docs/results/: atomic writes, scratch space for child runs, and the
//! description of the machine that every result file records.

mod machine;

pub use machine::Machine;

use std::path::{Path, PathBuf};

use crate::cli::CliError;
use crate::output::atomic::write_atomic;

/// A scratch directory for the summaries and outputs of child runs, removed when dropped
/// (the results worth keeping are written elsewhere).
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn scratch_dir() -> Result<Scratch, CliError> {
    let dir = std::env::temp_dir().join(format!("mps-results-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(CliError::io(format!("creating {}", dir.display())))?;
    Ok(Scratch(dir))
}

/// Writes a result file atomically, creating its directory.
pub fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(CliError::io(format!("creating {}", dir.display())))?;
    }
    write_atomic(path, |out| out.write_all(text.as_bytes()))
        .map_err(CliError::io(format!("writing {}", path.display())))
}
