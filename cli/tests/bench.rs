//! `mps bench paper --quick` end to end, and the all-pairs baseline it measures giving the
//! same simulation as the cell grid.

mod common;

use common::{mps, runner, settings, textbook};

use mps::neighbours::SearchMethod;
use mps::prelude::*;
use mps_kernels::FORMAT_NAMES;

#[test]
fn all_pairs_and_cell_grid_searches_give_the_same_run() {
    let mut grid = runner(textbook(), settings());
    let mut pairs = runner(
        textbook(),
        Settings {
            search: SearchMethod::AllPairs,
            ..settings()
        },
    );
    for _ in 0..15 {
        let (a, b) = (grid.step().unwrap(), pairs.step().unwrap());
        assert_eq!(a.pressure.cg_iterations, b.pressure.cg_iterations);
        assert_eq!(a.pressure.unknowns, b.pressure.unknowns);
        let (da, db) = (a.diagnostics, b.diagnostics);
        for (x, y) in [
            (da.max_pressure, db.max_pressure),
            (da.max_speed, db.max_speed),
            (da.front_x, db.front_x),
            (da.kinetic_energy, db.kinetic_energy),
        ] {
            approx::assert_relative_eq!(x, y, max_relative = 1e-9);
        }
    }
}

#[test]
fn bench_paper_quick_writes_tables_json_and_charts() {
    let dir = tempfile::tempdir().unwrap();
    let status = mps()
        .args(["bench", "paper", "--quick", "--dense-steps", "1"])
        .args(["--baseline-steps", "2", "--solve-steps", "2", "--out-dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );

    let md = std::fs::read_to_string(dir.path().join("paper-quick.md")).unwrap();
    for config in [
        "| 1: sequential scalar, all-pairs list rebuild, dense",
        "| 2: sequential",
        "| 3: all threads",
        "| 4: ours",
    ] {
        assert!(md.contains(config), "missing {config} in\n{md}");
    }
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("paper-quick.json")).unwrap(),
    )
    .unwrap();
    let results = json["results"].as_array().unwrap();
    let count = |key: &str| results.iter().filter(|r| r["configuration"] == key).count();
    assert_eq!(
        [count("1"), count("2"), count("3"), count("4")],
        [1, 1, 1, 1]
    );
    // Every format x backend x {1, all} threads with CG, plus PCG per format.
    let backends = Backend::available().len();
    assert_eq!(count("5"), FORMAT_NAMES.len() * (2 * backends + 1));
    assert!(json["machine"]["cpu"].is_string() && json["machine"]["commit"].is_string());
    let c4 = results.iter().find(|r| r["configuration"] == "4").unwrap();
    assert_eq!(c4["steps_run"], 667);
    assert_eq!(c4["extrapolated"], false);
    for png in ["paper-quick_fig4.png", "paper-quick_fig5.png"] {
        let bytes = std::fs::read(dir.path().join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}");
    }
}
