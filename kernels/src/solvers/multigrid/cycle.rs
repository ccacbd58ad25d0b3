//! The cycle: l1-Jacobi smoothing around a coarse correction, recursively; below the first
//! coarse level the coarse problem is solved by a K-cycle (Notay & Vassilevski, "Recursive
//! Krylov-based multigrid cycles", NLAA 15, 2008): two steps of flexible CG preconditioned by
//! the cycle of that level, the second skipped when the first already reduced the residual
//! by `K_CYCLE_TOLERANCE`. This is what makes unsmoothed aggregation scale: a V-cycle of it
//! loses accuracy with every level, the Krylov steps restore the coarse problem's energy.

use rayon::prelude::*;

use super::aggregation::{Aggregates, NO_AGGREGATE};
use super::{Cycle, Multigrid};
use crate::backend::Backend;
use crate::chunks::CHUNK;
use crate::grow::Grow;
use crate::real::{Native, Real};
use crate::vector;

/// Notay's t: skip the second Krylov step when `||r1|| <= t ||r0||`.
const K_CYCLE_TOLERANCE: f64 = 0.25;

/// One level's vectors for a cycle, kept between applications.
#[derive(Debug, Default)]
pub(crate) struct Work<H> {
    pub(crate) b: Vec<H>,
    pub(crate) x: Vec<H>,
    r: Vec<H>,
    c1: Vec<H>,
    v1: Vec<H>,
    c2: Vec<H>,
    v2: Vec<H>,
    t: Vec<H>,
}

impl<H: Real> Work<H> {
    /// `krylov`: the level runs a K-cycle and needs its vectors.
    pub(crate) fn resize(&mut self, rows: usize, krylov: bool) {
        for v in [&mut self.b, &mut self.x, &mut self.r] {
            v.grow_to(rows, H::zero());
        }
        let k = if krylov { rows } else { 0 };
        for v in [
            &mut self.c1,
            &mut self.v1,
            &mut self.c2,
            &mut self.v2,
            &mut self.t,
        ] {
            v.grow_to(k, H::zero());
        }
    }

    /// The fine level's cycle, `x = B b`.
    pub(crate) fn top(&mut self) -> (&mut [H], &mut [H], &mut [H]) {
        (&mut self.b, &mut self.x, &mut self.r)
    }
}

impl<H: Native> Multigrid<H> {
    /// `x = B_l b` from `x = 0`: pre-smoothing, coarse correction, post-smoothing (the same
    /// diagonal smoother both times, so the cycle is symmetric). `r` is scratch, `below` holds
    /// the coarser levels' vectors.
    pub(super) fn cycle(
        &self,
        backend: Backend,
        l: usize,
        b: &[H],
        x: &mut [H],
        r: &mut [H],
        below: &mut [Work<H>],
    ) {
        let level = &self.levels[l];
        let last = l + 1 == self.depth;
        if last && self.direct {
            self.cholesky.solve(b, x);
            return;
        }
        vector::mul_dot(backend, &level.smoother, b, x);
        if let Some((next, rest)) = below.split_first_mut().filter(|_| !last) {
            level.a.spmv(backend, x, r);
            vector::xpay(backend, b, -H::one(), r);
            restrict(&level.aggregates, 0, r, &mut next.b);
            let coarsest = l + 2 == self.depth;
            if coarsest || self.options.cycle == Cycle::V {
                let Work { b, x, r, .. } = next;
                self.cycle(backend, l + 1, b, x, r, rest);
            } else {
                self.k_cycle(backend, l + 1, next, rest);
            }
            prolong(&level.aggregates, &next.x, x);
        }
        level.a.spmv(backend, x, r);
        vector::jacobi_correct(backend, &level.smoother, b, r, x);
    }

    /// `w.x ~ A_l^-1 w.b` by two flexible CG steps preconditioned by [`Multigrid::cycle`].
    pub(super) fn k_cycle(
        &self,
        backend: Backend,
        l: usize,
        w: &mut Work<H>,
        below: &mut [Work<H>],
    ) {
        let Work {
            b,
            x,
            r,
            c1,
            v1,
            c2,
            v2,
            t,
        } = w;
        let a = &self.levels[l].a;
        self.cycle(backend, l, b, c1, r, below);
        a.spmv(backend, c1, v1);
        let rho1 = vector::dot(backend, c1, v1);
        let alpha1 = vector::dot(backend, c1, b);
        x.copy_from_slice(c1);
        // rho1 <= 0 only from round-off on a (near-)singular coarse matrix: keep c1.
        if !positive(rho1) {
            return;
        }
        let s1 = alpha1 / rho1;
        t.copy_from_slice(b);
        vector::axpy(backend, -s1, v1, t);
        let tolerance = H::from_f64(K_CYCLE_TOLERANCE * K_CYCLE_TOLERANCE);
        if vector::dot(backend, t, t) <= tolerance * vector::dot(backend, b, b) {
            vector::scale(backend, s1, x);
            return;
        }
        self.cycle(backend, l, t, c2, r, below);
        a.spmv(backend, c2, v2);
        let gamma = vector::dot(backend, c2, v1);
        let beta = vector::dot(backend, c2, v2);
        let alpha2 = vector::dot(backend, c2, t);
        let rho2 = beta - gamma * gamma / rho1;
        if !positive(rho2) {
            vector::scale(backend, s1, x);
            return;
        }
        let s2 = alpha2 / rho2;
        vector::scale(backend, s1 - gamma * s2 / rho1, x);
        vector::axpy(backend, s2, c2, x);
    }
}

/// False for zero, negative and NaN.
fn positive<H: Real>(v: H) -> bool {
    v > H::zero()
}

/// `coarse[I - first] = sum of r over the rows of aggregate I` (`P^T r`) for the aggregates
/// from `first` on.
pub(super) fn restrict<H: Real>(aggregates: &Aggregates, first: usize, r: &[H], coarse: &mut [H]) {
    coarse
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(chunk, out)| {
            for (k, o) in out.iter_mut().enumerate() {
                let members = aggregates.members(first + chunk * CHUNK + k);
                *o = members.iter().map(|&i| r[i as usize]).sum();
            }
        });
}

/// `x += P coarse`: each row receives its aggregate's value.
pub(super) fn prolong<H: Real>(aggregates: &Aggregates, coarse: &[H], x: &mut [H]) {
    x.par_chunks_mut(CHUNK)
        .zip(aggregates.of_row().par_chunks(CHUNK))
        .for_each(|(x, of_row)| {
            for (x, &a) in x.iter_mut().zip(of_row) {
                if a != NO_AGGREGATE {
                    *x += coarse[a as usize];
                }
            }
        });
}
