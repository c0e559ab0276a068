//! The examples refuse bad flags with an error naming the flag and its valid range, instead of
//! panicking or printing nonsense (regressions: `thermal_fluid --steps 0` and `--steps 1`
//! panicked, `--every 0` reported an error bar of 0, `friction_mapping --steps 0` reported
//! g = -5.79, `kicked_particle --steps 0` blamed `--position`, and
//! `--box 1`, an empty `--zeta-list` and `--position 2,0,0` were accepted).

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
        ("thermal_fluid", &["--steps", "0"][..], "--steps 0: valid is >= 40"),
        ("thermal_fluid", &["--steps", "1"][..], "--steps 1: valid is >= 40"),
        ("thermal_fluid", &["--every", "0"][..], "--every 0: valid is >= 1"),
        // A flag read before another one is declared: regression, the lenient parse stopped at
        // the first flag it did not know yet and took the default.
        ("thermal_fluid", &["--every", "5", "--steps", "0"][..], "--steps 0: valid is >= 40"),
        ("friction_mapping", &["--steps", "0"][..], "--steps 0: valid is >= 10"),
        ("kicked_particle", &["--steps", "0"][..], "--steps 0: valid is >= 3"),
        ("kicked_particle", &["--box", "1"][..], "--box 1: valid is >= 3"),
        ("kicked_particle", &["--zeta-list", ""][..], "--zeta-list []: valid is one or more numbers > 0"),
        ("kicked_particle", &["--position", "2,0,0"][..], "valid is three fractions of the cell edge in [0, 1)"),
        ("kicked_particle", &["--lambda", "-2"][..], "--lambda -2: valid is -2 < lambda < 0"),
        // Parsed by clap: unknown flags and missing values are refused with its messages.
        ("kicked_particle", &["--bogus", "1"][..], "unexpected argument '--bogus' found"),
        ("custom_coupling", &["--kernel-steps", "1"][..], "unexpected argument '--kernel-steps' found"),
        ("polymer_chain", &["--precision", "f16"][..], "invalid precision = f16: valid is f64 or f32"),
        ("bead_diffusion", &["--lag", "0.5"][..], "--lag 0.5: valid is a whole multiple of the sample spacing"),
        ("bead_diffusion", &["--lag", "300", "--tau-lj", "5000"][..], "up to half a block"),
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
            &["--resume", "/nonexistent/x.ckpt", "--n", "4", "--box", "6", "--tau-lj", "2", "--every", "1"][..],
            "/nonexistent/x.ckpt: No such file",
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
        ["--n", "8", "--box", "8", "--equilibration", "1", "--every", "1", "--seed", "3", "--precision", "f32"];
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
