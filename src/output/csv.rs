//! Plain-text particle dump, one row per particle, for scripts that do not read VTK.

use std::io;
use std::path::Path;

use mps_kernels::Real;

use super::atomic::write_atomic;
use crate::particles::Particles;

pub const PARTICLES_HEADER: &str = "id,type,x,y,z,u,v,w,p,n";

pub fn write_particles_csv<R: Real>(path: &Path, particles: &Particles<R>) -> io::Result<()> {
    write_atomic(path, |out| {
        writeln!(out, "{PARTICLES_HEADER}")?;
        for i in 0..particles.len() {
            let [x, y, z] = particles.position[i];
            let [u, v, w] = particles.velocity[i];
            writeln!(
                out,
                "{},{},{x},{y},{z},{u},{v},{w},{},{}",
                particles.id[i],
                particles.kind[i].name(),
                particles.pressure[i],
                particles.number_density[i]
            )?;
        }
        Ok(())
    })
}
