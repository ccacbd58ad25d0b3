//! The ParaView collection (`.pvd`) that lists the frames with their simulated times.

use std::io;
use std::path::Path;

use super::atomic::write_atomic;

/// Rewrites the whole collection: it always lists exactly the frames written so far.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> io::Result<()> {
    write_atomic(path, |out| {
        writeln!(out, "<?xml version=\"1.0\"?>")?;
        writeln!(
            out,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(out, "  <Collection>")?;
        for (time, file) in frames {
            writeln!(
                out,
                "    <DataSet timestep=\"{time}\" group=\"\" part=\"0\" file=\"{file}\"/>"
            )?;
        }
        writeln!(out, "  </Collection>")?;
        writeln!(out, "</VTKFile>")
    })
}
