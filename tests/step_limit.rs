//! Inputs that make the stable step tiny (or the run absurdly long) are
//! refused before the run starts, naming the element that sets the step,
//! instead of being accepted and crawling for days; and `--set` overrides,
//! which reach the same checks.

#[path = "support/shipped.rs"]
mod shipped;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A copy of the shipped scenario and vehicles with one line of the scenario
/// replaced (`from` → `to`), so relative paths keep working.
fn mutated(name: &str, from: &str, to: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("derail-step-{}-{name}", std::process::id()));
    shipped::copy_shipped(&root);
    let path = root.join("scenarios/en15227-obstacle.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{from}");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

fn run(scenario: &Path, extra: &[&str]) -> (Option<i32>, String, Duration) {
    let t = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_derail"))
        .args(["run", "--scenario", scenario.to_str().unwrap()])
        .args(["--angle-deg", "30", "--speed-kmh", "80"])
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        t.elapsed(),
    )
}

/// Contract: an obstacle of 1e-30 kg, a ground stiffness of 1e308 N/m and a
/// coupler solid stiffness of 1e308 or 9.2e18 N/m (each accepted by the key
/// checks: they are positive and finite) are refused with exit 2 within 20 s,
/// the message naming the element that sets the step and the limits (1e8
/// steps, a 1 µs step; a run with `--out` leaves no file), and a sweep
/// of them is refused before its output directory is created; so is
/// `--duration-s 1e9` on the shipped scenario, naming the flag.
#[test]
fn a_run_beyond_the_step_limit_is_refused_up_front() {
    let cases = [
        (
            "mass",
            "mass_kg = 15000.0",
            "mass_kg = 1e-30",
            "obstacle ground contact",
        ),
        (
            "ground",
            "stiffness_n_per_m = 1.0e8            # ASSUMPTION: per box corner",
            "stiffness_n_per_m = 1e308 # per box corner",
            "obstacle ground contact",
        ),
        (
            "coupler",
            "solid_stiffness_n_per_m = 1.0e8",
            "solid_stiffness_n_per_m = 1e308",
            "coupler1",
        ),
    ];
    for (name, from, to, element) in cases {
        let path = mutated(name, from, to);
        let (code, err, took) = run(&path, &[]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(element) && err.contains("1e8 steps"),
            "{name}: {err}"
        );
        assert!(took < Duration::from_secs(20), "{name}: {took:?}");
        // A sweep refuses it before its output directory exists.
        let out = path.parent().unwrap().join("sweep-out");
        let o = Command::new(env!("CARGO_BIN_EXE_derail"))
            .args(["sweep", "--scenario", path.to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{name}");
        assert!(!out.exists(), "{name}: the sweep created its directory");
        std::fs::remove_dir_all(path.parent().unwrap().parent().unwrap()).unwrap();
    }
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml");
    let (code, err, _) = run(&shipped, &["--duration-s", "1e9"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--duration-s") && err.contains("1e8 steps"),
        "{err}"
    );
    // 9.2e18 N/m gives a 5 ns step: 8e5 steps for 4 ms, under the step count,
    // but under the 1 µs floor (the input fuzzer found it as a 4-minute run).
    // Refused before its MCAP log is started: no `.partial` is left.
    let mcap = std::env::temp_dir().join(format!("derail-step-{}-floor.mcap", std::process::id()));
    let (code, err, took) = run(
        &shipped,
        &[
            "--set",
            "couplers.solid_stiffness_n_per_m=9.2e18",
            "--duration-s",
            "0.004",
            "--out",
            mcap.to_str().unwrap(),
        ],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("coupler1") && err.contains("1e-6 s"), "{err}");
    assert!(took < Duration::from_secs(20), "{took:?}");
    let partial = mcap.with_extension("mcap.partial");
    assert!(!mcap.exists() && !partial.exists(), "{}", partial.display());
}

/// Contract: `--set KEY=VALUE` reaches the scenario for `run` and `sweep`
/// (an obstacle of 1e-30 kg set on the command line is refused like one in
/// the file; an unknown key is an input error naming it and "with --set");
/// a sweep records its overrides in sweep.json and `--resume` with other
/// overrides is refused, naming `--set`.
#[test]
fn set_overrides_reach_run_and_sweep() {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml");
    let (code, err, _) = run(&shipped, &["--set", "obstacle.mass_kg=1e-30"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("obstacle ground contact"), "{err}");
    let (code, err, _) = run(&shipped, &["--set", "obstacle.no_such_key=1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("with --set") && err.contains("no_such_key"),
        "{err}"
    );
    let out = std::env::temp_dir().join(format!("derail-set-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let sweep = |set: &str, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_derail"))
            .args(["sweep", "--scenario", shipped.to_str().unwrap()])
            .args(["--angles", "0:0:5", "--speeds", "50:50:10", "--set", set])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = sweep("run.duration_s=0.2", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    assert!(manifest.contains("run.duration_s=0.2"), "{manifest}");
    let o = sweep("run.duration_s=0.3", &["--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--set"), "{err}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// Contract: the impact tolerance `run.impact_omega_h` is refused with exit 2,
/// naming the key, at 0, below 0, and above 1.39 (half of RK4's stability limit,
/// which every step keeps anyway); 0.25 is accepted.
#[test]
fn the_impact_tolerance_is_checked() {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml");
    for bad in ["0", "-0.5", "1.5", "nan"] {
        let (code, err, _) = run(
            &shipped,
            &[
                "--set",
                &format!("run.impact_omega_h={bad}"),
                "--duration-s",
                "0.01",
            ],
        );
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(err.contains("run.impact_omega_h"), "{bad}: {err}");
    }
    let (code, err, _) = run(
        &shipped,
        &["--set", "run.impact_omega_h=0.25", "--duration-s", "0.01"],
    );
    assert_eq!(code, Some(0), "{err}");
}
