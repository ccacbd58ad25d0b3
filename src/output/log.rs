//! The per-step CSV log, `log.csv`, streamed as it is written.

use std::io;
use std::path::Path;

use super::stream::CsvStream;
use crate::simulation::StepReport;

pub const LOG_HEADER: &str = "step,time,cg_iterations,residual,max_speed,front_x,back_height,\
kinetic_energy,t_neighbours,t_assembly,t_solve,t_other";

pub struct StepLog(CsvStream);

impl StepLog {
    pub fn create(path: &Path) -> io::Result<Self> {
        CsvStream::create(path, LOG_HEADER).map(StepLog)
    }

    /// Continues the log of an interrupted run after its rows up to `last_step`.
    pub fn resume(path: &Path, last_step: usize) -> io::Result<Self> {
        CsvStream::resume(path, LOG_HEADER, |step| {
            step.parse::<usize>().is_ok_and(|s| s <= last_step)
        })
        .map(StepLog)
    }

    pub fn write(&mut self, r: &StepReport) -> io::Result<()> {
        let d = &r.diagnostics;
        let t = &r.times;
        self.0.row(format_args!(
            "{},{:.6},{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
            r.step,
            r.time,
            r.pressure.cg_iterations,
            r.pressure.residual,
            d.max_speed,
            d.front_x,
            d.back_height,
            d.kinetic_energy,
            t.neighbours,
            t.assembly,
            t.solve,
            t.other
        ))
    }

    pub fn finish(self) -> io::Result<()> {
        self.0.finish()
    }
}
