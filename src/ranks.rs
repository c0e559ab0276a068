//! Who shares the box: the processes of an MPI job (with the `mpi` feature), each owning a slab
//! of whole z planes of the fluid ([`crate::domain::Domain`]).
//!
//! A [`Ranks`] is part of a run's [`crate::execution::Execution`], as its threads are: a fluid
//! built on several ranks keeps on each only its slab between two ghost planes, and exchanges per
//! step only the populations that cross each slab face (5 of the 19 per node and face, in the AA
//! pattern's two phases: `src/lattice/halo.rs`). Every result is bit-identical to one process's
//! (docs/user-guide.md, "Several processes"): the noise is keyed by global node ids and the step,
//! each node's arithmetic is the same, and every sum over nodes is taken plane by plane in the
//! box's z order.
//!
//! Without the `mpi` feature there is one rank, and nothing here costs anything.
//!
//! ```
//! use lbmd::ranks::Ranks;
//! let one = Ranks::single();
//! assert_eq!((one.rank(), one.count()), (0, 1));
//! assert_eq!(one.slab(10).unwrap(), 0..10);
//! ```

use std::ops::Range;

use crate::error::{Error, Result};

/// The processes sharing a run, and this one's place among them: one process unless built
/// from MPI (`Mpi::world`, with the `mpi` feature).
#[derive(Clone, Default)]
pub struct Ranks {
    #[cfg(feature = "mpi")]
    comm: Option<std::sync::Arc<Comm>>,
}

/// An MPI communicator that may move between threads: a step runs on whichever thread its
/// pool gives it ([`crate::execution::Execution::install`]), and MPI is initialised for calls
/// from any thread ([`Mpi::init`]).
#[cfg(feature = "mpi")]
struct Comm(mpi::topology::SimpleCommunicator);

// SAFETY: `Mpi::init` refuses an MPI below MPI_THREAD_SERIALIZED, and a communicator's calls
// come from the one thread stepping the fluid that holds it.
#[cfg(feature = "mpi")]
unsafe impl Send for Comm {}
#[cfg(feature = "mpi")]
unsafe impl Sync for Comm {}

#[cfg(feature = "mpi")]
impl std::ops::Deref for Comm {
    type Target = mpi::topology::SimpleCommunicator;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl std::fmt::Debug for Ranks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Ranks {{ rank: {}, count: {} }}", self.rank(), self.count())
    }
}

impl PartialEq for Ranks {
    /// The same place in a job of the same size.
    fn eq(&self, other: &Self) -> bool {
        (self.rank(), self.count()) == (other.rank(), other.count())
    }
}

impl Ranks {
    /// One process, owning the whole box.
    pub fn single() -> Self {
        Ranks::default()
    }
    /// This process's rank, `0 .. count()`.
    pub fn rank(&self) -> usize {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::traits::Communicator;
            return c.rank() as usize;
        }
        0
    }
    /// How many processes share the run.
    pub fn count(&self) -> usize {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::traits::Communicator;
            return c.size() as usize;
        }
        1
    }
    /// Whether this is rank 0, the one that writes files.
    pub fn is_root(&self) -> bool {
        self.rank() == 0
    }
    /// The z planes of a box of `nz` planes that this rank owns: rank `r` of `P` has
    /// `nz r / P .. nz (r + 1) / P` (slabs differ by at most one plane). Refuses fewer planes
    /// than ranks: a slab must hold at least one plane, the stencil's reach.
    pub fn slab(&self, nz: usize) -> Result<Range<usize>> {
        let (r, p) = (self.rank(), self.count());
        if nz < p {
            return Err(Error::invalid(
                "grid nz",
                format!("{nz} planes for {p} ranks"),
                format!(
                    "at least one z plane per rank, nz >= {p}: each rank owns a slab of whole z planes, at least one \
                     thick (the populations stream one plane per step); a larger box or fewer ranks"
                ),
            ));
        }
        Ok(nz * r / p..nz * (r + 1) / p)
    }
    /// The ranks owning the slabs below and above this one (periodically).
    fn neighbours(&self) -> [usize; 2] {
        let (r, p) = (self.rank(), self.count());
        [(r + p - 1) % p, (r + 1) % p]
    }

    /// Sends `send[0]` to the rank below and `send[1]` to the rank above, receives what they send
    /// into `recv[0]` (from below) and `recv[1]` (from above), and runs `during` while the
    /// messages travel (non-blocking sends and receives). One rank: never called.
    pub(crate) fn exchange(&self, send: [&[u8]; 2], recv: [&mut [u8]; 2], during: impl FnOnce()) {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::traits::{Communicator, Destination, Source};
            let [below, above] = self.neighbours().map(|n| c.process_at_rank(n as i32));
            let [recv_below, recv_above] = recv;
            // Tag 0 travels down, tag 1 up: with two ranks both neighbours are the same rank.
            mpi::request::scope(|scope| {
                let r0 = below.immediate_receive_into_with_tag(scope, recv_below, 1);
                let r1 = above.immediate_receive_into_with_tag(scope, recv_above, 0);
                let s0 = below.immediate_send_with_tag(scope, send[0], 0);
                let s1 = above.immediate_send_with_tag(scope, send[1], 1);
                during();
                r0.wait();
                r1.wait();
                s0.wait();
                s1.wait();
            });
            return;
        }
        let _ = (send, recv, self.neighbours());
        during();
    }

    /// The lowest rank for which `failed` is true on that rank, on every rank (one small
    /// collective): how every rank learns that one of them has stopped.
    pub(crate) fn first_failing(&self, failed: bool) -> Option<usize> {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::collective::{CommunicatorCollectives, SystemOperation};
            let mine = if failed { self.rank() as u64 } else { u64::MAX };
            let mut first = u64::MAX;
            c.all_reduce_into(&mine, &mut first, SystemOperation::min());
            return (first != u64::MAX).then_some(first as usize);
        }
        failed.then_some(0)
    }

    /// Merges `values`, each of which is set on one rank only and zero (all bits clear) on the
    /// others, so that every rank holds every value bit for bit (a bitwise-or reduction: no
    /// rounding, whatever the order). Nothing to do for one rank.
    pub(crate) fn merge(&self, values: &mut [f64]) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.comm.as_ref().filter(|_| self.count() > 1) {
            use mpi::collective::{CommunicatorCollectives, SystemOperation};
            let mine: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
            let mut all = vec![0u64; values.len()];
            c.all_reduce_into(&mine[..], &mut all[..], SystemOperation::bitwise_or());
            values.iter_mut().zip(all).for_each(|(v, b)| *v = f64::from_bits(b));
        }
        let _ = values;
    }

    /// Sums `counts` over the ranks, on every rank (exact: integers).
    pub(crate) fn sum(&self, counts: &mut [u64]) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.comm.as_ref().filter(|_| self.count() > 1) {
            use mpi::collective::{CommunicatorCollectives, SystemOperation};
            let mine = counts.to_vec();
            c.all_reduce_into(&mine[..], counts, SystemOperation::sum());
        }
        let _ = counts;
    }

    /// Every rank's `local` bytes, in rank order, on rank 0 (`None` on the others).
    pub(crate) fn gather(&self, local: &[u8]) -> Option<Vec<Vec<u8>>> {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::traits::{Communicator, Destination, Source};
            if !self.is_root() {
                c.process_at_rank(0).send(local);
                return None;
            }
            let mut all = vec![local.to_vec()];
            for r in 1..self.count() {
                all.push(c.process_at_rank(r as i32).receive_vec::<u8>().0);
            }
            return Some(all);
        }
        Some(vec![local.to_vec()])
    }

    /// Rank 0's `value` on every rank.
    pub(crate) fn broadcast(&self, value: &mut Vec<u8>) {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::traits::{Communicator, Root};
            let root = c.process_at_rank(0);
            let mut len = value.len() as u64;
            root.broadcast_into(&mut len);
            value.resize(len as usize, 0);
            if len > 0 {
                root.broadcast_into(&mut value[..]);
            }
        }
        let _ = value;
    }
}

/// MPI for the life of a program (the `mpi` feature): initialised by [`Mpi::init`], finalised
/// when dropped, which must happen on every rank before it exits (hold it in `main`).
///
/// A panic on any rank aborts the whole job (`MPI_Abort`) after printing its message, so that
/// the other ranks do not wait forever at the next exchange.
#[cfg(feature = "mpi")]
pub struct Mpi {
    universe: mpi::environment::Universe,
}

#[cfg(feature = "mpi")]
impl Mpi {
    /// Initialises MPI (once per process), for calls from whichever thread steps the fluid
    /// (`MPI_THREAD_SERIALIZED` at least; refused below).
    pub fn init() -> Result<Self> {
        let (universe, level) = mpi::initialize_with_threading(mpi::Threading::Multiple)
            .ok_or_else(|| Error::invalid("MPI", "initialised twice", "one Mpi::init per process"))?;
        if level < mpi::Threading::Serialized {
            return Err(Error::invalid(
                "MPI thread support",
                format!("{level:?}"),
                "Serialized or Multiple: the fluid's messages may come from any thread of its pool",
            ));
        }
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            previous(info);
            // SAFETY: MPI is initialised (this hook is set after it) and MPI_Abort may be called
            // from any state; it ends every rank of the job.
            unsafe { mpi::ffi::MPI_Abort(mpi::ffi::RSMPI_COMM_WORLD, 1) };
        }));
        Ok(Mpi { universe })
    }
    /// Every process of the job.
    pub fn world(&self) -> Ranks {
        Ranks { comm: Some(std::sync::Arc::new(Comm(self.universe.world()))) }
    }
}
