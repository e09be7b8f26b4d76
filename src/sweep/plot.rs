//! `boundary.svg` and `boundary.png`: grid cells coloured by outcome (safe,
//! derailed by jumping, derailed by climbing), the critical-speed line joining
//! the refined critical speeds with straight lines, broken at angles that never
//! derail (ref: [HST-FE], docs/references.md, its sweep procedure), a marker for the
//! mode at each critical speed, an open downward triangle where the critical
//! speed is censored (the lowest speed already derails: "at or below"), crosses
//! at the top speed of angles that never derail, and diamonds on safe cells
//! above a critical speed (non-monotone).
//! x: collision angle θ0 (degrees), y: speed (km/h). The PNG carries the same
//! picture with numeric tick labels only (no text font); the SVG is labelled.

use super::boundary::Censoring;
use super::png::Canvas;
use super::store::{write_atomic, SweepResult};
use crate::criteria::Mode;
use crate::error::Result;
use crate::output::svg::{nice_ticks, Chart, Marker};
use std::path::Path;

const SAFE: &str = "#cfe8cf";
const JUMPING: &str = "#f4b183";
const CLIMBING: &str = "#e06666";
const LINE: &str = "#1f4e9c";
const NONE: &str = "#555555";
const ODD: &str = "#8e44ad";

/// What both plots draw, in data units.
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

fn step(v: &mut Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.dedup();
    v.windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min)
}

fn scene(r: &SweepResult) -> Scene {
    let mut xs: Vec<f64> = r.grid.iter().map(|g| g.angle_deg).collect();
    let mut ys: Vec<f64> = r.grid.iter().map(|g| g.speed_kmh).collect();
    let (dx, dy) = (step(&mut xs), step(&mut ys));
    let cell_w = if dx.is_finite() { dx } else { 5.0 };
    let cell_h = if dy.is_finite() { dy } else { 10.0 };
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

/// The PNG picture: the same content, with title, axis titles and legend in
/// the rasteriser's bitmap font.
pub fn png(r: &SweepResult) -> Canvas {
    let s = scene(r);
    let palette = vec![
        [255, 255, 255],
        [0, 0, 0],
        [0xcf, 0xe8, 0xcf],
        [0xf4, 0xb1, 0x83],
        [0xe0, 0x66, 0x66],
        [0x1f, 0x4e, 0x9c],
        [0x55, 0x55, 0x55],
        [0x8e, 0x44, 0xad],
        [0xdd, 0xdd, 0xdd],
    ];
    let (w, h) = (800usize, 560usize);
    // Room for the title (top), the axis titles (left, bottom) and the legend
    // (right, beside the data).
    let (l, rt, t, b) = (70.0, 250.0, 56.0, 66.0);
    let mut cv = Canvas::new(w, h, palette);
    let px = |x: f64| l + (x - s.x.0) / (s.x.1 - s.x.0) * (w as f64 - l - rt);
    let py = |y: f64| h as f64 - b - (y - s.y.0) / (s.y.1 - s.y.0) * (h as f64 - t - b);
    for (pts, c) in [(&s.safe, 2u8), (&s.jumping, 3), (&s.climbing, 4)] {
        for &(x, y) in pts.iter() {
            let (hw, hh) = (s.cell_w / 2.0, s.cell_h / 2.0);
            cv.rect(
                px(x - hw) + 0.5,
                py(y + hh) + 0.5,
                px(x + hw) - 0.5,
                py(y - hh) - 0.5,
                c,
            );
        }
    }
    // Frame and ticks.
    let (x0, x1, y0, y1) = (px(s.x.0), px(s.x.1), py(s.y.0), py(s.y.1));
    for (a, bb) in [
        ((x0, y0), (x1, y0)),
        ((x0, y1), (x1, y1)),
        ((x0, y0), (x0, y1)),
        ((x1, y0), (x1, y1)),
    ] {
        cv.line(a, bb, 1.0, 1);
    }
    for v in nice_ticks(s.x.0, s.x.1, 8) {
        let x = px(v);
        cv.line((x, y0), (x, y0 + 5.0), 1.0, 1);
        let label = format!("{v}");
        let wd = label.len() as f64 * 8.0;
        cv.text(x - wd / 2.0, y0 + 10.0, &label, 2.0, 1);
    }
    for v in nice_ticks(s.y.0, s.y.1, 12) {
        let y = py(v);
        cv.line((x0 - 5.0, y), (x0, y), 1.0, 1);
        let label = format!("{v}");
        let wd = label.len() as f64 * 8.0;
        cv.text(x0 - 8.0 - wd, y - 5.0, &label, 2.0, 1);
    }
    for pair in s
        .line
        .windows(2)
        .filter(|p| p[0].1.is_finite() && p[1].1.is_finite())
    {
        cv.line(
            (px(pair[0].0), py(pair[0].1)),
            (px(pair[1].0), py(pair[1].1)),
            2.5,
            5,
        );
    }
    for &(x, y) in &s.mode_jumping {
        cv.triangle(px(x), py(y), 6.0, 5);
    }
    for &(x, y) in &s.mode_climbing {
        cv.rect(px(x) - 5.0, py(y) - 5.0, px(x) + 5.0, py(y) + 5.0, 5);
    }
    for &(x, y) in &s.never {
        let (cx, cy) = (px(x), py(y));
        cv.line((cx - 5.0, cy - 5.0), (cx + 5.0, cy + 5.0), 2.0, 6);
        cv.line((cx - 5.0, cy + 5.0), (cx + 5.0, cy - 5.0), 2.0, 6);
    }
    for &(x, y) in &s.odd {
        cv.diamond(px(x), py(y), 5.0, 7);
    }
    for &(x, y) in &s.at_or_below {
        // An open downward triangle: outline in the line colour, white inside.
        cv.down_triangle(px(x), py(y), 7.0, 5);
        cv.down_triangle(px(x), py(y) - 1.5, 3.5, 0);
    }
    // Title, axis titles with units, legend: as the SVG, in the bitmap font.
    let title = "Derailment boundary";
    cv.text(
        (w as f64 - title.len() as f64 * 12.0) / 2.0,
        14.0,
        title,
        3.0,
        1,
    );
    let xl = "collision angle theta0, deg";
    cv.text(
        (x0 + x1 - xl.len() as f64 * 8.0) / 2.0,
        y0 + 36.0,
        xl,
        2.0,
        1,
    );
    cv.text(x0 - 60.0, y1 - 22.0, "speed, km/h", 2.0, 1);
    let lx = x1 + 16.0;
    let mut ly = y1 + 6.0;
    let mut entry = |cv: &mut Canvas, label: &str, draw: &dyn Fn(&mut Canvas, f64, f64)| {
        draw(cv, lx + 8.0, ly + 5.0);
        cv.text(lx + 22.0, ly, label, 2.0, 1);
        ly += 22.0;
    };
    for (label, c) in [("safe", 2u8), ("jumping", 3), ("climbing", 4)] {
        entry(&mut cv, label, &|cv, x, y| {
            cv.rect(x - 6.0, y - 5.0, x + 6.0, y + 5.0, c)
        });
    }
    entry(&mut cv, "critical speed", &|cv, x, y| {
        cv.line((x - 8.0, y), (x + 8.0, y), 2.5, 5)
    });
    entry(&mut cv, "mode: jumping", &|cv, x, y| {
        cv.triangle(x, y, 6.0, 5)
    });
    entry(&mut cv, "mode: climbing", &|cv, x, y| {
        cv.rect(x - 5.0, y - 5.0, x + 5.0, y + 5.0, 5)
    });
    entry(&mut cv, "at or below (censored)", &|cv, x, y| {
        cv.down_triangle(x, y, 7.0, 5);
        cv.down_triangle(x, y - 1.5, 3.5, 0);
    });
    entry(&mut cv, "none up to top", &|cv, x, y| {
        cv.line((x - 5.0, y - 5.0), (x + 5.0, y + 5.0), 2.0, 6);
        cv.line((x - 5.0, y + 5.0), (x + 5.0, y - 5.0), 2.0, 6);
    });
    entry(&mut cv, "safe above critical", &|cv, x, y| {
        cv.diamond(x, y, 5.0, 7)
    });
    cv
}

/// Write `boundary.svg` and `boundary.png` into `dir`.
pub fn write_plots(dir: &Path, r: &SweepResult) -> Result<()> {
    write_atomic(&dir.join("boundary.svg"), svg(r).as_bytes())?;
    png(r).write(&dir.join("boundary.png"))
}
