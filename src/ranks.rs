//! Who shares the box: the processes of an MPI job (with the `mpi` feature), each owning a brick
//! of the fluid ([`crate::domain::Domain`]): whole x rows, a range of y rows and a range of z
//! planes, on a `1 x P_y x P_z` Cartesian grid of ranks ([`Ranks::grid`]).
//!
//! A [`Ranks`] is part of a run's [`crate::execution::Execution`], as its threads are: a fluid
//! built on several ranks keeps on each only its brick inside one ghost layer, and exchanges per
//! step only the populations that cross each face and edge of the brick (5 of the 19 per node of
//! a face, 1 per node of an edge, in the AA pattern's two phases: `src/lattice/halo.rs`). Every
//! result is bit-identical to one process's (docs/user-guide.md, "Several processes"): the noise
//! is keyed by global node ids and the step, each node's arithmetic is the same, and every sum
//! over nodes is taken node by node in the box's order within a z plane (carried from rank to
//! rank along y), then plane by plane in z order. Beads are cut with the bricks: each belongs to
//! the rank of its brick and migrates, with ghosts across the faces
//! (`src/particles/decomposition.rs`).
//!
//! Without the `mpi` feature there is one rank, and nothing here costs anything.
//!
//! ```
//! use lbmd::ranks::Ranks;
//! let one = Ranks::single();
//! assert_eq!((one.rank(), one.count()), (0, 1));
//! assert_eq!(one.grid([10, 10, 10]).unwrap(), [1, 1, 1]);
//! assert_eq!(one.brick([10, 8, 6]).unwrap(), [0..10, 0..8, 0..6]);
//! ```

use std::ops::Range;

use crate::error::{Error, Result};

/// The processes sharing a run, and this one's place among them: one process unless built
/// from MPI (`Mpi::world`, with the `mpi` feature).
#[derive(Clone, Default)]
pub struct Ranks {
    #[cfg(feature = "mpi")]
    comm: Option<std::sync::Arc<Comm>>,
    /// The grid of ranks asked for ([`Ranks::with_grid`]); chosen per box otherwise.
    grid: Option<[usize; 3]>,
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
    /// The same processes on the grid of ranks `grid = [1, P_y, P_z]` (`P_y P_z` of them)
    /// instead of the one [`Ranks::grid`] picks. Refuses a grid that splits x (the kernel's
    /// vectorised rows run along whole x rows) or whose product is not the rank count.
    pub fn with_grid(mut self, grid: [usize; 3]) -> Result<Self> {
        let p = self.count();
        if grid[0] != 1 || grid[1] * grid[2] != p || grid.contains(&0) {
            return Err(Error::invalid(
                "grid of ranks",
                format!("{}x{}x{}", grid[0], grid[1], grid[2]),
                format!("1 x P_y x P_z with P_y P_z = {p} ranks (x is never split: the kernel steps whole x rows)"),
            ));
        }
        self.grid = Some(grid);
        Ok(self)
    }

    /// The grid of ranks `[1, P_y, P_z]` a box of `size` nodes is cut into: the one asked for
    /// ([`Ranks::with_grid`]), or the one of least halo per rank ([`least_halo_grid`]: slabs of
    /// z planes on a tie). Refuses a grid with fewer nodes than ranks along an axis: a brick
    /// must hold at least one row and one plane, the stencil's reach.
    pub fn grid(&self, size: [usize; 3]) -> Result<[usize; 3]> {
        let p = self.count();
        let [nx, ny, nz] = size;
        let fits = |g: &[usize; 3]| g[1] <= ny && g[2] <= nz;
        if let Some(g) = self.grid {
            return match fits(&g) {
                true => Ok(g),
                false => Err(Error::invalid(
                    "grid",
                    format!("{nx}x{ny}x{nz} nodes for a {}x{}x{} grid of ranks", g[0], g[1], g[2]),
                    format!(
                        "at least one y row and one z plane per rank: n_y >= {} and n_z >= {} (each rank owns a brick \
                         at least one node thick, the populations stream one node per step); a larger box or another \
                         grid of ranks",
                        g[1], g[2]
                    ),
                )),
            };
        }
        least_halo_grid(size, p).ok_or_else(|| {
            Error::invalid(
                "grid",
                format!("{nx}x{ny}x{nz} nodes for {p} ranks"),
                format!(
                    "a 1 x P_y x P_z grid of ranks with P_y P_z = {p}, n_y >= P_y and n_z >= P_z (at least one y \
                     row and one z plane per rank: the populations stream one node per step); a larger box or \
                     fewer ranks"
                ),
            )
        })
    }

    /// [`Ranks::grid`] cut into slabs of whole z planes only, `1 x 1 x P` (what Lees-Edwards
    /// faces need: their resampled rows run across y); refuses a grid asked for that splits y.
    pub(crate) fn slab_grid(&self, size: [usize; 3]) -> Result<[usize; 3]> {
        let slabs = [1, 1, self.count()];
        match self.grid {
            Some(g) if g != slabs => Err(Error::invalid(
                "grid of ranks",
                format!("{}x{}x{} with Lees-Edwards faces", g[0], g[1], g[2]),
                format!("1x1x{}: slabs of whole z planes (the sheared faces' rows run across y)", self.count()),
            )),
            _ => self.clone().with_grid(slabs)?.grid(size),
        }
    }

    /// The grid of ranks asked for ([`Ranks::with_grid`]), or slabs of z planes: what a fluid
    /// holds once built (it asks for the grid it picked).
    pub(crate) fn layout(&self) -> [usize; 3] {
        self.grid.unwrap_or([1, 1, self.count()])
    }

    /// The nodes of a box of `size` that rank `rank` owns along x, y and z: all of x, and along
    /// y and z its share on [`Ranks::grid`], `n r / P .. n (r + 1) / P` for its place `r` of `P`
    /// along the axis (shares differ by at most one node). Refused as [`Ranks::grid`] is.
    pub fn brick_of(&self, rank: usize, size: [usize; 3]) -> Result<[Range<usize>; 3]> {
        Ok(brick_on(size, self.grid(size)?, rank))
    }

    /// The nodes of a box of `size` that this rank owns ([`Ranks::brick_of`]).
    pub fn brick(&self, size: [usize; 3]) -> Result<[Range<usize>; 3]> {
        self.brick_of(self.rank(), size)
    }

    /// The rank `step = [0, d_y, d_z]` (each -1, 0 or 1) away from this one on `grid`,
    /// periodically.
    pub(crate) fn neighbour(&self, grid: [usize; 3], step: [i32; 3]) -> usize {
        neighbour_on(grid, self.rank(), step)
    }

    /// Sends `send[k]` to rank `to[k]` with tag `tags[k].0` and receives from the same rank the
    /// message of tag `tags[k].1` into `recv[k]`, for every `k`, and runs `during` while the
    /// messages travel (non-blocking sends and receives). One rank: never called.
    pub(crate) fn exchange(
        &self,
        to: &[usize],
        tags: &[(i32, i32)],
        send: &[Vec<u8>],
        recv: &mut [Vec<u8>],
        during: impl FnOnce(),
    ) {
        #[cfg(feature = "mpi")]
        if let Some(c) = &self.comm {
            use mpi::traits::{Communicator, Destination, Source};
            mpi::request::scope(|scope| {
                let mut pending = Vec::with_capacity(2 * to.len());
                for ((&r, &(_, tag)), buf) in to.iter().zip(tags).zip(recv.iter_mut()) {
                    pending.push(c.process_at_rank(r as i32).immediate_receive_into_with_tag(scope, &mut buf[..], tag));
                }
                let sent: Vec<_> = to
                    .iter()
                    .zip(tags)
                    .zip(send)
                    .map(|((&r, &(tag, _)), buf)| {
                        c.process_at_rank(r as i32).immediate_send_with_tag(scope, &buf[..], tag)
                    })
                    .collect();
                during();
                pending.into_iter().for_each(|r| {
                    r.wait();
                });
                sent.into_iter().for_each(|r| {
                    r.wait();
                });
            });
            return;
        }
        let _ = (to, tags, send, recv);
        during();
    }

    /// Runs `add` on `running`, the running values of a sum (or hash) over the nodes of this
    /// rank's z planes, after the ranks before it along y on `grid` have added their rows (it
    /// receives their `running`) and before those after it (it sends them its own): so the
    /// values come out as if one process had gone through each plane node by node in the box's
    /// order. Returns whether this rank holds the finished values (the last along y). Blocking
    /// messages along y; nothing to send on a grid of one rank along y.
    pub(crate) fn carry_along_y(&self, grid: [usize; 3], running: &mut [f64], add: impl FnOnce(&mut [f64])) -> bool {
        let y = place_on(grid, self.rank())[1];
        #[cfg(feature = "mpi")]
        if let Some(c) = self.comm.as_ref().filter(|_| grid[1] > 1) {
            use mpi::traits::{Communicator, Destination, Source};
            if y > 0 {
                let mut bits = vec![0u64; running.len()];
                c.process_at_rank(self.neighbour(grid, [0, -1, 0]) as i32).receive_into(&mut bits[..]);
                running.iter_mut().zip(bits).for_each(|(v, b)| *v = f64::from_bits(b));
            }
            add(running);
            if y + 1 < grid[1] {
                let bits: Vec<u64> = running.iter().map(|v| v.to_bits()).collect();
                c.process_at_rank(self.neighbour(grid, [0, 1, 0]) as i32).send(&bits[..]);
                return false;
            }
            return true;
        }
        let _ = y;
        add(running);
        true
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

    /// `checked`, this rank's verdict on a step, made every rank's (a collective call on more
    /// than one rank): the failing rank returns its error, the others [`Error::OtherRank`] naming
    /// the lowest failing rank and `step`.
    pub(crate) fn agree<T>(&self, checked: Result<T>, step: u64) -> Result<T> {
        if self.count() > 1 {
            let failing = self.first_failing(checked.is_err());
            if let Some(rank) = failing.filter(|&r| r != self.rank()) {
                return Err(Error::OtherRank { rank, step });
            }
        }
        checked
    }

    /// Sends `send[r]` to every rank `r` and returns what every rank sent this one, in rank
    /// order (`MPI_Alltoallv` of bytes: a collective call). One rank: its own message back.
    pub(crate) fn all_to_all(&self, send: &[Vec<u8>]) -> Vec<Vec<u8>> {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.comm.as_ref().filter(|_| self.count() > 1) {
            use mpi::collective::CommunicatorCollectives;
            use mpi::datatype::{Partition, PartitionMut};
            let counts: Vec<i32> = send.iter().map(|b| b.len() as i32).collect();
            let mut got = vec![0i32; counts.len()];
            c.all_to_all_into(&counts[..], &mut got[..]);
            let starts =
                |n: &[i32]| n.iter().scan(0, |at, &k| Some(std::mem::replace(at, *at + k))).collect::<Vec<i32>>();
            let (sent_at, got_at) = (starts(&counts), starts(&got));
            // One spare byte each: the buffer of an empty Vec<u8> sits at address 1, which OpenMPI
            // reads as MPI_IN_PLACE.
            let mut flat = send.concat();
            flat.push(0);
            let mut all = vec![0u8; got.iter().map(|&k| k as usize).sum::<usize>() + 1];
            {
                let out = Partition::new(&flat[..], &counts[..], &sent_at[..]);
                let mut into = PartitionMut::new(&mut all[..], &got[..], &got_at[..]);
                c.all_to_all_varcount_into(&out, &mut into);
            }
            return got_at.iter().zip(&got).map(|(&at, &k)| all[at as usize..(at + k) as usize].to_vec()).collect();
        }
        send.to_vec()
    }

    /// Every rank's `local` bytes, in rank order, on every rank (a collective call).
    pub(crate) fn all_gather(&self, local: &[u8]) -> Vec<Vec<u8>> {
        self.all_to_all(&vec![local.to_vec(); self.count()])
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

/// The place `[0, r_y, r_z]` of rank `r = r_y + P_y r_z` on `grid`.
fn place_on(grid: [usize; 3], rank: usize) -> [usize; 3] {
    [0, rank % grid[1], rank / grid[1]]
}

/// The brick of a box of `size` that rank `rank` owns on `grid` ([`Ranks::brick_of`]).
pub(crate) fn brick_on(size: [usize; 3], grid: [usize; 3], rank: usize) -> [Range<usize>; 3] {
    let place = place_on(grid, rank);
    std::array::from_fn(|a| size[a] * place[a] / grid[a]..size[a] * (place[a] + 1) / grid[a])
}

/// The rank that owns the node at `coords` of a box of `size` on `grid`: along each axis the
/// place `r` with `size r / P <= c < size (r + 1) / P` ([`brick_on`]).
pub(crate) fn owner_on(size: [usize; 3], grid: [usize; 3], coords: [usize; 3]) -> usize {
    let place = |a: usize| ((coords[a] + 1) * grid[a] - 1) / size[a];
    place(1) + grid[1] * place(2)
}

/// The rank `step` away from rank `rank` on `grid`, periodically ([`Ranks::neighbour`]).
pub(crate) fn neighbour_on(grid: [usize; 3], rank: usize, step: [i32; 3]) -> usize {
    let p = place_on(grid, rank);
    let at = |a: usize| (p[a] as i64 + step[a] as i64).rem_euclid(grid[a] as i64) as usize;
    at(1) + grid[1] * at(2)
}

/// The `1 x P_y x P_z` grid of `ranks` ranks (`P_y P_z = ranks`, at least one y row and one z
/// plane of a box of `size` per rank) whose bricks send the least halo: the populations crossing
/// a z face scale with `n_x n_y / P_y`, a y face's with `n_x n_z / P_z`; slabs of z planes
/// (`P_y = 1`) on a tie, then the larger `P_z`. `None` where no grid fits ([`Ranks::grid`]).
///
/// ```
/// use lbmd::ranks::least_halo_grid;
/// assert_eq!(least_halo_grid([64; 3], 4), Some([1, 1, 4])); // a tie: slabs
/// assert_eq!(least_halo_grid([64; 3], 8), Some([1, 2, 4]));
/// assert_eq!(least_halo_grid([256; 3], 1000), Some([1, 25, 40]));
/// assert_eq!(least_halo_grid([4; 3], 5), None);
/// ```
pub fn least_halo_grid(size: [usize; 3], ranks: usize) -> Option<[usize; 3]> {
    let [_, ny, nz] = size;
    let halo = |g: &[usize; 3]| {
        let z_faces = if g[2] > 1 { ny.div_ceil(g[1]) } else { 0 };
        let y_faces = if g[1] > 1 { nz.div_ceil(g[2]) } else { 0 };
        z_faces + y_faces
    };
    // Ties go to the larger P_z: slabs first (`min_by_key` keeps the first of equals).
    (1..=ranks)
        .rev()
        .filter(|pz| ranks.is_multiple_of(*pz))
        .map(|pz| [1, ranks / pz, pz])
        .filter(|g| g[1] <= ny && g[2] <= nz)
        .min_by_key(halo)
}

/// A grid of ranks written `AxBxC` (`1x2x2`), as a program's flag gives it
/// ([`Ranks::with_grid`]).
///
/// ```
/// assert_eq!(lbmd::ranks::parse_grid("1x2x3").unwrap(), [1, 2, 3]);
/// assert!(lbmd::ranks::parse_grid("2x2").is_err());
/// ```
pub fn parse_grid(text: &str) -> Result<[usize; 3]> {
    let parts: Vec<Option<usize>> = text.split('x').map(|p| p.trim().parse().ok()).collect();
    match parts[..] {
        [Some(a), Some(b), Some(c)] => Ok([a, b, c]),
        _ => Err(Error::invalid("grid of ranks", text, "three counts written AxBxC, such as 1x2x2")),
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
        Ranks { comm: Some(std::sync::Arc::new(Comm(self.universe.world()))), grid: None }
    }
}
