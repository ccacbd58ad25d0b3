//! Moving Particle Semi-implicit (MPS) simulation of incompressible free-surface flow: the
//! textbook 3D dam break in O(N), parallel, generic over precision and matrix format.
//!
//! - [`scene`]: parameters, lattice constants, the dam-break geometry.
//! - [`particles`], [`particle_set`]: structure-of-arrays storage with stable ids, and the
//!   neighbour grid the particles own.
//! - [`neighbours`]: cell grid with counting sort, the all-pairs baseline, the list type.
//! - [`stages`]: the steps of the algorithm, one per file.
//! - [`simulation`]: [`simulation::Simulation`] runs the stages for one time step.
//! - [`output`]: VTU / PVD / CSV / log / JSON summary, written atomically; [`checkpoint`]:
//!   the state a resumed run continues from, bit-identically.
//! - [`cli`]: the `mps` command line; [`bench`]: `mps bench`, the paper reproduced;
//!   [`plot`]: PNG charts of results.

pub mod bench;
pub mod checkpoint;
pub mod child;
pub mod cli;
pub mod csr;
pub mod error;
pub mod neighbours;
pub mod output;
pub mod particle_set;
pub mod particles;
pub mod plot;
pub mod results;
pub mod scene;
pub mod simulation;
pub mod stages;
pub mod timers;
pub mod validation;
pub mod weight;
