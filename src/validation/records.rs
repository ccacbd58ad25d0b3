//! Reading back what `mps run` wrote: `log.csv` and the per-frame particle CSVs (both headers
//! are fixed contracts), by column name so that added columns do not break the reader.

use std::collections::HashMap;
use std::path::Path;

/// Rows of a CSV file as maps from column name to number (non-numeric cells are skipped).
fn read_numeric_csv(path: &Path) -> std::io::Result<Vec<HashMap<String, f64>>> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    Ok(lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            header
                .iter()
                .zip(l.split(','))
                .filter_map(|(h, v)| v.trim().parse::<f64>().ok().map(|v| (h.clone(), v)))
                .collect()
        })
        .collect())
}

/// One line of `log.csv`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LogRow {
    pub step: usize,
    pub time: f64,
    pub cg_iterations: usize,
    pub max_speed: f64,
    pub front_x: f64,
    pub back_height: f64,
    pub kinetic_energy: f64,
}

pub fn read_log(path: &Path) -> std::io::Result<Vec<LogRow>> {
    Ok(read_numeric_csv(path)?
        .into_iter()
        .map(|r| {
            let get = |k: &str| r.get(k).copied().unwrap_or(f64::NAN);
            LogRow {
                step: get("step") as usize,
                time: get("time"),
                cg_iterations: get("cg_iterations") as usize,
                max_speed: get("max_speed"),
                front_x: get("front_x"),
                back_height: get("back_height"),
                kinetic_energy: get("kinetic_energy"),
            }
        })
        .collect())
}

/// One fluid particle of a frame CSV.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidParticle {
    pub id: u64,
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub pressure: f64,
}

/// The fluid particles of a frame CSV (`id,type,x,y,z,u,v,w,p,n`), by id.
pub fn read_fluid(path: &Path) -> std::io::Result<HashMap<u64, FluidParticle>> {
    let text = std::fs::read_to_string(path)?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() < 9 || f[1] != "fluid" {
                return None;
            }
            let n = |i: usize| f[i].parse::<f64>().ok();
            Some(FluidParticle {
                id: f[0].parse().ok()?,
                position: [n(2)?, n(3)?, n(4)?],
                velocity: [n(5)?, n(6)?, n(7)?],
                pressure: n(8)?,
            })
        })
        .map(|p| (p.id, p))
        .collect())
}

/// The particle CSV of the last frame a run wrote into `dir`.
pub fn last_frame_csv(dir: &Path) -> std::io::Result<std::path::PathBuf> {
    let mut frames: Vec<_> = std::fs::read_dir(dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "csv")
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("particles_"))
        })
        .collect();
    frames.sort();
    frames
        .pop()
        .ok_or_else(|| std::io::Error::other(format!("no particle CSV in {}", dir.display())))
}
