//! CLI habits users rely on: negative numbers after a flag without `=`, and
//! progress written as plain lines (no carriage returns) when stderr is a
//! file or a pipe, as in a batch job's log.

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::Command;

fn derail() -> Command {
    Command::new(env!("CARGO_BIN_EXE_derail"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("derail-habits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Contract: an argument that starts with `-` and a digit or a point is
/// joined to the long flag before it (`--angles -10:10:10` →
/// `--angles=-10:10:10`); flags, `--x=...` forms, short flags and values after
/// positionals are left alone.
#[test]
fn negative_values_are_joined_to_their_flag() {
    let os = |v: &[&str]| v.iter().map(OsString::from).collect::<Vec<_>>();
    let j = |v: &[&str]| derail::cli::join_negative_values(os(v));
    assert_eq!(
        j(&["derail", "sweep", "--angles", "-10:10:10", "--json"]),
        os(&["derail", "sweep", "--angles=-10:10:10", "--json"])
    );
    assert_eq!(
        j(&["x", "--lateral-mm", "-.5"]),
        os(&["x", "--lateral-mm=-.5"])
    );
    assert_eq!(j(&["x", "--a=1", "-2"]), os(&["x", "--a=1", "-2"]));
    assert_eq!(j(&["x", "-h", "-2"]), os(&["x", "-h", "-2"]));
    assert_eq!(j(&["x", "--a", "--b"]), os(&["x", "--a", "--b"]));
    assert_eq!(j(&["x", "--a", "-b"]), os(&["x", "--a", "-b"]));
}

/// Contract: `derail sweep --angles -10:10:10` runs (three angles, −10 first
/// in boundary.csv), and the summary says "1 thread", not "1 threads".
#[test]
fn a_negative_range_needs_no_equals_sign() {
    let out = tmp("neg");
    let o = derail()
        .args(["sweep", "--synthetic", "monotone", "--angles", "-10:10:10"])
        .args(["--speeds", "50:250:50", "--threads", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("on 1 thread\n"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("boundary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("-10,"), "{csv}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// Contract: with stderr a pipe, a sweep's progress is plain lines
/// `k/n runs, … elapsed, ETA …` at the interval set by
/// `DERAIL_PROGRESS_EVERY_S` (here 0.1 s over a run of about 1.5 s: several
/// lines), with no carriage return.
#[test]
fn sweep_progress_is_plain_lines_in_a_log() {
    let out = tmp("progress");
    let o = derail()
        .env("DERAIL_PROGRESS_EVERY_S", "0.1")
        .args(["sweep", "--synthetic", "monotone", "--angles", "0:10:10"])
        .args(["--speeds", "50:250:10", "--threads", "2"])
        .args(["--synthetic-delay-ms", "25", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains('\r'), "{stderr:?}");
    let lines: Vec<&str> = stderr.lines().filter(|l| l.contains(" runs, ")).collect();
    assert!(lines.len() >= 3, "{stderr}");
    assert!(
        lines
            .iter()
            .all(|l| l.contains(" elapsed, ETA ") && l.contains('/')),
        "{stderr}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// Contract: with stderr a pipe, `derail run` reports simulated time as plain
/// lines `t = … / … s, … elapsed, ETA …`, no carriage return (0°, 50 km/h,
/// 0.6 s simulated, lines every 0.05 s of wall time).
#[test]
fn run_progress_is_plain_lines_in_a_log() {
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/en15227-obstacle.toml"
    );
    let o = derail()
        .env("DERAIL_PROGRESS_EVERY_S", "0.05")
        .args(["run", "--scenario", scenario, "--angle-deg", "0"])
        .args(["--speed-kmh", "50", "--duration-s", "0.6"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains('\r'), "{stderr:?}");
    let lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("t = ")).collect();
    assert!(!lines.is_empty(), "{stderr}");
    assert!(
        lines.iter().all(|l| l.contains(" elapsed, ETA ")),
        "{stderr}"
    );
}

/// Contract: numbers that would make a command meaningless or endless are
/// refused up front (exit 2, naming the flag): `modes --max-hz nan` (listed
/// nothing), `severity-fit --time-step-s 1e-9` (6e11 steps per ride-down).
#[test]
fn unusable_numbers_are_refused() {
    let repo = env!("CARGO_MANIFEST_DIR");
    let cases: [(Vec<String>, &str); 2] = [
        (
            vec![
                "modes".into(),
                "--vehicle".into(),
                format!("{repo}/vehicles/hst-head.toml"),
                "--max-hz".into(),
                "nan".into(),
            ],
            "--max-hz",
        ),
        (
            vec![
                "severity-fit".into(),
                "--data".into(),
                format!("{repo}/scenarios/severity/synthetic-manifest.csv"),
                "--train-type".into(),
                "manifest".into(),
                "--time-step-s".into(),
                "1e-9".into(),
            ],
            "--time-step-s",
        ),
    ];
    for (args, flag) in cases {
        let o = derail().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag), "{err}");
    }
}

/// Contract: one rule for outputs: `--out FILE.ext` is a file whose extension
/// is checked before any work (`run --out x.csv`, which wrote MCAP bytes into
/// a .csv, and `doe --out d.txt` are refused with exit 2 naming `--out`, and
/// nothing is written); directories are `--out-dir` (`sweep --out-dir DIR`;
/// `--out` stays accepted there as before).
#[test]
fn out_is_a_file_and_out_dir_a_directory() {
    let dir = tmp("out-rule");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/en15227-obstacle.toml"
    );
    let csv = dir.join("x.csv");
    let o = derail()
        .args([
            "run",
            "--scenario",
            scenario,
            "--angle-deg",
            "0",
            "--speed-kmh",
            "50",
        ])
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--out") && err.contains("FILE.mcap"), "{err}");
    assert!(!csv.exists() && !dir.join("x.csv.partial").exists());
    let o = derail()
        .args([
            "doe",
            "--vars",
            "n=1:8",
            "--levels",
            "5",
            "--method",
            "hammersley",
            "--out",
        ])
        .arg(dir.join("d.txt"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let out = dir.join("sweep");
    let o = derail()
        .args([
            "sweep",
            "--synthetic",
            "monotone",
            "--angles",
            "0:10:10",
            "--out-dir",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("boundary.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
