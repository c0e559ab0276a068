//! Checkpoints: a thermal coupled scene with bonds, stopped and restored into a freshly built
//! system, continues bit for bit; every kind of bad file is refused with its own error; a crash
//! between writing and renaming leaves the previous checkpoint whole. (The restart in a fresh
//! process with another thread count is `example_flags::polymer_chain_resumes_bit_for_bit`.)

use lbmd::prelude::*;
use std::path::PathBuf;

const N: usize = 8;

/// A KG chain in a thermal 8^3 fluid with FDT friction, two MD sub-steps per LB step.
fn scene(grid: usize, zeta: f64) -> System {
    scene_in(grid, zeta, Precision::F64)
}

/// [`scene`] with the populations stored in `precision`.
fn scene_in(grid: usize, zeta: f64, precision: Precision) -> System {
    let scene = Scene { grid: [grid; 3], dt: 0.005, seed: 31, precision, ..Scene::default() };
    let (chain, force_field) = KremerGrest::chain(N, grid as f64, 32).unwrap();
    scene.system().unwrap().beads(chain, force_field).coupling(FdtFriction::new(zeta, 33).unwrap()).build().unwrap()
}

fn path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join("lbmd-checkpoint-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every population, position, velocity and force, as bits.
fn bits(s: &System) -> Vec<u64> {
    let fluid = s.fluid().unwrap();
    let mut out: Vec<u64> = (0..fluid.n_nodes()).flat_map(|c| fluid.populations(c).map(f64::to_bits)).collect();
    let p = s.particles().unwrap();
    for v in [p.positions(), p.velocities(), p.forces()] {
        out.extend(v.iter().flat_map(|x| x.iter().map(|c| c.to_bits())));
    }
    out.extend(p.images().iter().flat_map(|i| i.map(|c| c as u64)));
    out.push(s.steps());
    out.push(s.md_steps());
    out
}

#[test]
fn restart_continues_bit_for_bit() {
    restart_in(Precision::F64);
}

/// f32 populations are saved as they are stored: the restart is exact too.
#[test]
fn f32_restart_continues_bit_for_bit() {
    restart_in(Precision::F32);
}

fn restart_in(precision: Precision) {
    let scene = |grid, zeta| scene_in(grid, zeta, precision);
    let mut straight = scene(8, 20.0);
    straight.run(600).unwrap();

    let mut first = scene(8, 20.0);
    first.run(300).unwrap();
    let file = path(&format!("restart-{}.ckpt", precision.name()));
    first.write_checkpoint(&file).unwrap();
    drop(first);
    let mut resumed = scene(8, 20.0);
    resumed.restore(&file).unwrap();
    assert_eq!(resumed.steps(), 300);
    resumed.run(300).unwrap();

    let builds = straight.force_field().unwrap().stats().neighbor_builds;
    assert!(builds > 2, "the neighbour list was rebuilt during the run ({builds} builds)");
    assert!(bits(&straight) == bits(&resumed), "the resumed run differs from the straight one");
    assert_eq!(straight.force_field().unwrap().stats(), resumed.force_field().unwrap().stats());
}

#[test]
fn bad_checkpoints_are_refused_each_with_its_own_error() {
    let mut s = scene(8, 20.0);
    s.run(10).unwrap();
    let good = path("good.ckpt");
    s.write_checkpoint(&good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let restore = |bytes: &[u8], name: &str| {
        let file = path(name);
        std::fs::write(&file, bytes).unwrap();
        scene(8, 20.0).restore(&file).unwrap_err()
    };

    let truncated = restore(&bytes[..bytes.len() - 100], "truncated.ckpt");
    assert!(
        matches!(&truncated, Error::CheckpointCorrupt { reason, .. } if reason.contains("truncated")),
        "{truncated}"
    );
    let empty = restore(&[], "empty.ckpt");
    assert!(matches!(&empty, Error::CheckpointCorrupt { reason, .. } if reason.contains("truncated")), "{empty}");

    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    let flipped = restore(&flipped, "flipped.ckpt");
    assert!(matches!(&flipped, Error::CheckpointCorrupt { reason, .. } if reason.contains("CRC-32")), "{flipped}");

    // A file of another format version, newer or older (version 4, before bead ids), is refused
    // by its version.
    let current = lbmd::system::FORMAT_VERSION;
    for other_version in [current + 1, 4] {
        let mut other = bytes.clone();
        other[8..12].copy_from_slice(&other_version.to_le_bytes());
        let end = other.len() - 4;
        let crc = crc32(&other[..end]);
        other[end..].copy_from_slice(&crc.to_le_bytes());
        let version = restore(&other, "version.ckpt");
        assert!(
            matches!(version, Error::CheckpointVersion { found, expected, .. } if found == other_version && expected == current),
            "{version}"
        );
    }

    let mut not_ours = bytes.clone();
    not_ours[..8].copy_from_slice(b"NOTLBMD!");
    let not_ours = restore(&not_ours, "other.ckpt");
    assert!(
        matches!(&not_ours, Error::CheckpointCorrupt { reason, .. } if reason.contains("not an lbmd")),
        "{not_ours}"
    );

    let grid = scene(10, 20.0).restore(&good).unwrap_err();
    assert!(matches!(&grid, Error::CheckpointMismatch { what: "grid", .. }), "{grid}");
    assert!(grid.to_string().contains("[8, 8, 8]") && grid.to_string().contains("[10, 10, 10]"), "{grid}");

    let scene18 = Scene { grid: [8; 3], dt: 0.005, seed: 31, ..Scene::default() };
    let (chain, force_field) = KremerGrest::chain(N, 8.0, 32).unwrap();
    let mut d3q18 = scene18
        .system_on::<D3Q18, _, _>()
        .unwrap()
        .beads(chain, force_field)
        .coupling(FdtFriction::new(20.0, 33).unwrap())
        .build()
        .unwrap();
    let lattice = d3q18.restore(&good).unwrap_err();
    assert!(matches!(&lattice, Error::CheckpointMismatch { what: "lattice", .. }), "{lattice}");

    let precision = scene_in(8, 20.0, Precision::F32).restore(&good).unwrap_err();
    assert!(matches!(&precision, Error::CheckpointMismatch { what: "precision", .. }), "{precision}");
    assert!(precision.to_string().contains("f64") && precision.to_string().contains("f32"), "{precision}");

    let zeta = scene(8, 21.0).restore(&good).unwrap_err();
    assert!(matches!(&zeta, Error::CheckpointMismatch { what: "coupling", .. }), "{zeta}");
    assert!(zeta.to_string().contains("zeta: 20,") && zeta.to_string().contains("zeta: 21,"), "{zeta}");

    // A parameter inside a group is named with both values (was a dump of the whole struct).
    let (chain, force_field) = KremerGrest::chain(N, 8.0, 32).unwrap();
    let hotter = Scene { grid: [8; 3], dt: 0.005, seed: 31, kt: 1.5, ..Scene::default() };
    let coupling = FdtFriction::new(20.0, 33).unwrap();
    let mut hot =
        hotter.system().unwrap().beads(chain.clone(), force_field.clone()).coupling(coupling).build().unwrap();
    let kt = hot.restore(&good).unwrap_err();
    assert!(
        matches!(&kt, Error::CheckpointMismatch { what: "fluid parameters", field, .. } if field == "kt"),
        "{kt:?}"
    );
    assert!(kt.to_string().contains("its fluid parameters kt is 0.000117647") && kt.to_string().len() < 250, "{kt}");
    let softer = force_field.with_pair(0, 0, lbmd::particles::LennardJones::wca(0.5, 1.0).unwrap());
    let coupling = FdtFriction::new(20.0, 33).unwrap();
    let scene8 = Scene { grid: [8; 3], dt: 0.005, seed: 31, ..Scene::default() };
    let mut soft = scene8.system().unwrap().beads(chain, softer).coupling(coupling).build().unwrap();
    let pairs = soft.restore(&good).unwrap_err();
    assert!(pairs.to_string().contains("its force field pairs[0].epsilon is 1.0, this system's is 0.5"), "{pairs}");

    // A refused restore changes nothing.
    let mut untouched = scene(10, 20.0);
    let before = bits(&untouched);
    untouched.restore(&good).unwrap_err();
    assert!(bits(&untouched) == before);
}

/// A crash after the temporary file was (partly) written and before the rename: the previous
/// checkpoint is still whole, and the next write replaces the leftover.
#[test]
fn a_crash_while_writing_keeps_the_previous_checkpoint() {
    let mut s = scene(8, 20.0);
    s.run(5).unwrap();
    let file = path("crash.ckpt");
    s.write_checkpoint(&file).unwrap();
    let mut tmp = file.clone().into_os_string();
    tmp.push(".tmp");
    std::fs::write(&tmp, b"LBMDCKPT half-written").unwrap();
    let mut restored = scene(8, 20.0);
    restored.restore(&file).unwrap();
    assert_eq!(restored.steps(), 5);
    s.run(5).unwrap();
    s.write_checkpoint(&file).unwrap();
    restored.restore(&file).unwrap();
    assert_eq!(restored.steps(), 10);
    assert!(!std::path::Path::new(&tmp).exists(), "the leftover temporary file was replaced and renamed");
}

/// CRC-32 (IEEE), bitwise: the test's own, independent of the crate's.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 == 1 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

/// Parameter types serialize, so a scene can be stored as text and read back unchanged.
#[test]
fn a_scene_round_trips_through_json() {
    let scene = Scene { grid: [12, 10, 8], a: 0.5, kt: 2.5, noise: Noise::Stress, seed: 9, ..Scene::default() };
    let text = serde_json::to_string_pretty(&scene).unwrap();
    assert!(text.contains("\"viscosity\": 2.4") && text.contains("\"Stress\""), "{text}");
    assert_eq!(serde_json::from_str::<Scene>(&text).unwrap(), scene);
    let friction = FdtFriction::new(20.8, 3).unwrap().with_spreading(Spreading::PairDeposit);
    let back: FdtFriction = serde_json::from_str(&serde_json::to_string(&friction).unwrap()).unwrap();
    assert_eq!(Coupling::<D3Q19>::describe(&back), Coupling::<D3Q19>::describe(&friction));
}

/// A scene with walls (a moving slab, an obstacle) restarts bit for bit, wall impulses
/// included; restoring it into a system with other walls names the walls.
#[test]
fn walls_restart_bit_for_bit_and_other_walls_are_refused() {
    let walled = || {
        let mut s = scene(8, 20.0);
        let fluid = s.fluid_mut().unwrap();
        fluid.add_wall(Wall::moving(Shape::slab([0.0, 0.0, 1.0], -0.5, 0.5), [0.01, 0.0, 0.0])).unwrap();
        fluid.add_wall(Wall::at_rest(Shape::sphere([2.0, 2.0, 5.0], 1.2))).unwrap();
        s
    };
    let impulse =
        |s: &System| (0..2).flat_map(|w| s.fluid().unwrap().wall_impulse(w)).map(f64::to_bits).collect::<Vec<_>>();
    let mut straight = walled();
    straight.run(200).unwrap();
    let mut first = walled();
    first.run(100).unwrap();
    let file = path("walls.ckpt");
    first.write_checkpoint(&file).unwrap();
    let mut resumed = walled();
    resumed.restore(&file).unwrap();
    resumed.run(100).unwrap();
    assert!(bits(&straight) == bits(&resumed), "the resumed run with walls differs from the straight one");
    assert_eq!(impulse(&straight), impulse(&resumed));
    let other = scene(8, 20.0).restore(&file).unwrap_err();
    assert!(matches!(&other, Error::CheckpointMismatch { what: "walls", .. }), "{other}");
}
