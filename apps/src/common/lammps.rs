//! LAMMPS data files of lbmd's starts, so that the peer runs from exactly the same state.

use std::io::Write;
use std::path::Path;

use lbmd::particles::{Particles, Topology};

/// Writes `particles` as a LAMMPS data file (`atom_style bond`, masses 1): bead `i` gets the
/// LAMMPS type `kinds[i]` (1-based) and molecule `molecule[i]`; every bond of `topology` is of
/// bond type 1 (FENE in the input scripts).
pub fn write_data(
    path: &Path,
    title: &str,
    particles: &Particles,
    (kinds, molecule): (&[usize], &[usize]),
    topology: &Topology,
) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let [lx, ly, lz] = particles.simbox().length();
    let types = kinds.iter().copied().max().unwrap_or(1);
    writeln!(out, "{title} (written by lbmd)\n")?;
    writeln!(out, "{} atoms\n{} bonds\n{types} atom types\n1 bond types\n", particles.len(), topology.bonds().len())?;
    writeln!(out, "0 {lx} xlo xhi\n0 {ly} ylo yhi\n0 {lz} zlo zhi\n\nMasses\n")?;
    for t in 1..=types {
        writeln!(out, "{t} 1.0")?;
    }
    writeln!(out, "\nAtoms # bond\n")?;
    for (i, x) in particles.positions().iter().enumerate() {
        let id = particles.ids()[i] + 1;
        writeln!(out, "{id} {} {} {} {} {}", molecule[i], kinds[i], x.x, x.y, x.z)?;
    }
    writeln!(out, "\nBonds\n")?;
    for (k, b) in topology.bonds().iter().enumerate() {
        writeln!(out, "{} 1 {} {}", k + 1, b.i + 1, b.j + 1)?;
    }
    out.flush()
}
