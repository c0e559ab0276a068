//! The ghost planes of a fluid shared over ranks ([`crate::ranks`]): what crosses each slab face
//! per step, in the AA pattern's two phases ([`super::layout`]).
//!
//! A rank's arrays hold its slab between two ghost planes. Only the 5 populations per node whose
//! velocity crosses a z face travel (of D3Q19's 19 and D3Q18's 18), one plane of nodes each:
//! - after an **even** step (local: each node's post-collision population `q` sits in plane
//!   `opp(q)` at the node), the slab's top plane sends the populations moving up to the ghost
//!   plane below the slab above, and its bottom plane those moving down to the ghost plane above
//!   the slab below: the next odd step reads them there;
//! - after an **odd** step (which wrote each post-collision population `q` to plane `q` at
//!   `x + c_q`), what the slab's boundary planes wrote into its ghost planes goes back to the
//!   rank owning those nodes.
//!
//! Either way a rank steps its two boundary planes first, starts the messages, steps its interior
//! planes while they travel, and writes what arrived into planes the interior step does not
//! touch (module docs of [`super::stream_collide`]: node-disjoint sets).

use super::Lattice;
use super::storage::Real;
use crate::domain::Domain;
use crate::ranks::Ranks;

/// The message buffers of one rank: `[to or from below, to or from above]`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Halo {
    send: [Vec<u8>; 2],
    recv: [Vec<u8>; 2],
}

/// The population planes whose velocity has z component `cz`, in index order.
fn crossing<L: Lattice>(cz: i32) -> impl Iterator<Item = usize> {
    (0..L::Q).filter(move |&q| L::VELOCITIES[q][2] == cz)
}

/// Where each message of a step of parity `even` is read from and written to: per direction
/// (below, above), the array plane sent and its population planes, then the array plane received
/// into and its population planes.
fn route(domain: &Domain, even: bool) -> [((usize, i32), (usize, i32)); 2] {
    let planes = domain.owned_planes();
    let (lo, hi) = (planes.start, planes.end - 1);
    if even {
        // The top plane's populations moving up sit in the planes of c_z = -1 (plane opp(q) at
        // the node holds q), the bottom plane's moving down in those of c_z = +1.
        [((lo, 1), (lo - 1, -1)), ((hi, -1), (hi + 1, 1))]
    } else {
        // The ghost planes hold what the boundary planes wrote: plane q of c_z = -1 below, of
        // c_z = +1 above; they go back into the owner's boundary planes.
        [((lo - 1, -1), (lo, 1)), ((hi + 1, 1), (hi, -1))]
    }
}

impl Halo {
    /// Bytes sent per step to each neighbour: 5 population planes of one plane of nodes.
    pub(crate) fn bytes_per_face<L: Lattice, T: Real>(domain: &Domain) -> usize {
        crossing::<L>(1).count() * domain.grid().stride()[2] * std::mem::size_of::<T>()
    }

    /// Copies the populations this rank sends after a step of parity `even` into the buffers.
    pub(crate) fn pack<L: Lattice, T: Real>(&mut self, pops: &[T], domain: &Domain, even: bool) {
        let (n, plane) = (domain.len(), domain.grid().stride()[2]);
        for (buf, ((k, cz), _)) in self.send.iter_mut().zip(route(domain, even)) {
            buf.clear();
            for q in crossing::<L>(cz) {
                buf.extend_from_slice(bytes(&pops[q * n + k * plane..q * n + (k + 1) * plane]));
            }
        }
        let len = self.send[0].len();
        self.recv.iter_mut().for_each(|r| r.resize(len, 0));
    }

    /// Sends the packed buffers, runs `during` while they travel, and waits for the neighbours'.
    pub(crate) fn exchange(&mut self, ranks: &Ranks, during: impl FnOnce()) {
        let [below, above] = &mut self.recv;
        ranks.exchange([&self.send[0], &self.send[1]], [below, above], during);
    }

    /// Writes what arrived after a step of parity `even` into its planes.
    pub(crate) fn unpack<L: Lattice, T: Real>(&self, pops: &mut [T], domain: &Domain, even: bool) {
        let (n, plane) = (domain.len(), domain.grid().stride()[2]);
        let size = plane * std::mem::size_of::<T>();
        for (buf, (_, (k, cz))) in self.recv.iter().zip(route(domain, even)) {
            for (chunk, q) in buf.chunks_exact(size).zip(crossing::<L>(cz)) {
                bytes_mut(&mut pops[q * n + k * plane..q * n + (k + 1) * plane]).copy_from_slice(chunk);
            }
        }
    }
}

/// The bytes of a slice of populations, for a message.
fn bytes<T: Real>(v: &[T]) -> &[u8] {
    // SAFETY: f64 and f32 (the only `Real`s) have no padding and every byte is initialised.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast(), std::mem::size_of_val(v)) }
}

/// [`bytes`], to receive into.
fn bytes_mut<T: Real>(v: &mut [T]) -> &mut [u8] {
    // SAFETY: as in `bytes`, and every byte pattern is an f64 or an f32.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast(), std::mem::size_of_val(v)) }
}
