//! Typed errors: every message names what was wrong and what would be valid.

use std::fmt::Display;

/// Everything that can go wrong when a scene is built or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter outside its valid range (checked before anything runs).
    #[error("invalid {name} = {value}: valid is {valid}")]
    InvalidParameter {
        /// The parameter's name as the user sees it.
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// The valid range or set, in words.
        valid: String,
    },
    /// The state became NaN or infinite during a run.
    #[error("{field} of {part} {index} became non-finite at step {step}: the run was stopped")]
    NonFinite {
        /// The step at which it was found (the first step is 1; MD steps for beads).
        step: u64,
        /// Which quantity (for example "density", "velocity").
        field: &'static str,
        /// Which part of the state: "fluid node" or "bead" (named by its id).
        part: &'static str,
        /// The node's index ([`crate::domain::Domain`]) or the bead's id
        /// ([`crate::particles::Particles::ids`]).
        index: u64,
    },
    /// A node's density fell to zero or below: the flow left the range the lattice can
    /// represent (too fast, too hot, or a viscosity too close to the stability edge).
    #[error(
        "fluid density fell to {density:.3e} at node ({}, {}, {}) at step {step} (must stay > 0){cause}: the run was stopped",
        node[0], node[1], node[2]
    )]
    NegativeDensity {
        /// The step whose pre-collision state had the density.
        step: u64,
        /// The node `[x, y, z]` with the smallest density.
        node: [usize; 3],
        /// The smallest density found.
        density: f64,
        /// What drove it there, as far as the scene knows (a [`crate::system::System`] names the
        /// bead nearest the node with its speed, and the body force; empty for a bare fluid).
        cause: String,
    },
    /// A forced fluid's mean flow passed the stable flow speed of its collision
    /// ([`crate::lattice::flow_limit`]): a body force accelerates a periodic box without bound
    /// (nothing dissipates a uniform flow), and past that speed the lattice is no fluid.
    #[error(
        "the fluid's mean flow reached |u| = {speed:.4} a/tau (Mach {mach:.3}) at step {step}, past the stable flow \
         speed {limit:.4} of its collision: a body force accelerates a periodic box without bound (nothing dissipates \
         a uniform flow): a smaller force or a shorter run; the run was stopped"
    )]
    FlowTooFast {
        /// The step at which it was found (checked every 256 steps of a forced fluid).
        step: u64,
        /// The mean flow speed, lattice units.
        speed: f64,
        /// The stable flow speed, lattice units.
        limit: f64,
        /// `speed / c_s`.
        mach: f64,
    },
    /// Another rank of a shared fluid stopped at this step with an error of its own (which it
    /// returns, naming the node): every rank stops at the same step instead of waiting for it.
    #[error(
        "rank {rank} stopped at step {step} with an error of its own (it names the cause); this rank stopped with it"
    )]
    OtherRank {
        /// The lowest rank that failed.
        rank: usize,
        /// The step.
        step: u64,
    },
    /// A bond reached the end of its range (a FENE bond at or past `R0`): the time step is too
    /// large or the beads were placed too far apart.
    #[error(
        "bond {bond} (bead ids {i}-{j}) has length {length:.4} at step {step}, at or beyond its range: the run was stopped"
    )]
    BondBroken {
        /// The step at which it was found.
        step: u64,
        /// Index of the bond in the topology.
        bond: usize,
        /// First bead's id.
        i: u64,
        /// Second bead's id.
        j: u64,
        /// Its length.
        length: f64,
    },
    /// Two parts of a scene disagree (the bead box and the fluid's grid, a force field and the
    /// scene's units, a coupling and the fluid's noise, a thermostat and a coupling): both sides
    /// named, and what would make them fit.
    #[error("{what}: {this} does not fit {that}: {fix}")]
    SceneMismatch {
        /// What disagrees.
        what: &'static str,
        /// One side, with its value.
        this: String,
        /// The other side, with its value.
        that: String,
        /// What would make them fit.
        fix: String,
    },
    /// An iterative solve (the inverse friction map) did not reach its tolerance.
    #[error("{what} did not converge in {iterations} iterations (target {target})")]
    NotConverged {
        /// What was solved for.
        what: &'static str,
        /// Iterations made.
        iterations: usize,
        /// The value it was asked to match.
        target: f64,
    },
    /// A bead reached the surface of a wall of the force field, or got inside it: the wall
    /// potential is infinite there (the time step is too large, the wall potential too soft for
    /// the flow, or the bead was placed inside).
    #[error(
        "bead of id {id} is {distance:.3e} from the surface of wall potential {wall} at step {step} (inside or on it:          the wall's force is not finite): the run was stopped"
    )]
    BeadInWall {
        /// The step at which it was found.
        step: u64,
        /// The bead's id.
        id: u64,
        /// The wall potential's index (order of [`crate::particles::ForceField::with_wall`]).
        wall: usize,
        /// Its signed distance from the surface (negative inside).
        distance: f64,
    },
    /// Two beads so close that their pair force is not finite.
    #[error("beads of ids {i} and {j} overlap (distance {distance:.3e}) at step {step}: the pair force is not finite")]
    Overlap {
        /// The step at which it was found.
        step: u64,
        /// First bead's id.
        i: u64,
        /// Second bead's id.
        j: u64,
        /// Their distance.
        distance: f64,
    },

    /// A file could not be read or written (a checkpoint, an output series).
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        reason: String,
    },
    /// A checkpoint file is damaged: too short (truncated), its checksum does not match (a
    /// flipped byte), or it is not a checkpoint at all.
    #[error("{path} is not a valid checkpoint: {reason}")]
    CheckpointCorrupt {
        /// The file.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A checkpoint written in another format version than this build reads.
    #[error("{path} has checkpoint format {found}, this build of lbmd reads format {expected}")]
    CheckpointVersion {
        /// The file.
        path: String,
        /// The file's format version.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// A checkpoint of another scene than the system it is restored into: another lattice, grid,
    /// precision or parameter, both named.
    #[error(
        "checkpoint {path} cannot be restored here: its {what}{} is {saved}, this system's is {this}",
        if field.is_empty() { String::new() } else { format!(" {field}") }
    )]
    CheckpointMismatch {
        /// The file.
        path: String,
        /// What differs ("lattice", "grid", "fluid parameters", ...).
        what: &'static str,
        /// The field within it that differs first (`collision.shear`, `pairs[0].epsilon`), or
        /// empty when `what` is one value.
        field: String,
        /// The checkpoint's value.
        saved: String,
        /// This system's value.
        this: String,
    },
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::SceneMismatch`]: `this` does not fit `that` in `what`; `fix` says what would.
    pub fn mismatch(
        what: &'static str,
        this: impl Into<String>,
        that: impl Into<String>,
        fix: impl Into<String>,
    ) -> Self {
        Error::SceneMismatch { what, this: this.into(), that: that.into(), fix: fix.into() }
    }
    /// An [`Error::InvalidParameter`] for `name = value`, valid range `valid`.
    pub fn invalid(name: &'static str, value: impl Display, valid: impl Into<String>) -> Self {
        Error::InvalidParameter { name, value: value.to_string(), valid: valid.into() }
    }
}

/// An [`Error::Io`] for `path`, from what the operating system said (for `map_err`).
pub(crate) fn io_error(path: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::Io { path: path.display().to_string(), reason: e.to_string() }
}

/// Checks `lo < value < hi` (open interval, so NaN fails too).
pub(crate) fn check_open(name: &'static str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value > lo && value < hi { Ok(value) } else { Err(Error::invalid(name, value, format!("{lo} < {name} < {hi}"))) }
}

/// Checks `value > 0` and finite.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64> {
    if value > 0.0 && value.is_finite() { Ok(value) } else { Err(Error::invalid(name, value, "a finite number > 0")) }
}

/// Checks `value >= 0` and finite.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value >= 0.0 && value.is_finite() { Ok(value) } else { Err(Error::invalid(name, value, "a finite number >= 0")) }
}

/// `x` with five significant digits: plain for moderate magnitudes, scientific otherwise (a
/// limit of 2e-8 must not print as 0.0000).
pub(crate) fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        format!("{x:.4}")
    } else if !(1e-3..1e5).contains(&x.abs()) {
        format!("{x:.4e}")
    } else {
        let digits = (4 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
        format!("{x:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    /// Regression: a limit of 2e-9 printed as `< 0.0000`.
    #[test]
    fn significant_keeps_five_digits() {
        assert_eq!(super::significant(2e-9), "2.0000e-9");
        assert_eq!(super::significant(1.35584), "1.3558");
        assert_eq!(super::significant(12.34567), "12.346");
        assert_eq!(super::significant(0.0123456), "0.012346");
        assert_eq!(super::significant(0.0), "0.0000");
    }
}
