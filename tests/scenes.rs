//! Scene files: the built-ins round-trip through TOML and reproduce the built-in run bit for
//! bit; bad input gets a clear error; no input makes the reader panic.

mod common;

use common::{runner, settings};
use mps::error::SceneError;
use mps::scene::{builtin, dam_break_3d, Scene, SceneDescription, SCENE_NAMES};
use mps::scheme::{Preset, WallPressure};

fn textbook_toml() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/dam-break-3d.toml"
    ))
    .unwrap()
}

fn error_of(text: &str) -> SceneError {
    Scene::from_toml(text).expect_err("rejected")
}

/// The textbook file with `old` replaced by `new` (which must occur once).
fn edited(old: &str, new: &str) -> String {
    let text = textbook_toml();
    assert_eq!(text.matches(old).count(), 1, "{old}");
    text.replacen(old, new, 1)
}

#[test]
fn every_builtin_parses_builds_and_round_trips() {
    for name in SCENE_NAMES {
        let d = SceneDescription::from_toml(builtin(name).unwrap()).unwrap();
        assert_eq!(d.name, name);
        assert_eq!(
            SceneDescription::from_toml(&d.to_toml()).unwrap(),
            d,
            "{name}"
        );
        // Coarse, but with at least four spacings across the narrowest side of the tank.
        let mut coarse = d.clone();
        let narrowest = (0..3)
            .map(|k| d.tank.max[k] - d.tank.min[k])
            .fold(f64::INFINITY, f64::min);
        coarse.particles.spacing = 0.05_f64.min(narrowest / 4.0);
        let scene = Scene::new(coarse).unwrap();
        assert!(scene.particles.len() > 1000, "{name}");
    }
}

#[test]
fn the_file_reproduces_the_builtin_run_bit_for_bit() {
    let from_file = {
        let mut d = SceneDescription::from_toml(&textbook_toml()).unwrap();
        d.particles.spacing = dam_break_3d::L0;
        Scene::new(d).unwrap()
    };
    let builtin = dam_break_3d::scene(dam_break_3d::L0);
    assert_eq!(from_file.particles, builtin.particles);
    assert_eq!(from_file.parameters, builtin.parameters);
    let mut a = runner(from_file, settings());
    let mut b = runner(builtin, settings());
    for _ in 0..5 {
        let (ra, rb) = (a.step().unwrap(), b.step().unwrap());
        assert_eq!(ra.diagnostics, rb.diagnostics);
        assert_eq!(ra.pressure.cg_iterations, rb.pressure.cg_iterations);
    }
    assert_eq!(a.particles(), b.particles());
}

#[test]
fn syntax_errors_name_the_line() {
    let text = edited("end = 2.0", "end = = 2.0");
    let line = text.lines().position(|l| l.contains("= =")).unwrap() + 1;
    match error_of(&text) {
        SceneError::Parse {
            line: Some((l, _)), ..
        } => assert_eq!(l, line),
        e => panic!("{e:?}"),
    }
}

#[test]
fn unknown_missing_and_negative_values_are_named() {
    let message = |text: &str| error_of(text).to_string();
    let m = message(&edited("end = 2.0", "end = 2.0\nendd = 3.0"));
    assert!(m.contains("unknown field") && m.contains("endd"), "{m}");
    let m = message(&edited("density = 1000.0\n", ""));
    assert!(m.contains("missing field") && m.contains("density"), "{m}");
    let m = message(&edited("dt = 0.003", "dt = -0.003"));
    assert!(m.contains("time.dt = -0.003"), "{m}");
    let m = message(&edited("\nspacing = 0.01875\n", "\nspacing = nan\n"));
    assert!(m.contains("particles.spacing"), "{m}");
    let m = message(&edited(
        "compressibility = 0.45e-9\n",
        "compressibility = 0.45e-9\nsound_speed = -5.0\n",
    ));
    assert!(m.contains("mps.sound_speed = -5"), "{m}");
    let m = message(&edited("tolerance = 1e-8", "tolerance = 2.0"));
    assert!(m.contains("solver.tolerance"), "{m}");
}

#[test]
fn geometry_errors_are_explained() {
    let message = |text: &str| error_of(text).to_string();
    let m = message(&edited("max = [0.25, 0.5, 0.3]", "max = [1.25, 0.5, 0.3]"));
    assert!(
        m.contains("fluid_box[0]") && m.contains("tank walls"),
        "{m}"
    );
    let m = message(&edited("max = [1.0, 0.6, 0.3]", "max = [1.0, 0.6, 0.05]"));
    assert!(m.contains("interaction radius"), "{m}");
    let with_obstacle = edited(
        "[[fluid_box]]",
        "[[obstacle]]\nmin = [0.1, 0.0, 0.0]\nmax = [0.2, 0.1, 0.1]\n\n[[fluid_box]]",
    );
    let m = message(&with_obstacle);
    assert!(m.contains("obstacle[0]"), "{m}");
    // Probes whose kernel never reaches the tank read 0 for ever: named errors. The tank's
    // interior is 1.0 x 0.6 x 0.3 m from the origin; a sensor on a wall's face is in it.
    let probe = |kind: &str, at: &str| {
        format!(
            "{}\n[[probe]]\nname = \"p\"\nkind = \"{kind}\"\nat = {at}\n",
            textbook_toml()
        )
    };
    for (kind, at) in [
        ("pressure", "[1.0, 0.02, 0.15]"),
        ("pressure", "[0.5, 0.0, 0.0]"),
        ("level", "[0.5, 0.15]"),
    ] {
        SceneDescription::from_toml(&probe(kind, at))
            .and_then(Scene::new)
            .unwrap_or_else(|e| panic!("{kind} at {at}: {e}"));
    }
    for (kind, at) in [
        ("pressure", "[3.0, 0.02, 0.15]"),
        ("pressure", "[0.5, -1.0, 0.15]"),
        ("level", "[0.5, 0.35]"),
        ("level", "[-0.1, 0.15]"),
    ] {
        let m = message(&probe(kind, at));
        assert!(
            m.contains("probe[0]") && m.contains("\"p\"") && m.contains("outside the tank"),
            "{kind} at {at}: {m}"
        );
    }
    match error_of(&edited("\nspacing = 0.01875\n", "\nspacing = 1e-5\n")) {
        SceneError::TooLarge { particles, .. } => assert!(particles > 1e10),
        e => panic!("{e:?}"),
    }
}

#[test]
fn optional_sections_may_be_left_out() {
    let text = edited("collision = { distance = 0.5, restitution = 0.2 }\n", "")
        .replace("viscosity = 1.0e-6\n", "")
        .replace("[output]\nevery = 20\n", "")
        .replace("compressibility = 0.45e-9\n", "");
    let mut d = SceneDescription::from_toml(&text).unwrap();
    d.particles.spacing = 0.075;
    let scene = Scene::new(d).unwrap();
    assert_eq!(scene.parameters.collision_ratio, 0.0);
    assert_eq!(scene.parameters.kinematic_viscosity, 0.0);
    let mut sim = runner(scene, settings());
    for _ in 0..3 {
        sim.step().unwrap();
    }
}

/// A small deterministic generator (xorshift), so the fuzz loop needs no crate.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn no_input_makes_the_reader_panic() {
    let base = textbook_toml();
    let pieces = [
        "",
        "=",
        "[",
        "]",
        "\"",
        "-",
        "0",
        "1e308",
        "-1e308",
        "nan",
        "inf",
        "-0.0",
        "1e-300",
        "[[fluid_box]]",
        "[tank]",
        "{",
        "}",
        ",",
        "\n",
        "min = [0.0, 0.0]",
        "true",
        "'x'",
        "99999999999999999999",
        "[0.0, 0.0, 0.0]",
        "[1e9, 1e9, 1e9]",
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for _ in 0..3000 {
        let mut text = base.clone().into_bytes();
        for _ in 0..1 + rng.below(4) {
            let at = rng.below(text.len() + 1);
            match rng.below(3) {
                0 => {
                    let end = (at + rng.below(12)).min(text.len());
                    text.drain(at..end);
                }
                1 => {
                    let piece = pieces[rng.below(pieces.len())];
                    text.splice(at..at, piece.bytes());
                }
                _ => {
                    if at < text.len() {
                        text[at] = (rng.next() % 128) as u8;
                    }
                }
            }
        }
        let text = String::from_utf8_lossy(&text);
        // Only check: never a panic. A scene that builds must have a sane size.
        if let Ok(mut d) = SceneDescription::from_toml(&text) {
            // Keep the fuzz loop fast: a coarse spacing when the mutation left it fine.
            if d.particles.spacing < 0.03 {
                d.particles.spacing = 0.075;
            }
            let _ = Scene::new(d);
        }
    }
}

#[test]
fn explicit_operators_select_the_same_scheme_without_the_preset() {
    // What a checkpoint records: every operator and coefficient written out, so that the
    // preset's name no longer decides them (a later build may change what a preset holds).
    for preset in [Preset::Textbook, Preset::Improved] {
        let mut d = SceneDescription::load("dam-break-3d").unwrap();
        d.mps.scheme = Some(preset);
        d.mps.walls = Some(WallPressure::Solved);
        let explicit = d.with_explicit_operators();
        let mut without_preset = explicit.clone();
        without_preset.mps.scheme = None;
        for e in [&explicit, &without_preset] {
            let back = SceneDescription::from_toml(&e.to_toml()).unwrap();
            assert_eq!(back.mps.scheme(), d.mps.scheme(), "{preset}");
            let (a, b) = (Scene::new(back).unwrap(), Scene::new(d.clone()).unwrap());
            assert_eq!(a.parameters, b.parameters, "{preset}");
        }
    }
}

#[test]
fn every_choice_reads_and_writes_by_the_name_the_docs_give() {
    // One type per choice: the scene file, the command line and the records of a run all
    // spell a choice by the same name, and each name reads back as the choice it names.
    fn names_round_trip<T>(names: &[&str])
    where
        T: serde::Serialize + serde::de::DeserializeOwned + std::str::FromStr + std::fmt::Debug,
        T: PartialEq + std::fmt::Display,
        <T as std::str::FromStr>::Err: std::fmt::Debug,
    {
        for &name in names {
            let choice: T = name.parse().unwrap();
            assert_eq!(choice.to_string(), name);
            assert_eq!(serde_json::to_value(&choice).unwrap(), name);
            let back: T = serde_json::from_value(name.into()).unwrap();
            assert_eq!(back, choice);
        }
    }
    use mps::scheme::*;
    names_round_trip::<Preset>(Preset::NAMES);
    names_round_trip::<Source>(Source::NAMES);
    names_round_trip::<Gradient>(Gradient::NAMES);
    names_round_trip::<Laplacian>(Laplacian::NAMES);
    names_round_trip::<Surface>(Surface::NAMES);
    names_round_trip::<WallPressure>(WallPressure::NAMES);
    names_round_trip::<WallVelocity>(WallVelocity::NAMES);
    names_round_trip::<WallArrival>(WallArrival::NAMES);
    names_round_trip::<NegativePressure>(NegativePressure::NAMES);
    names_round_trip::<Regularisation>(Regularisation::NAMES);
    names_round_trip::<SurfacePressure>(SurfacePressure::NAMES);
    names_round_trip::<CollisionModel>(CollisionModel::NAMES);
    names_round_trip::<mps::walls::WallModel>(mps::walls::WallModel::NAMES);
    names_round_trip::<mps_kernels::Precision>(&mps_kernels::Precision::NAMES);
    names_round_trip::<mps_kernels::SolverKind>(&mps_kernels::SolverKind::NAMES);
}

#[test]
fn an_unknown_operator_is_an_error_at_its_line_that_lists_the_names() {
    let text = builtin("dam-break-3d")
        .unwrap()
        .replace("[mps]\n", "[mps]\nsource = \"hss\"\n");
    let e = SceneDescription::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("line") && e.contains("hss"), "{e}");
    for name in mps::scheme::Source::NAMES {
        assert!(e.contains(name), "{e}");
    }
}

#[test]
fn a_scene_naming_no_solver_gets_pcg_only_for_small_systems_under_geometry_walls() {
    use mps::settings::{default_solver, Settings};
    use mps::walls::WallModel;
    use mps_kernels::SolverKind;
    let at = |count: usize, model: WallModel| {
        let mut d = SceneDescription::from_toml(&textbook_toml()).unwrap();
        d.particles.spacing = (dam_break_3d::presets().into_iter())
            .find(|&(n, _)| n == count)
            .unwrap()
            .1;
        d.mps.wall_model = Some(model);
        d
    };
    // 5,408 fluid particles against 153,600 (the 30,976 and 357,120 presets).
    assert_eq!(
        default_solver(&at(30_976, WallModel::Geometry)),
        SolverKind::Pcg
    );
    assert_eq!(
        default_solver(&at(357_120, WallModel::Geometry)),
        SolverKind::Mgcg
    );
    for count in [30_976, 357_120] {
        assert_eq!(
            default_solver(&at(count, WallModel::Particles)),
            SolverKind::Mgcg
        );
    }
    // A scene that names its solver keeps it.
    let mut named = at(30_976, WallModel::Geometry);
    named.solver.kind = Some(SolverKind::Mgcg);
    assert_eq!(Settings::for_scene(&named).solver, SolverKind::Mgcg);
    assert_eq!(
        Settings::for_scene(&at(30_976, WallModel::Geometry)).solver,
        SolverKind::Pcg
    );
}

#[test]
fn geometry_walls_list_with_a_thinner_skin_and_particle_walls_keep_theirs() {
    use mps::particle_set::DEFAULT_SKIN;
    use mps::settings::{default_skin, Settings, GEOMETRY_WALLS_SKIN};
    use mps::walls::WallModel;
    let mut d = SceneDescription::from_toml(&textbook_toml()).unwrap();
    // Particle walls (left out or named) keep the skin every page of them was measured with.
    assert_eq!(default_skin(&d), DEFAULT_SKIN);
    d.mps.wall_model = Some(WallModel::Particles);
    assert_eq!(Settings::for_scene(&d).skin, DEFAULT_SKIN);
    d.mps.wall_model = Some(WallModel::Geometry);
    assert_eq!(default_skin(&d), GEOMETRY_WALLS_SKIN);
    assert_eq!(Settings::for_scene(&d).skin, GEOMETRY_WALLS_SKIN);
    assert!(Settings::for_scene(&d).check().is_ok());
}

#[test]
fn a_scene_naming_no_laplacian_radius_gets_the_compact_one_only_for_improved_geometry_walls() {
    use mps::scene::TEXTBOOK_LAPLACIAN_RADIUS;
    use mps::scheme::Preset;
    use mps::walls::WallModel;
    let at = |scheme: Preset, model: WallModel| {
        let mut d = SceneDescription::from_toml(&textbook_toml()).unwrap();
        d.mps.scheme = Some(scheme);
        d.mps.wall_model = Some(model);
        d
    };
    let compact = at(Preset::Improved, WallModel::Geometry);
    assert_eq!(
        compact.mps.laplacian_radius, None,
        "the built-in scene names none"
    );
    assert_eq!(compact.mps.laplacian_radius(), compact.mps.density_radius);
    for (scheme, model) in [
        (Preset::Improved, WallModel::Particles),
        (Preset::Textbook, WallModel::Geometry),
        (Preset::Textbook, WallModel::Particles),
    ] {
        assert_eq!(
            at(scheme, model).mps.laplacian_radius(),
            TEXTBOOK_LAPLACIAN_RADIUS
        );
    }
    // A scene that names its radius keeps it, and the run's parameters follow the rule.
    let mut named = at(Preset::Improved, WallModel::Geometry);
    named.mps.laplacian_radius = Some(3.1);
    assert_eq!(named.mps.laplacian_radius(), 3.1);
    let scene = mps::scene::Scene::new(compact).unwrap();
    assert_eq!(scene.parameters.laplacian_radius_ratio, 2.1);
}
