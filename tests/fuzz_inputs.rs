//! Fuzz test of the input contract (issue 15): deterministic mutations of the
//! shipped input files (scenarios, vehicles, profiles, the severity data set),
//! of two MCAP logs made by the binary, and of command-line arguments, each run
//! through the real `derail` binary.
//!
//! Contract asserted for every case:
//! - the run ends within its timeout (no hang), by an exit code 0, 1 or 2 (no
//!   panic, exit 101, no signal), and nothing on standard error says "panicked";
//! - on a non-zero exit, standard error ends with one line `error: …` and no other
//!   line starts with `error:` (the error is one line). Argument-parsing errors of
//!   clap are recognised by clap's own trailer (`Usage:` or `For more information,
//!   try '--help'.`): they must exit 2 and their first line must start with
//!   `error:`; the lines clap adds after it (usage, tip) are accepted;
//! - on exit 2 from our own error (not clap's), the error line names the mutated
//!   file (its file name; or a path the mutation wrote into it) or command-line
//!   option, and for a type error, a misspelt or an unknown key, the key (an
//!   integer beyond i64 is a TOML syntax error: the line is named instead);
//! - no `*.partial` file is left anywhere in the case directory, and every MCAP,
//!   CSV, SVG or JSON file the run left is complete (MCAP: starts and ends with
//!   the magic; CSV: ends with a newline; SVG: ends with `</svg>`; JSON: parses);
//! - a mutation that makes an input invalid is refused: a NaN or an infinity
//!   where a number belongs, a duplicated name, a wheel profile given as a rail
//!   exits non-zero; a type error, an unknown or misspelt key, a duplicated TOML
//!   table, a malformed profile row exits 2.
//!
//! Cases are generated from a fixed seed (SplitMix64 in support/fuzz/rng.rs), so every run makes the
//! same cases from the same shipped files. Cases whose failure is known and not yet
//! fixed match an entry of [`KNOWN_FAILING`]: they are run, counted and printed but
//! do not fail the test; every other failure does. Remove an entry once fixed.
//!
//! Environment: `FUZZ_WORKERS` (default 2) parallel cases, `FUZZ_KEEP=1` keeps
//! the scratch directory (each case in `case-N/`), `FUZZ_FILTER=text` runs only the
//! cases whose target or mutation contains `text`, `FUZZ_VERBOSE=1` prints every case.

#[path = "support/fuzz/mod.rs"]
mod fuzz;

use fuzz::*;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// A known failure, not fixed yet. It excuses one failure of a case when the
/// case's target and mutation contain `target` and `mutation`, the failure's text
/// contains `failure` and the case's standard error contains `stderr` (empty
/// patterns match everything). A case whose every failure is excused is reported
/// but does not fail the test. Remove an entry when its cause is fixed (the test
/// then guards the fix).
struct Known {
    target: &'static str,
    mutation: &'static str,
    failure: &'static str,
    stderr: &'static str,
    reason: &'static str,
}

/// Empty: the 138 failures of the harness's first run (two-line TOML errors,
/// profile errors naming "command line", swapped wheel/rail profiles, planar
/// errors in SI keys, duplicate link names, empty design cells, misplaced
/// blame for 1e308/1e-30 values, a `.partial` left by `doe`, a
/// `critical-speed` hang) are fixed; add an entry here only with its reason.
const KNOWN_FAILING: &[Known] = &[];

/// The first entry of [`KNOWN_FAILING`] that excuses `failure` of `case`.
fn known(case: &Case, failure: &str, stderr: &str) -> Option<&'static Known> {
    KNOWN_FAILING.iter().find(|k| {
        case.target.contains(k.target)
            && case.mutation.contains(k.mutation)
            && failure.contains(k.failure)
            && stderr.contains(k.stderr)
    })
}

/// Contract (issue 15): every deterministic mutation of the shipped inputs and of
/// the command line ends within its timeout with exit 0, 1 or 2, a one-line error
/// naming the file or option, no `.partial` or half-written file, and a refusal of
/// what is invalid; known failures ([`KNOWN_FAILING`]) are reported, not asserted.
#[test]
fn fuzz_inputs() {
    let t0 = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scratch = std::env::temp_dir().join(format!("derail-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let base = scratch.join("base");
    for d in ["scenarios", "vehicles", "profiles"] {
        copy_dir(&root.join(d), &base.join(d));
    }
    // Inputs made by the binary itself: two MCAP logs and a design of experiments.
    std::fs::create_dir_all(base.join("logs")).unwrap();
    for a in [
        &[
            "severity",
            "--case",
            "scenarios/severity/aliceville.toml",
            "--out",
            "logs/severity.mcap",
        ][..],
        &[
            "run",
            "--scenario",
            "scenarios/en15227-obstacle.toml",
            "--angle-deg",
            "10",
            "--speed-kmh",
            "120",
            "--duration-s",
            "0.004",
            "--out",
            "logs/run.mcap",
        ][..],
        &[
            "doe",
            "--vars",
            "n=1:6,m=30:60,v=10:40",
            "--levels",
            "6",
            "--out",
            "logs/design.csv",
        ][..],
    ] {
        let o = Command::new(EXE)
            .args(a)
            .current_dir(&base)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "set-up `derail {}` failed: {}",
            a.join(" "),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let cases = all_cases(root, &base);
    let workers: usize = std::env::var("FUZZ_WORKERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2)
        .max(1);
    let verbose = std::env::var("FUZZ_VERBOSE").is_ok();
    let keep = std::env::var("FUZZ_KEEP").is_ok();
    let next = AtomicUsize::new(0);
    let reports: Mutex<Vec<Option<Report>>> = Mutex::new((0..cases.len()).map(|_| None).collect());
    std::thread::scope(|sc| {
        for _ in 0..workers {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= cases.len() {
                    break;
                }
                let dir = scratch.join(format!("case-{i}"));
                let r = run_case(&cases[i], &base, &dir);
                if verbose {
                    eprintln!(
                        "[{i}] {:?} {:.2}s {} | {} | {}",
                        r.outcome,
                        r.elapsed.as_secs_f64(),
                        cases[i].target,
                        cases[i].mutation,
                        head(&r.stderr)
                    );
                }
                if !keep {
                    let _ = std::fs::remove_dir_all(&dir);
                }
                reports.lock().unwrap()[i] = Some(r);
            });
        }
    });
    let reports: Vec<Report> = reports
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.unwrap())
        .collect();

    // Counts.
    let mut by_outcome: BTreeMap<Outcome, usize> = BTreeMap::new();
    let mut by_target: BTreeMap<String, BTreeMap<Outcome, usize>> = BTreeMap::new();
    let mut by_failure: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut failing_new = Vec::new();
    let mut failing_known = Vec::new();
    let mut slowest = (0.0f64, 0usize);
    for (i, (c, r)) in cases.iter().zip(&reports).enumerate() {
        *by_outcome.entry(r.outcome).or_default() += 1;
        let t = c.target.split(' ').next().unwrap_or("").to_string();
        *by_target
            .entry(t)
            .or_default()
            .entry(r.outcome)
            .or_default() += 1;
        if r.outcome != Outcome::Hang && r.elapsed.as_secs_f64() > slowest.0 {
            slowest = (r.elapsed.as_secs_f64(), i);
        }
        if r.failures.is_empty() {
            continue;
        }
        let mut all_known = true;
        for f in &r.failures {
            let kn = known(c, f, &r.stderr);
            all_known &= kn.is_some();
            let kind = f.split(':').next().unwrap_or(f).to_string();
            let kind = if kind.starts_with("left ") {
                s("left a .partial file")
            } else if kind.starts_with("half-written") {
                s("half-written output")
            } else if kind.starts_with("error does not name the key") {
                s("error does not name the key")
            } else if kind.starts_with("error does not name") {
                s("error does not name the file or option")
            } else if kind.starts_with("killed by signal") || kind.starts_with("exit code") {
                s("signal or unexpected exit code")
            } else {
                kind
            };
            let e = by_failure.entry(kind).or_default();
            if kn.is_some() {
                e.1 += 1;
            } else {
                e.0 += 1;
            }
        }
        if all_known {
            failing_known.push(i);
        } else {
            failing_new.push(i);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "\n=== fuzz_inputs: {} cases in {wall:.1} s on {workers} workers",
        cases.len()
    );
    println!("outcomes:");
    for (o, n) in &by_outcome {
        println!("  {o:?}: {n}");
    }
    println!("by command (outcome counts):");
    for (t, m) in &by_target {
        let parts: Vec<String> = m.iter().map(|(o, n)| format!("{o:?} {n}")).collect();
        println!("  {t}: {}", parts.join(", "));
    }
    println!(
        "slowest finished case: {:.2} s: {} | {}",
        slowest.0, cases[slowest.1].target, cases[slowest.1].mutation
    );
    println!("failures by kind (not known / known):");
    for (k, (a, b)) in &by_failure {
        println!("  {k}: {a} / {b}");
    }
    let print = |title: &str, list: &[usize]| {
        println!("{title}: {}", list.len());
        for &i in list {
            let (c, r) = (&cases[i], &reports[i]);
            println!(
                "- [{i}] {} | {} | exit {} in {:.2} s | {}",
                c.target,
                c.mutation,
                r.code.map(|c| c.to_string()).unwrap_or_else(|| s("-")),
                r.elapsed.as_secs_f64(),
                r.failures.join("; ")
            );
            for f in &r.failures {
                if let Some(k) = known(c, f, &r.stderr) {
                    println!("    known ({f}): {}", k.reason);
                }
            }
            println!("    derail {}", shell_words(&c.args));
            println!("    stderr: {}", head(&r.stderr));
        }
    };
    print(
        "known failing cases (KNOWN_FAILING, not asserted)",
        &failing_known,
    );
    let unused: Vec<&Known> = KNOWN_FAILING
        .iter()
        .filter(|k| {
            !cases.iter().zip(&reports).any(|(c, r)| {
                r.failures
                    .iter()
                    .any(|f| known(c, f, &r.stderr).is_some_and(|e| std::ptr::eq(e, *k)))
            })
        })
        .collect();
    if !unused.is_empty() {
        println!("KNOWN_FAILING entries that excused nothing (fixed? remove them):");
        for k in unused {
            println!(
                "  {:?} {:?} {:?}: {}",
                k.target, k.mutation, k.failure, k.reason
            );
        }
    }
    print("FAILING cases", &failing_new);
    if !keep {
        let _ = std::fs::remove_dir_all(&scratch);
    } else {
        println!("scratch directory kept: {}", scratch.display());
    }
    assert!(
        failing_new.is_empty(),
        "{} of {} fuzz cases broke the input contract (list above)",
        failing_new.len(),
        cases.len()
    );
}
