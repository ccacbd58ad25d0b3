//! The `mps` binary end to end: a short run that writes every kind of output, and the
//! configuration errors that must exit with code 2.

mod common;

use common::mps;
use std::path::Path;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn run_writes_vtu_pvd_csv_log_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let summary = dir.path().join("summary.json");
    let status = mps()
        .args([
            "run",
            "--particles",
            "2680",
            "--steps",
            "5",
            "--output-every",
            "2",
        ])
        .args([
            "--particles-csv",
            "--threads",
            "2",
            "--format",
            "csr",
            "--solver",
            "pcg",
        ])
        .arg("--output")
        .arg(&out)
        .arg("--summary")
        .arg(&summary)
        .status()
        .unwrap();
    assert!(status.success());

    let json: serde_json::Value = serde_json::from_str(&read(&summary)).unwrap();
    assert_eq!(json["status"], "completed");
    assert_eq!(json["particles"], 2680);
    assert_eq!(json["fluid_particles"], 72);
    assert_eq!(json["steps"], 5);
    assert_eq!(json["format"], "csr");
    assert_eq!(json["precision"], "f64");
    assert_eq!(json["threads"], 2);
    // Particle walls, no --skin: the default skin, 0.5 l0.
    assert_eq!(json["skin"], 0.5);
    assert!(json["cg_iterations_total"].as_u64().unwrap() > 0);
    assert!(json["wall_seconds"].as_f64().unwrap() > 0.0);
    for phase in ["neighbours", "assembly", "solve", "other"] {
        assert!(
            json["phase_seconds"][phase].as_f64().unwrap() >= 0.0,
            "{phase}"
        );
    }
    assert!(json["backend"].is_string());

    // Frames 0, 2, 4 and the last step.
    let pvd = read(&out.join("particles.pvd"));
    for step in [0, 2, 4, 5] {
        let stem = format!("particles_{step:06}");
        assert!(pvd.contains(&format!("file=\"{stem}.vtu\"")), "{pvd}");
        let vtu = std::fs::read(out.join(format!("{stem}.vtu"))).unwrap();
        let header = String::from_utf8_lossy(&vtu[..vtu.len().min(2000)]);
        assert!(header.contains("<VTKFile type=\"UnstructuredGrid\""));
        assert!(header.contains("NumberOfPoints=\"2680\""));
        for name in [
            "velocity",
            "pressure",
            "number_density",
            "type",
            "id",
            "position",
        ] {
            assert!(header.contains(&format!("Name=\"{name}\"")), "{name}");
        }
        let csv = read(&out.join(format!("{stem}.csv")));
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("id,type,x,y,z,u,v,w,p,n"));
        assert_eq!(lines.clone().count(), 2680);
        assert_eq!(
            lines
                .filter(|l| l.split(',').nth(1) == Some("fluid"))
                .count(),
            72
        );
    }
    assert!(!out.join("particles_000003.vtu").exists());

    let log = read(&out.join("log.csv"));
    let mut rows = log.lines();
    assert_eq!(
        rows.next(),
        Some(
            "step,time,cg_iterations,residual,max_speed,front_x,back_height,kinetic_energy,\
             t_neighbours,t_assembly,t_solve,t_other"
        )
    );
    assert_eq!(rows.count(), 5);
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|name| name.ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn no_output_writes_only_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    let status = mps()
        .args([
            "run",
            "--l0",
            "0.075",
            "--steps",
            "2",
            "--no-output",
            "--precision",
            "mixed",
        ])
        .arg("--output")
        .arg(dir.path().join("frames"))
        .arg("--summary")
        .arg(&summary)
        .status()
        .unwrap();
    assert!(status.success());
    assert!(!dir.path().join("frames").exists());
    let json: serde_json::Value = serde_json::from_str(&read(&summary)).unwrap();
    assert_eq!(json["precision"], "mixed");
    assert_eq!(json["skin"], 0.5);
}

#[test]
fn the_summary_records_the_skin_the_run_listed_with() {
    let dir = tempfile::tempdir().unwrap();
    // Geometry walls list with 0.2 l0 unless told otherwise.
    for (extra, skin) in [(&[][..], 0.2), (&["--skin", "0.7"][..], 0.7)] {
        let summary = dir.path().join("s.json");
        let status = mps()
            .args(["run", "--l0", "0.075", "--steps", "2", "--no-output"])
            .args(["--wall-model", "geometry"])
            .args(extra)
            .arg("--summary")
            .arg(&summary)
            .status()
            .unwrap();
        assert!(status.success());
        let json: serde_json::Value = serde_json::from_str(&read(&summary)).unwrap();
        assert_eq!(json["skin"], skin, "{extra:?}");
    }
}

#[test]
fn configuration_errors_exit_with_code_2() {
    let code = |args: &[&str], simd: Option<&str>| {
        let mut cmd = mps();
        cmd.args(args);
        if let Some(s) = simd {
            cmd.env("MPS_SIMD", s);
        }
        let out = cmd.output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (status, stderr) = code(&["run", "--particles", "1234"], None);
    assert_eq!(status, Some(2));
    assert!(stderr.contains("30976"), "{stderr}");
    let (status, _) = code(&["run", "--format", "nonsense"], None);
    assert_eq!(status, Some(2));
    let (status, stderr) = code(&["info"], Some("sse9"));
    assert_eq!(status, Some(2));
    assert!(stderr.contains("unknown SIMD backend"), "{stderr}");
    // The flag overrides the environment.
    let (status, _) = code(&["info", "--simd", "scalar"], Some("sse9"));
    assert_eq!(status, Some(0));
}

#[test]
fn forcing_an_unsupported_backend_is_a_clear_error() {
    let supported = mps_kernels::Backend::available();
    for name in ["avx2", "avx512"] {
        let out = mps().args(["info", "--simd", name]).output().unwrap();
        if supported.iter().any(|b| b.name() == name) {
            assert!(out.status.success());
            assert!(
                String::from_utf8_lossy(&out.stdout).contains(&format!("SIMD backend:  {name}"))
            );
        } else {
            assert_eq!(out.status.code(), Some(2));
            assert!(String::from_utf8_lossy(&out.stderr).contains("was forced but this CPU lacks"));
        }
    }
}

#[test]
fn info_lists_precisions_and_formats() {
    let out = mps().arg("info").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("CPU features:"));
    for name in mps_kernels::FORMAT_NAMES
        .iter()
        .chain(&mps_kernels::Precision::NAMES)
    {
        assert!(text.contains(name), "{name} missing from:\n{text}");
    }
}

/// A source term that over-corrects the density error twentyfold each step (relaxation
/// gamma = 20 where the textbook's 0.2 damps it) blows up at 2,680 particles: the divergence
/// check stops the run with exit code 1 and a summary that says why, while `--keep-going`
/// runs on and names the first step past the bound.
#[test]
fn a_diverged_run_stops_with_its_summary_unless_told_to_keep_going() {
    let dir = tempfile::tempdir().unwrap();
    let builtin = mps().args(["scene", "dam-break-3d"]).output().unwrap();
    let text = String::from_utf8(builtin.stdout).unwrap();
    assert!(text.contains("\nrelaxation = 0.2\n"), "{text}");
    let scene = dir.path().join("over-relaxed.toml");
    std::fs::write(
        &scene,
        text.replace("\nrelaxation = 0.2\n", "\nrelaxation = 20.0\n"),
    )
    .unwrap();
    let run = |extra: &[&str], name: &str| {
        let summary = dir.path().join(name);
        let output = mps()
            .args(["run", "--particles", "2680", "--scene"])
            .arg(&scene)
            .args(["--steps", "150", "--no-output", "--summary"])
            .arg(&summary)
            .args(extra)
            .output()
            .unwrap();
        let json: serde_json::Value = serde_json::from_str(&read(&summary)).unwrap();
        (output, json)
    };
    let (stopped, json) = run(&[], "stopped.json");
    assert!(!stopped.status.success());
    let stderr = String::from_utf8_lossy(&stopped.stderr);
    assert!(stderr.contains("divergence check"), "{stderr}");
    assert_eq!(json["status"], "failed");
    let at = json["steps"].as_u64().unwrap();
    assert!(at < 150);

    let (going, json) = run(&["--keep-going"], "going.json");
    assert!(going.status.success());
    assert_eq!(json["status"], "completed");
    assert_eq!(json["steps"], 150);
    assert_eq!(json["diverged_at_step"].as_u64(), Some(at));
}
