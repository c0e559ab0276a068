//! `lbmd` from Python: the scene, the beads, the couplings and the system of the Rust crate behind
//! a thin facade (pyo3), numpy arrays in and out, the crate's errors as Python exceptions.
//!
//! The facade picks the lattice (`lattice="D3Q19"` or `"D3Q18"`) and the bond potential (FENE or
//! harmonic) by value and monomorphises the system behind an enum here, not in the crate; the
//! pair potential is a truncated Lennard-Jones (WCA by default: the Kremer-Grest model). Every call that runs the
//! simulation releases the GIL. Arrays handed out are copies (the system rewrites its beads every
//! step, and a view would alias memory a later `run` changes); arrays handed in are read once.
//! Errors: a refused input raises `lbmd.SceneError` (a `ValueError`), a checkpoint or file
//! error `lbmd.CheckpointError` (an `OSError`), a run that stops (a non-finite state, a broken
//! bond) `lbmd.SimulationError` (a `RuntimeError`), each with the crate's message; a panic inside
//! the crate raises `lbmd.InternalError` (a `RuntimeError`) instead of crossing into Python.

use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard};

use lbmd::coupling::{FdtFriction as RustFdt, PlainFriction as RustPlain, Update};
use lbmd::lattice::{D3Q18, D3Q19, Lattice, Noise, Precision, Wall as RustWall};
use lbmd::nalgebra::Vector3;
use lbmd::output::{CsvWriter as RustCsv, Positions, VtkSeries as RustVtk, XyzWriter as RustXyz};
use lbmd::particles::{
    Fene as RustFene, ForceField, Harmonic as RustHarmonic, KremerGrest, Langevin as RustLangevin,
    LennardJones as RustLj, Particles as RustParticles, SimBox, Topology,
};
use lbmd::shapes::Shape as RustShape;
use lbmd::system::System as RustSystem;
use numpy::ndarray::{Array2, Array3, Array4};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArray4, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

/// The exception classes (several bases each, so defined in Python at import).
const EXCEPTIONS: &CStr = c"
class LbmdError(Exception):
    'An error of the lbmd crate; its text is the crate message.'
class SceneError(LbmdError, ValueError):
    'A refused input: the parameter, its value and the valid range.'
class CheckpointError(LbmdError, OSError):
    'A checkpoint or output file that cannot be written, read or restored.'
class SimulationError(LbmdError, RuntimeError):
    'A run that stopped: a non-finite state, a broken bond, a bead in a wall.'
class InternalError(LbmdError, RuntimeError):
    'A panic inside lbmd (a bug: please report it); the system is no longer usable.'
";

static ERRORS: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// The exception class `name` of [`EXCEPTIONS`].
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    let module = ERRORS
        .get_or_try_init(py, || PyModule::from_code(py, EXCEPTIONS, c"lbmd_errors.py", c"lbmd").map(Bound::unbind))?;
    Ok(module.bind(py).getattr(name)?.cast_into::<PyType>()?)
}

/// The crate's error as the Python exception of its kind.
fn raise(py: Python<'_>, e: lbmd::Error) -> PyErr {
    use lbmd::Error as E;
    let name = match &e {
        E::InvalidParameter { .. } | E::SceneMismatch { .. } => "SceneError",
        E::Io { .. } | E::CheckpointCorrupt { .. } | E::CheckpointVersion { .. } | E::CheckpointMismatch { .. } => {
            "CheckpointError"
        }
        _ => "SimulationError",
    };
    match class(py, name) {
        Ok(c) => PyErr::from_type(c, e.to_string()),
        Err(err) => err,
    }
}

/// Runs `f` without the GIL, a panic turned into `lbmd.InternalError` and an error into its
/// exception.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> lbmd::Result<T> + Send) -> PyResult<T> {
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(raise(py, e)),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(match class(py, "InternalError") {
                Ok(c) => PyErr::from_type(c, format!("lbmd panicked (a bug, please report it): {msg}")),
                Err(err) => err,
            })
        }
    }
}

/// `(N, 3)` array of vectors (a copy).
fn vectors<'py>(py: Python<'py>, v: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| [x.x, x.y, x.z]).collect();
    Array2::from_shape_vec((v.len(), 3), flat).expect("3 per vector").into_pyarray(py)
}

/// The rows of an `(N, 3)` array as vectors.
fn rows(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vector3<f64>>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(PyValueError::new_err(format!("{name}: an (N, 3) array, not {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect())
}

/// A scene in its own units (`lbmd::scene::Scene`): the same names, units and defaults as the
/// Rust struct (Lennard-Jones units: the solvent of Ahlrichs & Duenweg 1999 on 16^3 nodes).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Scene {
    /// Lattice nodes along x, y, z; the box is `grid * a`.
    #[pyo3(get, set)]
    grid: [usize; 3],
    /// Lattice spacing (length).
    #[pyo3(get, set)]
    a: f64,
    /// LB time step (time).
    #[pyo3(get, set)]
    tau: f64,
    /// MD time step; `tau / dt` a whole number.
    #[pyo3(get, set)]
    dt: f64,
    /// Solvent mass density (mass / length^3).
    #[pyo3(get, set)]
    density: f64,
    /// Kinematic viscosity (length^2 / time).
    #[pyo3(get, set)]
    viscosity: f64,
    /// `k_B T` (energy); 0: a deterministic fluid.
    #[pyo3(get, set)]
    kt: f64,
    /// Thermalised modes at `kt > 0`: "all_modes", "stress" or "none".
    #[pyo3(get, set)]
    noise: String,
    /// Seed of the fluid's noise.
    #[pyo3(get, set)]
    seed: u64,
    /// Storage of the populations: "f64" or "f32".
    #[pyo3(get, set)]
    precision: String,
}

/// The noise models by their Python names.
const NOISES: [(&str, Noise); 3] = [("all_modes", Noise::AllModes), ("stress", Noise::Stress), ("none", Noise::None)];

impl Scene {
    fn rust(&self) -> lbmd::Result<lbmd::scene::Scene> {
        let Some(&(_, noise)) = NOISES.iter().find(|(name, _)| *name == self.noise) else {
            return Err(lbmd::Error::invalid("noise", &self.noise, "\"all_modes\", \"stress\" or \"none\""));
        };
        let precision: Precision = self.precision.parse()?;
        Ok(lbmd::scene::Scene {
            grid: self.grid,
            a: self.a,
            tau: self.tau,
            dt: self.dt,
            density: self.density,
            viscosity: self.viscosity,
            kt: self.kt,
            noise,
            seed: self.seed,
            precision,
        })
    }
}

#[pymethods]
impl Scene {
    #[new]
    #[pyo3(signature = (*, grid = None, a = None, tau = None, dt = None, density = None, viscosity = None,
        kt = None, noise = None, seed = None, precision = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        grid: Option<[usize; 3]>,
        a: Option<f64>,
        tau: Option<f64>,
        dt: Option<f64>,
        density: Option<f64>,
        viscosity: Option<f64>,
        kt: Option<f64>,
        noise: Option<String>,
        seed: Option<u64>,
        precision: Option<String>,
    ) -> Self {
        let d = lbmd::scene::Scene::default();
        Scene {
            grid: grid.unwrap_or(d.grid),
            a: a.unwrap_or(d.a),
            tau: tau.unwrap_or(d.tau),
            dt: dt.unwrap_or(d.dt),
            density: density.unwrap_or(d.density),
            viscosity: viscosity.unwrap_or(d.viscosity),
            kt: kt.unwrap_or(d.kt),
            noise: noise.unwrap_or_else(|| {
                NOISES.iter().find(|(_, n)| *n == d.noise).map_or("all_modes", |(name, _)| name).to_string()
            }),
            seed: seed.unwrap_or(d.seed),
            precision: precision.unwrap_or_else(|| d.precision.name().to_string()),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(grid={:?}, a={}, tau={}, dt={}, density={}, viscosity={}, kt={}, noise={:?}, seed={}, precision={:?})",
            self.grid,
            self.a,
            self.tau,
            self.dt,
            self.density,
            self.viscosity,
            self.kt,
            self.noise,
            self.seed,
            self.precision
        )
    }
}

/// A Lennard-Jones pair potential, truncated and shifted (`lbmd::particles::LennardJones`).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct LennardJones(RustLj);

#[pymethods]
impl LennardJones {
    /// `4 epsilon ((sigma / r)^12 - (sigma / r)^6)`, cut and shifted at `cutoff`.
    #[new]
    fn new(py: Python<'_>, epsilon: f64, sigma: f64, cutoff: f64) -> PyResult<Self> {
        RustLj::new(epsilon, sigma, cutoff).map(LennardJones).map_err(|e| raise(py, e))
    }
    /// The purely repulsive WCA potential (cut at `2^(1/6) sigma`).
    #[staticmethod]
    fn wca(py: Python<'_>, epsilon: f64, sigma: f64) -> PyResult<Self> {
        RustLj::wca(epsilon, sigma).map(LennardJones).map_err(|e| raise(py, e))
    }
}

/// The FENE bond `-k r0^2 / 2 ln(1 - (r / r0)^2)` (`lbmd::particles::Fene`).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Fene(RustFene);

#[pymethods]
impl Fene {
    #[new]
    fn new(py: Python<'_>, k: f64, r0: f64) -> PyResult<Self> {
        RustFene::new(k, r0).map(Fene).map_err(|e| raise(py, e))
    }
    /// Kremer & Grest's `k = 30 epsilon / sigma^2`, `r0 = 1.5 sigma`.
    #[staticmethod]
    fn kremer_grest() -> Self {
        Fene(RustFene::kremer_grest())
    }
}

/// The harmonic bond `k (r - r0)^2 / 2` (`lbmd::particles::Harmonic`).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Harmonic(RustHarmonic);

#[pymethods]
impl Harmonic {
    #[new]
    fn new(py: Python<'_>, k: f64, r0: f64) -> PyResult<Self> {
        RustHarmonic::new(k, r0).map(Harmonic).map_err(|e| raise(py, e))
    }
}

/// A bond potential chosen in Python.
#[derive(Clone)]
enum Bond {
    Fene(RustFene),
    Harmonic(RustHarmonic),
}

/// Beads and their force field: one pair potential between every pair of types, one bond
/// potential along the bonds, and wall potentials (by default the Kremer-Grest model: WCA of
/// `epsilon = sigma = 1`, FENE of `k = 30`, `r0 = 1.5`).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Beads {
    particles: RustParticles,
    topology: Topology,
    pair: RustLj,
    bond: Bond,
    walls: Vec<(RustShape, RustLj)>,
}

impl Beads {
    /// The force field with bond potential `bond`.
    fn force_field<B: lbmd::particles::BondPotential>(&self, bond: B) -> ForceField<RustLj, B> {
        let n = self.particles.kinds().iter().max().map_or(1, |&k| k as usize + 1);
        let mut ff = ForceField::new(n);
        for a in 0..n {
            for b in a..n {
                ff = ff.with_pair(a, b, self.pair);
            }
        }
        let mut ff = ff.with_bonds(self.topology.clone(), bond);
        for (shape, potential) in &self.walls {
            ff = ff.with_wall(shape.clone(), *potential);
        }
        ff
    }
}

#[pymethods]
impl Beads {
    /// `positions` (N, 3) in a periodic box of edges `box` (the scene's units), optionally
    /// `velocities` (N, 3), `masses` (N), `types` (N; `T0`, `T1`, ... in XYZ frames; the pair
    /// potential acts between every pair of types), `bonds` (M, 2) of bead indices, the `pair`
    /// potential (an `lbmd.LennardJones`; WCA by default) and the `bond` potential (an
    /// `lbmd.Fene` or `lbmd.Harmonic`; Kremer-Grest's FENE by default).
    #[new]
    #[pyo3(signature = (positions, r#box, *, velocities = None, masses = None, types = None, bonds = None,
        pair = None, bond = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        positions: PyReadonlyArray2<'_, f64>,
        r#box: [f64; 3],
        velocities: Option<PyReadonlyArray2<'_, f64>>,
        masses: Option<Vec<f64>>,
        types: Option<Vec<u32>>,
        bonds: Option<Vec<[u64; 2]>>,
        pair: Option<LennardJones>,
        bond: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let x = rows("positions", &positions)?;
        let v = match &velocities {
            Some(v) => rows("velocities", v)?,
            None => vec![Vector3::zeros(); x.len()],
        };
        let m = masses.unwrap_or_else(|| vec![1.0; x.len()]);
        let t = types.unwrap_or_else(|| vec![0; x.len()]);
        if v.len() != x.len() || m.len() != x.len() || t.len() != x.len() {
            return Err(PyValueError::new_err(format!(
                "velocities, masses and types: one per bead ({} positions; {} velocities, {} masses, {} types)",
                x.len(),
                v.len(),
                m.len(),
                t.len()
            )));
        }
        let bond = match &bond {
            None => Bond::Fene(RustFene::kremer_grest()),
            Some(b) => match (b.extract::<Fene>(), b.extract::<Harmonic>()) {
                (Ok(f), _) => Bond::Fene(f.0),
                (_, Ok(h)) => Bond::Harmonic(h.0),
                _ => return Err(PyValueError::new_err("bond: an lbmd.Fene or an lbmd.Harmonic")),
            },
        };
        let built = (|| {
            let mut p = RustParticles::new(SimBox::new(r#box)?);
            for (((x, v), m), t) in x.iter().zip(&v).zip(&m).zip(&t) {
                p.add(*x, *v, *m, *t)?;
            }
            let mut topology = Topology::new();
            for [i, j] in bonds.unwrap_or_default() {
                topology.add_bond(i, j)?;
            }
            let pair = match pair {
                Some(p) => p.0,
                None => RustLj::wca(1.0, 1.0)?,
            };
            Ok(Beads { particles: p, topology, pair, bond, walls: vec![] })
        })();
        built.map_err(|e| raise(py, e))
    }

    /// A self-avoiding Kremer-Grest chain of `n` beads in a cubic box of edge `box_length`
    /// (Lennard-Jones units), from `seed`.
    #[staticmethod]
    fn kremer_grest_chain(py: Python<'_>, n: usize, box_length: f64, seed: u64) -> PyResult<Self> {
        let (particles, force_field) = KremerGrest::chain(n, box_length, seed).map_err(|e| raise(py, e))?;
        let pair = RustLj::wca(1.0, 1.0).map_err(|e| raise(py, e))?;
        let topology = force_field.topology().clone();
        Ok(Beads { particles, topology, pair, bond: Bond::Fene(RustFene::kremer_grest()), walls: vec![] })
    }

    /// These beads kept out of `shape` by a WCA potential of `epsilon` and `sigma` of their
    /// distance from its surface (give the same shape as a fluid wall: `lbmd.Wall`).
    fn with_wall(&self, py: Python<'_>, shape: Shape, epsilon: f64, sigma: f64) -> PyResult<Self> {
        let wca = RustLj::wca(epsilon, sigma).map_err(|e| raise(py, e))?;
        let mut beads = self.clone();
        beads.walls.push((shape.0, wca));
        Ok(beads)
    }

    fn __len__(&self) -> usize {
        self.particles.len()
    }

    /// Positions, folded into the box (a copy, (N, 3)).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, self.particles.positions())
    }
}

/// Friction with the fluctuation-dissipation-correct random force (AD98 eqs. 17, 20).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct FdtFriction(RustFdt);

#[pymethods]
impl FdtFriction {
    /// Friction `zeta` (mass / time), the random force from `seed`; `update` "explicit" (AD98)
    /// or "midpoint" (exact bead temperature at any friction).
    #[new]
    #[pyo3(signature = (zeta, seed, *, update = "explicit"))]
    fn new(py: Python<'_>, zeta: f64, seed: u64, update: &str) -> PyResult<Self> {
        let made = (|| Ok(RustFdt::new(zeta, seed)?.with_update(update_of(update)?)))();
        made.map(FdtFriction).map_err(|e| raise(py, e))
    }
}

/// The update named `name`.
fn update_of(name: &str) -> lbmd::Result<Update> {
    match name {
        "explicit" => Ok(Update::Explicit),
        "midpoint" => Ok(Update::Midpoint),
        other => Err(lbmd::Error::invalid("update", other, "\"explicit\" or \"midpoint\"")),
    }
}

/// The plain friction `F = -zeta (V - u(R))` (AD98 eqs. 9-10), without a random force.
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct PlainFriction(RustPlain);

#[pymethods]
impl PlainFriction {
    /// Friction `zeta` (mass / time); `update` as for `FdtFriction`.
    #[new]
    #[pyo3(signature = (zeta, *, update = "explicit"))]
    fn new(py: Python<'_>, zeta: f64, update: &str) -> PyResult<Self> {
        let made = (|| Ok(RustPlain::new(zeta)?.with_update(update_of(update)?)))();
        made.map(PlainFriction).map_err(|e| raise(py, e))
    }
}

/// A Langevin thermostat of friction `zeta` at the scene's `kt` (`lbmd::particles::Langevin`):
/// beads in an implicit solvent, without a fluid (no hydrodynamic interactions; the control of
/// a run in the LB fluid).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Langevin {
    zeta: f64,
    seed: u64,
}

#[pymethods]
impl Langevin {
    #[new]
    fn new(py: Python<'_>, zeta: f64, seed: u64) -> PyResult<Self> {
        RustLangevin::new(0.0, zeta, seed).map_err(|e| raise(py, e))?;
        Ok(Langevin { zeta, seed })
    }
}

/// Lees-Edwards faces in the scene's units (`lbmd::lees_edwards::LeesEdwards`): the box's image
/// one edge up along axis `normal` (0, 1, 2) slides along axis `shear`, steadily at `velocity`,
/// or by `amplitude sin(omega t)`; `sampling` "spectral" (default), "variance-preserving" or
/// "linear" (the crossing populations' sampling).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct LeesEdwards(lbmd::lees_edwards::LeesEdwards);

#[pymethods]
impl LeesEdwards {
    #[new]
    #[pyo3(signature = (normal, shear, *, velocity = None, amplitude = None, omega = None, sampling = "spectral"))]
    fn new(
        py: Python<'_>,
        normal: usize,
        shear: usize,
        velocity: Option<f64>,
        amplitude: Option<f64>,
        omega: Option<f64>,
        sampling: &str,
    ) -> PyResult<Self> {
        use lbmd::lees_edwards::{LeesEdwards as Le, ShearInterpolation as Si};
        let le = match (velocity, amplitude, omega) {
            (Some(v), None, None) => Le::steady(normal, shear, v),
            (None, Some(a), Some(w)) => Le::oscillatory(normal, shear, a, w),
            _ => return Err(PyValueError::new_err("LeesEdwards: velocity= (steady), or amplitude= and omega=")),
        };
        let sampling = match sampling {
            "spectral" => Si::Spectral,
            "variance-preserving" => Si::VariancePreserving,
            "linear" => Si::Linear,
            other => {
                return Err(raise(
                    py,
                    lbmd::Error::invalid("sampling", other, "\"spectral\", \"variance-preserving\" or \"linear\""),
                ));
            }
        };
        let le = le.with_interpolation(sampling);
        le.validate().map_err(|e| raise(py, e))?;
        Ok(LeesEdwards(le))
    }
}

/// A region of space in the scene's units (`lbmd::shapes::Shape`): where a wall is solid, or
/// what a wall potential keeps beads out of.
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Shape(RustShape);

#[pymethods]
impl Shape {
    /// The solid side `n . r < offset` of a plane (`normal` points into the fluid).
    #[staticmethod]
    fn half_space(normal: [f64; 3], offset: f64) -> Self {
        Shape(RustShape::half_space(normal, offset))
    }
    /// The layer `lower < n . r < upper`.
    #[staticmethod]
    fn slab(normal: [f64; 3], lower: f64, upper: f64) -> Self {
        Shape(RustShape::slab(normal, lower, upper))
    }
    /// The infinite cylinder of `radius` around the line through `centre` along `axis`.
    #[staticmethod]
    fn cylinder(centre: [f64; 3], axis: [f64; 3], radius: f64) -> Self {
        Shape(RustShape::cylinder(centre, axis, radius))
    }
    /// The ball of `radius` around `centre`.
    #[staticmethod]
    fn sphere(centre: [f64; 3], radius: f64) -> Self {
        Shape(RustShape::sphere(centre, radius))
    }
    /// The box between the corners `lower` and `upper`.
    #[staticmethod]
    fn cuboid(lower: [f64; 3], upper: [f64; 3]) -> Self {
        Shape(RustShape::cuboid(lower, upper))
    }
    /// Everything outside this shape.
    fn complement(&self) -> Self {
        Shape(self.0.clone().complement())
    }
    fn __repr__(&self) -> String {
        format!("{:?}", self.0)
    }
}

/// A wall of the fluid: a solid `shape` whose surface moves with `velocity` (scene units; at
/// rest by default), with half-way bounce-back (`lbmd::lattice::Wall`).
#[pyclass(module = "lbmd", from_py_object)]
#[derive(Clone)]
struct Wall(RustWall);

#[pymethods]
impl Wall {
    #[new]
    #[pyo3(signature = (shape, velocity = [0.0; 3]))]
    fn new(shape: Shape, velocity: [f64; 3]) -> Self {
        Wall(RustWall::moving(shape.0, velocity))
    }
}

/// A system on either lattice with either bond potential.
enum Lattices {
    D3Q19Fene(RustSystem<D3Q19, RustLj, RustFene>),
    D3Q19Harmonic(RustSystem<D3Q19, RustLj, RustHarmonic>),
    D3Q18Fene(RustSystem<D3Q18, RustLj, RustFene>),
    D3Q18Harmonic(RustSystem<D3Q18, RustLj, RustHarmonic>),
}

/// `$body` with `$s` bound to the system of whichever lattice and bond.
macro_rules! on_lattice {
    ($inner:expr, $s:ident => $body:expr) => {
        match $inner {
            Lattices::D3Q19Fene($s) => $body,
            Lattices::D3Q19Harmonic($s) => $body,
            Lattices::D3Q18Fene($s) => $body,
            Lattices::D3Q18Harmonic($s) => $body,
        }
    };
}

/// A coupling chosen in Python.
enum Choice {
    Fdt(RustFdt),
    Plain(RustPlain),
}

impl Choice {
    fn of(c: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(f) = c.extract::<FdtFriction>() {
            Ok(Choice::Fdt(f.0))
        } else if let Ok(p) = c.extract::<PlainFriction>() {
            Ok(Choice::Plain(p.0))
        } else {
            Err(PyValueError::new_err("coupling: an lbmd.FdtFriction or an lbmd.PlainFriction"))
        }
    }
}

/// What a system is built from besides its scene.
struct Parts<'a> {
    coupling: Option<Choice>,
    walls: &'a [Wall],
    thermostat: Option<Langevin>,
    lees_edwards: Option<LeesEdwards>,
}

/// The system of `scene` on lattice `L` with bond potential `B`, with the beads (and their
/// force field's bond potential `bond`) and the other parts given: with a thermostat, the beads
/// alone in the scene's units (no fluid).
fn build<L: Lattice, B: lbmd::particles::BondPotential>(
    scene: &lbmd::scene::Scene,
    beads: Option<(&Beads, B)>,
    Parts { coupling, walls, thermostat, lees_edwards }: Parts<'_>,
) -> lbmd::Result<RustSystem<L, RustLj, B>> {
    let mut b = match thermostat {
        Some(t) => {
            let mut langevin = RustLangevin::new(scene.kt, t.zeta, t.seed)?;
            // In a sheared box the implicit solvent flows with the box's linear profile.
            if let Some(le) = &lees_edwards {
                let simbox = beads.as_ref().map_or(scene.simbox(), |(b, _)| Ok(*b.particles.simbox()))?;
                let flow = lbmd::particles::ImposedFlow::lees_edwards(&simbox.with_lees_edwards(le.0)?)?;
                langevin = langevin.with_flow(flow)?;
            }
            lbmd::system::SystemBuilder::<L, RustLj, B>::new()
                .units(scene.units()?)
                .substeps(scene.substeps()?)
                .thermostat(langevin)
        }
        None => scene.system_on::<L, RustLj, B>()?,
    };
    for w in walls {
        b = b.wall(w.0.clone());
    }
    if let Some((beads, bond)) = beads {
        b = b.beads(beads.particles.clone(), beads.force_field(bond));
    }
    if let Some(le) = lees_edwards {
        b = b.lees_edwards(le.0);
    }
    match coupling {
        Some(Choice::Fdt(f)) => b = b.coupling(f),
        Some(Choice::Plain(p)) => b = b.coupling(p),
        None => {}
    }
    b.build()
}

/// A scene's fluid, beads and coupling, stepped together (`lbmd::system::System`).
#[pyclass(module = "lbmd")]
struct System {
    /// Behind a lock: a system is `Send` but not `Sync` (its coupling is a `Box<dyn Coupling +
    /// Send>`), and Python may call it from any thread.
    inner: Mutex<Lattices>,
}

#[pymethods]
impl System {
    /// The system of `scene` on `lattice` ("D3Q19" or "D3Q18"), with `beads` (an `lbmd.Beads`)
    /// coupled by `coupling` (an `lbmd.FdtFriction` or `lbmd.PlainFriction`), and the fluid's
    /// `walls` (`lbmd.Wall`s); or, with a `thermostat` (an `lbmd.Langevin`), the beads alone in
    /// an implicit solvent at the scene's `kt` (no fluid, so no coupling and no walls). With
    /// `lees_edwards` (an `lbmd.LeesEdwards`) the box is sheared: the fluid, the beads' box, and
    /// a Langevin solvent's flow (the box's linear profile).
    #[new]
    #[pyo3(signature = (scene, *, beads = None, coupling = None, walls = vec![], thermostat = None, lattice = "D3Q19",
        lees_edwards = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scene: Scene,
        beads: Option<Beads>,
        coupling: Option<Bound<'_, PyAny>>,
        walls: Vec<Wall>,
        thermostat: Option<Langevin>,
        lattice: &str,
        lees_edwards: Option<LeesEdwards>,
    ) -> PyResult<Self> {
        let scene = scene.rust().map_err(|e| raise(py, e))?;
        let coupling = coupling.as_ref().map(Choice::of).transpose()?;
        let beads = beads.as_ref();
        let parts = Parts { coupling, walls: &walls, thermostat, lees_edwards };
        // A system type per lattice and bond potential; FENE also where there are no bonds.
        let fene = |b: &Beads| match b.bond {
            Bond::Fene(f) => f,
            Bond::Harmonic(_) => RustFene::kremer_grest(),
        };
        let inner = match (lattice, beads.map(|b| b.bond.clone())) {
            ("D3Q19", Some(Bond::Harmonic(h))) => {
                build::<D3Q19, _>(&scene, beads.map(|b| (b, h)), parts).map(Lattices::D3Q19Harmonic)
            }
            ("D3Q19", _) => build::<D3Q19, _>(&scene, beads.map(|b| (b, fene(b))), parts).map(Lattices::D3Q19Fene),
            ("D3Q18", Some(Bond::Harmonic(h))) => {
                build::<D3Q18, _>(&scene, beads.map(|b| (b, h)), parts).map(Lattices::D3Q18Harmonic)
            }
            ("D3Q18", _) => build::<D3Q18, _>(&scene, beads.map(|b| (b, fene(b))), parts).map(Lattices::D3Q18Fene),
            (other, _) => Err(lbmd::Error::invalid("lattice", other, "\"D3Q19\" or \"D3Q18\"")),
        };
        Ok(System { inner: Mutex::new(inner.map_err(|e| raise(py, e))?) })
    }

    /// `steps` LB steps, without the GIL (other Python threads run meanwhile).
    fn run(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let mut inner = self.lock();
        let inner = &mut *inner;
        detached(py, || on_lattice!(inner, s => s.run(steps)))
    }

    /// `steps` LB steps, calling `callback(system)` after every `every`-th (with the GIL; the
    /// steps between run without it).
    fn run_with(slf: &Bound<'_, Self>, steps: u64, every: u64, callback: Bound<'_, PyAny>) -> PyResult<()> {
        let py = slf.py();
        if every == 0 {
            return Err(raise(py, lbmd::Error::invalid("steps between measurements", 0, ">= 1")));
        }
        let mut done = 0;
        while done < steps {
            let n = every.min(steps - done);
            slf.borrow_mut().run(py, n)?;
            done += n;
            if n == every {
                callback.call1((slf,))?;
            }
        }
        Ok(())
    }

    /// LB steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        on_lattice!(&*self.lock(), s => s.steps())
    }

    /// Simulated time (scene units).
    #[getter]
    fn time(&self) -> f64 {
        on_lattice!(&*self.lock(), s => s.time())
    }

    /// The MD time step (scene units).
    #[getter]
    fn dt(&self) -> f64 {
        on_lattice!(&*self.lock(), s => s.dt())
    }

    /// Bead positions, folded into the box (a copy, (N, 3)); empty without beads.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        on_lattice!(&*self.lock(), s => vectors(py, s.particles().map_or(&[][..], |p| p.positions())))
    }

    /// Bead positions continued across the periodic boundaries (a copy, (N, 3)).
    #[getter]
    fn unwrapped_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let unwrapped = on_lattice!(&*self.lock(), s => match s.particles() {
            Some(p) => p.unwrapped_positions(0..p.len()),
            None => Ok(vec![]),
        });
        Ok(vectors(py, &unwrapped.map_err(|e| raise(py, e))?))
    }

    /// Bead velocities (a copy, (N, 3)).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        on_lattice!(&*self.lock(), s => vectors(py, s.particles().map_or(&[][..], |p| p.velocities())))
    }

    /// Forces on the beads at the last step (a copy, (N, 3)).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        on_lattice!(&*self.lock(), s => vectors(py, s.particles().map_or(&[][..], |p| p.forces())))
    }

    /// The beads' ids, in the order of the arrays (a copy).
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        on_lattice!(&*self.lock(), s => s.particles().map_or(vec![], |p| p.ids().to_vec()).into_pyarray(py))
    }

    /// The beads' kinetic temperature (energy).
    fn temperature(&self) -> f64 {
        on_lattice!(&*self.lock(), s => s.particles().map_or(0.0, |p| p.temperature()))
    }

    /// The conserved momentum of fluid, beads and walls (scene units, 3 values).
    fn total_momentum(&self) -> [f64; 3] {
        on_lattice!(&*self.lock(), s => s.total_momentum().into())
    }

    /// The fluid's density at every node, `(nx, ny, nz)` (scene units; a copy).
    fn fluid_density<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (grid, values) = self.fields(py, 1)?;
        Ok(Array3::from_shape_vec(grid, values).expect("one value per node").into_pyarray(py))
    }

    /// The fluid's velocity at every node, `(nx, ny, nz, 3)` (scene units; a copy).
    fn fluid_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray4<f64>>> {
        let ((nx, ny, nz), values) = self.fields(py, 3)?;
        Ok(Array4::from_shape_vec((nx, ny, nz, 3), values).expect("three values per node").into_pyarray(py))
    }

    /// Sets a uniform body force density on the fluid (scene units: force / length^3).
    fn set_body_force(&self, py: Python<'_>, force_density: [f64; 3]) -> PyResult<()> {
        on_lattice!(&mut *self.lock(), s => s.set_body_force(Vector3::from(force_density))).map_err(|e| raise(py, e))
    }

    /// The force on each wall in the last LB step (scene units), `(walls, 3)`.
    fn wall_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        on_lattice!(&*self.lock(), s => {
            let f: Vec<Vector3<f64>> = s.fluid().map_or(vec![], |fl| {
                (0..fl.walls().len()).map(|w| {
                    Vector3::from(fl.wall_force(w)).map(|p| s.units().momentum_from_lattice(p) / s.units().tau)
                }).collect()
            });
            vectors(py, &f)
        })
    }

    /// A 64-bit hash of the fluid's and the beads' state, bit for bit (equal hashes: the same
    /// state; 0 for a part the scene does not have).
    fn fingerprint(&self) -> (u64, u64) {
        on_lattice!(&*self.lock(), s => (
            s.fluid().map_or(0, |f| f.fingerprint()),
            s.particles().map_or(0, |p| p.fingerprint()),
        ))
    }

    /// Writes a checkpoint (atomically): a restore continues bit for bit.
    fn write_checkpoint(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let mut inner = self.lock();
        let inner = &mut *inner;
        detached(py, || on_lattice!(inner, s => s.write_checkpoint(&path)))
    }

    /// Restores a checkpoint of a system built from the same scene (refused, naming the
    /// difference, otherwise).
    fn restore(&mut self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let mut inner = self.lock();
        let inner = &mut *inner;
        detached(py, || on_lattice!(inner, s => s.restore(&path)))
    }
}

impl System {
    /// The system (a poisoned lock is taken over: a panic inside a run is caught before the
    /// lock is released, and raises `lbmd.InternalError`).
    fn lock(&self) -> MutexGuard<'_, Lattices> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Per node in the order of an `(nx, ny, nz, k)` array, the density (`k = 1`) or the
    /// velocity (`k = 3`), in scene units.
    fn fields(&self, py: Python<'_>, k: usize) -> PyResult<((usize, usize, usize), Vec<f64>)> {
        on_lattice!(&*self.lock(), s => {
            let Some(fluid) = s.fluid() else {
                return Err(raise(py, lbmd::Error::invalid("fluid field", "of a scene without a fluid", "a scene with a fluid")));
            };
            let units = s.units();
            let [nx, ny, nz] = fluid.size();
            let mut out = Vec::with_capacity(k * nx * ny * nz);
            for x in 0..nx {
                for y in 0..ny {
                    for z in 0..nz {
                        let (rho, u) = fluid.density_velocity(fluid.node(x, y, z));
                        if k == 1 {
                            out.push(units.density_from_lattice(rho));
                        } else {
                            out.extend(units.velocity_vector_from_lattice(u.into()).iter());
                        }
                    }
                }
            }
            Ok(((nx, ny, nz), out))
        })
    }
}

/// A series of VTK image-data frames of the fluid (density, velocity, node kind) and its `.pvd`
/// index, for ParaView (`lbmd::output::VtkSeries`).
#[pyclass(module = "lbmd")]
struct VtkSeries(Mutex<RustVtk>);

#[pymethods]
impl VtkSeries {
    /// Frames `directory/name_000000.vti`, ... and the index `directory/name.pvd`.
    #[new]
    fn new(py: Python<'_>, directory: std::path::PathBuf, name: &str) -> PyResult<Self> {
        RustVtk::new(directory, name).map(|v| VtkSeries(Mutex::new(v))).map_err(|e| raise(py, e))
    }
    /// Writes `system`'s fluid as the next frame; returns its path.
    fn write(&self, py: Python<'_>, system: &System) -> PyResult<std::path::PathBuf> {
        let mut series = self.0.lock().unwrap_or_else(|e| e.into_inner());
        on_lattice!(&*system.lock(), s => match s.fluid() {
            Some(f) => series.write(f, &s.units(), s.time()),
            None => Err(lbmd::Error::invalid("VTK frame", "of a scene without a fluid", "a scene with a fluid")),
        })
        .map_err(|e| raise(py, e))
    }
}

/// An extended-XYZ trajectory of the beads, for OVITO, VMD and ASE (`lbmd::output::XyzWriter`).
#[pyclass(module = "lbmd")]
struct XyzWriter(Mutex<RustXyz>);

#[pymethods]
impl XyzWriter {
    /// A trajectory in `path`; positions folded into the box, or `unwrapped` across it.
    #[new]
    #[pyo3(signature = (path, *, unwrapped = false))]
    fn new(py: Python<'_>, path: std::path::PathBuf, unwrapped: bool) -> PyResult<Self> {
        let positions = if unwrapped { Positions::Unwrapped } else { Positions::Wrapped };
        RustXyz::create(path, positions).map(|w| XyzWriter(Mutex::new(w))).map_err(|e| raise(py, e))
    }
    /// Writes `system`'s beads as the next frame.
    fn write(&self, py: Python<'_>, system: &System) -> PyResult<()> {
        let mut xyz = self.0.lock().unwrap_or_else(|e| e.into_inner());
        on_lattice!(&*system.lock(), s => match s.particles() {
            Some(p) => xyz.write(p, s.time()),
            None => Err(lbmd::Error::invalid("XYZ frame", "of a scene without beads", "a scene with beads")),
        })
        .map_err(|e| raise(py, e))
    }
}

/// Observables as CSV, a header naming each column and its unit (`lbmd::output::CsvWriter`).
#[pyclass(module = "lbmd")]
struct CsvWriter(Mutex<RustCsv>);

#[pymethods]
impl CsvWriter {
    /// A new file at `path` with `columns`, a list of `(name, unit)` pairs.
    #[new]
    fn new(py: Python<'_>, path: std::path::PathBuf, columns: Vec<(String, String)>) -> PyResult<Self> {
        let columns: Vec<(&str, &str)> = columns.iter().map(|(n, u)| (n.as_str(), u.as_str())).collect();
        RustCsv::create(path, &columns).map(|w| CsvWriter(Mutex::new(w))).map_err(|e| raise(py, e))
    }
    /// Appends one row (as many values as columns), flushed at once.
    fn row(&self, py: Python<'_>, values: Vec<f64>) -> PyResult<()> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).row(&values).map_err(|e| raise(py, e))
    }
}

/// Panics inside the guard every call into the crate runs in: the test suite's check that a panic
/// becomes `lbmd.InternalError` (no input of the bound API is known to reach one).
#[pyfunction]
fn _panic_inside(py: Python<'_>, message: String) -> PyResult<()> {
    detached(py, move || -> lbmd::Result<()> { panic!("{message}") })
}

/// The module: `import lbmd`.
#[pymodule(name = "lbmd")]
fn lbmd_python(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scene>()?;
    m.add_class::<Beads>()?;
    m.add_class::<LennardJones>()?;
    m.add_class::<Fene>()?;
    m.add_class::<Harmonic>()?;
    m.add_class::<FdtFriction>()?;
    m.add_class::<PlainFriction>()?;
    m.add_class::<Langevin>()?;
    m.add_class::<LeesEdwards>()?;
    m.add_class::<System>()?;
    m.add_function(wrap_pyfunction!(_panic_inside, m)?)?;
    m.add_class::<Shape>()?;
    m.add_class::<Wall>()?;
    m.add_class::<VtkSeries>()?;
    m.add_class::<XyzWriter>()?;
    m.add_class::<CsvWriter>()?;
    for name in ["LbmdError", "SceneError", "CheckpointError", "SimulationError", "InternalError"] {
        m.add(name, class(py, name)?)?;
    }
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
