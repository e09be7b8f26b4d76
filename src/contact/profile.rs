//! Wheel and rail profiles: the 2-D cross-section curves, their published generators
//! (S1002 wheel, 60E1 rail head) and the writer of the shipped coordinate files.
//!
//! Conventions of a [`Profile`] (and of every two-column file, see `loader.rs`):
//! - points in mm, an ordered polyline;
//! - lateral coordinate positive toward the **field side** (away from the track
//!   centre), the same for left and right wheels/rails (the track model mirrors);
//! - vertical coordinate positive **up**;
//! - wheel: origin on the taping line (nominal rolling circle), so `z = −F(s)` where
//!   F is the rise of the wheel radius above r0 (flange tip at z = −28 mm);
//! - rail: origin at the top of the crown, in the rail's own (un-inclined) frame.

use std::f64::consts::PI;

/// Whether a profile describes a wheel or a rail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileKind {
    /// Wheel tread and flange.
    Wheel,
    /// Rail head.
    Rail,
}

/// A wheel or rail cross-section (see module docs for the axes).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Name for messages and file headers.
    pub name: String,
    /// Wheel or rail.
    pub kind: ProfileKind,
    /// Ordered points `[lateral_mm, vertical_mm]`.
    pub points: Vec<[f64; 2]>,
    /// Where it came from, for errors about its shape: the file path, or
    /// `builtin:NAME`.
    pub source: String,
}

// ---------------------------------------------------------------------------
// S1002 wheel (EN 13715). ref: [EN13715] (docs/references.md), sections A–H.
// s in mm from the taping line, negative toward the flange; F(s) rise of radius.
// ---------------------------------------------------------------------------

/// Section boundaries of S1002 in s (mm), from the field side to the flange back.
/// ref: \[EN13715\] (docs/references.md), sections A–H.
pub const S1002_BREAKS: [f64; 9] = [
    60.0,
    32.15796,
    -26.0,
    -35.0,
    -38.426669071,
    -39.764473993,
    -49.662510381,
    -62.764705882,
    -70.0,
];

/// F(s) of S1002 section `k` (0 = A … 7 = H), evaluated anywhere (for continuity checks).
/// ref: \[EN13715\] (docs/references.md), sections A–H.
pub fn s1002_section(k: usize, s: f64) -> f64 {
    // Square roots are clamped at 0 so a section evaluated a hair past its end is finite.
    let sq = |v: f64| v.max(0.0).sqrt();
    match k {
        0 => 1.364323640 - 0.066666667 * s,
        1 => {
            let c = [
                0.0,
                -3.358537058e-2,
                1.565681624e-3,
                -2.810427944e-5,
                5.844240864e-8,
                -1.562379023e-8,
                5.309217349e-15,
                -5.957839843e-12,
                2.646656573e-13,
            ];
            c.iter().rev().fold(0.0, |acc, &ci| acc * s + ci)
        }
        2 => {
            let c = [
                -4.320221063e3,
                -1.038384026e3,
                -1.065501873e2,
                -6.051367875,
                -2.054332446e-1,
                -4.169739389e-3,
                -4.687195829e-5,
                -2.252755540e-7,
            ];
            c.iter().rev().fold(0.0, |acc, &ci| acc * s + ci)
        }
        3 => 16.446 - sq(13.0 * 13.0 - (s + 26.210665).powi(2)),
        4 => -93.576667419 - 2.747477419 * s,
        5 => 8.834924130 + sq(20.0 * 20.0 - (s + 58.558326413).powi(2)),
        6 => 16.0 + sq(12.0 * 12.0 - (s + 55.0).powi(2)),
        _ => 9.519259302 + sq(20.5 * 20.5 - (s + 49.5).powi(2)),
    }
}

/// F(s) of S1002 (mm), s in [−70, 60] mm (clamped outside).
pub fn s1002_f(s: f64) -> f64 {
    let s = s.clamp(-70.0, 60.0);
    let k = (0..8).find(|&k| s >= S1002_BREAKS[k + 1]).unwrap_or(7);
    s1002_section(k, s)
}

/// The S1002 wheel profile sampled every `step_mm` from the field side (s = 60)
/// to the flange back (s = −70), lateral = s, vertical = −F(s).
pub fn s1002(step_mm: f64) -> Profile {
    let n = ((130.0 / step_mm).round() as usize).max(2);
    let points = (0..=n)
        .map(|i| {
            let s = 60.0 - 130.0 * i as f64 / n as f64;
            [s, -s1002_f(s)]
        })
        .collect();
    Profile {
        name: "S1002".into(),
        kind: ProfileKind::Wheel,
        points,
        source: "builtin:S1002".into(),
    }
}

// ---------------------------------------------------------------------------
// 60E1 rail head (EN 13674-1). ref: [EN13674] (docs/references.md).
// ---------------------------------------------------------------------------

/// Depth (mm below the crown) where the 1:20 gauge face meets the underside of the
/// head (corner rounded by the R3 fillet). NOT taken from \[EN13674\]: an assumed
/// value that puts the head depth near 48 mm; it lies below every contact position
/// of a wheel on the head, so it only shapes the drawn outline.
pub const RAIL_FACE_CORNER_DEPTH_MM: f64 = 37.5;
/// Half web thickness (mm) where the 1:2.75 under-head line ends. Assumed (16.5 mm
/// web), outside the contact zone like [`RAIL_FACE_CORNER_DEPTH_MM`].
pub const RAIL_WEB_HALF_MM: f64 = 8.25;

/// One side (x ≥ 0) of the 60E1 head outline, ordered from the crown (x = 0) down
/// to the web, points roughly `step_mm` apart along the curve.
fn rail_60e1_half(step_mm: f64) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = Vec::new();
    // Arc helper: centre, radius, from angle a0 to a1 (radians, measured from +x).
    let arc = |c: [f64; 2], r: f64, a0: f64, a1: f64, pts: &mut Vec<[f64; 2]>| {
        let n = ((r * (a1 - a0).abs() / step_mm).ceil() as usize).max(1);
        for i in 0..n {
            let a = a0 + (a1 - a0) * i as f64 / n as f64;
            pts.push([c[0] + r * a.cos(), c[1] + r * a.sin()]);
        }
    };
    // ref: [EN13674] — crown R300 centre (0, −300) to x = 10.228.
    let ang = |c: [f64; 2], p: [f64; 2]| (p[1] - c[1]).atan2(p[0] - c[0]);
    let c1 = [0.0, -300.0];
    let p1 = [
        10.228,
        -300.0 + (300.0f64.powi(2) - 10.228f64.powi(2)).sqrt(),
    ];
    arc(c1, 300.0, PI / 2.0, ang(c1, p1), &mut pts);
    // R80 centre (7.5005, −80.128) to x = 26.0265.
    let c2 = [7.5005, -80.128];
    let p2 = [
        26.0265,
        -80.128 + (80.0f64.powi(2) - (26.0265f64 - 7.5005).powi(2)).sqrt(),
    ];
    arc(c2, 80.0, ang(c2, p1), ang(c2, p2), &mut pts);
    // R13 centre (23.016, −14.949) until its tangent is inclined 1:20 from vertical.
    let c3 = [23.016, -14.949];
    let a_end = (1.0f64 / 20.0).atan(); // normal inclined 1:20 above horizontal
    arc(c3, 13.0, ang(c3, p2), a_end, &mut pts);
    let p3 = [c3[0] + 13.0 * a_end.cos(), c3[1] + 13.0 * a_end.sin()]; // ≈ (36.000, −14.300)
                                                                       // Gauge face 1:20 (widening downward) to the corner, then R3 fillet, then 1:2.75.
    let corner = [
        p3[0] + (p3[1] + RAIL_FACE_CORNER_DEPTH_MM) / 20.0,
        -RAIL_FACE_CORNER_DEPTH_MM,
    ];
    let norm = |v: [f64; 2]| {
        let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
        [v[0] / l, v[1] / l]
    };
    let u1 = norm([-1.0 / 20.0, 1.0]); // from the corner back up the face
    let u2 = norm([-1.0, -1.0 / 2.75]); // from the corner inward under the head
    let theta = (u1[0] * u2[0] + u1[1] * u2[1]).acos();
    let t = 3.0 / (theta / 2.0).tan();
    let t1 = [corner[0] + u1[0] * t, corner[1] + u1[1] * t];
    let t2 = [corner[0] + u2[0] * t, corner[1] + u2[1] * t];
    let w = norm([u1[0] + u2[0], u1[1] + u2[1]]);
    let d = 3.0 / (theta / 2.0).sin();
    let cf = [corner[0] + w[0] * d, corner[1] + w[1] * d];
    let line = |a: [f64; 2], b: [f64; 2], pts: &mut Vec<[f64; 2]>| {
        let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let n = ((l / step_mm).ceil() as usize).max(1);
        for i in 0..n {
            let f = i as f64 / n as f64;
            pts.push([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]);
        }
    };
    line(p3, t1, &mut pts);
    // Fillet goes clockwise (outside of the corner) from t1 to t2.
    let (a0, mut a1) = (ang(cf, t1), ang(cf, t2));
    if a1 > a0 {
        a1 -= 2.0 * PI;
    }
    arc(cf, 3.0, a0, a1, &mut pts);
    let end = [RAIL_WEB_HALF_MM, t2[1] - (t2[0] - RAIL_WEB_HALF_MM) / 2.75];
    line(t2, end, &mut pts);
    pts.push(end);
    pts
}

/// The 60E1 rail head outline, field side (+lateral) to gauge side, from under the
/// head on one side over the crown to under the head on the other (symmetric head).
pub fn rail_60e1(step_mm: f64) -> Profile {
    let half = rail_60e1_half(step_mm);
    let mut points: Vec<[f64; 2]> = half.iter().rev().map(|p| [p[0], p[1]]).collect();
    points.extend(half.iter().skip(1).map(|p| [-p[0], p[1]]));
    Profile {
        name: "60E1".into(),
        kind: ProfileKind::Rail,
        points,
        source: "builtin:60E1".into(),
    }
}

/// Text of a shipped coordinate file: a `#` header (source, origin, axes) and two
/// columns `lateral_mm vertical_mm`. Both shipped files are this function's output.
pub fn to_coordinate_file(p: &Profile) -> String {
    let mut out = String::new();
    let header = match p.kind {
        ProfileKind::Wheel => format!(
            "# {} wheel profile, generated by derail (src/contact/profile.rs) from the\n\
             # published section formulas of EN 13715 (restated in docs: profiles/README.md).\n\
             # Units: mm. Columns: lateral vertical.\n\
             # Origin: taping line (nominal rolling circle, 70 mm from the flange back).\n\
             # Lateral: positive toward the field side (flange at negative lateral).\n\
             # Vertical: positive up, zero at the taping line (= minus the rise of the\n\
             #   wheel radius above r0; flange tip at -28 mm).\n",
            p.name
        ),
        ProfileKind::Rail => format!(
            "# {} rail head profile, generated by derail (src/contact/profile.rs) from the\n\
             # published arcs of EN 13674-1 (R300, R80, R13, 1:20 face; see profiles/README.md).\n\
             # The lower head corner (R3 fillet at 37.5 mm depth, 1:2.75 underside) is an\n\
             # approximation below the contact zone.\n\
             # Units: mm. Columns: lateral vertical. Rail's own (un-inclined) frame.\n\
             # Origin: top of the crown. Lateral: positive toward the field side\n\
             #   (symmetric head). Vertical: positive up.\n",
            p.name
        ),
    };
    out.push_str(&header);
    for q in &p.points {
        out.push_str(&format!("{:.9} {:.9}\n", q[0], q[1]));
    }
    out
}

/// Sampling step (mm) of the shipped files.
pub const SHIPPED_STEP_MM: f64 = 0.25;

/// The built-in profile called `name` (`S1002` or `60E1`), as shipped.
pub fn builtin(name: &str) -> Option<Profile> {
    match name.to_ascii_uppercase().as_str() {
        "S1002" => Some(s1002(SHIPPED_STEP_MM)),
        "60E1" | "UIC60" => Some(rail_60e1(SHIPPED_STEP_MM)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: neighbouring S1002 sections meet within 2e-4 mm at every break
    /// (the published sections meet to about 1e-4 mm).
    #[test]
    fn s1002_sections_continuous() {
        for k in 0..7 {
            let s = S1002_BREAKS[k + 1];
            let d = (s1002_section(k, s) - s1002_section(k + 1, s)).abs();
            assert!(d < 2e-4, "break {k} at s = {s}: jump {d} mm");
        }
    }

    /// Contract: the flange tip is 28 mm above the taping line at s = −55 and
    /// F(0) = 0 (taping line).
    #[test]
    fn s1002_flange_height() {
        assert!((s1002_f(-55.0) - 28.0).abs() < 1e-9);
        assert!(s1002_f(0.0).abs() < 1e-12);
        // The flange tip is the highest point of F.
        let max = (0..=1300)
            .map(|i| s1002_f(-70.0 + 0.1 * i as f64))
            .fold(f64::MIN, f64::max);
        assert!((max - 28.0).abs() < 1e-6);
    }

    /// Contract: 60E1 head width is 72.0 mm (at the R13/1:20 tangent point, 14.3 mm
    /// below the crown) and the outline is continuous (no gap > 0.3 mm between points).
    #[test]
    fn rail_60e1_width_and_continuity() {
        let p = rail_60e1(0.25);
        let at = |y: f64| {
            // widest lateral extent above depth y
            p.points
                .iter()
                .filter(|q| q[1] >= y)
                .map(|q| q[0].abs())
                .fold(0.0, f64::max)
        };
        let w = 2.0 * at(-14.3);
        assert!((w - 72.0).abs() < 0.01, "head width {w}");
        for w in p.points.windows(2) {
            let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            assert!(d < 0.3, "gap {d} mm at {:?}", w[0]);
        }
        // Crown top at the origin.
        let top = p.points.iter().map(|q| q[1]).fold(f64::MIN, f64::max);
        assert!(top.abs() < 1e-12);
    }
}
