//! Printing: the head of standard error, a command line.

use super::*;

/// The first two non-empty lines of standard error (shortened), and how many more.
pub(crate) fn head(stderr: &str) -> String {
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return s("(empty)");
    }
    let short = |l: &str| {
        let mut h: String = l.chars().take(200).collect();
        if l.chars().count() > 200 {
            h.push('…');
        }
        h
    };
    let mut h = lines
        .iter()
        .take(2)
        .map(|l| short(l))
        .collect::<Vec<_>>()
        .join(" ⏎ ");
    if lines.len() > 2 {
        h.push_str(&format!("  [+{} more lines]", lines.len() - 2));
    }
    h
}

pub(crate) fn shell_words(a: &[String]) -> String {
    a.iter()
        .map(|x| {
            if x.is_empty() || x.contains(|c: char| c.is_whitespace() || "\"'$*".contains(c)) {
                format!("'{x}'")
            } else {
                x.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}
