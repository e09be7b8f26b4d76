//! Error types of the library, mapped to exit codes in one place (`Error::exit_code`).
//!
//! Bad input names the file, the key path inside it and the reason (exit code 2);
//! a failed run says when and where it failed (exit code 1).

use std::path::Path;

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a file that cannot be read or parsed, an unknown or missing key,
    /// a value out of range, inconsistent geometry.
    #[error("{}", input_message(file, key, reason))]
    Input {
        /// The file (or command-line option, written `--option`) the value came from.
        file: String,
        /// Dotted key path inside the file (`bodies.carbody.mass_kg`), or `-` for the whole file.
        key: String,
        /// Why the value was refused.
        reason: String,
    },
    /// A simulation state became non-finite.
    #[error("run went non-finite at t = {time_s:.6} s: body `{body}`, DOF `{dof}`")]
    NonFinite {
        /// Simulation time of the failing step, s.
        time_s: f64,
        /// Name of the body whose state blew up.
        body: String,
        /// Which degree of freedom (`x`, `vy`, `wz`, …).
        dof: String,
    },
    /// Writing a result failed.
    #[error("cannot write {path}: {reason}")]
    Output {
        /// The file being written.
        path: String,
        /// Why it failed.
        reason: String,
    },
    /// Any other failure during a run (solver did not converge, …).
    #[error("{0}")]
    Run(String),
}

/// `file: key: reason`, or `file: reason` when the error concerns the whole file
/// or a command-line option (key `-`).
fn input_message(file: &str, key: &str, reason: &str) -> String {
    if key == "-" || key.is_empty() {
        format!("{file}: {reason}")
    } else {
        format!("{file}: {key}: {reason}")
    }
}

/// `text` with its lines joined by `: ` (blank lines and surrounding spaces
/// dropped); a one-line text is returned as it is.
pub fn one_line(text: String) -> String {
    if !text.contains('\n') {
        return text;
    }
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(": ")
}

/// Library result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Build an input error. A reason of several lines (the toml crate's
    /// syntax messages have two: `invalid table header` / `duplicate key …`)
    /// is joined into one, so every error is one line.
    pub fn input(file: impl AsRef<str>, key: impl AsRef<str>, reason: impl Into<String>) -> Self {
        Error::Input {
            file: file.as_ref().to_string(),
            key: key.as_ref().to_string(),
            reason: one_line(reason.into()),
        }
    }

    /// Build an output error for `path`.
    pub fn output(path: &Path, reason: impl std::fmt::Display) -> Self {
        Error::Output {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }

    /// Process exit code for this error: 2 for bad input, 1 for a failed run.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input { .. } => 2,
            _ => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: an input error is one line whatever its reason holds (a
    /// TOML syntax message of two lines is joined with `: `).
    #[test]
    fn input_errors_are_one_line() {
        let e = Error::input(
            "a.toml",
            "-",
            "invalid table header\nduplicate key `brake` in document root (line 26)\n",
        );
        assert_eq!(
            e.to_string(),
            "a.toml: invalid table header: duplicate key `brake` in document root (line 26)"
        );
        assert_eq!(one_line("one".into()), "one");
    }
}
