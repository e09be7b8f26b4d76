//! Input files as read, with a content hash, so a sweep can tell whether the
//! scenario or any file it reads changed between an interrupted run and its
//! `--resume`.
//!
//! Every scenario, vehicle and profile file is read through [`read_text`]. While
//! [`recording`] runs a closure on a thread, the files that closure reads on that
//! thread are listed with their size and FNV-1a 64-bit hash (stable across
//! machines and Rust versions, unlike `std`'s hasher; enough to notice an edit,
//! not meant against deliberate collisions).

use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::Path;

/// One file read while recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputFile {
    /// The path as it was opened.
    pub path: String,
    /// Size, bytes.
    pub bytes: u64,
    /// FNV-1a 64-bit hash of the content, 16 hex digits.
    pub fnv1a64: String,
}

thread_local! {
    static RECORDER: RefCell<Option<Vec<InputFile>>> = const { RefCell::new(None) };
}

/// FNV-1a, 64 bits.
pub fn fnv1a64(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Read a whole input file as UTF-8 text (recorded when a recording is active).
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let text = std::fs::read_to_string(path)?;
    RECORDER.with(|r| {
        if let Some(list) = r.borrow_mut().as_mut() {
            let entry = InputFile {
                path: path.display().to_string(),
                bytes: text.len() as u64,
                fnv1a64: format!("{:016x}", fnv1a64(text.as_bytes())),
            };
            // A file read twice (a profile shared by two wheels) is listed once.
            if !list.contains(&entry) {
                list.push(entry);
            }
        }
    });
    Ok(text)
}

/// Run `f`, returning its result and the input files it read on this thread,
/// in the order first read. Recordings do not nest: an inner one takes over.
pub fn recording<T>(f: impl FnOnce() -> T) -> (T, Vec<InputFile>) {
    let previous = RECORDER.with(|r| r.borrow_mut().replace(Vec::new()));
    let out = f();
    let files = RECORDER.with(|r| std::mem::replace(&mut *r.borrow_mut(), previous));
    (out, files.unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: FNV-1a 64 of the published test vectors ("" and "a", from the
    /// algorithm's reference page by Fowler, Noll and Vo).
    #[test]
    fn fnv1a64_matches_the_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    /// Contract: files read inside a recording are listed once each, with
    /// their size; files read outside it are not; a changed file has another
    /// hash.
    #[test]
    fn recording_lists_what_was_read() {
        let dir = std::env::temp_dir().join(format!("derail-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.toml");
        std::fs::write(&a, "x = 1\n").unwrap();
        read_text(&a).unwrap();
        let ((), files) = recording(|| {
            read_text(&a).unwrap();
            read_text(&a).unwrap();
        });
        assert_eq!(files.len(), 1);
        assert_eq!(files[0].bytes, 6);
        std::fs::write(&a, "x = 2\n").unwrap();
        let ((), again) = recording(|| {
            read_text(&a).unwrap();
        });
        assert_ne!(files[0].fnv1a64, again[0].fnv1a64);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
