//! Profile file loaders: two-column text (lateral, vertical; mm) and SIMPACK-style
//! `.prw` (wheel) / `.prr` (rail) ASCII profiles. Errors name file, line and reason.
//!
//! Two-column files use the conventions of [`Profile`]:
//! lateral positive toward the field side, vertical positive up, mm; `#` starts a
//! comment; blank lines are ignored; columns separated by spaces, tabs, `,` or `;`.
//!
//! SIMPACK-style files: blocks `header.begin … header.end` (keys `version`, `type`
//! 0 = rail, 1 = wheel) and `spline.begin … spline.end` holding
//! `units.len.f = F` (file lengths divided by F give metres; 1000 = mm, the default)
//! and a `point.begin … point.end` list of `y z` pairs. SIMPACK's z axis points
//! **down**, so z is negated on reading. A wheel file whose flange lies at positive y
//! (the flange is where the profile reaches lowest) is mirrored so that the flange
//! ends up at negative lateral, as in every other derail profile. Other keys
//! (`approx.smooth`, `comment`, `units.ang.f`, …) are accepted and ignored.

use super::profile::{Profile, ProfileKind};
use crate::error::{Error, Result};
use std::path::Path;

/// Load a profile file; `.prw`/`.prr` (any case) are read as SIMPACK-style, anything
/// else as two-column text. `kind` says what the caller expects.
pub fn load_profile(path: &Path, kind: ProfileKind) -> Result<Profile> {
    let file = path.display().to_string();
    let text = crate::util::input_files::read_text(path)
        .map_err(|e| Error::input(&file, "-", format!("cannot read file: {e}")))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("profile")
        .to_string();
    let p = if ext == "prw" || ext == "prr" {
        parse_simpack(&text, &file, name, kind)?
    } else {
        parse_two_column(&text, &file, name, kind)?
    };
    check_points(&p, &file)?;
    Ok(p)
}

fn line_err(file: &str, line: usize, reason: impl Into<String>) -> Error {
    Error::input(file, format!("line {line}"), reason)
}

fn parse_pair(s: &str, file: &str, line: usize) -> Result<[f64; 2]> {
    let cols: Vec<&str> = s
        .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .filter(|c| !c.is_empty())
        .collect();
    if cols.len() != 2 {
        return Err(line_err(
            file,
            line,
            format!(
                "expected two numbers (lateral vertical), found {} fields",
                cols.len()
            ),
        ));
    }
    let mut v = [0.0; 2];
    for (k, c) in cols.iter().enumerate() {
        v[k] = c
            .parse::<f64>()
            .map_err(|_| line_err(file, line, format!("`{c}` is not a number")))?;
        if !v[k].is_finite() {
            return Err(line_err(
                file,
                line,
                format!("`{c}` is not a finite number"),
            ));
        }
    }
    Ok(v)
}

/// Parse two-column text (see module docs).
pub fn parse_two_column(
    text: &str,
    file: &str,
    name: String,
    kind: ProfileKind,
) -> Result<Profile> {
    let mut points = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let s = raw.split('#').next().unwrap_or("").trim();
        if s.is_empty() {
            continue;
        }
        points.push(parse_pair(s, file, i + 1)?);
    }
    Ok(Profile {
        name,
        kind,
        points,
        source: file.to_string(),
    })
}

/// Parse a SIMPACK-style `.prw`/`.prr` profile (see module docs).
pub fn parse_simpack(text: &str, file: &str, name: String, kind: ProfileKind) -> Result<Profile> {
    let mut len_f = 1000.0;
    let mut in_points = false;
    let mut seen_points = false;
    let mut file_type: Option<(i64, usize)> = None;
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let s = raw.split(['!', '#']).next().unwrap_or("").trim();
        if s.is_empty() {
            continue;
        }
        if in_points {
            if s == "point.end" {
                in_points = false;
                continue;
            }
            let p = parse_pair(s, file, line)?;
            pts.push(p);
            continue;
        }
        if s == "point.begin" {
            in_points = true;
            seen_points = true;
            continue;
        }
        if let Some((k, v)) = s.split_once('=') {
            let (k, v) = (k.trim(), v.trim());
            match k {
                "units.len.f" => {
                    len_f = v.parse::<f64>().map_err(|_| {
                        line_err(file, line, format!("units.len.f `{v}` is not a number"))
                    })?;
                    if !(len_f.is_finite() && len_f > 0.0) {
                        return Err(line_err(file, line, "units.len.f must be positive"));
                    }
                }
                "type" => {
                    let t = v.parse::<i64>().map_err(|_| {
                        line_err(file, line, format!("type `{v}` is not an integer"))
                    })?;
                    file_type = Some((t, line));
                }
                _ => {}
            }
        }
        // Block markers and other keys are accepted as they are.
    }
    if in_points {
        return Err(Error::input(file, "-", "point.begin without point.end"));
    }
    if !seen_points {
        return Err(Error::input(file, "-", "no point.begin … point.end block"));
    }
    if let Some((t, line)) = file_type {
        let want = if kind == ProfileKind::Wheel { 1 } else { 0 };
        if t != want {
            let what = if t == 1 { "a wheel" } else { "a rail" };
            return Err(line_err(
                file,
                line,
                format!(
                    "file declares type = {t} ({what} profile) but a {kind:?} profile was expected"
                ),
            ));
        }
    }
    // To mm, z up.
    let scale = 1000.0 / len_f;
    let mut points: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] * scale, -p[1] * scale]).collect();
    if kind == ProfileKind::Wheel {
        // The flange is the lowest part of a wheel profile (z up): put it at negative lateral.
        if let Some(low) = points.iter().min_by(|a, b| a[1].total_cmp(&b[1])) {
            let mean = points.iter().map(|p| p[0]).sum::<f64>() / points.len().max(1) as f64;
            if low[0] > mean {
                for p in &mut points {
                    p[0] = -p[0];
                }
            }
        }
    }
    Ok(Profile {
        name,
        kind,
        points,
        source: file.to_string(),
    })
}

/// Largest |coordinate| a profile point may have, mm: a wheel or rail
/// profile spans a few hundred millimetres (this also catches files in
/// metres or micrometres read as millimetres, and overflowing values that
/// would break the tables built from the profile).
pub const MAX_COORDINATE_MM: f64 = 1000.0;

/// A coordinate for a message: plain, or in e-notation when huge.
fn short(v: f64) -> String {
    if v.abs() >= 1e6 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn check_points(p: &Profile, file: &str) -> Result<()> {
    if p.points.len() < 4 {
        return Err(Error::input(
            file,
            "-",
            format!(
                "a profile needs at least 4 points, found {}",
                p.points.len()
            ),
        ));
    }
    if let Some((i, q)) = p
        .points
        .iter()
        .enumerate()
        .find(|(_, q)| q[0].abs() > MAX_COORDINATE_MM || q[1].abs() > MAX_COORDINATE_MM)
    {
        return Err(Error::input(
            file,
            "-",
            format!(
                "point {} ({}, {}) lies more than {MAX_COORDINATE_MM} mm from the origin; profile coordinates are in mm and span a few hundred mm",
                i + 1,
                short(q[0]),
                short(q[1])
            ),
        ));
    }
    check_no_crossing(p, file)?;
    check_kind(p, file)
}

/// Orientation of `c` about the line `a`→`b` (> 0 left, < 0 right).
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Refuse a contour that crosses itself: two points out of order (swapped
/// rows) make the polyline double back across its own path, which no wheel
/// or rail has. Segments sharing a point are not compared; a crossing must be
/// proper (each segment's ends strictly on both sides of the other).
fn check_no_crossing(p: &Profile, file: &str) -> Result<()> {
    let q = &p.points;
    let n = q.len();
    for i in 0..n.saturating_sub(1) {
        let (a, b) = (q[i], q[i + 1]);
        let (lo_x, hi_x) = (a[0].min(b[0]), a[0].max(b[0]));
        for j in i + 2..n - 1 {
            let (c, d) = (q[j], q[j + 1]);
            if c[0].max(d[0]) < lo_x || c[0].min(d[0]) > hi_x {
                continue;
            }
            let (o1, o2) = (orient(a, b, c), orient(a, b, d));
            let (o3, o4) = (orient(c, d, a), orient(c, d, b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return Err(Error::input(
                    file,
                    "-",
                    format!(
                        "the profile crosses itself between points {} and {} and points {} and {}: points out of order?",
                        i + 1,
                        i + 2,
                        j + 1,
                        j + 2
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Refuse a wheel profile where a rail belongs and the reverse. In the
/// loader's frame (vertical up) a wheel's lowest point is its flange tip,
/// inside the contour with both ends well above it (S1002: 18 mm); a rail's
/// highest point is its head, with both ends well below (60E1: 48 mm). A
/// profile is refused when it shows the other kind's shape by more than 5 mm
/// and more clearly than its own.
fn check_kind(p: &Profile, file: &str) -> Result<()> {
    let z = |q: &[f64; 2]| q[1];
    let (first, last) = (z(&p.points[0]), z(&p.points[p.points.len() - 1]));
    let max = p.points.iter().map(z).fold(f64::MIN, f64::max);
    let min = p.points.iter().map(z).fold(f64::MAX, f64::min);
    let hill = max - first.max(last); // both ends below the top: a rail head
    let valley = first.min(last) - min; // both ends above the bottom: a flange
    let (looks, depth, own) = match p.kind {
        ProfileKind::Rail => ("a wheel (its flange tip lies", valley, hill),
        ProfileKind::Wheel => ("a rail (its head rises", hill, valley),
    };
    if depth > 5.0 && depth > own {
        let (dir, needed) = match p.kind {
            ProfileKind::Rail => ("below", "a rail profile"),
            ProfileKind::Wheel => ("above", "a wheel profile"),
        };
        return Err(Error::input(
            file,
            "-",
            format!(
                "this looks like {looks} {depth:.1} mm {dir} both ends), but {needed} is needed here: wheel and rail swapped?"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: a SIMPACK wheel file (z down, metres via units.len.f = 1, flange at
    /// +y) reads as mm, z up, flange at negative lateral.
    #[test]
    fn simpack_wheel_units_and_mirroring() {
        let text = "header.begin\n version = 1\n type = 1\nheader.end\nspline.begin\n units.len.f = 1.\n point.begin\n  0.030 0.0005\n  0.0 0.0\n -0.010 0.0003\n -0.030 -0.001\n  0.035 0.028\n point.end\nspline.end\n";
        let p = parse_simpack(text, "w.prw", "w".into(), ProfileKind::Wheel).unwrap();
        // flange point (0.035, 0.028 down) becomes lateral -35 mm, vertical -28 mm
        assert!(p
            .points
            .iter()
            .any(|q| (q[0] + 35.0).abs() < 1e-9 && (q[1] + 28.0).abs() < 1e-9));
    }

    /// Contract: a point far outside any wheel or rail (an abscissa of 1e308,
    /// which once overflowed the tables built from the profile) is refused
    /// naming the file and the point, not read.
    #[test]
    fn a_point_beyond_a_metre_is_refused() {
        let text = "-40 1\n-20 0\n0 0\n1e308 0\n30 -1\n";
        let p = parse_two_column(text, "w.txt", "w".into(), ProfileKind::Wheel);
        let m = match p.and_then(|p| check_points(&p, "w.txt")) {
            Ok(()) => panic!("accepted"),
            Err(e) => e.to_string(),
        };
        assert!(m.contains("w.txt") && m.contains("point 4"), "{m}");
    }

    /// Contract: a bad number names the file and the line.
    #[test]
    fn two_column_error_names_line() {
        let e = parse_two_column("# c\n1 2\n3 x\n", "r.txt", "r".into(), ProfileKind::Rail)
            .unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("r.txt") && m.contains("line 3") && m.contains("`x`"),
            "{m}"
        );
        let e = parse_simpack(
            "type = 1\npoint.begin\n1 2\n",
            "r.prr",
            "r".into(),
            ProfileKind::Rail,
        )
        .unwrap_err();
        assert!(e.to_string().contains("r.prr"), "{e}");
    }

    fn shipped(name: &str) -> String {
        std::fs::read_to_string(format!("{}/profiles/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// Contract: the shipped S1002 and 60E1 files load as their own kind and
    /// are refused as the other (named file, "swapped"), by their shape: a
    /// wheel's flange tip is its lowest point, a rail's head its highest.
    #[test]
    fn a_wheel_is_not_a_rail() {
        let (w, r) = (shipped("s1002.txt"), shipped("60e1.txt"));
        let ok = |t: &str, k| {
            let p = parse_two_column(t, "f.txt", "f".into(), k).unwrap();
            check_points(&p, "f.txt")
        };
        assert!(ok(&w, ProfileKind::Wheel).is_ok());
        assert!(ok(&r, ProfileKind::Rail).is_ok());
        for (t, k) in [(&w, ProfileKind::Rail), (&r, ProfileKind::Wheel)] {
            let e = ok(t, k).unwrap_err().to_string();
            assert!(e.starts_with("f.txt: ") && e.contains("swapped"), "{e}");
        }
    }

    /// Contract: two points out of order (rows 101 and 301 swapped, or two
    /// neighbours swapped) make the contour cross itself and are refused,
    /// naming the points; the file in order loads.
    #[test]
    fn swapped_rows_are_refused() {
        let r = shipped("60e1.txt");
        let rows: Vec<&str> = r
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .collect();
        for (a, b) in [(100, 300), (200, 201)] {
            let mut v = rows.clone();
            v.swap(a, b);
            let p =
                parse_two_column(&v.join("\n"), "r.txt", "r".into(), ProfileKind::Rail).unwrap();
            let e = check_points(&p, "r.txt").unwrap_err().to_string();
            assert!(e.contains("crosses itself"), "{e}");
        }
    }
}
