//! Ctrl-C: the handler only raises a flag; the time loop checks it between steps, writes a
//! checkpoint and exits cleanly, so an interrupt never cuts a file or a step in half.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once per process; a second call, e.g. from tests, is a no-op).
pub fn install() {
    if let Err(e) = ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst)) {
        eprintln!("warning: Ctrl-C will not write a checkpoint: {e}");
    }
}

pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
