//! Profile (two-column), CSV and MCAP mutations.

use super::*;

/// Mutations of a two-column profile; `other` is the other profile's text.
pub(crate) fn profile_mutations(
    text: &str,
    other: &str,
    n: usize,
    rng: &mut Rng,
) -> Vec<(String, Vec<u8>, Expect)> {
    let lines: Vec<String> = text.lines().map(|l| format!("{l}\n")).collect();
    let data: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim();
            !l.is_empty() && !l.starts_with('#')
        })
        .collect();
    let join = |l: &[String]| l.concat().into_bytes();
    let mut out = Vec::new();
    while out.len() < n {
        let r = rng.below(19);
        let mut l = lines.clone();
        let i = *rng.pick(&data);
        let row = i + 1;
        let m = match r {
            0 | 1 => {
                let j = *rng.pick(&data);
                if i == j {
                    continue;
                }
                l.swap(i, j);
                (
                    format!(
                        "swap rows at lines {} and {}",
                        row.min(j + 1),
                        row.max(j + 1)
                    ),
                    join(&l),
                    Expect::Any,
                )
            }
            2 | 3 => {
                l.remove(i);
                (format!("delete row at line {row}"), join(&l), Expect::Any)
            }
            4 => {
                l[i] = format!("{} 1.0\n", l[i].trim_end());
                (
                    format!("3-column row at line {row}"),
                    join(&l),
                    Expect::Input,
                )
            }
            5..=8 => {
                let (v, e) = *rng.pick(&[
                    ("NaN", Expect::Input),
                    ("inf", Expect::Input),
                    ("1e308", Expect::Input),
                    ("-1e308", Expect::Input),
                    ("1000.5", Expect::Input),
                    ("999.0", Expect::Any),
                    ("abc", Expect::Input),
                    ("", Expect::Input),
                ]);
                let cols: Vec<&str> = l[i].split_whitespace().collect();
                let c = rng.below(2);
                let mut cols: Vec<String> = cols.iter().map(|x| x.to_string()).collect();
                cols[c] = v.to_string();
                l[i] = format!("{}\n", cols.join(" "));
                (
                    format!("column {} of the row at line {row} = {v:?}", c + 1),
                    join(&l),
                    e,
                )
            }
            9 => {
                let at = rng.below(text.len());
                (
                    format!("truncate at byte {at} of {}", text.len()),
                    text.as_bytes()[..at].to_vec(),
                    Expect::Any,
                )
            }
            10 => {
                let at = rng.below(text.len());
                let mut b = text.as_bytes().to_vec();
                b[at] ^= (rng.below(255) + 1) as u8;
                (format!("flip byte {at}"), b, Expect::Any)
            }
            11 => {
                let keep: Vec<String> = lines
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| !data.contains(k) || data[..3].contains(k))
                    .map(|(_, x)| x.clone())
                    .collect();
                (s("only the first 3 rows"), join(&keep), Expect::Input)
            }
            12 => (s("empty file"), vec![], Expect::Input),
            13 => {
                l.insert(i, l[i].clone());
                (
                    format!("duplicate row at line {row}"),
                    join(&l),
                    Expect::Any,
                )
            }
            14 => {
                let mut rows: Vec<String> = data.iter().map(|&k| lines[k].clone()).collect();
                rows.reverse();
                for (k, &d) in data.iter().enumerate() {
                    l[d] = rows[k].clone();
                }
                (s("rows in reverse order"), join(&l), Expect::Any)
            }
            15 => (
                s("the other profile's file (wheel and rail swapped)"),
                other.as_bytes().to_vec(),
                Expect::Reject,
            ),
            16 => {
                let scale = *rng.pick(&[1000.0, 0.001]);
                for &d in &data {
                    let v: Vec<f64> = l[d]
                        .split_whitespace()
                        .map(|x| x.parse::<f64>().unwrap() * scale)
                        .collect();
                    l[d] = format!("{} {}\n", v[0], v[1]);
                }
                let e = if scale > 1.0 {
                    Expect::Input
                } else {
                    Expect::Any
                };
                (format!("every coordinate times {scale}"), join(&l), e)
            }
            17 => {
                for &d in &data {
                    l[d] = l[d].trim_end().replace(' ', ",") + "\r\n";
                }
                (s("comma-separated, CRLF line ends"), join(&l), Expect::Any)
            }
            _ => {
                l[i] = s("lateral vertical\n");
                (format!("text row at line {row}"), join(&l), Expect::Input)
            }
        };
        out.push(m);
    }
    out
}

/// Mutations of a CSV data set. `numeric` says which columns must be finite
/// numbers (a NaN there is refused).
pub(crate) fn csv_mutations(
    text: &str,
    numeric: &dyn Fn(&str) -> bool,
    n: usize,
    rng: &mut Rng,
) -> Vec<(String, Vec<u8>, Expect)> {
    let lines: Vec<String> = text.lines().map(|l| format!("{l}\n")).collect();
    let hi = lines
        .iter()
        .position(|l| !l.starts_with('#') && !l.trim().is_empty())
        .unwrap();
    let header: Vec<String> = lines[hi].trim_end().split(',').map(s).collect();
    let rows: Vec<usize> = (hi + 1..lines.len())
        .filter(|&i| !lines[i].trim().is_empty() && !lines[i].starts_with('#'))
        .collect();
    let join = |l: &[String]| l.concat().into_bytes();
    let mut out = Vec::new();
    while out.len() < n {
        let mut l = lines.clone();
        let i = *rng.pick(&rows);
        let line = i + 1;
        let r = rng.below(16);
        let m = match r {
            0 => {
                l.remove(i);
                (format!("delete row at line {line}"), join(&l), Expect::Any)
            }
            1 => {
                let j = *rng.pick(&rows);
                l.swap(i, j);
                (
                    format!("swap rows at lines {line} and {}", j + 1),
                    join(&l),
                    Expect::Any,
                )
            }
            2 => {
                l.remove(hi);
                (s("delete the header"), join(&l), Expect::Input)
            }
            3 => {
                let c = rng.below(header.len());
                let mut h = header.clone();
                h[c] = format!("{}_typo", h[c]);
                l[hi] = format!("{}\n", h.join(","));
                (
                    format!("rename column {} in the header", header[c]),
                    join(&l),
                    Expect::Any,
                )
            }
            4 => {
                l[i] = format!("{},7\n", l[i].trim_end());
                (
                    format!("extra field in the row at line {line}"),
                    join(&l),
                    Expect::Input,
                )
            }
            5 => {
                let mut cells: Vec<&str> = l[i].trim_end().split(',').collect();
                cells.pop();
                l[i] = format!("{}\n", cells.join(","));
                (
                    format!("a field short in the row at line {line}"),
                    join(&l),
                    Expect::Input,
                )
            }
            6..=11 => {
                let c = rng.below(header.len());
                let (v, mut e) = *rng.pick(&[
                    ("nan", Expect::Reject),
                    ("inf", Expect::Reject),
                    ("1e308", Expect::Any),
                    ("-1", Expect::Any),
                    ("0", Expect::Any),
                    ("", Expect::Input),
                    ("garbage", Expect::Input),
                    ("1e-300", Expect::Any),
                ]);
                if !numeric(&header[c]) {
                    e = Expect::Any;
                }
                let mut cells: Vec<String> = l[i].trim_end().split(',').map(s).collect();
                cells[c] = v.to_string();
                l[i] = format!("{}\n", cells.join(","));
                (
                    format!("{} in the row at line {line} = {v:?}", header[c]),
                    join(&l),
                    e,
                )
            }
            12 => {
                let at = rng.below(text.len());
                (
                    format!("truncate at byte {at} of {}", text.len()),
                    text.as_bytes()[..at].to_vec(),
                    Expect::Any,
                )
            }
            13 => {
                let at = rng.below(text.len());
                let mut b = text.as_bytes().to_vec();
                b[at] ^= (rng.below(255) + 1) as u8;
                (format!("flip byte {at}"), b, Expect::Any)
            }
            14 => (s("empty file"), vec![], Expect::Input),
            _ => (s("only the header"), join(&lines[..=hi]), Expect::Reject),
        };
        out.push(m);
    }
    out
}

/// Mutations of a binary MCAP log.
pub(crate) fn mcap_mutations(
    bytes: &[u8],
    n: usize,
    rng: &mut Rng,
) -> Vec<(String, Vec<u8>, Expect)> {
    let mut out = Vec::new();
    while out.len() < n {
        let r = rng.below(6);
        let at = rng.below(bytes.len());
        let m = match r {
            0 | 1 => (
                format!("truncate at byte {at} of {}", bytes.len()),
                bytes[..at].to_vec(),
                Expect::Any,
            ),
            2 | 3 => {
                let mut b = bytes.to_vec();
                let x = (rng.below(255) + 1) as u8;
                b[at] ^= x;
                (format!("flip byte {at} (xor {x:#04x})"), b, Expect::Any)
            }
            4 => {
                let mut b = bytes.to_vec();
                let len = (rng.below(4096) + 1).min(b.len() - at);
                for x in &mut b[at..at + len] {
                    *x = 0;
                }
                (format!("zero {len} bytes at {at}"), b, Expect::Any)
            }
            _ => {
                let mut b = bytes.to_vec();
                b.extend_from_slice(b"garbage after the end");
                (s("bytes appended after the end"), b, Expect::Input)
            }
        };
        out.push(m);
    }
    out
}
