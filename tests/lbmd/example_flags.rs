//! The examples refuse bad flags with an error naming the flag and its valid range, instead of
//! panicking or printing nonsense (regressions: `thermal_fluid --steps 0` and `--steps 1`
//! panicked, `--every 0` reported an error bar of 0, `friction_mapping --steps 0` reported
//! g = -5.79, `kicked_particle --steps 0` blamed `--position`, and
//! `--box 1`, an empty `--zeta-list` and `--position 2,0,0` were accepted).

use std::path::PathBuf;
use std::process::Command;

/// The example binary `name`, built by `cargo test` next to the test binary's folder.
fn example(name: &str) -> Option<PathBuf> {
    let deps = std::env::current_exe().ok()?.parent()?.to_path_buf();
    let path = deps.parent()?.join("examples").join(name);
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
    ] {
        let Some((code, stderr)) = refuse(name, args) else { continue };
        assert_eq!(code, 2, "{name} {args:?}: exit code {code}, stderr {stderr}");
        assert!(stderr.contains(expected), "{name} {args:?}: {stderr:?} lacks {expected:?}");
        assert!(!stderr.contains("panicked"), "{name} {args:?} panicked: {stderr}");
    }
}
