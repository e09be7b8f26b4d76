//! Writing results to a closed pipe or a full disk (issue: no panics on any
//! input): every subcommand prints through `outln!`/`print_stdout`, which
//! treat a closed pipe as the end of the reader's interest and any other write
//! failure as an output error.

use std::process::{Command, Stdio};

fn derail() -> Command {
    Command::new(env!("CARGO_BIN_EXE_derail"))
}

const COMMANDS: [&[&str]; 3] = [
    &["severity", "--case", "scenarios/severity/aliceville.toml"],
    &["crash-test", "--scenario", "scenarios/train-to-train.toml"],
    &[
        "doe",
        "--vars",
        "n=1:8,m=30:60",
        "--levels",
        "20",
        "--method",
        "hammersley",
    ],
];

/// Contract: with stdout a pipe whose reader has gone (`| head -c 0`), the
/// command exits 0 and prints no panic.
#[test]
fn a_closed_pipe_ends_quietly() {
    for args in COMMANDS {
        let mut child = derail()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
    }
}

/// Contract: with stdout on a full device (/dev/full) the command exits 1 with
/// one error line naming stdout, and prints no panic.
#[test]
fn a_full_disk_is_an_output_error() {
    if !std::path::Path::new("/dev/full").exists() {
        return;
    }
    for args in COMMANDS {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = derail().args(args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("<stdout>"), "{err}");
    }
}
