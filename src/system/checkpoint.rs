//! Checkpoints: a [`System`]'s whole state in one file, to stop a run and continue it bit for
//! bit ([`System::write_checkpoint`], [`System::restore`]).
//!
//! **What is saved.** The parameters (lattice, grid, precision, fluid parameters, units,
//! sub-steps, force field with its topology, thermostat, the coupling's
//! [`Coupling::parameter_bytes`](crate::coupling::Coupling::parameter_bytes)) and the state: populations with
//! their phase, the force densities carried into the next step, the beads with their image
//! counters and the forces of the last half kick, the neighbour list (its order fixes the order
//! of the force sums), the step counters that key every random number (fluid noise, random
//! friction force, thermostat: counter-based, so no generator state exists besides them).
//!
//! **How a run restarts.** The program builds its scene as it did the first time and calls
//! [`System::restore`]. Every saved parameter is compared with the rebuilt system's, and the first
//! difference is refused with both values ([`Error::CheckpointMismatch`]). The state is then
//! overwritten. This is how ESPResSo and LAMMPS scripts restart, and it serves any coupling, a
//! user's too: a coupling is code, not data.
//!
//! **The file.** `LBMDCKPT`, the format version (`u32`, little endian), the payload (postcard),
//! then the payload's length (`u64`) and a CRC-32 of everything before it. It is written to
//! `FILE.tmp`, synced, and renamed over `FILE`, so a crash while writing leaves the previous
//! checkpoint whole. A short file, a checksum that does not match, another format version,
//! another lattice, grid, precision or parameter each has its own error.

use std::borrow::Cow;
use std::io::{BufWriter, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::System;
use crate::error::{Error, Result, io_error};
use crate::lattice::{FluidParams, FluidState, Lattice, Precision, Wall};
use crate::particles::{BondPotential, ForceStats, Langevin, PairPotential, Particles, VerletList};
use crate::units::Units;

/// The file's first bytes.
const MAGIC: &[u8; 8] = b"LBMDCKPT";
/// The format version this build writes and reads (5: beads carry their ids, issue 24; 6: the
/// force field's parameters as JSON, so that a mismatch names its field; 7: the fluid's walls,
/// node kinds, boundary links and wall impulses; 8: the walls' pending deposits per z plane, and
/// the boundary links worked out again on a restore instead of stored, so that a box shared over
/// ranks writes the one process's file; 9: the fluid's Lees-Edwards faces among its parameters, so
/// that the offset, a function of the protocol and the step counter, carries over; 10: the walls'
/// pending deposits per x row, so that a box cut along y as well as z writes the one process's
/// file; 11: the neighbour list without its scratch stride, so that beads shared over ranks write
/// the one process's list).
pub const FORMAT_VERSION: u32 = 11;
/// Magic and version.
const PREFIX: usize = 12;
/// Payload length and CRC-32.
const TRAILER: usize = 12;

/// The parameters a restore compares, in the order it compares them.
#[derive(Serialize, Deserialize, PartialEq)]
struct Parameters {
    lattice: String,
    precision: Precision,
    grid: Option<[usize; 3]>,
    fluid: Option<FluidParams>,
    /// The fluid's walls, in the order added (shapes and velocities).
    walls: Vec<Wall>,
    units: Units,
    substeps: u32,
    beads: Option<usize>,
    /// The force field's parameters as JSON ([`ForceField::parameter_json`](crate::particles::ForceField)).
    force_field: Option<String>,
    thermostat: Option<Langevin>,
    /// The coupling's description (for the message) and its encoded parameters (compared).
    coupling: Option<(String, Vec<u8>)>,
}

/// Everything in a checkpoint.
#[derive(Serialize, Deserialize)]
struct Saved<'a> {
    crate_version: Cow<'a, str>,
    parameters: Parameters,
    fluid: Option<FluidState<'a>>,
    particles: Option<Cow<'a, Particles>>,
    neighbors: Option<Cow<'a, VerletList>>,
    force_stats: ForceStats,
    md_steps: u64,
    lb_steps: u64,
    potential_energy: f64,
    wall_potential_impulse: [f64; 3],
}

/// The beads, their neighbour list and force statistics of a checkpoint.
type CarriedBeads<'a> = (Option<Cow<'a, Particles>>, Option<Cow<'a, VerletList>>, ForceStats);

/// A writer that counts and checksums what passes through it.
struct Checksummed<W> {
    inner: W,
    crc: crc32fast::Hasher,
    len: u64,
}

impl<W: Write> Write for Checksummed<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.crc.update(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

impl<L: Lattice, P: PairPotential + Serialize, B: BondPotential + Serialize> System<L, P, B> {
    fn parameters(&self) -> Parameters {
        Parameters {
            lattice: L::NAME.to_string(),
            precision: self.fluid.as_ref().map_or(Precision::F64, |f| f.params().precision),
            grid: self.fluid.as_ref().map(|f| f.size()),
            fluid: self.fluid.as_ref().map(|f| *f.params()),
            walls: self.fluid.as_ref().map_or(vec![], |f| f.walls().to_vec()),
            units: self.units,
            substeps: self.substeps,
            beads: self.beads.as_ref().map(|_| self.bead_count()),
            force_field: self.beads.as_ref().map(|b| b.force_field.parameter_json()),
            thermostat: self.thermostat,
            coupling: self.coupling.as_ref().map(|c| (c.describe(), c.parameter_bytes())),
        }
    }

    /// Writes the whole state to `path` (module documentation), atomically: into `path.tmp`,
    /// synced, then renamed over `path`. Logs the file, its size and the time it took.
    ///
    /// On a box shared over ranks it is a collective call: rank 0 gathers the fluid and writes
    /// the file the one process would have written, bit for bit, which any rank count restores;
    /// every rank returns rank 0's result.
    pub fn write_checkpoint(&self, path: impl AsRef<Path>) -> Result<()> {
        let Some(f) = self.fluid.as_ref().filter(|f| f.domain().is_shared()) else {
            let beads = self.carried_beads()?;
            let fluid = self.fluid.as_ref().map(|f| f.state());
            return self.write_checkpoint_with(path.as_ref(), fluid, beads, self.potential_energy());
        };
        let ranks = f.execution().ranks().clone();
        // The collective parts first, on every rank: the beads and their sums, then the fluid.
        let beads = self.carried_beads();
        let energy = self.potential_energy();
        let written = match (f.whole_state(), beads) {
            (Some(state), Ok(beads)) => self.write_checkpoint_with(path.as_ref(), Some(state), beads, energy),
            (Some(_), Err(e)) => Err(e),
            (None, _) => Ok(()),
        };
        // Rank 0's error, as text, reaches every rank.
        let mut message = written.as_ref().err().map_or(vec![], |e| e.to_string().into_bytes());
        ranks.broadcast(&mut message);
        match (written, message.is_empty()) {
            (Err(e), _) => Err(e),
            (Ok(()), true) => Ok(()),
            (Ok(()), false) => Err(Error::Io {
                path: path.as_ref().display().to_string(),
                reason: format!("rank 0 could not write it: {}", String::from_utf8_lossy(&message)),
            }),
        }
    }

    /// The beads, their neighbour list and force statistics as one process holds them: on a
    /// fluid shared over ranks gathered from every rank (a collective call).
    fn carried_beads(&self) -> Result<CarriedBeads<'_>> {
        let Some(b) = &self.beads else { return Ok((None, None, ForceStats::default())) };
        let (list, stats) = b.force_field.carried();
        let Some(shared) = &b.shared else {
            return Ok((Some(Cow::Borrowed(&b.particles)), list.map(Cow::Borrowed), stats));
        };
        let simbox = b.particles.simbox();
        let list = list.map(|l| shared.gather_list(l, simbox)).transpose()?;
        Ok((Some(Cow::Owned(shared.gather(&b.particles))), list.map(Cow::Owned), stats))
    }

    /// [`System::write_checkpoint`] with the fluid's state, the beads' and the potential
    /// energy given.
    fn write_checkpoint_with(
        &self,
        path: &Path,
        fluid: Option<FluidState<'_>>,
        (particles, neighbors, force_stats): CarriedBeads<'_>,
        potential_energy: f64,
    ) -> Result<()> {
        let start = std::time::Instant::now();
        let saved = Saved {
            crate_version: Cow::Borrowed(env!("CARGO_PKG_VERSION")),
            parameters: self.parameters(),
            fluid,
            particles,
            neighbors,
            force_stats,
            md_steps: self.md_steps,
            lb_steps: self.lb_steps,
            potential_energy,
            wall_potential_impulse: self.wall_potential_impulse.into(),
        };
        let mut tmp_name = path.as_os_str().to_owned();
        tmp_name.push(".tmp");
        let tmp = Path::new(&tmp_name);
        let written = write_file(tmp, &saved);
        if written.is_err() {
            // A failed write (a full disk, a lost mount) leaves no partial file behind.
            let _ = std::fs::remove_file(tmp);
        }
        let payload = written?;
        std::fs::rename(tmp, path).map_err(io_error(path))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            // The rename itself is durable once the directory is synced (where the platform allows).
            if let Ok(d) = std::fs::File::open(dir) {
                let _ = d.sync_all();
            }
        }
        log::info!(
            "checkpoint {} written: step {}, {} bytes in {:.3} s",
            path.display(),
            self.lb_steps,
            payload + (PREFIX + TRAILER) as u64,
            start.elapsed().as_secs_f64()
        );
        Ok(())
    }

    /// Continues from the checkpoint at `path`: this system must be the scene that wrote it,
    /// built the same way (same lattice, grid, parameters, force field, thermostat and coupling);
    /// the first difference is refused with both values and nothing is changed. Then every
    /// part of the state is replaced by the saved one, so that the run continues bit for bit as
    /// if it had not stopped, with any thread count. A damaged, truncated or other-version file is
    /// refused with its own error.
    ///
    /// On a box shared over ranks every rank reads the file (written on any rank count) and
    /// keeps its own planes; if any rank fails, all do (a collective call).
    pub fn restore(&mut self, path: impl AsRef<Path>) -> Result<()> {
        let restored = self.restore_here(path.as_ref());
        match &self.fluid {
            Some(f) => f.agree(restored),
            None => restored,
        }
    }

    /// [`System::restore`] on this process.
    fn restore_here(&mut self, path: &Path) -> Result<()> {
        let name = || path.display().to_string();
        let corrupt = |reason: String| Error::CheckpointCorrupt { path: name(), reason };
        let bytes = std::fs::read(path).map_err(io_error(path))?;
        if bytes.len() < PREFIX + TRAILER || &bytes[..8] != MAGIC {
            return Err(corrupt(if bytes.len() >= 8 && &bytes[..8] != MAGIC {
                "it does not start with LBMDCKPT (not an lbmd checkpoint)".into()
            } else {
                format!("{} bytes, shorter than any checkpoint (truncated)", bytes.len())
            }));
        }
        let (body, trailer) = bytes.split_at(bytes.len() - TRAILER);
        let payload = u64::from_le_bytes(trailer[..8].try_into().expect("8 bytes"));
        if payload != (body.len() - PREFIX) as u64 {
            return Err(corrupt(format!(
                "{} bytes where the trailer announces {} (truncated, or not the end of the file)",
                bytes.len(),
                payload as usize + PREFIX + TRAILER
            )));
        }
        let crc = u32::from_le_bytes(trailer[8..].try_into().expect("4 bytes"));
        let mut hasher = crc32fast::Hasher::new();
        hasher.update(&bytes[..bytes.len() - 4]);
        if hasher.finalize() != crc {
            return Err(corrupt("its CRC-32 does not match its contents (a damaged or changed byte)".into()));
        }
        let version = u32::from_le_bytes(body[8..12].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(Error::CheckpointVersion { path: name(), found: version, expected: FORMAT_VERSION });
        }
        let saved: Saved = postcard::from_bytes(&body[PREFIX..]).map_err(|e| corrupt(format!("undecodable ({e})")))?;
        self.check(&saved.parameters, path)?;
        if let (Some(fluid), Some(state)) = (self.fluid.as_mut(), saved.fluid) {
            fluid.set_state(state)?;
        }
        if let (Some(beads), Some(particles)) = (self.beads.as_mut(), saved.particles) {
            beads.particles = particles.into_owned();
            let simbox = *beads.particles.simbox();
            beads.force_field.set_carried(saved.neighbors.map(Cow::into_owned), saved.force_stats, &simbox)?;
            if let Some(shared) = beads.shared.as_mut() {
                super::redistribute_everywhere(shared, &mut beads.particles, &mut beads.force_field)?;
            }
        }
        self.md_steps = saved.md_steps;
        self.lb_steps = saved.lb_steps;
        self.potential_energy = Some(saved.potential_energy);
        self.wall_potential_impulse = saved.wall_potential_impulse.into();
        log::info!("restored {} (written by lbmd {}): step {}", path.display(), saved.crate_version, self.lb_steps);
        Ok(())
    }

    /// Refuses `saved` parameters that differ from this system's, naming the first difference:
    /// its group, the field within it and both values.
    fn check(&self, saved: &Parameters, path: &Path) -> Result<()> {
        let this = self.parameters();
        let mismatch = |what: &'static str, (field, saved, this): (String, String, String)| {
            Err(Error::CheckpointMismatch { path: path.display().to_string(), what, field, saved, this })
        };
        let whole = |saved: String, this: String| (String::new(), saved, this);
        if saved.lattice != this.lattice {
            return mismatch("lattice", whole(saved.lattice.clone(), this.lattice));
        }
        if saved.precision != this.precision {
            return mismatch("precision", whole(saved.precision.to_string(), this.precision.to_string()));
        }
        if saved.grid != this.grid {
            return mismatch("grid", whole(format!("{:?}", saved.grid), format!("{:?}", this.grid)));
        }
        if saved.fluid != this.fluid {
            return mismatch("fluid parameters", difference(&json(&saved.fluid), &json(&this.fluid)));
        }
        if saved.walls != this.walls {
            return mismatch("walls", difference(&json(&saved.walls), &json(&this.walls)));
        }
        if saved.units != this.units {
            return mismatch("units", difference(&json(&saved.units), &json(&this.units)));
        }
        if saved.substeps != this.substeps {
            return mismatch("MD sub-steps per LB step", whole(saved.substeps.to_string(), this.substeps.to_string()));
        }
        if saved.beads != this.beads {
            return mismatch("number of beads", whole(format!("{:?}", saved.beads), format!("{:?}", this.beads)));
        }
        if saved.force_field != this.force_field {
            let parse =
                |f: &Option<String>| f.as_deref().map_or(Value::Null, |s| serde_json::from_str(s).unwrap_or_default());
            return mismatch("force field", difference(&parse(&saved.force_field), &parse(&this.force_field)));
        }
        if saved.thermostat != this.thermostat {
            return mismatch("thermostat", difference(&json(&saved.thermostat), &json(&this.thermostat)));
        }
        if saved.coupling.as_ref().map(|c| &c.1) != this.coupling.as_ref().map(|c| &c.1) {
            let describe = |c: &Option<(String, Vec<u8>)>| c.as_ref().map_or("none".to_string(), |c| c.0.clone());
            return mismatch("coupling", whole(describe(&saved.coupling), describe(&this.coupling)));
        }
        Ok(())
    }
}

/// Writes `saved` to `tmp` with the magic, the version and the trailer, and syncs it; returns the
/// payload's length.
fn write_file(tmp: &Path, saved: &Saved) -> Result<u64> {
    let file = std::fs::File::create(tmp).map_err(io_error(tmp))?;
    let mut out = Checksummed { inner: BufWriter::with_capacity(1 << 20, file), crc: crc32fast::Hasher::new(), len: 0 };
    out.write_all(MAGIC).map_err(io_error(tmp))?;
    out.write_all(&FORMAT_VERSION.to_le_bytes()).map_err(io_error(tmp))?;
    postcard::to_io(saved, &mut out)
        .map_err(|e| Error::Io { path: tmp.display().to_string(), reason: e.to_string() })?;
    let payload = out.len - PREFIX as u64;
    out.write_all(&payload.to_le_bytes()).map_err(io_error(tmp))?;
    let crc = out.crc.clone().finalize();
    let mut writer = out.inner;
    writer.write_all(&crc.to_le_bytes()).map_err(io_error(tmp))?;
    let file = writer.into_inner().map_err(|e| io_error(tmp)(e.into_error()))?;
    file.sync_all().map_err(io_error(tmp))?;
    drop(file);
    Ok(payload)
}

/// `value` as JSON (`null` for `None`).
fn json(value: &impl Serialize) -> Value {
    serde_json::to_value(value).unwrap_or_default()
}

/// The first field where `saved` and `this` differ, by its path (`collision.shear`,
/// `pairs[0].epsilon`, `topology.bonds length`), with both values; the whole values if none is
/// found (equal JSON of values that compared unequal).
fn difference(saved: &Value, this: &Value) -> (String, String, String) {
    first_difference("", saved, this).unwrap_or_else(|| (String::new(), saved.to_string(), this.to_string()))
}

fn first_difference(path: &str, saved: &Value, this: &Value) -> Option<(String, String, String)> {
    let join = |key: &str| if path.is_empty() { key.to_string() } else { format!("{path}.{key}") };
    match (saved, this) {
        (Value::Object(a), Value::Object(b)) => {
            a.iter().find_map(|(key, v)| first_difference(&join(key), v, b.get(key).unwrap_or(&Value::Null)))
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            a.iter().zip(b).enumerate().find_map(|(i, (x, y))| first_difference(&format!("{path}[{i}]"), x, y))
        }
        (Value::Array(a), Value::Array(b)) => Some((join("length"), a.len().to_string(), b.len().to_string())),
        _ => (saved != this).then(|| (path.to_string(), saved.to_string(), this.to_string())),
    }
}
