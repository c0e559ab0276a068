//! The programs refuse bad flags with an error naming the flag and its valid range, instead of
//! panicking or printing nonsense (regressions: `thermal_fluid` with too few samples
//! panicked, `--every 0` reported an error bar of 0, `friction_mapping --steps 0` reported
//! g = -5.79, `kicked_particle --steps 0` blamed `--position`, and a box of 1 node, an empty
//! friction list and `--position 2,0,0` were accepted), and each flag name has one unit in
//! every program.

use std::path::PathBuf;
use std::process::Command;

/// The program binary `name`, built by `cargo test` beside this test binary's folder.
fn example(name: &str) -> Option<PathBuf> {
    let deps = std::env::current_exe().ok()?.parent()?.to_path_buf();
    let path = deps.parent()?.join(name);
    path.exists().then_some(path)
}

/// Runs `name args` and returns its exit code and standard error.
fn refuse(name: &str, args: &[&str]) -> Option<(i32, String)> {
    let Some(exe) = example(name) else {
        eprintln!("skipped: example {name} not built next to the tests");
        return None;
    };
    let folder = std::env::temp_dir().join(format!("lbmd-example-flags-{name}"));
    let out = Command::new(exe).args(args).arg("--out").arg(&folder).output().expect("runs");
    Some((out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned()))
}

#[test]
fn examples_refuse_bad_flags_by_name() {
    for (name, args, expected) in [
        ("thermal_fluid", &["--samples", "0"][..], "--samples 0: valid is >= 40"),
        ("thermal_fluid", &["--samples", "1"][..], "--samples 1: valid is >= 40"),
        ("thermal_fluid", &["--every", "0"][..], "'0' for '--every <LB_STEPS>': valid is >= 1"),
        // A check that depends on another flag, whichever comes first (regression: the old
        // lenient parse stopped at the first flag it did not know yet and took the default).
        ("thermal_fluid", &["--every", "5", "--samples", "0"][..], "--samples 0: valid is >= 40"),
        ("thermal_fluid", &["--samples", "9", "--blocks", "5"][..], "--samples 9: valid is >= 10"),
        ("friction_mapping", &["--steps", "0"][..], "'0' for '--steps <LB_STEPS>': valid is >= 10"),
        ("kicked_particle", &["--steps", "0"][..], "'0' for '--steps <LB_STEPS>': valid is >= 3"),
        ("kicked_particle", &["--grid", "1"][..], "'1' for '--grid <NODES>': valid is >= 3"),
        ("kicked_particle", &["--zeta-lattice-list", ""][..], "for '--zeta-lattice-list <MU/TAU>'"),
        ("kicked_particle", &["--position", "2,0,0"][..], "valid is a fraction of the cell edge in [0, 1)"),
        ("kicked_particle", &["--position", "0.2,0.1"][..], "valid is three fractions of the cell edge"),
        ("kicked_particle", &["--lambda", "-2"][..], "'-2' for '--lambda <EIGENVALUE>': valid is -2 < lambda < 0"),
        // A flag in the other unit system is unknown, not silently read in the wrong unit.
        ("kicked_particle", &["--zeta", "0.1"][..], "unexpected argument '--zeta' found"),
        ("polymer_chain", &["--zeta-lattice", "0.1"][..], "unexpected argument '--zeta-lattice' found"),
        ("kicked_particle", &["--bogus", "1"][..], "unexpected argument '--bogus' found"),
        ("custom_coupling", &["--kernel-steps", "1"][..], "unexpected argument '--kernel-steps' found"),
        ("polymer_chain", &["--precision", "f16"][..], "invalid precision = f16: valid is f64 or f32"),
        ("polymer_chain", &["--solvent", "water"][..], "invalid value 'water' for '--solvent <SOLVENT>'"),
        ("bead_diffusion", &["--lag", "0.5"][..], "--lag 0.5: valid is a whole multiple of the sample spacing"),
        ("bead_diffusion", &["--lag", "300", "--tau-lj", "5000"][..], "up to half a block"),
        ("polymer_chain", &["--checkpoint-every", "100"][..], "--checkpoint-every 100: valid with --checkpoint FILE"),
        ("polymer_chain", &["--lammps-data", "x.data"][..], "--lammps-data with --solvent lb: valid with explicit"),
        ("kicked_particle", &["--threads", "100000"][..], "--threads 100000: invalid threads = 100000: valid is 1 to"),
        ("shear_wave", &["--e-folds", "1e9"][..], "invalid e-folds = 1000000000: valid is 0 < e-folds <= 18.4"),
        ("chain_diffusion", &[][..], "--runs: valid is at least one CSV file"),
        ("chain_diffusion", &["--runs", "/nonexistent.csv"][..], "/nonexistent.csv: No such file"),
        (
            "polymer_chain",
            &["--solvent", "brownian", "--resume", "x.ckpt"][..],
            "--checkpoint / --resume with --solvent brownian: valid with lb and langevin",
        ),
        (
            "polymer_chain",
            &["--solvent", "langevin", "--vtk-every", "10"][..],
            "valid with lb (the solvent with a fluid)",
        ),
        (
            "polymer_chain",
            &["--resume", "/nonexistent/x.ckpt", "--n", "4", "--grid", "6", "--tau-lj", "2", "--every", "1"][..],
            "/nonexistent/x.ckpt: No such file",
        ),
        // A negative number is a value refused by its range (was "unexpected argument '-1' found").
        (
            "kicked_particle",
            &["--rho-lattice", "-1"][..],
            "invalid value '-1' for '--rho-lattice <MU/A^3>': valid is > 0",
        ),
        ("polymer_chain", &["--nu", "-2.4"][..], "invalid value '-2.4' for '--nu <SIGMA^2/TAU_LJ>': valid is > 0"),
        // A friction past the limit in the flag's units (was the mapping's lattice-unit refusal).
        ("polymer_chain", &["--zeta", "1e9"][..], "--zeta 1000000000: valid is < 146.4855 m/tau_LJ"),
        (
            // An unwritable checkpoint is found before the run, not at its end.
            "polymer_chain",
            &["--checkpoint", "/nonexistent/x.ckpt", "--n", "4", "--grid", "6", "--tau-lj", "2000"][..],
            "--checkpoint /nonexistent/x.ckpt: No such file or directory (os error 2): valid is a file in a writable folder",
        ),
    ] {
        let Some((code, stderr)) = refuse(name, args) else { continue };
        assert_eq!(code, 2, "{name} {args:?}: exit code {code}, stderr {stderr}");
        assert!(stderr.contains(expected), "{name} {args:?}: {stderr:?} lacks {expected:?}");
        assert!(!stderr.contains("panicked"), "{name} {args:?} panicked: {stderr}");
    }
}

/// A run stopped and resumed in a fresh process with another thread count ends in the same
/// state as one that ran straight: their final checkpoints are equal byte for byte (populations,
/// beads, neighbour list, counters). 500 LB steps straight on 1 thread against 300, a
/// checkpoint, and 200 more on 2 threads, with f32 populations (f64 restarts are
/// `checkpoint::restart_continues_bit_for_bit`).
#[test]
fn polymer_chain_resumes_bit_for_bit() {
    let Some(exe) = example("polymer_chain") else {
        eprintln!("skipped: example polymer_chain not built next to the tests");
        return;
    };
    let dir = std::env::temp_dir().join("lbmd-example-resume");
    std::fs::create_dir_all(&dir).unwrap();
    let common =
        ["--n", "8", "--grid", "8", "--equilibration", "1", "--every", "1", "--seed", "3", "--precision", "f32"];
    let run = |extra: &[&str], name: &str| {
        let out = Command::new(&exe).args(common).args(extra).arg("--out").arg(dir.join(name)).output().expect("runs");
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    };
    let file = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let (straight, first, resumed) = (file("straight.ckpt"), file("first.ckpt"), file("resumed.ckpt"));
    run(&["--tau-lj", "4", "--threads", "1", "--checkpoint", &straight], "straight");
    run(&["--tau-lj", "2", "--threads", "1", "--checkpoint", &first, "--checkpoint-every", "50"], "first");
    run(&["--tau-lj", "4", "--threads", "2", "--resume", &first, "--checkpoint", &resumed], "resumed");
    let (a, b) = (std::fs::read(&straight).unwrap(), std::fs::read(&resumed).unwrap());
    assert!(a.len() > 1000 && a == b, "the resumed run's final state differs from the straight run's");
    // Refused, each with what to do: a finished run resumed (it said "invalid samples = 0"), and
    // a resume into the folder whose trajectory it would overwrite.
    let refused = |extra: &[&str], name: &str| {
        let out = Command::new(&exe).args(common).args(extra).arg("--out").arg(dir.join(name)).output().expect("runs");
        assert_eq!(out.status.code(), Some(2), "{name}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let finished = refused(&["--tau-lj", "4", "--resume", &straight], "finished");
    assert!(finished.contains("where this run ends") && finished.contains("a longer --tau-lj"), "{finished}");
    run(&["--tau-lj", "2", "--checkpoint", &first, "--xyz-every", "50"], "segments");
    let again = refused(&["--tau-lj", "4", "--resume", &first, "--xyz-every", "50"], "segments");
    assert!(again.contains("beads.xyz from an earlier segment") && again.contains("another --out folder"), "{again}");
    assert!(!dir.join(format!("{first}.tmp")).exists() && !dir.join("segments").join("beads.xyz.tmp").exists());
}

/// The reduced `accuracy_cost` (the tau knob): it skips an LB step the thermal scene refuses,
/// naming the refusal, and its shear-wave errors are the lattice's O(k^2) term
/// `(1 - 6 nu)^2 k^2 / 12` (docs/theory.md 7.1) within 2 %, the size of the O(k^4) remainder at
/// `k = 2 pi / 16` (measured: 0.4 % and 0.6 %); the cheaper, larger tau is the more accurate one.
#[test]
fn accuracy_cost_measures_the_tau_knob() {
    let Some(exe) = example("accuracy_cost") else {
        eprintln!("skipped: example accuracy_cost not built next to the tests");
        return;
    };
    let dir = std::env::temp_dir().join("lbmd-example-accuracy-cost");
    let args = ["--knob", "tau", "--tau-list", "0.01,0.04,0.08", "--repeats", "1", "--threads", "1"];
    let out = Command::new(exe).args(args).arg("--out").arg(&dir).output().expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("tau = 0.08 skipped") && stderr.contains("invalid kT"), "{stderr}");
    let csv = std::fs::read_to_string(dir.join("accuracy_cost.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    let k = 2.0 * std::f64::consts::PI / 16.0;
    for row in &rows {
        let (tau, error) = (row[2], row[3]);
        let nu = 2.4 * tau;
        let want = (1.0 - 6.0 * nu).powi(2) * k * k / 12.0;
        assert!((error / want - 1.0).abs() < 0.02, "tau {tau}: error {error:e}, the O(k^2) term {want:e}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["tau_cheapest_setting"].as_f64(), Some(0.04), "{summary}");
}

/// Each flag name has one meaning and one unit in every program: the value name `--help` shows
/// (the unit: `NODES`, `SIGMA`, `M/TAU_LJ`, `LB_STEPS`, ...) is the same wherever the name
/// appears (regression: `--zeta`, `--box` and `--kt` were lattice units in `kicked_particle`
/// and scene units in `polymer_chain`), and a flag in lattice units (`MU`, `A`, `TAU`) says so
/// in its name (`-lattice`).
#[test]
fn every_flag_name_has_one_unit_in_every_program() {
    use std::collections::BTreeMap;
    let mut units: BTreeMap<String, (String, &str)> = BTreeMap::new();
    for (program, command) in lbmd_apps::programs::commands() {
        command.clone().debug_assert();
        for arg in command.get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            let unit = arg.get_value_names().map(|v| v.join(" ")).unwrap_or_default();
            let lattice_unit =
                unit.split(['/', '*']).any(|p| p == "MU" || p == "TAU" || p.starts_with("A^") || p.starts_with("TAU^"));
            assert_eq!(
                lattice_unit,
                long.contains("-lattice"),
                "{program} --{long} <{unit}>: a flag in lattice units (and only one) is named -lattice"
            );
            let (first, seen_in) = units.entry(long.to_string()).or_insert((unit.clone(), program));
            assert_eq!(*first, unit, "--{long} is <{first}> in {seen_in} but <{unit}> in {program}");
        }
    }
    assert!(units.len() > 60, "{} flag names", units.len());
}

/// The channel programs run reduced, both solvents, and write what they announce: the chains'
/// distribution across the slit with its mean 1, and a finite extension per force.
#[test]
fn polymer_channel_runs_both_solvents() {
    let Some(exe) = example("polymer_channel") else {
        eprintln!("skipped: example polymer_channel not built next to the tests");
        return;
    };
    for solvent in ["lb", "langevin"] {
        let dir = std::env::temp_dir().join(format!("lbmd-example-channel-{solvent}"));
        let args = ["--solvent", solvent, "--chains", "2", "--beads", "4", "--grid", "8", "--width", "5"];
        let short = ["--tau-lj", "4", "--equilibration", "0.5", "--every", "5", "--force-density-list", "0.1"];
        let out = Command::new(&exe).args(args).args(short).arg("--out").arg(&dir).output().expect("runs");
        assert!(out.status.success(), "{solvent}: {}", String::from_utf8_lossy(&out.stderr));
        let csv = std::fs::read_to_string(dir.join("com_distribution.csv")).unwrap();
        for column in 1..=2 {
            let mean: f64 =
                csv.lines().skip(1).map(|l| l.split(',').nth(column).unwrap().parse::<f64>().unwrap()).sum::<f64>()
                    / 10.0;
            assert!((mean - 1.0).abs() < 1e-9, "{solvent}: distribution {column} has mean {mean}");
        }
        let extension = std::fs::read_to_string(dir.join("extension.csv")).unwrap();
        assert_eq!(extension.lines().count(), 3, "{extension}");
        assert!(dir.join("summary.json").exists() && dir.join("com_distribution.png").exists());
    }
}

/// `chain_in_shear` runs with both solvents (a short chain in a small Lees-Edwards box): the
/// run at rest gives `tau_1`, the sheared run its gyration tensor and flips, all finite.
#[test]
fn chain_in_shear_runs_both_solvents() {
    let Some(exe) = example("chain_in_shear") else {
        eprintln!("skipped: example chain_in_shear not built next to the tests");
        return;
    };
    for solvent in ["lb", "langevin"] {
        let dir = std::env::temp_dir().join(format!("lbmd-example-shear-{solvent}"));
        let args = ["--solvent", solvent, "--beads", "4", "--grid", "8", "--wi-list", "10"];
        let short = ["--tau-lj", "200", "--equilibration", "1", "--every", "5"];
        let out = Command::new(&exe).args(args).args(short).arg("--out").arg(&dir).output().expect("runs");
        assert!(out.status.success(), "{solvent}: {}", String::from_utf8_lossy(&out.stderr));
        let csv = std::fs::read_to_string(dir.join("shear.csv")).unwrap();
        assert_eq!(csv.lines().count(), 3, "{csv}");
        for line in csv.lines().skip(1) {
            assert!(line.split(',').all(|v| v.parse::<f64>().is_ok_and(f64::is_finite)), "{solvent}: {line}");
        }
        assert!(dir.join("summary.json").exists() && dir.join("gyration.png").exists());
    }
}
