//! Checkpoints: a resumed run is bit-identical to one that was never interrupted, in the
//! library and through `mps run --checkpoint-every` / `mps resume`, and Ctrl-C checkpoints.

mod common;

use common::{mps, runner, settings, textbook};
use std::path::Path;
use std::process::Command;

use mps::checkpoint::{self, Checkpoint};
use mps::prelude::*;

#[test]
fn a_restored_simulation_continues_bit_identically() {
    let mut straight = runner(textbook(), settings());
    for _ in 0..12 {
        straight.step().unwrap();
    }
    let mut first = runner(textbook(), settings());
    for _ in 0..5 {
        first.step().unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(checkpoint::FILE_NAME);
    first
        .write_checkpoint(&path, &serde_json::Value::Null, &[])
        .unwrap();
    drop(first);
    let saved = Checkpoint::read(&path).unwrap();
    let mut resumed = runner(textbook(), settings());
    resumed.restore(&saved).unwrap();
    while !resumed.reached(End::Steps(12)) {
        resumed.step().unwrap();
    }
    assert_eq!(resumed.particles(), straight.particles());
    assert_eq!(resumed.time().to_bits(), straight.time().to_bits());
    assert_eq!(resumed.totals().cg_total, straight.totals().cg_total);
    // The wrong precision and a truncated file are errors, not garbage.
    let (header, arrays) = (&saved.header, &saved.arrays);
    assert!(checkpoint::state::<f32>(header, arrays).is_err());
    assert!(checkpoint::state::<f64>(header, &arrays[..arrays.len() - 1]).is_err());
}

fn run(out: &Path, extra: &[&str]) {
    let status = mps()
        .args([
            "run",
            "--particles",
            "2680",
            "--steps",
            "10",
            "--output-every",
            "1",
        ])
        .args([
            "--particles-csv",
            "--checkpoint-every",
            "4",
            "--threads",
            "2",
        ])
        .args(extra)
        .arg("--output")
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn mps_resume_reproduces_the_uninterrupted_frames() {
    resume_reproduces(&[]);
}

/// Geometry walls keep nothing in a checkpoint: the resumed run rebuilds them from the scene.
#[test]
fn mps_resume_reproduces_the_uninterrupted_frames_with_geometry_walls() {
    resume_reproduces(&["--scheme", "improved", "--wall-model", "geometry"]);
}

fn resume_reproduces(extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run(&out, extra);
    let last = |name: &str| std::fs::read(out.join(name)).unwrap();
    let reference = [last("particles_000010.vtu"), last("particles_000010.csv")];
    // Pretend the run died after step 8, where its last checkpoint is.
    for step in 9..=10 {
        for ext in ["vtu", "csv"] {
            std::fs::remove_file(out.join(format!("particles_{step:06}.{ext}"))).unwrap();
        }
    }
    let status = mps().arg("resume").arg(&out).status().unwrap();
    assert!(status.success());
    assert_eq!(last("particles_000010.vtu"), reference[0]);
    assert_eq!(last("particles_000010.csv"), reference[1]);
    let log = std::fs::read_to_string(out.join("log.csv")).unwrap();
    let steps: Vec<&str> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(steps, (1..=10).map(|s| s.to_string()).collect::<Vec<_>>());
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 11);
}

#[test]
fn ctrl_c_writes_a_checkpoint_and_exits_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let summary = dir.path().join("s.json");
    let child = mps()
        .args([
            "run",
            "--particles",
            "2680",
            "--steps",
            "100000",
            "--threads",
            "1",
        ])
        .arg("--output")
        .arg(&out)
        .arg("--summary")
        .arg(&summary)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for a few steps, so the handler is installed.
    let partial = out.join("log.csv.partial");
    for _ in 0..600 {
        let rows = std::fs::read_to_string(&partial).map_or(0, |s| s.lines().count());
        if rows > 3 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("mps resume"), "{stderr}");
    assert!(out.join(checkpoint::FILE_NAME).exists());
    assert!(out.join("log.csv").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(json["status"], "interrupted");
}
