//! Files that common tools open, each written incrementally, one frame at a time:
//! - [`VtkSeries`]: the fluid's density, velocity and node kind (0 fluid, `k` solid of wall
//!   `k - 1`) as VTK XML image data (`.vti`, one file per
//!   frame, raw binary appended data) and a `.pvd` index of the series, for ParaView and VisIt;
//! - [`XyzWriter`]: bead trajectories as extended XYZ (OVITO, VMD, ASE), with the box in every
//!   frame's header and positions wrapped into the box or unwrapped;
//! - [`CsvWriter`]: observables as CSV with a header naming each column and its unit.
//!
//! Values are written in the scene's units ([`Units`]): lengths in `a`'s unit, velocities in
//! length per time, densities in mass per volume.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, io_error};
use crate::lattice::{Fluid, Lattice, NodeKind};
use crate::particles::Particles;
use crate::units::Units;

/// A time series of fluid fields: `DIR/NAME_000000.vti`, ... and the index `DIR/NAME.pvd`
/// (rewritten after every frame, so it lists every frame written so far).
///
/// Each `.vti` holds the node density (`Float64`, scalar) and velocity (`Float64`, 3 components)
/// on the grid with origin 0 and spacing `a`: `8 + 4 * 8 = 40` bytes per node (plus 16 bytes of
/// block headers per frame).
///
/// ```
/// # use lbmd::prelude::*;
/// use lbmd::output::VtkSeries;
/// let fluid = Fluid::<D3Q19>::new(FluidParams::new([4; 3], CollisionParams::new(-1.0)))?;
/// let dir = std::env::temp_dir().join("lbmd-doc-vtk");
/// let mut series = VtkSeries::new(&dir, "fluid")?;
/// let frame = series.write(&fluid, &Units::default(), 0.0)?;
/// assert!(frame.ends_with("fluid_000000.vti") && dir.join("fluid.pvd").exists());
/// # Ok::<(), lbmd::Error>(())
/// ```
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    name: String,
    frames: Vec<(f64, String)>,
}

/// Refuses a frame's simulated time that is not finite (it would be written as `NaN` or `inf`
/// into the series' index or the frame's header).
fn check_time(time: f64) -> Result<()> {
    if time.is_finite() { Ok(()) } else { Err(Error::invalid("output time", time, "a finite time")) }
}

impl VtkSeries {
    /// A series in `dir` (created if missing) with file names starting with `name`.
    pub fn new(dir: impl AsRef<Path>, name: &str) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        Ok(VtkSeries { dir, name: name.to_string(), frames: vec![] })
    }

    /// Writes `fluid`'s density and velocity at simulated time `time` as the next frame and
    /// updates the index; returns the frame's path.
    ///
    /// On a fluid shared over ranks, a collective call: rank 0 gathers every rank's planes (in
    /// rank order, which is VTK's z order) and writes the one process's file; a rank whose
    /// write failed makes every rank return an error.
    pub fn write<L: Lattice>(&mut self, fluid: &Fluid<L>, units: &Units, time: f64) -> Result<PathBuf> {
        check_time(time)?;
        let file_name = format!("{}_{:06}.vti", self.name, self.frames.len());
        let path = self.dir.join(&file_name);
        let written = self.write_frame(&path, file_name, fluid, units, time);
        fluid.agree(written).map(|_| path)
    }

    /// [`VtkSeries::write`] into `path`, frame `file_name`: the frame and the index (on rank 0
    /// only where shared).
    fn write_frame<L: Lattice>(
        &mut self,
        path: &Path,
        file_name: String,
        fluid: &Fluid<L>,
        units: &Units,
        time: f64,
    ) -> Result<()> {
        let mut blocks = vti_blocks(fluid, units);
        if fluid.domain().is_shared() {
            let ranks = fluid.execution().ranks();
            let Some(bricks) = ranks.gather(&blocks.concat()) else {
                self.frames.push((time, file_name));
                return Ok(());
            };
            // Each rank's bytes: its density, velocity and kind blocks, 8 + 24 + 1 per node, put
            // in their places in VTK's point order (the box's node order).
            let owned: Vec<_> = (0..bricks.len())
                .map(|r| ranks.brick_of(r, fluid.size()).expect("the grid the fluid was built on"))
                .collect();
            let split = |b: &Vec<u8>| {
                let m = b.len() / 33;
                (
                    b[..8 * m].chunks_exact(8).map(|c| c.try_into().unwrap()).collect::<Vec<[u8; 8]>>(),
                    b[8 * m..32 * m].chunks_exact(24).map(|c| c.try_into().unwrap()).collect::<Vec<[u8; 24]>>(),
                    b[32 * m..].to_vec(),
                )
            };
            let parts: Vec<_> = bricks.iter().map(split).collect();
            let size = fluid.size();
            let density = crate::domain::join_bricks(size, &owned, parts.iter().map(|p| &p.0[..]), 1);
            let velocity = crate::domain::join_bricks(size, &owned, parts.iter().map(|p| &p.1[..]), 1);
            let kind = crate::domain::join_bricks(size, &owned, parts.iter().map(|p| &p.2[..]), 1);
            blocks = [density.concat(), velocity.concat(), kind];
        }
        write_vti(path, fluid.size(), units, &blocks).map_err(io_error(path))?;
        self.frames.push((time, file_name));
        let index = self.dir.join(format!("{}.pvd", self.name));
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (t, f) in &self.frames {
            pvd.push_str(&format!("<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>\n"));
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        std::fs::write(&index, pvd).map_err(io_error(&index))
    }
}

/// The density, velocity and node-kind blocks of the nodes this process owns, in VTK's point
/// order (x fastest, then y, then z, whatever the fluid's own numbering), in the scene's units.
fn vti_blocks<L: Lattice>(fluid: &Fluid<L>, units: &Units) -> [Vec<u8>; 3] {
    let domain = fluid.domain();
    let [xs, ys, zs] = domain.owned().clone();
    let n = xs.len() * ys.len() * zs.len();
    let (mut density, mut velocity) = (Vec::with_capacity(8 * n), Vec::with_capacity(24 * n));
    let mut kind = Vec::with_capacity(n);
    for z in zs {
        for y in ys.clone() {
            for x in xs.clone() {
                let node = domain.node([x, y, z]);
                kind.push(match fluid.node_kind(node) {
                    NodeKind::Fluid => 0,
                    NodeKind::Solid { wall } => wall as u8 + 1,
                });
                let (rho, u) = fluid.density_velocity(node);
                density.extend_from_slice(&units.density_from_lattice(rho).to_le_bytes());
                for c in units.velocity_vector_from_lattice(u.into()).iter() {
                    velocity.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
    }
    [density, velocity, kind]
}

/// One frame of `size` nodes from its blocks ([`vti_blocks`] of the whole box).
fn write_vti(path: &Path, size: [usize; 3], units: &Units, blocks: &[Vec<u8>; 3]) -> std::io::Result<()> {
    let [nx, ny, nz] = size;
    let n = nx * ny * nz;
    let mut out = BufWriter::new(File::create(path)?);
    let a = units.a;
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(out, "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">")?;
    writeln!(
        out,
        "<ImageData WholeExtent=\"0 {} 0 {} 0 {}\" Origin=\"0 0 0\" Spacing=\"{a:e} {a:e} {a:e}\">",
        nx - 1,
        ny - 1,
        nz - 1
    )?;
    writeln!(out, "<Piece Extent=\"0 {} 0 {} 0 {}\">", nx - 1, ny - 1, nz - 1)?;
    writeln!(out, "<PointData Scalars=\"density\" Vectors=\"velocity\">")?;
    writeln!(out, "<DataArray type=\"Float64\" Name=\"density\" format=\"appended\" offset=\"0\"/>")?;
    writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/>",
        8 + 8 * n
    )?;
    writeln!(out, "<DataArray type=\"UInt8\" Name=\"node_kind\" format=\"appended\" offset=\"{}\"/>", 16 + 32 * n)?;
    writeln!(out, "</PointData>\n</Piece>\n</ImageData>\n<AppendedData encoding=\"raw\">")?;
    out.write_all(b"_")?;
    for block in blocks {
        out.write_all(&(block.len() as u64).to_le_bytes())?;
        out.write_all(block)?;
    }
    writeln!(out, "\n</AppendedData>\n</VTKFile>")?;
    out.flush()
}

/// Positions as written by [`XyzWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Positions {
    /// Folded into the box `[0, L)` (what a viewer shows with periodic images).
    Wrapped,
    /// Continuous across the boundaries (image counters applied): for MSDs and chain shapes.
    Unwrapped,
}

/// An extended-XYZ trajectory (one frame per [`XyzWriter::write`], flushed at once): the bead
/// count, a header with `Lattice` (the box), `Properties=species:S:1:pos:R:3:velo:R:3:id:I:1`,
/// `Time`, `pbc` and `positions=wrapped|unwrapped`, then one line per bead
/// `T<type> x y z vx vy vz 0`. OVITO and VMD take the species `T0`, `T1`, ... as the particle
/// types; the atomic number 0 makes ASE read the beads as dummy atoms (species are not element
/// symbols). About 130 bytes per bead and frame.
///
/// ```
/// # use lbmd::prelude::*;
/// use lbmd::output::{Positions, XyzWriter};
/// let (chain, _) = KremerGrest::chain(3, 8.0, 1)?;
/// let path = std::env::temp_dir().join("lbmd-doc.xyz");
/// let mut xyz = XyzWriter::create(&path, Positions::Unwrapped)?;
/// xyz.write(&chain, 0.0)?;
/// let text = std::fs::read_to_string(&path).unwrap();
/// assert!(text.starts_with("3\nLattice=\"8 0 0 0 8 0 0 0 8\""));
/// # Ok::<(), lbmd::Error>(())
/// ```
#[derive(Debug)]
pub struct XyzWriter {
    path: PathBuf,
    out: BufWriter<File>,
    positions: Positions,
}

impl XyzWriter {
    /// A new trajectory file at `path` (replaced if it exists).
    pub fn create(path: impl AsRef<Path>, positions: Positions) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let out = BufWriter::new(File::create(&path).map_err(io_error(&path))?);
        Ok(XyzWriter { path, out, positions })
    }

    /// Appends a frame of `particles` at simulated time `time`. On a fluid shared over ranks a
    /// system's [`crate::system::System::particles`] are one rank's beads: write its
    /// [`crate::system::System::gather_particles`] on rank 0 instead.
    pub fn write(&mut self, particles: &Particles, time: f64) -> Result<()> {
        check_time(time)?;
        let [lx, ly, lz] = particles.simbox().length();
        let mut frame = || -> std::io::Result<()> {
            let out = &mut self.out;
            writeln!(out, "{}", particles.len())?;
            writeln!(
                out,
                "Lattice=\"{lx} 0 0 0 {ly} 0 0 0 {lz}\" Properties=species:S:1:pos:R:3:velo:R:3:id:I:1 Time={time} pbc=\"T T T\" positions={}",
                match self.positions {
                    Positions::Wrapped => "wrapped",
                    Positions::Unwrapped => "unwrapped",
                }
            )?;
            for i in 0..particles.len() {
                let x = match self.positions {
                    Positions::Wrapped => particles.positions()[i],
                    Positions::Unwrapped => particles.unwrapped(i),
                };
                let v = particles.velocities()[i];
                let (kind, id) = (particles.kinds()[i], particles.ids()[i]);
                writeln!(out, "T{kind} {} {} {} {} {} {} {id}", x.x, x.y, x.z, v.x, v.y, v.z)?;
            }
            out.flush()
        };
        frame().map_err(io_error(&self.path))
    }
}

/// Observables as CSV: a header of `name (unit)` columns, then one row per [`CsvWriter::row`],
/// flushed at once.
///
/// ```
/// use lbmd::output::CsvWriter;
/// let path = std::env::temp_dir().join("lbmd-doc.csv");
/// let mut csv = CsvWriter::create(&path, &[("time", "tau_LJ"), ("rg2", "sigma^2")])?;
/// csv.row(&[0.5, 2.75])?;
/// assert_eq!(std::fs::read_to_string(&path).unwrap(), "time (tau_LJ),rg2 (sigma^2)\n0.5,2.75\n");
/// # Ok::<(), lbmd::Error>(())
/// ```
#[derive(Debug)]
pub struct CsvWriter {
    path: PathBuf,
    out: BufWriter<File>,
    columns: usize,
}

impl CsvWriter {
    /// A new file at `path` with `(name, unit)` columns; refuses none, and a name or unit with
    /// a comma, a quote or a line break (it would shift every later column).
    pub fn create(path: impl AsRef<Path>, columns: &[(&str, &str)]) -> Result<Self> {
        if columns.is_empty() {
            return Err(Error::invalid("CSV columns", "none", "at least one (name, unit)"));
        }
        let breaks_csv = |text: &str| text.contains([',', '"', '\n', '\r']);
        if let Some((n, u)) = columns.iter().find(|(n, u)| breaks_csv(n) || breaks_csv(u)) {
            return Err(Error::invalid(
                "CSV column",
                format!("{n:?} ({u:?})"),
                "a name and unit without commas, quotes or line breaks",
            ));
        }
        let path = path.as_ref().to_path_buf();
        let mut out = BufWriter::new(File::create(&path).map_err(io_error(&path))?);
        let header: Vec<String> = columns.iter().map(|(n, u)| format!("{n} ({u})")).collect();
        writeln!(out, "{}", header.join(",")).map_err(io_error(&path))?;
        Ok(CsvWriter { path, out, columns: columns.len() })
    }

    /// Appends one row; refuses a row of another length than the header.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        if values.len() != self.columns {
            return Err(Error::invalid(
                "CSV row length",
                values.len(),
                format!("{} (the header's columns)", self.columns),
            ));
        }
        let line: Vec<String> = values.iter().map(f64::to_string).collect();
        writeln!(self.out, "{}", line.join(",")).and_then(|_| self.out.flush()).map_err(io_error(&self.path))
    }
}
