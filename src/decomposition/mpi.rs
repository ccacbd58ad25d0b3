//! [`Transport`] over MPI (rsmpi). MPI is initialised with `MPI_THREAD_SERIALIZED`: the
//! collectives are called from whichever thread of the run's pool is stepping, never from
//! two at once.

use std::cell::Cell;

use mpi::datatype::PartitionMut;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Threading;

use super::transport::{Traffic, Transport};

/// The world communicator of this process, holding MPI open while it lives.
pub struct MpiTransport {
    world: SimpleCommunicator,
    traffic: Cell<Traffic>,
    /// Dropped last: finalises MPI.
    _universe: Universe,
}

// SAFETY: MPI runs with MPI_THREAD_SERIALIZED, and the transport is used by one thread at a
// time (it is owned by the simulation, which steps on one thread of the pool at a time).
unsafe impl Send for MpiTransport {}

impl MpiTransport {
    /// Initialises MPI (once per process): under `mpirun` the ranks of the job, otherwise
    /// a world of one.
    pub fn init() -> Result<Self, String> {
        let (universe, threading) = mpi::initialize_with_threading(Threading::Serialized)
            .ok_or("MPI is already initialised in this process")?;
        if threading < Threading::Serialized {
            return Err(format!(
                "the MPI library offers only {threading:?} threading; MPI_THREAD_SERIALIZED is needed"
            ));
        }
        Ok(MpiTransport {
            world: universe.world(),
            traffic: Cell::new(Traffic::default()),
            _universe: universe,
        })
    }

    fn count(&self, f: impl FnOnce(&mut Traffic)) {
        let mut t = self.traffic.get();
        f(&mut t);
        self.traffic.set(t);
    }
}

/// The tag of [`Transport::exchange_around`]'s messages (each exchange completes before the
/// next, and MPI keeps their order between two ranks).
const TAG: mpi::Tag = 17;

fn displacements(counts: &[i32]) -> Vec<i32> {
    counts
        .iter()
        .scan(0, |at, &c| {
            let d = *at;
            *at += c;
            Some(d)
        })
        .collect()
}

impl Transport for MpiTransport {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn sum(&self, values: &mut [f64]) {
        self.count(|t| t.reductions += 1);
        let size = self.size();
        let mut all = vec![0.0; values.len() * size];
        self.world.all_gather_into(&values[..], &mut all[..]);
        values.fill(0.0);
        for part in all.chunks_exact(values.len().max(1)).take(size) {
            for (v, x) in values.iter_mut().zip(part) {
                *v += x;
            }
        }
    }

    fn max(&self, value: f64) -> f64 {
        self.count(|t| t.reductions += 1);
        let mut out = value;
        self.world
            .all_reduce_into(&value, &mut out, mpi::collective::SystemOperation::max());
        out
    }

    fn exchange(&self, outgoing: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        self.exchange_around(outgoing, &mut || {})
    }

    /// The counts go first (one all-to-all); then each non-empty message travels by a
    /// nonblocking send to its rank alone, and `work` runs until they have arrived.
    fn exchange_around(&self, outgoing: Vec<Vec<u8>>, work: &mut dyn FnMut()) -> Vec<Vec<u8>> {
        let me = self.rank();
        let send_counts: Vec<i32> = outgoing.iter().map(|b| b.len() as i32).collect();
        self.count(|t| {
            for (q, b) in outgoing.iter().enumerate() {
                if !b.is_empty() && q != me {
                    t.messages += 1;
                    t.bytes += b.len() as u64;
                }
            }
        });
        let mut recv_counts = vec![0i32; self.size()];
        self.world
            .all_to_all_into(&send_counts[..], &mut recv_counts[..]);
        let mut incoming: Vec<Vec<u8>> =
            recv_counts.iter().map(|&c| vec![0u8; c as usize]).collect();
        incoming[me].clone_from(&outgoing[me]);
        mpi::request::scope(|scope| {
            let mut requests = Vec::new();
            for (q, buf) in incoming.iter_mut().enumerate() {
                if q != me && !buf.is_empty() {
                    let from = self.world.process_at_rank(q as i32);
                    requests.push(from.immediate_receive_into_with_tag(scope, &mut buf[..], TAG));
                }
            }
            for (q, buf) in outgoing.iter().enumerate() {
                if q != me && !buf.is_empty() {
                    let to = self.world.process_at_rank(q as i32);
                    requests.push(to.immediate_send_with_tag(scope, &buf[..], TAG));
                }
            }
            work();
            for request in requests {
                request.wait();
            }
        });
        incoming
    }

    fn gather(&self, bytes: Vec<u8>) -> Option<Vec<Vec<u8>>> {
        let root = self.world.process_at_rank(0);
        let count = bytes.len() as i32;
        if self.rank() != 0 {
            root.gather_into(&count);
            root.gather_varcount_into(&bytes[..]);
            return None;
        }
        let mut counts = vec![0i32; self.size()];
        root.gather_into_root(&count, &mut counts[..]);
        let displs = displacements(&counts);
        let mut all = vec![0u8; counts.iter().sum::<i32>() as usize];
        {
            let mut into = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
            root.gather_varcount_into_root(&bytes[..], &mut into);
        }
        Some(
            counts
                .iter()
                .zip(&displs)
                .map(|(&c, &d)| all[d as usize..(d + c) as usize].to_vec())
                .collect(),
        )
    }

    fn traffic(&self) -> Traffic {
        self.traffic.get()
    }
}
