//! The output formats read back by independent readers: VTK's own XML reader and ASE's
//! extended-XYZ reader (Python `vtk` and `ase`; the test says so and passes when they are
//! missing: `LBMD_PYTHON` names the interpreter, default `python3`), and, always, the
//! appended raw data of the `.vti` decoded here byte by byte against the fluid's fields.

use lbmd::output::{CsvWriter, Positions, VtkSeries, XyzWriter};
use lbmd::prelude::*;
use std::process::Command;

/// A fluid with a shear flow and a density bump, lattice units scaled by `a = 0.5`,
/// `tau = 0.25`, `mu = 2`.
fn fields() -> (Fluid<D3Q19>, Units) {
    let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([6, 5, 4], CollisionParams::new(-1.0))).unwrap();
    fluid
        .set_equilibrium(|[x, y, z]| (1.0 + 0.01 * x as f64, [0.01 * y as f64, -0.02 * z as f64, 0.003 * x as f64]))
        .unwrap();
    (fluid, Units::new(0.5, 0.25, 2.0).unwrap())
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("lbmd-output-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn vti_appended_data_is_the_fluid_in_scene_units() {
    let (mut fluid, units) = fields();
    fluid.add_wall(Wall::at_rest(Shape::sphere([2.0, 2.0, 1.0], 1.5))).unwrap();
    let mut series = VtkSeries::new(dir("raw"), "f").unwrap();
    let path = series.write(&fluid, &units, 1.5).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">\n_";
    let start = bytes.windows(marker.len()).position(|w| w == marker).expect("appended data") + marker.len();
    let n = fluid.n_nodes();
    let block = |offset: usize| -> Vec<f64> {
        let len = u64::from_le_bytes(bytes[start + offset..][..8].try_into().unwrap()) as usize;
        bytes[start + offset + 8..][..len].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
    };
    let (density, velocity) = (block(0), block(8 + 8 * n));
    assert_eq!((density.len(), velocity.len()), (n, 3 * n));
    let kinds = &bytes[start + 16 + 32 * n..];
    assert_eq!(u64::from_le_bytes(kinds[..8].try_into().unwrap()), n as u64);
    for cell in 0..n {
        let want = if fluid.node_kind(cell) == NodeKind::Fluid { 0 } else { 1 };
        assert_eq!(kinds[8 + cell], want, "node kind of node {cell}");
        let (rho, u) = fluid.density_velocity(cell);
        assert_eq!(density[cell], units.density_from_lattice(rho));
        let u = units.velocity_vector_from_lattice(u.into());
        assert_eq!(&velocity[3 * cell..3 * cell + 3], u.as_slice());
    }
    let pvd = std::fs::read_to_string(path.parent().unwrap().join("f.pvd")).unwrap();
    assert!(pvd.contains("timestep=\"1.5e0\"") && pvd.contains("file=\"f_000000.vti\""), "{pvd}");
}

/// VTK's reader and ASE's, when Python has them: the values they read equal those written.
#[test]
fn vtk_and_ase_read_back_what_was_written() {
    let python = std::env::var("LBMD_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = Command::new(&python).args(["-c", "import vtk, ase"]).output();
    if !probe.is_ok_and(|o| o.status.success()) {
        eprintln!(
            "skipped: {python} cannot import vtk and ase (pip install vtk ase; LBMD_PYTHON names the interpreter)"
        );
        return;
    }
    let d = dir("python");
    let (fluid, units) = fields();
    let mut series = VtkSeries::new(&d, "f").unwrap();
    series.write(&fluid, &units, 0.0).unwrap();
    let (mut chain, _) = KremerGrest::chain(5, 6.0, 7).unwrap();
    chain.velocities_mut()[2] = Vector3::new(0.5, -1.0, 2.0);
    chain.drift(40.0); // crosses the box: wrapped and unwrapped differ
    for (positions, name) in [(Positions::Unwrapped, "unwrapped.xyz"), (Positions::Wrapped, "wrapped.xyz")] {
        let mut xyz = XyzWriter::create(d.join(name), positions).unwrap();
        xyz.write(&chain, 1.0).unwrap();
        xyz.write(&chain, 2.0).unwrap();
    }
    let mut lines = vec![];
    for cell in 0..fluid.n_nodes() {
        let (rho, u) = fluid.density_velocity(cell);
        let u = units.velocity_vector_from_lattice(u.into());
        lines.push(format!("0 {} {} {} {}", units.density_from_lattice(rho), u.x, u.y, u.z));
    }
    for i in 0..chain.len() {
        let (x, w) = (chain.unwrapped(i), chain.positions()[i]);
        lines.push(format!("1 {} {} {}", x.x, x.y, x.z));
        lines.push(format!("2 {} {} {}", w.x, w.y, w.z));
    }
    std::fs::write(d.join("expected.txt"), lines.join("\n")).unwrap();
    let script = r#"
import sys, vtk, ase.io
from vtk.util.numpy_support import vtk_to_numpy
d = sys.argv[1]
rows = [list(map(float, l.split())) for l in open(d + "/expected.txt")]
fluid = [r[1:] for r in rows if r[0] == 0]
reader = vtk.vtkXMLImageDataReader(); reader.SetFileName(d + "/f_000000.vti"); reader.Update()
img = reader.GetOutput()
assert img.GetDimensions() == (6, 5, 4), img.GetDimensions()
assert img.GetSpacing() == (0.5, 0.5, 0.5), img.GetSpacing()
rho = vtk_to_numpy(img.GetPointData().GetArray("density"))
u = vtk_to_numpy(img.GetPointData().GetArray("velocity"))
for c, r in enumerate(fluid):
    assert rho[c] == r[0] and list(u[c]) == r[1:], (c, rho[c], u[c], r)
for kind, name in [(1, "unwrapped.xyz"), (2, "wrapped.xyz")]:
    frames = ase.io.read(d + "/" + name, index=":")
    assert len(frames) == 2, len(frames)
    want = [r[1:] for r in rows if r[0] == kind]
    for f in frames:
        assert list(f.cell.lengths()) == [6.0, 6.0, 6.0], f.cell
        for got, w in zip(f.get_positions(), want):
            assert list(got) == w, (got, w)
    assert list(frames[0].arrays["velo"][2]) == [0.5, -1.0, 2.0], frames[0].arrays["velo"][2]
print("ok")
"#;
    let out = Command::new(&python).args(["-c", script]).arg(&d).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.contains("ok"), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn csv_refuses_a_row_of_the_wrong_length() {
    let path = dir("csv").join("x.csv");
    let mut csv = CsvWriter::create(&path, &[("time", "tau"), ("x", "a")]).unwrap();
    csv.row(&[1.0, 2.0]).unwrap();
    let e = csv.row(&[1.0]).unwrap_err();
    assert!(e.to_string().contains("valid is 2 (the header's columns)"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "time (tau),x (a)\n1,2\n");
}
