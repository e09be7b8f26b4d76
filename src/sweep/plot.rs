//! `boundary.svg` and `boundary.png`: grid cells coloured by outcome (safe,
//! derailed by jumping, derailed by climbing), the critical-speed line joining
//! the refined critical speeds with straight lines, broken at angles that never
//! derail (ref: [HST-FE], docs/references.md, its sweep procedure), a marker for the
//! mode at each critical speed, an open downward triangle where the critical
//! speed is censored (the lowest speed already derails: "at or below"), crosses
//! at the top speed of angles that never derail, and diamonds on safe cells
//! above a critical speed (non-monotone).
//! x: collision angle θ0 (degrees), y: speed (km/h). The PNG is the SVG
//! rendered ([`crate::output::png`]): the same picture, as fully labelled.

use super::boundary::Censoring;
use super::grid::{distinct, spacing};
use super::store::SweepResult;
use crate::criteria::Mode;
use crate::error::Result;
use crate::output::svg::{Chart, Marker};
use crate::output::write_atomic;
use std::path::Path;

const SAFE: &str = "#cfe8cf";
const JUMPING: &str = "#f4b183";
const CLIMBING: &str = "#e06666";
const LINE: &str = "#1f4e9c";
const NONE: &str = "#555555";
const ODD: &str = "#8e44ad";

/// What the plot draws, in data units.
struct Scene {
    cell_w: f64,
    cell_h: f64,
    x: (f64, f64),
    y: (f64, f64),
    safe: Vec<(f64, f64)>,
    jumping: Vec<(f64, f64)>,
    climbing: Vec<(f64, f64)>,
    line: Vec<(f64, f64)>,
    mode_jumping: Vec<(f64, f64)>,
    mode_climbing: Vec<(f64, f64)>,
    never: Vec<(f64, f64)>,
    odd: Vec<(f64, f64)>,
    at_or_below: Vec<(f64, f64)>,
}

fn scene(r: &SweepResult) -> Scene {
    let xs = distinct(r.grid.iter().map(|g| g.angle_deg));
    let ys = distinct(r.grid.iter().map(|g| g.speed_kmh));
    let (cell_w, cell_h) = (spacing(&xs, 5.0), spacing(&ys, 10.0));
    let span = |v: &[f64], w: f64| match (v.first(), v.last()) {
        (Some(a), Some(b)) => (a - w / 2.0, b + w / 2.0),
        _ => (0.0, 1.0),
    };
    let mut s = Scene {
        cell_w,
        cell_h,
        x: span(&xs, cell_w),
        y: span(&ys, cell_h),
        safe: vec![],
        jumping: vec![],
        climbing: vec![],
        line: vec![],
        mode_jumping: vec![],
        mode_climbing: vec![],
        never: vec![],
        odd: vec![],
        at_or_below: vec![],
    };
    for g in &r.grid {
        let p = (g.angle_deg, g.speed_kmh);
        match (g.outcome.derailed, g.outcome.mode) {
            (false, _) => s.safe.push(p),
            (true, Mode::Climbing) => s.climbing.push(p),
            (true, _) => s.jumping.push(p),
        }
    }
    for b in &r.boundaries {
        match b.critical_speed_kmh {
            // Censored from above (the lowest speed already derails): its own
            // marker, never drawn like an exact critical speed.
            Some(v) if b.censored == Censoring::AtOrBelow => {
                s.line.push((b.angle_deg, v));
                s.at_or_below.push((b.angle_deg, v));
            }
            Some(v) => {
                s.line.push((b.angle_deg, v));
                match b.mode {
                    Mode::Climbing => s.mode_climbing.push((b.angle_deg, v)),
                    _ => s.mode_jumping.push((b.angle_deg, v)),
                }
            }
            None => {
                // A gap in the boundary line: no critical speed at this angle.
                s.line.push((b.angle_deg, f64::NAN));
                s.never.push((b.angle_deg, b.top_kmh));
            }
        }
        s.odd
            .extend(b.safe_above_critical_kmh.iter().map(|&v| (b.angle_deg, v)));
    }
    s
}

/// The labelled SVG.
pub fn svg(r: &SweepResult) -> String {
    let s = scene(r);
    let mut c = Chart::new("Derailment boundary")
        .x_label("collision angle θ0, deg")
        .y_label("speed, km/h")
        .x_range(s.x.0, s.x.1)
        .y_range(s.y.0, s.y.1);
    c.cells("safe", SAFE, s.cell_w, s.cell_h, &s.safe);
    c.cells("derailed: jumping", JUMPING, s.cell_w, s.cell_h, &s.jumping);
    c.cells(
        "derailed: climbing",
        CLIMBING,
        s.cell_w,
        s.cell_h,
        &s.climbing,
    );
    c.line("critical speed", LINE, &s.line);
    c.scatter(
        "mode at critical: jumping",
        LINE,
        Marker::Triangle,
        &s.mode_jumping,
    );
    c.scatter(
        "mode at critical: climbing",
        LINE,
        Marker::Square,
        &s.mode_climbing,
    );
    c.scatter(
        "critical at or below the lowest speed (censored)",
        LINE,
        Marker::OpenDownTriangle,
        &s.at_or_below,
    );
    c.scatter(
        "no derailment up to top speed",
        NONE,
        Marker::Cross,
        &s.never,
    );
    c.scatter(
        "safe above critical (non-monotone)",
        ODD,
        Marker::Diamond,
        &s.odd,
    );
    c.to_svg()
}

/// Write `boundary.svg` and `boundary.png` (the SVG rendered) into `dir`.
pub fn write_plots(dir: &Path, r: &SweepResult) -> Result<()> {
    let svg = svg(r);
    write_atomic(&dir.join("boundary.svg"), svg.as_bytes())?;
    crate::output::png::write(&dir.join("boundary.png"), &svg)
}
