"""The Python package against the crate: refusals, the polymer numbers, exact restarts, copies,
the GIL released during a run (`pytest python/tests`, after `pip install ./python`)."""
import pathlib
import sys
import threading
import time

import numpy as np
import pytest

import lbmd

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
from polymer_in_solvent import polymer_in_solvent  # noqa: E402


# The Rust example's numbers (examples/polymer_in_solvent.rs, 100 000 steps; the Python program
# prints the same digits: docs/user-guide.md, "Python").
RUST_RG2 = (7.170, 0.491)
RUST_KT = (1.0231, 0.0067)


def chain_system(seed=1, **scene):
    return lbmd.System(lbmd.Scene(**scene), beads=lbmd.Beads.kremer_grest_chain(20, 16.0, seed=seed),
                       coupling=lbmd.FdtFriction(20.0, seed=2))


def test_scene_has_the_rust_defaults_and_names():
    s = lbmd.Scene()
    assert s.grid == [16, 16, 16] and s.density == 0.85 and s.viscosity == 2.4 and s.kt == 1.0
    assert s.noise == "all_modes" and s.precision == "f64"
    assert lbmd.Scene(grid=[8, 8, 8], kt=0.0).grid == [8, 8, 8]


@pytest.mark.parametrize("scene, words", [
    (dict(viscosity=-1.0), ["viscosity", "-1", "> 0"]),
    (dict(dt=0.003), ["dt", "whole number"]),
    (dict(precision="f16"), ["precision", "f16", "f64 or f32"]),
    (dict(noise="loud"), ["noise", "loud", "all_modes"]),
])
def test_a_refused_scene_raises_scene_error_naming_both_sides(scene, words):
    with pytest.raises(lbmd.SceneError) as e:
        lbmd.System(lbmd.Scene(**scene))
    assert isinstance(e.value, ValueError) and isinstance(e.value, lbmd.LbmdError)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_other_refusals_and_errors():
    with pytest.raises(lbmd.SceneError, match="lattice"):
        lbmd.System(lbmd.Scene(), lattice="D2Q9")
    with pytest.raises(lbmd.SceneError, match="zeta"):
        lbmd.FdtFriction(-1.0, seed=1)
    with pytest.raises(lbmd.CheckpointError) as e:
        chain_system().restore("/nonexistent/run.ckpt")
    assert isinstance(e.value, OSError)
    # Two beads on top of each other: the first forces are not finite.
    beads = lbmd.Beads(np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]), [16.0, 16.0, 16.0])
    with pytest.raises(lbmd.SimulationError) as e:
        lbmd.System(lbmd.Scene(), beads=beads, coupling=lbmd.FdtFriction(20.0, seed=2))
    assert isinstance(e.value, RuntimeError)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        lbmd.Beads(np.zeros((3, 2)), [16.0, 16.0, 16.0])


def test_beads_from_arrays_with_bonds_run():
    x = np.array([[4.0, 4.0, 4.0], [5.0, 4.0, 4.0], [6.0, 4.0, 4.0]])
    beads = lbmd.Beads(x, [16.0, 16.0, 16.0], velocities=np.zeros((3, 3)), bonds=[[0, 1], [1, 2]])
    assert len(beads) == 3 and np.array_equal(beads.positions, x)
    s = lbmd.System(lbmd.Scene(), beads=beads, coupling=lbmd.PlainFriction(20.0), lattice="D3Q18")
    s.run(20)
    assert s.steps == 20 and np.isfinite(s.positions).all() and list(s.ids) == [0, 1, 2]
    typed = lbmd.Beads(x, [16.0, 16.0, 16.0], types=[0, 1, 1], bonds=[[0, 1], [1, 2]])
    t = lbmd.System(lbmd.Scene(), beads=typed, coupling=lbmd.PlainFriction(20.0), lattice="D3Q18")
    t.run(20)
    assert np.array_equal(t.positions, s.positions)  # types are labels: the same WCA for every pair
    # The potentials chosen by value: a harmonic chain with a cut Lennard-Jones pair.
    springs = lbmd.Beads(x, [16.0, 16.0, 16.0], bonds=[[0, 1], [1, 2]], pair=lbmd.LennardJones(1.0, 1.0, 2.5),
                         bond=lbmd.Harmonic(100.0, 1.0))
    h = lbmd.System(lbmd.Scene(), beads=springs, coupling=lbmd.FdtFriction(20.0, seed=2))
    h.run(50)
    r = np.linalg.norm(h.unwrapped_positions[1:] - h.unwrapped_positions[:-1], axis=1)
    assert np.all(abs(r - 1.0) < 0.5), r
    with pytest.raises(ValueError, match="lbmd.Fene or an lbmd.Harmonic"):
        lbmd.Beads(x, [16.0, 16.0, 16.0], bond=lbmd.LennardJones.wca(1.0, 1.0))
    with pytest.raises(lbmd.SceneError, match="FENE R0"):
        lbmd.Fene(30.0, -1.0)


def test_arrays_are_copies_with_the_shapes_of_the_docs():
    s = chain_system()
    s.run(10)
    x = s.positions
    assert x.shape == (20, 3) and s.velocities.shape == (20, 3) and s.forces.shape == (20, 3)
    x[:] = 0.0  # a copy: the system keeps its beads
    assert not np.array_equal(s.positions, x)
    rho, u = s.fluid_density(), s.fluid_velocity()
    assert rho.shape == (16, 16, 16) and u.shape == (16, 16, 16, 3)
    # Mass is conserved: the mean density is the scene's.
    assert abs(rho.mean() - 0.85) < 1e-12


def test_checkpoint_round_trip_is_bit_identical(tmp_path):
    path = tmp_path / "run.ckpt"
    a = chain_system()
    a.run(50)
    a.write_checkpoint(path)
    a.run(50)
    b = chain_system()
    b.restore(path)
    assert b.steps == 50
    b.run(50)
    assert a.fingerprint() == b.fingerprint()
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.fluid_velocity(), b.fluid_velocity())
    with pytest.raises(lbmd.CheckpointError, match="fluid"):
        chain_system(viscosity=2.0).restore(path)


def test_the_readme_system_is_the_rust_one_bit_for_bit():
    # The Rust test polymer_solution::the_readme_system_has_the_fingerprints_python_checks
    # asserts the same file for the same system.
    want = (pathlib.Path(__file__).parent / "readme_fingerprints.txt").read_text().strip()
    s = chain_system()
    s.run(200)
    assert "%016x %016x" % s.fingerprint() == want


def test_run_with_calls_back_every_every_steps():
    s = chain_system()
    times = []
    s.run_with(25, 10, lambda sys_: times.append(sys_.steps))
    assert times == [10, 20] and s.steps == 25


def test_run_releases_the_gil():
    s = chain_system()
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    before = len(ticks)
    s.run(1500)
    during = len(ticks) - before
    stop.set()
    t.join()
    assert during > 20, f"the other thread ran {during} times during run()"


def test_the_polymer_program_gives_the_rust_numbers():
    # The same system as the Rust example's, shortened to 20 000 steps: within errors of its
    # 100 000-step numbers.
    (rg2, rg2_err), (kt, kt_err) = polymer_in_solvent(20_000)
    assert abs(rg2 - RUST_RG2[0]) < 3 * np.hypot(rg2_err, RUST_RG2[1]), (rg2, rg2_err)
    assert abs(kt - RUST_KT[0]) < 3 * np.hypot(kt_err, RUST_KT[1]), (kt, kt_err)


def test_a_slit_with_a_body_force_balances_it_on_its_walls():
    # Lattice units, deterministic fluid: plates at z = 0.5 and 8.5, 8 fluid layers.
    scene = lbmd.Scene(grid=[4, 4, 10], a=1.0, tau=1.0, dt=1.0, density=1.0, viscosity=1 / 6, kt=0.0)
    walls = [lbmd.Wall(lbmd.Shape.half_space([0, 0, 1], 0.5)), lbmd.Wall(lbmd.Shape.half_space([0, 0, -1], -8.5))]
    s = lbmd.System(scene, walls=walls)
    g = 1e-6
    s.set_body_force([g, 0.0, 0.0])
    s.run(3000)
    f = s.wall_forces()
    assert f.shape == (2, 3)
    # In the steady state the walls take the force on the 4 x 4 x 8 fluid nodes.
    assert abs(f[:, 0].sum() - g * 128) < 1e-3 * g * 128, f
    u = s.fluid_velocity()[0, 0, :, 0]
    assert u[0] == 0.0 and u[-1] == 0.0 and u[5] > u[2] > 0.0  # at rest in the walls, the parabola between
    with pytest.raises(lbmd.SceneError, match="wall shape"):
        lbmd.System(scene, walls=[lbmd.Wall(lbmd.Shape.sphere([50.0, 50.0, 50.0], 1.0))])


def test_updates_and_writers(tmp_path):
    s = lbmd.System(lbmd.Scene(), beads=lbmd.Beads.kremer_grest_chain(20, 16.0, seed=1),
                    coupling=lbmd.FdtFriction(20.0, seed=2, update="midpoint"))
    with pytest.raises(lbmd.SceneError, match="update"):
        lbmd.PlainFriction(20.0, update="implicit")
    vtk = lbmd.VtkSeries(tmp_path / "vtk", "fluid")
    xyz = lbmd.XyzWriter(tmp_path / "chain.xyz", unwrapped=True)
    for _ in range(2):
        s.run(10)
        vtk.write(s)
        xyz.write(s)
    assert (tmp_path / "vtk" / "fluid.pvd").exists() and (tmp_path / "vtk" / "fluid_000001.vti").exists()
    lines = (tmp_path / "chain.xyz").read_text().splitlines()
    assert lines[0] == "20" and len(lines) == 2 * 22
    csv = lbmd.CsvWriter(tmp_path / "t.csv", [("time", "tau_LJ"), ("kT", "epsilon")])
    csv.row([s.time, s.temperature()])
    with pytest.raises(lbmd.SceneError, match="CSV row length"):
        csv.row([1.0])
    assert (tmp_path / "t.csv").read_text().splitlines()[0] == "time (tau_LJ),kT (epsilon)"


def test_a_panic_inside_the_crate_raises_internal_error():
    with pytest.raises(lbmd.InternalError, match="lbmd panicked.*on purpose") as e:
        lbmd._panic_inside("on purpose")
    assert isinstance(e.value, RuntimeError) and isinstance(e.value, lbmd.LbmdError)


def test_a_langevin_chain_without_fluid_has_the_scene_temperature():
    s = lbmd.System(lbmd.Scene(), beads=lbmd.Beads.kremer_grest_chain(20, 16.0, seed=1),
                    thermostat=lbmd.Langevin(1.0, seed=3))
    with pytest.raises(lbmd.SceneError, match="fluid"):
        s.fluid_density()
    s.run(2_000)
    kt = []
    s.run_with(20_000, 10, lambda sys_: kt.append(sys_.temperature()))
    blocks = np.mean(np.array_split(np.array(kt), 10), axis=1)
    mean, err = blocks.mean(), blocks.std(ddof=1) / np.sqrt(10)
    assert abs(mean - 1.0) < 4 * err, (mean, err)
    with pytest.raises(lbmd.SceneError):
        lbmd.System(lbmd.Scene(), beads=lbmd.Beads.kremer_grest_chain(20, 16.0, seed=1),
                    coupling=lbmd.FdtFriction(20.0, seed=2), thermostat=lbmd.Langevin(1.0, seed=3))
    with pytest.raises(lbmd.SceneError, match="zeta"):
        lbmd.Langevin(-1.0, seed=3)


def test_a_sheared_box_from_python():
    # A fluid alone in steady Lees-Edwards shear (scene units, 0.001 a/tau across each node):
    # it develops the linear profile across y.
    scene = lbmd.Scene(grid=[4, 16, 2], kt=0.0)
    s = lbmd.System(scene, lees_edwards=lbmd.LeesEdwards(1, 0, velocity=scene.grid[1] * 0.001 / scene.tau))
    s.run(3_000)
    u = s.fluid_velocity()[0, :, 0, 0]
    slope = np.polyfit(np.arange(16), u, 1)[0]
    assert slope > 0 and abs(u[15] - u[0] - 15 * slope) < 1e-3 * abs(u[15] - u[0])
    # A Langevin chain in the box's linear flow: its unwrapped positions stay a chain (no jump
    # across the sheared face).
    chain = lbmd.Beads.kremer_grest_chain(10, 16.0, seed=1)
    rest = lbmd.System(lbmd.Scene(), beads=chain, thermostat=lbmd.Langevin(1.0, seed=3))
    sheared = lbmd.System(lbmd.Scene(), beads=chain, thermostat=lbmd.Langevin(1.0, seed=3),
                          lees_edwards=lbmd.LeesEdwards(1, 0, velocity=16.0))
    for system in (rest, sheared):
        system.run(20_000)
        r = system.unwrapped_positions
        assert np.all(np.linalg.norm(np.diff(r, axis=0), axis=1) < 1.5)
    with pytest.raises(lbmd.SceneError, match="sampling"):
        lbmd.LeesEdwards(1, 0, velocity=0.1, sampling="cubic")
    with pytest.raises(lbmd.SceneError, match="other than the normal"):
        lbmd.LeesEdwards(1, 1, velocity=0.1)
