//! One MPS time step as a sequence of named stages, generic over the working precision `R`,
//! the matrix value type `T` (`T = R`, or f32 values with f64 vectors for mixed precision)
//! and the matrix format `F`.

use std::marker::PhantomData;

use mps_kernels::{
    Backend, BuildOptions, Format, Real, SolveOptions, SolverKind, SparseMatrix, Stored,
};
use serde::Serialize;

use crate::error::{Cause, SimulationError};
use crate::neighbours::SearchMethod;
use crate::particle_set::ParticleSet;
use crate::particles::Particles;
use crate::scene::{LatticeConstants, Parameters, Scene};
use crate::stages::diagnostics::{diagnostics, Diagnostics};
use crate::stages::pressure_system::LaplacianRows;
use crate::stages::{
    boundary, collision, gravity_viscosity, movement, number_density, pressure_gradient,
    pressure_solve, pressure_system, Coefficients,
};
use crate::timers::{Phase, PhaseTimes};

/// How the pressure system is solved.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    pub kind: SolverKind,
    pub options: SolveOptions,
}

/// What one step did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StepReport {
    pub step: usize,
    pub time: f64,
    pub cg_iterations: usize,
    pub residual: f64,
    pub unknowns: usize,
    /// Fluid and wall particles on the free surface (p = 0).
    pub surface: usize,
    /// Unknowns with no path to the free surface (diagonal doubled).
    pub isolated: usize,
    /// Particles that left the domain in this step.
    pub ghosts: usize,
    pub matrix_nnz: usize,
    pub matrix_bytes: usize,
    pub diagnostics: Diagnostics,
    pub times: PhaseTimes,
}

pub struct Simulation<R: Real, T: Stored<R>, F: Format> {
    parameters: Parameters,
    constants: LatticeConstants,
    coefficients: Coefficients<R>,
    set: ParticleSet<R>,
    backend: Backend,
    solver: SolverSettings,
    build_options: BuildOptions,
    acceleration: Vec<[R; 3]>,
    laplacian: LaplacianRows<R>,
    step: usize,
    time: f64,
    format: PhantomData<fn() -> (T, F)>,
}

impl<R: Real, T: Stored<R>, F: Format> Simulation<R, T, F> {
    /// A simulation with the O(N) cell-grid neighbour search.
    pub fn new(scene: &Scene, backend: Backend, solver: SolverSettings) -> Self {
        Self::with_search(scene, backend, solver, SearchMethod::CellGrid)
    }

    pub fn with_search(
        scene: &Scene,
        backend: Backend,
        solver: SolverSettings,
        search: SearchMethod,
    ) -> Self {
        Simulation {
            parameters: scene.parameters.clone(),
            constants: scene.constants,
            coefficients: Coefficients::new(&scene.parameters, &scene.constants),
            set: ParticleSet::new(scene, search),
            backend,
            solver,
            build_options: BuildOptions::for_backend::<R>(backend),
            acceleration: Vec::new(),
            laplacian: LaplacianRows::default(),
            step: 0,
            time: 0.0,
            format: PhantomData,
        }
    }

    pub fn particles(&self) -> &Particles<R> {
        &self.set.particles
    }

    pub fn particle_set(&self) -> &ParticleSet<R> {
        &self.set
    }

    /// Simulated time, accumulated `+= dt` as the textbook does.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps done so far.
    pub fn steps(&self) -> usize {
        self.step
    }

    pub fn dt(&self) -> f64 {
        self.parameters.dt
    }

    /// Changes the time step of the next steps (adaptive stepping).
    pub fn set_dt(&mut self, dt: f64) {
        if dt != self.parameters.dt {
            self.parameters.dt = dt;
            self.coefficients = Coefficients::new(&self.parameters, &self.constants);
        }
    }

    /// Continues from a checkpoint: the step count, the time, and the particles in their
    /// stored order, with the neighbour list rebuilt at the positions it was last built at
    /// (`built_at`), so that every later refresh decides, and every sum runs, exactly as in
    /// the run that wrote the checkpoint.
    pub fn restore(
        &mut self,
        step: usize,
        time: f64,
        particles: Particles<R>,
        built_at: Vec<[R; 3]>,
    ) {
        self.step = step;
        self.time = time;
        self.set.particles = particles;
        if built_at.len() == self.set.particles.len() {
            // The particles are in cell order of `built_at`, so the stable re-sort is the
            // identity and only the list is rebuilt.
            let ids = self.set.particles.id.clone();
            let current = std::mem::replace(&mut self.set.particles.position, built_at);
            self.set.neighbourhood.rebuild(&mut self.set.particles);
            self.set.particles.position = current;
            debug_assert_eq!(ids, self.set.particles.id);
        }
    }

    /// Advances one time step; on error the particles are left as they were when it happened.
    pub fn step(&mut self) -> Result<StepReport, SimulationError> {
        let step = self.step + 1;
        let c = self.coefficients;
        let p = &self.parameters;
        let mut times = PhaseTimes::default();
        let mut ghosts = 0;
        let fail = |phase, cause| SimulationError { step, phase, cause };

        // 1-3: gravity, viscosity, explicit move.
        if c.viscosity.is_some() {
            ghosts += times.measure(Phase::Neighbours, || self.set.refresh(p.laplacian_radius()));
        }
        times.measure(Phase::Other, || {
            let set = &mut self.set;
            gravity_viscosity::gravity_viscosity(
                &set.particles,
                set.neighbourhood.list(),
                &c,
                &mut self.acceleration,
            );
            movement::move_explicit(&mut set.particles, &self.acceleration, c.dt);
        });
        check_finite(&self.set.particles).map_err(|e| fail("explicit move", e))?;

        // 4: collisions, unless the scene has no collision model.
        if p.collision_ratio > 0.0 {
            ghosts += times.measure(Phase::Neighbours, || {
                self.set.refresh(p.collision_distance())
            });
            times.measure(Phase::Other, || {
                let set = &mut self.set;
                collision::collision(&mut set.particles, set.neighbourhood.list(), &c);
            });
            check_finite(&self.set.particles).map_err(|e| fail("collision", e))?;
        }

        // 5: pressure.
        ghosts += times.measure(Phase::Neighbours, || self.set.refresh(p.laplacian_radius()));
        let set = &mut self.set;
        times.measure(Phase::Other, || {
            let list = set
                .neighbourhood
                .list_for(&set.particles, p.density_radius());
            number_density::number_density(&mut set.particles, list, &c)
        });
        let list = set.neighbourhood.list();
        let (unknowns, isolated, matrix, b) = times.measure(Phase::Assembly, || {
            let unknowns = boundary::classify(&set.particles, &c);
            let rows = &mut self.laplacian;
            rows.rebuild(&set.particles, list, &unknowns, &c);
            let isolated = boundary::isolated(rows);
            let matrix = pressure_system::assemble::<R, T, F::Matrix<T>>(
                rows,
                &isolated,
                &self.build_options,
            );
            let b = pressure_system::source(&set.particles, &unknowns, &c);
            (unknowns, isolated.iter().filter(|&&x| x).count(), matrix, b)
        });
        let matrix = matrix.map_err(|e| fail("pressure matrix assembly", Cause::Assembly(e)))?;
        let stats = times
            .measure(Phase::Solve, || {
                pressure_solve::solve_pressure(
                    self.backend,
                    &matrix,
                    &b,
                    &mut set.particles,
                    &unknowns,
                    self.solver.kind,
                    &self.solver.options,
                )
            })
            .map_err(|e| fail("pressure solve", Cause::Solve(e)))?;

        // 6-7: pressure gradient and correction.
        times.measure(Phase::Other, || {
            pressure_gradient::pressure_gradient(
                &set.particles,
                set.neighbourhood
                    .list_for(&set.particles, p.density_radius()),
                &c,
                &mut self.acceleration,
            );
            movement::move_pressure(&mut set.particles, &self.acceleration, c.dt);
        });
        check_finite(&self.set.particles).map_err(|e| fail("pressure correction", e))?;

        ghosts += times.measure(Phase::Neighbours, || self.set.refresh(p.density_radius()));
        let diagnostics = times.measure(Phase::Other, || {
            diagnostics(&self.set.particles, self.set.neighbourhood.list(), &c, p.l0)
        });

        self.step = step;
        self.time += p.dt;
        Ok(StepReport {
            step,
            time: self.time,
            cg_iterations: stats.iterations,
            residual: stats.relative_residual,
            unknowns: unknowns.rows(),
            surface: unknowns.surface_count,
            isolated,
            ghosts,
            matrix_nnz: matrix.nnz(),
            matrix_bytes: matrix.memory().total(),
            diagnostics,
            times,
        })
    }
}

fn check_finite<R: Real>(particles: &Particles<R>) -> Result<(), Cause> {
    match movement::first_non_finite(particles) {
        Some((particle, quantity)) => Err(Cause::NonFinite { quantity, particle }),
        None => Ok(()),
    }
}
