//! How the fluid receives a bead's reaction impulse (AD98 eq. 10 leaves the choice open).

use nalgebra::Vector3;

use super::Deposit;
use super::interpolation::Cell;
use crate::domain::Grid;

/// The two ways of handing an impulse `a^3 Delta j` to the fluid around a bead.
///
/// - [`Spreading::Trilinear`] (default): a force density on the 8 corner nodes with the
///   interpolation's own weights, applied with the second-order forcing. Being the transpose of
///   the interpolation, the friction exchanges power `-zeta |V - u(R)|^2 <= 0`: it can only
///   dissipate (docs/theory.md 6.2).
/// - [`Spreading::PairDeposit`]: AD98 eq. 11. Along each axis, each of the cell's four links
///   moves `delta = Delta j_a W_perp / 2` by raising the `+a` population of its lower node and
///   lowering the `-a` population of its upper node (`W_perp`: the link's bilinear transverse
///   weight). Exact in mass and momentum, but split 1/2-1/2 along the force's own axis whatever
///   the bead's position there, so it is not the interpolation's transpose.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Spreading {
    /// Force density on the 8 nodes, weights of the trilinear interpolation.
    #[default]
    Trilinear,
    /// The population pairs of AD98 eq. 11.
    PairDeposit,
}

impl Spreading {
    /// Owes `impulse` (lattice units, momentum `mu a / tau`) to the fluid of `size` nodes around
    /// `r` (node coordinates, folded periodically): the public form of what the built-in
    /// frictions do with their reaction.
    ///
    /// ```
    /// use lbmd::coupling::{Deposit, Spreading};
    /// let mut deposit = Deposit::default();
    /// use lbmd::nalgebra::Vector3;
    /// Spreading::Trilinear.spread_at([4; 3], Vector3::repeat(0.5), Vector3::x(), &mut deposit);
    /// assert_eq!(deposit.total(), [1.0, 0.0, 0.0]);
    /// ```
    pub fn spread_at(self, size: [usize; 3], r: Vector3<f64>, impulse: Vector3<f64>, deposit: &mut Deposit) {
        self.spread(&Cell::of(Grid::new(size), r.into()), impulse, deposit);
    }

    /// Owes `impulse` to the fluid around the point whose cell is `cell`.
    #[inline]
    pub(crate) fn spread(self, cell: &Cell, impulse: Vector3<f64>, deposit: &mut Deposit) {
        match self {
            Spreading::Trilinear => {
                for k in 0..8 {
                    let (node, w) = cell.corner(k);
                    deposit.add(node, impulse * w);
                }
            }
            Spreading::PairDeposit => {
                for a in 0..3 {
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    for k in 0..4 {
                        let mut pick = [0usize; 3];
                        pick[b] = k & 1;
                        pick[c] = k >> 1;
                        let w_perp = cell.weight(b, pick[b]) * cell.weight(c, pick[c]);
                        let lower = cell.node(pick);
                        pick[a] = 1;
                        deposit.add_pair(lower, cell.node(pick), a, 0.5 * impulse[a] * w_perp);
                    }
                }
            }
        }
    }
}
