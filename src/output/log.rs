//! The per-step CSV log. It is streamed to `log.csv.partial` (flushed every row) and renamed
//! to `log.csv` when the run ends, successfully or not.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::atomic::partial_path;
use crate::simulation::StepReport;

pub const LOG_HEADER: &str = "step,time,cg_iterations,residual,max_speed,front_x,back_height,\
kinetic_energy,t_neighbours,t_assembly,t_solve,t_other";

pub struct StepLog {
    out: BufWriter<File>,
    path: PathBuf,
}

impl StepLog {
    pub fn create(path: &Path) -> io::Result<Self> {
        let mut out = BufWriter::new(File::create(partial_path(path))?);
        writeln!(out, "{LOG_HEADER}")?;
        Ok(StepLog {
            out,
            path: path.to_path_buf(),
        })
    }

    /// Continues the log of an interrupted run: keeps its rows up to `last_step` (from
    /// `log.csv`, or `log.csv.partial` if that run never finished) and appends after them.
    pub fn resume(path: &Path, last_step: usize) -> io::Result<Self> {
        let partial = partial_path(path);
        let old = fs::read_to_string(&partial).or_else(|_| fs::read_to_string(path))?;
        let mut log = StepLog::create(path)?;
        for row in old.lines().skip(1) {
            match row.split(',').next().and_then(|s| s.parse::<usize>().ok()) {
                Some(step) if step <= last_step => writeln!(log.out, "{row}")?,
                _ => break,
            }
        }
        log.out.flush()?;
        Ok(log)
    }

    pub fn write(&mut self, r: &StepReport) -> io::Result<()> {
        let d = &r.diagnostics;
        let t = &r.times;
        writeln!(
            self.out,
            "{},{:.6},{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
            r.step,
            r.time,
            r.cg_iterations,
            r.residual,
            d.max_speed,
            d.front_x,
            d.back_height,
            d.kinetic_energy,
            t.neighbours,
            t.assembly,
            t.solve,
            t.other
        )?;
        self.out.flush()
    }

    /// Flushes and moves the log to its final name.
    pub fn finish(self) -> io::Result<()> {
        let file = self.out.into_inner().map_err(|e| e.into_error())?;
        file.sync_data()?;
        fs::rename(partial_path(&self.path), &self.path)
    }
}
