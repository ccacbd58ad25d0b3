//! One MPS time step as a short sequence of named stages over a particle set, generic over
//! the working precision `R` only: the format-dependent assembly and solve sit behind
//! [`PressureSolver`], chosen at run time.

use mps_kernels::{Real, SolverKind, WholeSystem};
use serde::{Deserialize, Serialize};

use crate::decomposition::{
    transport, Decomposition, DecompositionState, RowDistribution, Transport,
};
use crate::error::{Cause, SimulationError};
use crate::neighbours::SearchMethod;
use crate::particle_set::ParticleSet;
use crate::particles::{ParticleType, Particles};
use crate::scene::{Aabb, LatticeConstants, Parameters, Scene};
use crate::scheme::{Gradient, Regularisation, Scheme, Source, Walls};
use crate::stages::aggregates::GeometricAggregates;
use crate::stages::corrective::Corrections;
use crate::stages::diagnostics::{diagnostics, Diagnostics};
use crate::stages::pairs::Pairs;
use crate::stages::pressure_gradient::carries_pressure;
use crate::stages::pressure_solve::{
    initial_guess, store_pressure, MatrixSize, PressureSolver, Solved,
};
use crate::stages::pressure_system::LaplacianRows;
use crate::stages::source::{density_rates, source};
use crate::stages::{
    boundary, collision, gravity_viscosity, movement, norm2, number_density, pressure_gradient,
    shifting, wall_pressure, Coefficients,
};
use crate::timers::{Phase, PhaseTimes};
use rayon::prelude::*;

/// What one step did.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    pub step: usize,
    pub time: f64,
    /// The step size this step used (s).
    pub dt: f64,
    pub cg_iterations: usize,
    pub residual: f64,
    /// Seconds of the preconditioner's setup, part of the solve phase.
    pub preconditioner_setup: f64,
    pub unknowns: usize,
    /// Fluid particles (those that left the domain not counted).
    pub fluid: usize,
    /// Neighbour pairs within the Laplacian radius, over every particle with neighbours.
    pub pairs: usize,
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

/// Per-step bookkeeping that the stages fill in.
struct StepProgress {
    step: usize,
    times: PhaseTimes,
    ghosts: usize,
}

impl StepProgress {
    fn fail(&self, phase: &'static str, cause: Cause) -> SimulationError {
        SimulationError {
            step: self.step,
            phase,
            cause,
        }
    }

    /// Fails the step if a stage left a non-finite position or velocity.
    fn check_finite<R: Real>(
        &self,
        phase: &'static str,
        particles: &Particles<R>,
    ) -> Result<(), SimulationError> {
        match movement::first_non_finite(particles) {
            Some((particle, quantity)) => {
                Err(self.fail(phase, Cause::NonFinite { quantity, particle }))
            }
            None => Ok(()),
        }
    }
}

pub struct Simulation<R: Real> {
    parameters: Parameters,
    constants: LatticeConstants,
    coefficients: Coefficients<R>,
    scheme: Scheme,
    domain: Aabb,
    set: ParticleSet<R>,
    pressure_solver: Box<dyn PressureSolver<R>>,
    /// Buffers of the stages, kept between steps.
    work: Workspace<R>,
    step: usize,
    time: f64,
}

/// What the stages compute and hand on within a step, kept between steps so that a step
/// allocates nothing once the buffers have grown.
#[derive(Default)]
struct Workspace<R> {
    acceleration: Vec<[R; 3]>,
    pairs: Pairs<R>,
    unknowns: boundary::Unknowns,
    /// The pressure of each surface particle.
    dirichlet: Vec<R>,
    laplacian: LaplacianRows<R>,
    rates: Vec<R>,
    b: Vec<R>,
    guess: Vec<R>,
    corrections: Corrections<R>,
    minimum: Vec<R>,
    aggregates: GeometricAggregates,
    /// Per particle, for the wall-pressure extrapolation.
    scratch: Vec<R>,
    shifts: Vec<[R; 3]>,
}

/// What the pressure stage hands on to the report.
struct PressureOutcome {
    setup: f64,
    fluid: usize,
    pairs: usize,
    iterations: usize,
    residual: f64,
    unknowns: usize,
    surface: usize,
    isolated: usize,
    nnz: usize,
    bytes: usize,
}

impl<R: Real> Simulation<R> {
    /// A simulation of `scene` whose pressure system is solved by `pressure_solver`, with
    /// neighbour lists of the Laplacian radius plus `skin` l0.
    pub fn new(
        scene: &Scene,
        search: SearchMethod,
        skin: f64,
        pressure_solver: Box<dyn PressureSolver<R>>,
    ) -> Self {
        let mut set = ParticleSet::new(scene, search, skin);
        if scene.scheme.source == Source::ErrorCompensating {
            let n0 = <R as Real>::from_f64(scene.constants.n0_density);
            set.particles.history = vec![[n0, R::zero()]; set.particles.len()];
        }
        Simulation {
            parameters: scene.parameters.clone(),
            constants: scene.constants,
            coefficients: Coefficients::new(&scene.parameters, &scene.constants),
            scheme: scene.scheme,
            domain: scene.domain,
            set,
            pressure_solver,
            work: Workspace::default(),
            step: 0,
            time: 0.0,
        }
    }

    /// Makes this simulation one rank's share of a run over the ranks of `transport`.
    /// Every rank builds the whole scene, then keeps its slab.
    pub fn distribute(&mut self, transport: Box<dyn Transport>) -> Result<(), String> {
        let domain = self.domain;
        self.set.distribute(&domain, transport)
    }

    /// Takes up a checkpoint's decomposition after [`Simulation::restore`] put its particles
    /// back (see [`Decomposition::restore`]).
    pub fn restore_decomposition(&mut self, state: DecompositionState) -> Result<(), String> {
        let set = &mut self.set;
        match &mut set.decomposition {
            Some(d) => d.restore(state, &set.particles),
            None => Err("this run is not distributed".into()),
        }
    }

    /// `(rank, ranks)`: `(0, 1)` in one process.
    pub fn ranks(&self) -> (usize, usize) {
        self.set
            .decomposition
            .as_ref()
            .map_or((0, 1), |d| (d.rank(), d.size()))
    }

    /// This rank's own particles (every particle in one process).
    pub fn own_particles(&self) -> std::borrow::Cow<'_, Particles<R>> {
        match &self.set.decomposition {
            None => std::borrow::Cow::Borrowed(&self.set.particles),
            Some(d) => std::borrow::Cow::Owned(d.own(&self.set.particles)),
        }
    }

    pub fn scheme(&self) -> &Scheme {
        &self.scheme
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

    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// `--format` name of the pressure matrix.
    pub fn format(&self) -> &'static str {
        self.pressure_solver.format()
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
        let mut progress = StepProgress {
            step: self.step + 1,
            times: PhaseTimes::default(),
            ghosts: 0,
        };
        self.explicit(&mut progress)?;
        self.collide(&mut progress)?;
        let pressure = self.pressure(&mut progress)?;
        self.correct(&mut progress)?;
        let diagnostics = self.diagnose(&mut progress);

        self.step = progress.step;
        self.time += self.parameters.dt;
        Ok(StepReport {
            step: self.step,
            time: self.time,
            dt: self.parameters.dt,
            cg_iterations: pressure.iterations,
            preconditioner_setup: pressure.setup,
            residual: pressure.residual,
            unknowns: pressure.unknowns,
            fluid: pressure.fluid,
            pairs: pressure.pairs,
            surface: pressure.surface,
            isolated: pressure.isolated,
            ghosts: progress.ghosts,
            matrix_nnz: pressure.nnz,
            matrix_bytes: pressure.bytes,
            diagnostics,
            times: progress.times,
        })
    }

    /// Makes the neighbour list cover `radius`, timed as neighbour search.
    fn refresh(&mut self, progress: &mut StepProgress, radius: f64) {
        let set = &mut self.set;
        progress.ghosts += progress
            .times
            .measure(Phase::Neighbours, || set.refresh(radius));
    }

    /// Steps 1-3: gravity, viscosity, explicit move.
    fn explicit(&mut self, progress: &mut StepProgress) -> Result<(), SimulationError> {
        let c = self.coefficients;
        if c.viscosity.is_some() {
            self.refresh(progress, self.parameters.laplacian_radius());
        }
        let (set, acceleration) = (&mut self.set, &mut self.work.acceleration);
        progress.times.measure(Phase::Other, || {
            let list = set.neighbourhood.list();
            gravity_viscosity::gravity_viscosity(&set.particles, list, &c, acceleration);
            movement::move_explicit(&mut set.particles, acceleration, c.dt);
        });
        self.sync_copies(progress);
        self.check_finite(progress, "explicit move")
    }

    /// Step 4: collisions, unless the scheme's model is the textbook's and the scene has none.
    fn collide(&mut self, progress: &mut StepProgress) -> Result<(), SimulationError> {
        let model = self.scheme.collision;
        let Some(reach) = collision::reach(model, &self.parameters) else {
            return Ok(());
        };
        let c = self.coefficients;
        self.refresh(progress, reach);
        let (set, after) = (&mut self.set, &mut self.work.acceleration);
        progress.times.measure(Phase::Other, || {
            collision::collision(
                &mut set.particles,
                set.neighbourhood.list(),
                &c,
                model,
                reach,
                after,
            )
        });
        self.sync_copies(progress);
        self.check_finite(progress, "collision")
    }

    /// Step 5: number density, the pressure system and its solve.
    fn pressure(
        &mut self,
        progress: &mut StepProgress,
    ) -> Result<PressureOutcome, SimulationError> {
        let c = self.coefficients;
        let scheme = self.scheme;
        self.refresh(progress, self.parameters.laplacian_radius());
        let (set, work) = (&mut self.set, &mut self.work);
        progress.times.measure(Phase::Neighbours, || {
            work.pairs.rebuild(&set.particles, &set.neighbourhood, &c)
        });
        progress.times.measure(Phase::Other, || {
            number_density::number_density(&mut set.particles, &work.pairs)
        });
        if let Some(d) = &set.decomposition {
            progress
                .times
                .measure(Phase::Exchange, || d.refresh_particles(&mut set.particles));
        }
        let solver = &mut self.pressure_solver;
        let (isolated, size) = progress.times.measure(Phase::Assembly, || {
            let particles = &set.particles;
            boundary::mark_surface(
                particles,
                &work.pairs,
                &c,
                &scheme,
                &mut work.unknowns,
                &mut work.dirichlet,
            );
            let copies = set.decomposition.as_ref().map_or(&[][..], |d| d.copies());
            if let Some(d) = &set.decomposition {
                share_surface(d, &particles.id, &mut work.unknowns, &mut work.dirichlet);
            }
            boundary::number_unknowns(particles, &work.pairs, &scheme, &mut work.unknowns, copies);
            let rows = &mut work.laplacian;
            rows.rebuild(
                particles,
                &work.pairs,
                &work.unknowns,
                &work.dirichlet,
                &c,
                &scheme,
            );
            if let Some(d) = &set.decomposition {
                let (ids, row_of) = (&particles.id, &work.unknowns.row_of);
                rows.reach_across(|reached| share_reach(d, ids, row_of, reached));
                let mut diagonal: Vec<R> = (0..rows.len()).map(|r| rows.diagonal(r)).collect();
                d.refresh_rows(ids, row_of, &mut diagonal, |local, owner| *local = owner);
                rows.adopt_diagonals(work.unknowns.owned_rows..rows.len(), &diagonal);
            }
            let size = solver.assemble(rows);
            if scheme.source == Source::ErrorCompensating {
                density_rates(particles, &work.pairs, &c, &scheme, &mut work.rates);
            }
            source(
                particles,
                &work.pairs,
                &work.unknowns,
                rows,
                &c,
                &scheme,
                &work.rates,
                &mut work.b,
            );
            let owned = &rows.isolated()[..work.unknowns.owned_rows];
            (owned.iter().filter(|&&x| x).count(), size)
        });
        let size = size.map_err(|e| progress.fail("pressure matrix assembly", Cause::Assembly(e)));
        let size = agree(
            set.decomposition.as_ref(),
            "pressure matrix assembly",
            progress.step,
            size,
        )?;
        let floor = <R as Real>::from_f64(
            scheme
                .negative_pressure
                .floor(self.parameters.layer_pressure()),
        );
        let (domain, l0) = (self.domain, self.parameters.l0);
        let solved = progress
            .times
            .measure(Phase::Solve, || {
                initial_guess(&set.particles, &work.unknowns, &mut work.guess);
                let aggregates: &[u32] = if solver.solver() == SolverKind::Mgcg {
                    work.aggregates
                        .rebuild(&set.particles, &work.unknowns, &domain, l0)
                } else {
                    &[]
                };
                let solved = match &set.decomposition {
                    None => solver.solve(&work.b, &mut work.guess, aggregates, &WholeSystem)?,
                    Some(d) => {
                        let rows = RowDistribution {
                            decomposition: d,
                            ids: &set.particles.id,
                            row_of: &work.unknowns.row_of,
                            owned_rows: work.unknowns.owned_rows,
                            interior_rows: work.unknowns.interior_rows,
                        };
                        solver.solve(&work.b, &mut work.guess, aggregates, &rows)?
                    }
                };
                store_pressure(
                    &mut set.particles,
                    &work.unknowns,
                    &work.dirichlet,
                    &work.guess,
                    floor,
                );
                Ok(solved)
            })
            .map_err(|e| progress.fail("pressure solve", Cause::Solve(e)));
        let solved = agree(
            set.decomposition.as_ref(),
            "pressure solve",
            progress.step,
            solved,
        )?;
        progress.times.measure(Phase::Other, || {
            if scheme.walls == Walls::Hydrostatic {
                wall_pressure::extrapolate_wall_pressure(
                    &mut set.particles,
                    &work.pairs,
                    &c,
                    floor,
                    &mut work.scratch,
                );
            }
            if scheme.source == Source::ErrorCompensating {
                let p = &mut set.particles;
                for ((h, &n), &rate) in p.history.iter_mut().zip(&p.number_density).zip(&work.rates)
                {
                    *h = [n, rate];
                }
            }
        });
        self.sync_copies(progress);
        if let Some(d) = &self.set.decomposition {
            return Ok(self.distributed_outcome(d, &solved, isolated, size));
        }
        let (set, work) = (&self.set, &self.work);
        let particles = &set.particles;
        Ok(PressureOutcome {
            fluid: particles
                .kind
                .par_iter()
                .filter(|&&k| k == ParticleType::Fluid)
                .count(),
            pairs: work.pairs.laplacian_pairs(),
            setup: solved.setup_seconds,
            iterations: solved.stats.iterations,
            residual: solved.stats.relative_residual,
            unknowns: work.unknowns.rows(),
            surface: work.unknowns.surface_count,
            isolated,
            nnz: size.nnz,
            bytes: size.bytes,
        })
    }

    /// Steps 6-7: pressure gradient, correction, and the optional shifting.
    fn correct(&mut self, progress: &mut StepProgress) -> Result<(), SimulationError> {
        let c = self.coefficients;
        let scheme = self.scheme;
        let (set, work) = (&mut self.set, &mut self.work);
        let cmps = scheme.gradient == Gradient::Cmps;
        progress.times.measure(Phase::Other, || {
            if scheme.gradient == Gradient::Corrected {
                work.corrections
                    .rebuild(&set.particles, &work.pairs, &c, |k| {
                        carries_pressure(&scheme, k)
                    });
            }
            if cmps {
                pressure_gradient::minimum_pressures(
                    &set.particles,
                    &work.pairs,
                    &scheme,
                    &mut work.minimum,
                );
            }
        });
        if let Some(d) = set.decomposition.as_ref().filter(|_| cmps) {
            // A copy at the halo's edge misses some of its neighbours: its owner's minimum.
            progress.times.measure(Phase::Exchange, || {
                d.refresh(&set.particles.id, &mut work.minimum)
            });
        }
        progress.times.measure(Phase::Other, || {
            pressure_gradient::pressure_gradient(
                &set.particles,
                &work.pairs,
                &c,
                &scheme,
                &work.corrections,
                &work.minimum,
                &mut work.acceleration,
            );
            movement::move_pressure(&mut set.particles, &work.acceleration, c.dt);
        });
        if scheme.regularisation == Regularisation::Shifting {
            self.sync_copies(progress);
            let (set, work) = (&mut self.set, &mut self.work);
            progress.times.measure(Phase::Other, || {
                shifting::shift(
                    &mut set.particles,
                    &work.pairs,
                    &work.unknowns,
                    &c,
                    &mut work.shifts,
                )
            });
        }
        self.sync_copies(progress);
        self.check_finite(progress, "pressure correction")
    }

    /// The per-step figures of the flow for the log.
    fn diagnose(&mut self, progress: &mut StepProgress) -> Diagnostics {
        self.refresh(progress, self.parameters.density_radius());
        let c = self.coefficients;
        let (set, l0) = (&self.set, self.parameters.l0);
        let local = progress.times.measure(Phase::Other, || {
            diagnostics(&set.particles, set.neighbourhood.list(), &c, l0)
        });
        let Some(d) = &set.decomposition else {
            return local;
        };
        // Maxima do not mind copies (they hold their owners' values); the energy does.
        let copies = d.copies();
        let speed2: f64 = (0..set.particles.len())
            .filter(|&i| !copies[i] && set.particles.kind[i] == ParticleType::Fluid)
            .map(|i| norm2(&set.particles.velocity[i]).as_f64())
            .sum();
        let t = d.transport();
        let mass = c.density.as_f64() * l0.powi(3);
        Diagnostics {
            max_speed: t.max(local.max_speed),
            front_x: t.max(local.front_x),
            back_height: t.max(local.back_height),
            kinetic_energy: 0.5 * mass * transport::sum(t, speed2),
            max_pressure: t.max(local.max_pressure),
        }
    }

    /// Fails the step on every rank if a stage left a non-finite value on any.
    fn check_finite(
        &self,
        progress: &StepProgress,
        phase: &'static str,
    ) -> Result<(), SimulationError> {
        let local = progress.check_finite(phase, &self.set.particles);
        agree(self.set.decomposition.as_ref(), phase, progress.step, local)
    }

    /// Overwrites the copies with their owners' particles (nothing in one process).
    fn sync_copies(&mut self, progress: &mut StepProgress) {
        let set = &mut self.set;
        if let Some(d) = &set.decomposition {
            progress
                .times
                .measure(Phase::Exchange, || d.refresh_particles(&mut set.particles));
        }
    }

    /// The pressure stage's figures summed over the ranks, each rank counting its own
    /// particles and rows.
    fn distributed_outcome(
        &self,
        d: &Decomposition,
        solved: &Solved,
        isolated: usize,
        size: MatrixSize,
    ) -> PressureOutcome {
        let (set, work) = (&self.set, &self.work);
        let copies = d.copies();
        let own = |i: usize| !copies[i];
        let p = &set.particles;
        let owned_rows = work.unknowns.owned_rows;
        let mut figures = [
            (0..p.len())
                .filter(|&i| own(i) && p.kind[i] == ParticleType::Fluid)
                .count() as f64,
            (0..p.len())
                .filter(|&i| own(i) && set.neighbourhood.has_row(i))
                .map(|i| work.pairs.laplacian(i).len())
                .sum::<usize>() as f64,
            owned_rows as f64,
            (0..p.len())
                .filter(|&i| own(i) && work.unknowns.surface[i])
                .count() as f64,
            isolated as f64,
            (0..owned_rows)
                .map(|r| 1 + work.laplacian.row(r).len())
                .sum::<usize>() as f64,
            size.bytes as f64,
        ];
        d.transport().sum(&mut figures);
        let [fluid, pairs, unknowns, surface, isolated, nnz, bytes] = figures.map(|x| x as usize);
        PressureOutcome {
            setup: solved.setup_seconds,
            fluid,
            pairs,
            iterations: solved.stats.iterations,
            residual: solved.stats.relative_residual,
            unknowns,
            surface,
            isolated,
            nnz,
            bytes,
        }
    }
}

/// Gives every copy its owner's surface flag and surface pressure, which depend on
/// neighbours a copy at the halo's edge lacks.
fn share_surface<R: Real>(
    d: &Decomposition,
    ids: &[u32],
    unknowns: &mut boundary::Unknowns,
    dirichlet: &mut [R],
) {
    let surface = &mut unknowns.surface;
    let flag = |s: bool| if s { R::one() } else { R::zero() };
    let incoming = d.send_values(ids, |i| Some([flag(surface[i]), dirichlet[i]]));
    d.receive_values(&incoming, |k, [on, value]: [R; 2]| {
        surface[k] = on != R::zero();
        dirichlet[k] = value;
    });
}

/// One round of [`LaplacianRows::reach_across`]: the owners' reached flags merged into the
/// copies' rows; whether any rank reached a new row.
fn share_reach(d: &Decomposition, ids: &[u32], row_of: &[u32], reached: &mut [bool]) -> bool {
    let mut flags: Vec<u8> = reached.iter().map(|&r| u8::from(r)).collect();
    d.refresh_rows(ids, row_of, &mut flags, |local, owner| *local |= owner);
    let mut changed = false;
    for (r, &f) in reached.iter_mut().zip(&flags) {
        if f != 0 && !*r {
            *r = true;
            changed = true;
        }
    }
    transport::any(d.transport(), changed)
}

/// `local` on this rank, agreed among the ranks: if any rank failed, every rank fails
/// here (the first failing rank named on the others), so none waits for a rank that
/// has stopped. One process: `local` itself.
fn agree<T>(
    decomposition: Option<&Decomposition>,
    phase: &'static str,
    step: usize,
    local: Result<T, SimulationError>,
) -> Result<T, SimulationError> {
    let Some(d) = decomposition else {
        return local;
    };
    let t = d.transport();
    // The lowest failing rank, as the largest of `size - rank`.
    let mine = if local.is_err() {
        (d.size() - d.rank()) as f64
    } else {
        0.0
    };
    let failed = t.max(mine);
    match local {
        Err(e) => Err(e),
        Ok(_) if failed > 0.0 => Err(SimulationError {
            step,
            phase,
            cause: Cause::OtherRank {
                rank: Some(d.size() - failed as usize),
            },
        }),
        ok => ok,
    }
}
