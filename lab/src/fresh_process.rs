//! Runs one configuration as a fresh `mps run` process and reads its typed [`Summary`] back:
//! only for what a fresh process is itself the measurement of (its own peak memory).

use std::path::Path;
use std::process::{Command, Stdio};

use mps::error::Error;
use mps::output::summary::Summary;

/// `<mps> <args> --summary <scratch>/<name>.json`; a failed run is an error carrying the
/// child's own message.
pub fn run_summary(
    mps: &Path,
    args: &[String],
    scratch: &Path,
    name: &str,
) -> Result<Summary, Error> {
    run_summary_under(&[], mps, args, scratch, name)
}

/// [`run_summary`] started by `launcher` (e.g. `mpirun -n 2`; none if empty).
pub fn run_summary_under(
    launcher: &[String],
    mps: &Path,
    args: &[String],
    scratch: &Path,
    name: &str,
) -> Result<Summary, Error> {
    let path = scratch.join(format!("{name}.json"));
    let mut command = match launcher.split_first() {
        Some((program, rest)) => {
            let mut c = Command::new(program);
            c.args(rest).arg(mps);
            c
        }
        None => Command::new(mps),
    };
    let output = command
        .args(args)
        .arg("--summary")
        .arg(&path)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(Error::io(format!(
            "starting {} {} for '{name}'",
            launcher.join(" "),
            mps.display()
        )))?;
    if !output.status.success() {
        return Err(Error::Data(format!(
            "benchmark run '{name}' ({} {}) failed: {}",
            mps.display(),
            args.join(" "),
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    Summary::read(&path).map_err(Error::io(format!("reading {}", path.display())))
}
