//! Support of the fuzz harness tests/fuzz_inputs.rs (its only user): the
//! constants and case types shared by the modules below.

pub(crate) mod cases;
pub(crate) mod cli_cases;
pub(crate) mod mutate;
pub(crate) mod report;
pub(crate) mod rng;
pub(crate) mod runner;
pub(crate) mod toml_text;

pub(crate) use cases::*;
pub(crate) use cli_cases::*;
pub(crate) use mutate::*;
pub(crate) use report::*;
pub(crate) use rng::*;
pub(crate) use runner::*;
pub(crate) use toml_text::*;

use std::path::Path;
use std::time::Duration;

pub(crate) const EXE: &str = env!("CARGO_BIN_EXE_derail");
pub(crate) const SEED: u64 = 0x0015_F022_2024;
/// Timeout of a case whose unmutated run takes well under a second.
pub(crate) const TIMEOUT: Duration = Duration::from_secs(10);
/// Timeout of the commands whose unmutated run takes about a second.
pub(crate) const TIMEOUT_SLOW: Duration = Duration::from_secs(20);
/// Address-space limit of a child (unix), KiB: a huge count that allocates
/// without bound aborts instead of exhausting the machine.
pub(crate) const MEMORY_LIMIT_KIB: u64 = 6 * 1024 * 1024;

// ---------------------------------------------------------------------------
// Cases.

/// What a case's outcome must be, beyond the contract every case meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Expect {
    /// Exit 0, 1 or 2.
    Any,
    /// The input is invalid: exit 1 or 2, not 0.
    Reject,
    /// The input is malformed (type, syntax, unknown key): exit 2.
    Input,
}

pub(crate) struct Case {
    /// What is fuzzed: the command and the file or option, e.g. `severity scenarios/severity/wagner.toml`.
    pub(crate) target: String,
    /// The mutation, e.g. `set brake.delay_s = nan`.
    pub(crate) mutation: String,
    /// Files written into the case directory (relative path, content) over the copies.
    pub(crate) files: Vec<(String, Vec<u8>)>,
    /// Arguments, paths relative to the case directory.
    pub(crate) args: Vec<String>,
    /// An exit-2 error line (not clap's) must contain one of these (none: no check).
    pub(crate) names: Vec<String>,
    /// An exit-2 error line (not clap's) must contain this key.
    pub(crate) key: Option<String>,
    pub(crate) expect: Expect,
    pub(crate) timeout: Duration,
}

/// One mutation of a file.
pub(crate) struct Mutation {
    pub(crate) desc: String,
    pub(crate) bytes: Vec<u8>,
    pub(crate) expect: Expect,
    /// The key an exit-2 error must name (a type error, an unknown key).
    pub(crate) key: Option<String>,
    /// What else the error may name instead of the file (a path put in a value).
    pub(crate) also: Option<String>,
}

impl From<(String, Vec<u8>, Expect)> for Mutation {
    fn from((desc, bytes, expect): (String, Vec<u8>, Expect)) -> Mutation {
        Mutation {
            desc,
            bytes,
            expect,
            key: None,
            also: None,
        }
    }
}

impl Mutation {
    fn key(mut self, k: &str) -> Mutation {
        self.key = Some(k.to_string());
        self
    }
    fn also(mut self, a: &str) -> Mutation {
        if !a.is_empty() {
            self.also = Some(a.to_string());
        }
        self
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Outcome {
    Exit0,
    Exit1,
    Exit2,
    Exit2Usage,
    Hang,
    Signal,
    OtherCode,
}

pub(crate) struct Report {
    pub(crate) outcome: Outcome,
    pub(crate) code: Option<i32>,
    pub(crate) failures: Vec<String>,
    pub(crate) stderr: String,
    pub(crate) elapsed: Duration,
}

pub(crate) fn s(x: &str) -> String {
    x.to_string()
}

pub(crate) fn args(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|x| x.to_string()).collect()
}

pub(crate) fn file_name(rel: &str) -> String {
    Path::new(rel)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned()
}
