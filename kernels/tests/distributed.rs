//! CG and the distributed multigrid over several processes, played by threads that share
//! memory behind the `Distribution` trait: a water-block matrix is cut into slabs along x,
//! each "process" holds its rows and copies of the rows they couple to, and every process
//! must reach the one-process solution. Through the distributed path, one process must give
//! the one-process multigrid's bits.

use std::sync::{Barrier, Mutex};

use mps_kernels::formats::Sell;
use mps_kernels::formats::{Format, SparseMatrix};
use mps_kernels::synthetic::{block_aggregates, SyntheticMatrix as TestMatrix};
use mps_kernels::{
    Backend, BuildOptions, Distribution, MultigridOptions, Setup, SetupError, SolveError,
    SolveOptions, SolverKind, SolverWorkspace, WholeSystem,
};

type Matrix = <Sell as Format>::Matrix<f64>;

/// What the threads share: one slot each, and a barrier between writing and reading.
struct Shared {
    barrier: Barrier,
    slots: Mutex<Vec<Vec<u8>>>,
}

/// One process's rows: own rows first (global ids ascending), then its copies.
struct Process {
    global: Vec<usize>,
    owned: usize,
    /// The leading own rows that couple to no copy (their product overlaps the exchange).
    interior: usize,
    /// For each copy: its owner and its row there.
    copy_of: Vec<(usize, usize)>,
}

struct Threads<'a> {
    me: usize,
    process: &'a Process,
    shared: &'a Shared,
}

impl Threads<'_> {
    /// Every process's `bytes`, in process order.
    fn exchange(&self, bytes: &[u8]) -> Vec<Vec<u8>> {
        self.shared.slots.lock().unwrap()[self.me] = bytes.to_vec();
        self.shared.barrier.wait();
        let all = self.shared.slots.lock().unwrap().clone();
        self.shared.barrier.wait();
        all
    }

    fn refresh<T: bytemuck::Pod>(&self, v: &mut [T]) {
        let own = self.exchange(bytemuck::cast_slice(&v[..self.process.owned]));
        let size = std::mem::size_of::<T>();
        for (k, &(owner, row)) in self.process.copy_of.iter().enumerate() {
            let bytes = &own[owner][row * size..(row + 1) * size];
            v[self.process.owned + k] = bytemuck::pod_read_unaligned(bytes);
        }
    }
}

impl Distribution for Threads<'_> {
    fn owned_rows(&self, _rows: usize) -> usize {
        self.process.owned
    }

    fn interior_rows(&self) -> usize {
        self.process.interior
    }

    fn process(&self) -> usize {
        self.me
    }

    fn sum(&self, local: f64) -> f64 {
        let all = self.exchange(&local.to_le_bytes());
        all.iter()
            .map(|b| f64::from_le_bytes(b[..8].try_into().unwrap()))
            .sum()
    }

    fn refresh_halo_4(&self, v: &mut [u32], during: &mut dyn FnMut(&[u32])) {
        during(v);
        self.refresh(v);
    }

    fn refresh_halo_8(&self, v: &mut [u64], during: &mut dyn FnMut(&[u64])) {
        during(v);
        self.refresh(v);
    }

    fn all_gather(&self, local: &[u8]) -> Vec<u8> {
        self.exchange(local).concat()
    }
}

/// Slabs of `processes` along x (the splash rows, without a cell, on process 0): each
/// process's own rows and the copies its rows couple to.
fn cut(m: &TestMatrix, cells: &[Option<[u32; 3]>], processes: usize) -> Vec<Process> {
    let nx = cells.iter().flatten().map(|c| c[0] + 1).max().unwrap() as usize;
    let owner_of = |i: usize| cells[i].map_or(0, |c| c[0] as usize * processes / nx);
    let mut local_of = vec![0; m.rows()];
    let mut processes: Vec<Process> = (0..processes)
        .map(|p| {
            let global: Vec<usize> = (0..m.rows()).filter(|&i| owner_of(i) == p).collect();
            for (k, &i) in global.iter().enumerate() {
                local_of[i] = k;
            }
            Process {
                owned: global.len(),
                interior: 0,
                global,
                copy_of: Vec::new(),
            }
        })
        .collect();
    for (p, process) in processes.iter_mut().enumerate() {
        let mut copies: Vec<usize> = process.global[..process.owned]
            .iter()
            .flat_map(|&i| m.row(i).iter().map(|&(c, _)| c as usize))
            .filter(|&j| owner_of(j) != p)
            .collect();
        copies.sort_unstable();
        copies.dedup();
        process.copy_of = copies.iter().map(|&j| (owner_of(j), local_of[j])).collect();
        process.interior = process.global[..process.owned]
            .iter()
            .take_while(|&&i| m.row(i).iter().all(|&(c, _)| owner_of(c as usize) == p))
            .count();
        process.global.extend(copies);
    }
    processes
}

/// A process's local matrix: its own rows whole; its copies' rows with the owner's
/// diagonal and the couplings to rows this process holds.
fn local_matrix(m: &TestMatrix, process: &Process) -> TestMatrix {
    let mut local = vec![u32::MAX; m.rows()];
    for (k, &i) in process.global.iter().enumerate() {
        local[i] = k as u32;
    }
    let mut matrix = TestMatrix {
        name: "slab",
        diagonal: Vec::new(),
        offsets: vec![0],
        entries: Vec::new(),
    };
    for &i in &process.global {
        matrix.diagonal.push(m.diagonal[i]);
        let row = m
            .row(i)
            .iter()
            .filter(|&&(c, _)| local[c as usize] != u32::MAX);
        matrix
            .entries
            .extend(row.map(|&(c, v)| (local[c as usize], v)));
        matrix.offsets.push(matrix.entries.len());
    }
    matrix
}

struct Solution {
    x: Vec<f64>,
    iterations: usize,
}

const TOLERANCE: f64 = 1e-10;

fn options() -> SolveOptions {
    SolveOptions {
        tolerance: TOLERANCE,
        ..SolveOptions::default()
    }
}

fn build(m: &TestMatrix) -> Matrix {
    m.assemble(&BuildOptions::for_backend::<f64>(Backend::detect()))
        .unwrap()
}

fn one_process(m: &TestMatrix, aggregates: &[u32], b: &[f64]) -> Solution {
    let a = build(m);
    let mut x = vec![0.0; m.rows()];
    let mut workspace = SolverWorkspace::<f64, f32>::new(MultigridOptions::default());
    let setup = Setup::Aggregates(aggregates);
    let (kind, backend) = (SolverKind::Mgcg, Backend::detect());
    workspace.prepare(kind, setup, &a, &WholeSystem).unwrap();
    let stats = workspace
        .solve(kind, backend, &a, b, &mut x, &WholeSystem, &options())
        .unwrap();
    Solution {
        x,
        iterations: stats.iterations,
    }
}

/// What each process's solve returned: its rows' solution and iterations, or its error.
type Outcome = Result<(Vec<f64>, usize), SolveError>;

/// Every process sets up and solves its rows on its own thread. `spoil` makes one process's
/// first row non-positive-definite, as a broken assembly on one rank would.
fn solve_on_threads(
    m: &TestMatrix,
    cells: &[Option<[u32; 3]>],
    processes: &[Process],
    b: &[f64],
    spoil: Option<usize>,
) -> Vec<Outcome> {
    let p = processes.len();
    let aggregates = block_aggregates(cells, 2);
    let shared = Shared {
        barrier: Barrier::new(p),
        slots: Mutex::new(vec![Vec::new(); p]),
    };
    std::thread::scope(|scope| {
        let handles: Vec<_> = processes
            .iter()
            .enumerate()
            .map(|(me, process)| {
                let (shared, aggregates) = (&shared, &aggregates);
                scope.spawn(move || -> Outcome {
                    let distribution = Threads {
                        me,
                        process,
                        shared,
                    };
                    let mut local = local_matrix(m, process);
                    if spoil == Some(me) {
                        local.diagonal[0] = -1.0;
                    }
                    let a = build(&local);
                    let ids: Vec<u32> = process.global.iter().map(|&i| aggregates[i]).collect();
                    let b: Vec<f64> = process.global.iter().map(|&i| b[i]).collect();
                    let mut x = vec![0.0; a.rows()];
                    let mut workspace =
                        SolverWorkspace::<f64, f32>::new(MultigridOptions::default());
                    let (kind, backend) = (SolverKind::Mgcg, Backend::detect());
                    workspace.prepare(kind, Setup::Aggregates(&ids), &a, &distribution)?;
                    let stats = workspace.solve(
                        kind,
                        backend,
                        &a,
                        &b,
                        &mut x,
                        &distribution,
                        &options(),
                    )?;
                    Ok((x, stats.iterations))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The solution over `p` processes, put back in global order.
fn over_processes(m: &TestMatrix, cells: &[Option<[u32; 3]>], p: usize, b: &[f64]) -> Solution {
    let processes = cut(m, cells, p);
    let results: Vec<(Vec<f64>, usize)> = solve_on_threads(m, cells, &processes, b, None)
        .into_iter()
        .map(Result::unwrap)
        .collect();
    let mut x = vec![f64::NAN; m.rows()];
    for (process, (local, _)) in processes.iter().zip(&results) {
        for (k, &i) in process.global[..process.owned].iter().enumerate() {
            x[i] = local[k];
        }
    }
    let iterations = results[0].1;
    assert!(
        results.iter().all(|r| r.1 == iterations),
        "processes disagree"
    );
    Solution { x, iterations }
}

fn water() -> (TestMatrix, Vec<Option<[u32; 3]>>, Vec<f64>) {
    let (m, cells) = TestMatrix::water_block(18, 12, 11, 5);
    let b = (0..m.rows()).map(|i| 1.0 + (i % 7) as f64 * 0.1).collect();
    (m, cells, b)
}

#[test]
fn one_process_through_the_distributed_path_gives_the_multigrids_bits() {
    let (m, cells, b) = water();
    let whole = one_process(&m, &block_aggregates(&cells, 2), &b);
    let one = over_processes(&m, &cells, 1, &b);
    assert_eq!(one.iterations, whole.iterations);
    assert_eq!(one.x, whole.x);
}

#[test]
fn two_and_three_processes_reach_the_one_process_solution() {
    let (m, cells, b) = water();
    let whole = one_process(&m, &block_aggregates(&cells, 2), &b);
    let norm = whole.x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut iterations = vec![("1", whole.iterations)];
    for p in [2, 3] {
        let split = over_processes(&m, &cells, p, &b);
        let diff = split
            .x
            .iter()
            .zip(&whole.x)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        // Both meet ||b - A x|| <= 1e-10 ||b||; the condition number of this block is
        // far below 1e4, so the solutions agree to 1e-6.
        assert!(
            diff <= 1e-6 * norm,
            "{p} processes: error {:.2e}",
            diff / norm
        );
        iterations.push((if p == 2 { "2" } else { "3" }, split.iterations));
    }
    insta::assert_debug_snapshot!(iterations);
}

#[test]
fn a_setup_that_fails_on_one_process_fails_on_every_process() {
    let (m, cells, b) = water();
    let processes = cut(&m, &cells, 3);
    let outcomes = solve_on_threads(&m, &cells, &processes, &b, Some(1));
    let errors: Vec<SolveError> = outcomes.into_iter().map(|o| o.unwrap_err()).collect();
    assert!(matches!(
        errors[1],
        SolveError::Setup(SetupError::NotPositiveDefinite { level: 0, row: 0 })
    ));
    assert_eq!(errors[0], SolveError::OtherProcess);
    assert_eq!(errors[2], SolveError::OtherProcess);
}
