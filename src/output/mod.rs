//! Files a run writes. Every whole file goes through [`atomic::write_atomic`], so a crash
//! never leaves a truncated one; the streamed log is renamed into place at the end.

pub mod atomic;
pub mod csv;
pub mod log;
pub mod probes;
pub mod pvd;
pub mod stream;
pub mod summary;
pub mod vtu;

use std::io;
use std::path::{Path, PathBuf};

use mps_kernels::Real;

use crate::particles::Particles;

/// The frames of a run: `particles_NNNNNN.vtu` (and `.csv`), listed in `particles.pvd`.
pub struct FrameSeries {
    dir: PathBuf,
    csv: bool,
    frames: Vec<(f64, String)>,
}

impl FrameSeries {
    pub fn create(dir: &Path, csv: bool) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(FrameSeries {
            dir: dir.to_path_buf(),
            csv,
            frames: Vec::new(),
        })
    }

    /// Continues a series whose first frames (time, file) were written by an earlier run.
    pub fn resume(dir: &Path, csv: bool, frames: Vec<(f64, String)>) -> io::Result<Self> {
        let mut series = FrameSeries::create(dir, csv)?;
        series.frames = frames;
        Ok(series)
    }

    /// Whether each frame also gets a CSV.
    pub fn csv(&self) -> bool {
        self.csv
    }

    /// (time, file) of the frames written so far.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// Writes the frame of `step` and updates the collection.
    pub fn write<R: Real>(
        &mut self,
        step: usize,
        time: f64,
        particles: &Particles<R>,
    ) -> io::Result<()> {
        let stem = format!("particles_{step:06}");
        let vtu = format!("{stem}.vtu");
        vtu::write_vtu(&self.dir.join(&vtu), particles)?;
        if self.csv {
            csv::write_particles_csv(&self.dir.join(format!("{stem}.csv")), particles)?;
        }
        self.frames.push((time, vtu));
        pvd::write_pvd(&self.dir.join("particles.pvd"), &self.frames)
    }

    /// Writes rank `rank`'s piece of the frame of `step` (its own particles); rank 0 also
    /// writes the `.pvtu` joining the `ranks` pieces, the collection, and the CSV of `all`
    /// (every rank's particles, gathered on it).
    #[allow(clippy::too_many_arguments)]
    pub fn write_piece<R: Real>(
        &mut self,
        step: usize,
        time: f64,
        own: &Particles<R>,
        rank: usize,
        ranks: usize,
        all: Option<&Particles<R>>,
    ) -> io::Result<()> {
        let stem = format!("particles_{step:06}");
        let piece = |r: usize| format!("{stem}_{r}.vtu");
        vtu::write_vtu(&self.dir.join(piece(rank)), own)?;
        let pvtu = format!("{stem}.pvtu");
        self.frames.push((time, pvtu.clone()));
        if rank != 0 {
            return Ok(());
        }
        let pieces: Vec<String> = (0..ranks).map(piece).collect();
        vtu::write_pvtu::<R>(&self.dir.join(&pvtu), &pieces)?;
        if let (true, Some(all)) = (self.csv, all) {
            csv::write_particles_csv(&self.dir.join(format!("{stem}.csv")), all)?;
        }
        pvd::write_pvd(&self.dir.join("particles.pvd"), &self.frames)
    }
}
