//! Running a case: a child process with a timeout, and the contract checks.

use super::*;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

pub(crate) fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        let q = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&p, &q);
        } else {
            std::fs::copy(&p, &q).unwrap();
        }
    }
}

pub(crate) fn command(exe: &str, a: &[String]) -> Command {
    #[cfg(unix)]
    {
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg(format!(
                "ulimit -v {MEMORY_LIMIT_KIB} 2>/dev/null; exec \"$0\" \"$@\""
            ))
            .arg(exe)
            .args(a);
        c
    }
    #[cfg(not(unix))]
    {
        let mut c = Command::new(exe);
        c.args(a);
        c
    }
}

/// Every file under `dir` (recursively).
pub(crate) fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                files_under(&p, out);
            } else {
                out.push(p);
            }
        }
    }
}

/// Why an output file looks half-written, if it does.
pub(crate) fn incomplete(p: &Path) -> Option<String> {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    let b = std::fs::read(p).ok()?;
    let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "mcap" if !(b.starts_with(MAGIC) && b.ends_with(MAGIC) && b.len() >= 2 * MAGIC.len()) => {
            return Some(format!("{} bytes, no MCAP magic at both ends", b.len()));
        }
        "csv" if (b.is_empty() || !b.ends_with(b"\n")) => {
            return Some(format!("{} bytes, no newline at the end", b.len()));
        }
        "svg" if !String::from_utf8_lossy(&b).trim_end().ends_with("</svg>") => {
            return Some(format!("{} bytes, no </svg> at the end", b.len()));
        }
        "json" if serde_json::from_slice::<serde_json::Value>(&b).is_err() => {
            return Some(format!("{} bytes, not valid JSON", b.len()));
        }
        _ => {}
    }
    None
}

pub(crate) fn run_case(case: &Case, base: &Path, dir: &Path) -> Report {
    let _ = std::fs::remove_dir_all(dir);
    // The shipped trees; the logs made at set-up only for the cases that read them.
    let logs = case.args.iter().any(|a| a.starts_with("logs/"));
    for d in ["scenarios", "vehicles", "profiles", "logs"] {
        if d != "logs" || logs {
            copy_dir(&base.join(d), &dir.join(d));
        }
    }
    std::fs::create_dir_all(dir.join("out")).unwrap();
    for (rel, bytes) in &case.files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, bytes).unwrap();
    }
    let before: Vec<PathBuf> = {
        let mut v = Vec::new();
        files_under(dir, &mut v);
        v
    };
    let out_path = dir.join(".stdout");
    let err_path = dir.join(".stderr");
    let start = Instant::now();
    let mut child = command(EXE, &case.args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("spawn derail");
    let mut hung = false;
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break Some(st);
        }
        if start.elapsed() > case.timeout {
            let _ = child.kill();
            let _ = child.wait();
            hung = true;
            break None;
        }
        let e = start.elapsed();
        std::thread::sleep(if e < Duration::from_millis(50) {
            Duration::from_millis(2)
        } else {
            Duration::from_millis(10)
        });
    };
    let elapsed = start.elapsed();
    let stderr =
        String::from_utf8_lossy(&std::fs::read(&err_path).unwrap_or_default()).into_owned();
    let mut failures = Vec::new();
    let code = status.and_then(|s| s.code());
    let usage =
        stderr.contains("\nUsage: ") || stderr.contains("For more information, try '--help'.");
    let outcome = if hung {
        failures.push(format!(
            "hang: killed after {:.0} s",
            case.timeout.as_secs_f64()
        ));
        Outcome::Hang
    } else {
        match code {
            Some(0) => Outcome::Exit0,
            Some(1) => Outcome::Exit1,
            Some(2) if usage => Outcome::Exit2Usage,
            Some(2) => Outcome::Exit2,
            Some(c) => {
                failures.push(format!("exit code {c}"));
                Outcome::OtherCode
            }
            None => {
                #[cfg(unix)]
                let sig = {
                    use std::os::unix::process::ExitStatusExt;
                    status.and_then(|s| s.signal()).unwrap_or(0)
                };
                #[cfg(not(unix))]
                let sig = 0;
                failures.push(format!("killed by signal {sig}"));
                Outcome::Signal
            }
        }
    };
    if stderr.contains("panicked") {
        failures.push(s("panic"));
    }
    if !hung && code.is_some_and(|c| c != 0) {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        if usage {
            if !lines.first().is_some_and(|l| l.starts_with("error:")) {
                failures.push(s("usage error whose first line is not `error: …`"));
            }
        } else {
            let errors = lines.iter().filter(|l| l.starts_with("error:")).count();
            let last_ok = lines.last().is_some_and(|l| l.starts_with("error:"));
            if errors != 1 || !last_ok {
                failures.push(format!(
                    "error not one line (last line not `error:`, or {errors} `error:` lines)"
                ));
            }
            let line = lines.iter().find(|l| l.starts_with("error:"));
            if let (Some(2), Some(line)) = (code, line) {
                if !case.names.is_empty() && !case.names.iter().any(|n| line.contains(n.as_str())) {
                    failures.push(format!("error does not name {}", case.names.join(" or ")));
                }
                if let Some(k) = &case.key {
                    if !line.contains(k.as_str()) {
                        failures.push(format!("error does not name the key {k}"));
                    }
                }
            }
        }
    }
    if !hung {
        match (case.expect, code) {
            (Expect::Reject | Expect::Input, Some(0)) => {
                failures.push(s("invalid input accepted (exit 0)"))
            }
            (Expect::Input, Some(1)) => failures.push(s("malformed input gave exit 1, not 2")),
            _ => {}
        }
    }
    let mut after = Vec::new();
    files_under(dir, &mut after);
    for p in &after {
        let rel = p.strip_prefix(dir).unwrap().display().to_string();
        if rel.ends_with(".partial") {
            failures.push(format!("left {rel}"));
        } else if !hung && !before.contains(p) {
            if let Some(why) = incomplete(p) {
                failures.push(format!("half-written {rel}: {why}"));
            }
        }
    }
    Report {
        outcome,
        code,
        failures,
        stderr,
        elapsed,
    }
}
