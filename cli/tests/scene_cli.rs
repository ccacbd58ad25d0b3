//! `mps scene` and `mps run --scene FILE` end to end, and bad input on the command line.

mod common;

use common::mps;

fn run_csv(scene: &str, out: &std::path::Path) -> String {
    let status = mps()
        .args([
            "run",
            "--scene",
            scene,
            "--particles",
            "2680",
            "--steps",
            "3",
        ])
        .args(["--output-every", "3", "--particles-csv", "--output"])
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success(), "{scene}");
    std::fs::read_to_string(out.join("particles_000003.csv")).unwrap()
}

#[test]
fn a_written_scene_file_runs_exactly_like_the_builtin() {
    let dir = tempfile::tempdir().unwrap();
    let written = mps().args(["scene", "dam-break-3d"]).output().unwrap();
    assert!(written.status.success());
    let file = dir.path().join("my.toml");
    std::fs::write(&file, &written.stdout).unwrap();
    let from_file = run_csv(file.to_str().unwrap(), &dir.path().join("a"));
    let builtin = run_csv("dam-break-3d", &dir.path().join("b"));
    assert_eq!(from_file, builtin);
    let list = mps().arg("scene").output().unwrap();
    let list = String::from_utf8_lossy(&list.stdout);
    for name in mps::scene::SCENE_NAMES {
        assert!(list.contains(name), "{list}");
    }
}

#[test]
fn bad_scene_files_and_unwritable_outputs_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[particles\nspacing = 1\n").unwrap();
    let out = mps()
        .args(["run", "--scene", bad.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("line 2"), "{stderr}");

    let out = mps()
        .args(["run", "--scene", "no/such.toml"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot read the scene file"), "{stderr}");

    // A file where the output directory should be.
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "").unwrap();
    let out = mps()
        .args(["run", "--particles", "2680", "--steps", "1", "--output"])
        .arg(blocker.join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot write to"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");

    // A probe outside the tank: a scene error that names the file and the probe, once.
    let far = dir.path().join("far.toml");
    let text = mps()
        .args(["scene", "dam-break-3d"])
        .output()
        .unwrap()
        .stdout;
    let mut text = String::from_utf8(text).unwrap();
    text.push_str("\n[[probe]]\nname = \"far\"\nkind = \"pressure\"\nat = [5.0, 0.1, 0.1]\n");
    std::fs::write(&far, text).unwrap();
    let out = mps()
        .args(["run", "--steps", "1", "--no-output", "--scene"])
        .arg(&far)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("scene {}: ", far.display()))
            && stderr.contains("probe[0] (\"far\")")
            && stderr.contains("outside the tank"),
        "{stderr}"
    );
    assert!(!stderr.contains("scene scene"), "{stderr}");
}

#[test]
fn a_courant_number_above_one_is_warned_of() {
    let run = |courant: &str| {
        let out = mps()
            .args(["run", "--particles", "2680", "--steps", "1", "--no-output"])
            .args(["--courant", courant])
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let warned = run("5");
    assert!(
        warned.contains("warning: Courant number 5 is above 1"),
        "{warned}"
    );
    assert!(!run("0.5").contains("warning"));
}

#[test]
fn a_step_beyond_the_courant_limit_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    let out = mps()
        .args([
            "run",
            "--particles",
            "30976",
            "--steps",
            "2",
            "--dt",
            "0.003",
            "--no-output",
            "--summary",
        ])
        .arg(&summary)
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("Courant") && stderr.contains("dt <="),
        "{stderr}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert!(json["courant_max"].as_f64().unwrap() > 0.0);
}
