//! Helpers shared by the integration tests. The SIMD backend of every test that runs the
//! pipeline follows `MPS_SIMD` (CI runs the suite once detected and once forced to scalar).
#![allow(dead_code)]

use mps::prelude::*;
use mps::scene::{dam_break_3d, SceneDescription};

/// The backend `MPS_SIMD` asks for (detected when unset).
pub fn backend() -> Backend {
    let request = SimdRequest::from_env().expect("MPS_SIMD names a backend");
    Backend::select(request).expect("the requested backend is supported here")
}

/// The default settings on the backend `MPS_SIMD` asks for.
/// The paper's format and solver (ext-ELL, CG), which the reference data were made with; the
/// library's defaults (SELL, multigrid CG) are tested where a test names them.
pub fn settings() -> Settings {
    Settings {
        backend: backend(),
        format: "ext-ell".into(),
        solver: SolverKind::Cg,
        ..Settings::default()
    }
}

/// The textbook case at its own spacing (2,680 particles) and fixed step.
pub fn textbook() -> Scene {
    dam_break_3d::textbook(dam_break_3d::L0)
}

/// The textbook case under the improved preset (`--scheme improved`), same spacing and step.
pub fn improved() -> Scene {
    let mut d = SceneDescription::load(dam_break_3d::NAME).expect("a built-in scene");
    d.particles.spacing = dam_break_3d::L0;
    d.set_time_step(Some(dam_break_3d::TEXTBOOK_DT), None);
    d.mps.scheme = Some(mps::scheme::Preset::Improved);
    Scene::new(d).expect("the built-in scene is valid")
}

/// The library's defaults (SELL, multigrid CG) on the backend `MPS_SIMD` asks for: the
/// improved scheme's reference data were made with them.
pub fn default_settings() -> Settings {
    Settings {
        backend: backend(),
        ..Settings::default()
    }
}

/// A runner of `scene` with `settings`.
pub fn runner(scene: Scene, settings: Settings) -> Runner {
    Runner::new(scene, settings).expect("the test configuration is valid")
}

/// Runs still water for `steps` steps (library defaults): the largest fluid speed over the
/// last half of them, and the fluid pressures at the end in particle id order.
pub fn still_water_run(scene: Scene, steps: usize) -> (f64, Vec<f64>) {
    let mut runner = runner(scene, default_settings());
    let mut speed: f64 = 0.0;
    for step in 0..steps {
        let report = runner.step().expect("still water steps");
        if step >= steps / 2 {
            speed = speed.max(report.diagnostics.max_speed);
        }
    }
    let p = runner.particles();
    let mut fluid: Vec<(u32, f64)> = (0..p.len())
        .filter(|&i| p.kind[i] == mps::particles::ParticleType::Fluid)
        .map(|i| (p.id[i], p.pressure[i]))
        .collect();
    fluid.sort_by_key(|f| f.0);
    (speed, fluid.into_iter().map(|f| f.1).collect())
}

/// `|a - b|_2 / |b|_2`.
pub fn relative_l2(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n).sqrt()
}

/// The `[fluid]` (water) and `[mps]` tables of a test scene in TOML: the textbook's
/// coefficients and the default radii (the Laplacian's left to the scheme and wall model),
/// after `operators` (`[mps]` keys such as `scheme = "improved"`).
pub fn water_and_operators(operators: &str) -> String {
    format!(
        "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\ngravity = [0.0, -9.8, 0.0]\n[mps]\n\
         {operators}\ndensity_radius = 2.1\nsurface_threshold = 0.97\n\
         relaxation = 0.2\ncompressibility = 0.45e-9\n\
         collision = {{ distance = 0.5, restitution = 0.2 }}\n"
    )
}
