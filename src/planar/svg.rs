//! Hand-written SVG: the pile-up in plan view (car outlines at chosen times, one
//! strip per time, true aspect ratio) and the plots of a `--vary` study.

use super::model::Model;
use super::sim::Recording;
use super::vary::{Study, METRICS};
use crate::output::svg::{esc, stack, Chart};
use std::fmt::Write as _;

const WIDTH: f64 = 1600.0;
const MARGIN: f64 = 40.0;
const COLOURS: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

fn corners(x: f64, y: f64, psi: f64, l: f64, w: f64) -> [(f64, f64); 4] {
    let (s, c) = psi.sin_cos();
    let (hl, hw) = (0.5 * l, 0.5 * w);
    let pt = |a: f64, b: f64| (x + a * c - b * s, y + a * s + b * c);
    [pt(hl, hw), pt(-hl, hw), pt(-hl, -hw), pt(hl, -hw)]
}

/// Index of the recorded sample closest to each requested time.
fn nearest(times: &[f64], want: &[f64]) -> Vec<usize> {
    want.iter()
        .map(|t| {
            (0..times.len())
                .min_by(|&a, &b| (times[a] - t).abs().total_cmp(&(times[b] - t).abs()))
                .unwrap_or(0)
        })
        .collect()
}

/// Plan view of the recorded run at `times` (s; the nearest samples are drawn;
/// times after the run ended show the final state). y (left) points up. The view
/// starts three car lengths behind the point of derailment, so the pile-up is drawn
/// large; cars wholly behind that are left out (they are still on the rails).
pub fn pileup(m: &Model, rec: &Recording, times: &[f64], x_pod: f64) -> String {
    let n = m.cars.len();
    let nc = m.n_couplers();
    let idx = nearest(&rec.times, times);
    let l_max = m.cars.iter().map(|c| c.length_m).fold(0.0, f64::max);
    let view_x0 = x_pod - 3.0 * l_max;
    let shown = |k: usize, i: usize| {
        let p = rec.poses[k * n + i];
        let c = &m.cars[i];
        corners(p[0], p[1], p[2], c.length_m, c.width_m)
            .iter()
            .any(|q| q.0 >= view_x0)
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, -5.0f64, 5.0f64);
    for &k in &idx {
        for (i, c) in m.cars.iter().enumerate() {
            if !shown(k, i) {
                continue;
            }
            let p = rec.poses[k * n + i];
            for (cx, cy) in corners(p[0], p[1], p[2], c.length_m, c.width_m) {
                x0 = x0.min(cx);
                x1 = x1.max(cx);
                y0 = y0.min(cy);
                y1 = y1.max(cy);
            }
        }
    }
    if !x0.is_finite() {
        (x0, x1) = (-1.0, 1.0);
    }
    let scale = (WIDTH - 2.0 * MARGIN) / (x1 - x0).max(1.0);
    let strip = (y1 - y0) * scale + 30.0;
    let height = 2.0 * MARGIN + strip * idx.len() as f64;
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height:.0}" viewBox="0 0 {WIDTH} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="{MARGIN}" y="20">{}: plan view (x forward →, y left ↑), {:.1} px/m; red = lead car; dashed = point of derailment</text>"#,
        esc(&m.name),
        scale
    );
    for (row, &k) in idx.iter().enumerate() {
        let top = MARGIN + row as f64 * strip + 20.0;
        let sx = |x: f64| MARGIN + (x - x0) * scale;
        let sy = |y: f64| top + (y1 - y) * scale;
        let _ = writeln!(
            o,
            r#"<text x="{MARGIN}" y="{:.1}">t = {:.2} s</text>"#,
            top - 4.0,
            rec.times[k]
        );
        let _ = writeln!(
            o,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#999" stroke-width="1"/>"##,
            sx(x0),
            sy(0.0),
            sx(x1),
            sy(0.0)
        );
        let _ = writeln!(
            o,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#999" stroke-dasharray="4 3"/>"##,
            sx(x_pod),
            sy(y1),
            sx(x_pod),
            sy(y0)
        );
        for (i, c) in m.cars.iter().enumerate() {
            if !shown(k, i) {
                continue;
            }
            let p = rec.poses[k * n + i];
            let pts: Vec<String> = corners(p[0], p[1], p[2], c.length_m, c.width_m)
                .iter()
                .map(|(x, y)| format!("{:.1},{:.1}", sx(*x), sy(*y)))
                .collect();
            let fill = if i == 0 {
                "#d62728"
            } else if i % 2 == 0 {
                "#6baed6"
            } else {
                "#2171b5"
            };
            let _ = writeln!(
                o,
                r##"<polygon points="{}" fill="{fill}" fill-opacity="0.8" stroke="#08306b" stroke-width="0.5"><title>car {}</title></polygon>"##,
                pts.join(" "),
                i + 1
            );
        }
        for j in 0..nc {
            if m.coupler.is_none() || rec.broken[k * nc + j] || !shown(k, j + 1) {
                continue;
            }
            let (a, b) = (rec.poses[k * n + j], rec.poses[k * n + j + 1]);
            let (la, lb) = (0.5 * m.cars[j].length_m, 0.5 * m.cars[j + 1].length_m);
            let (ax, ay) = (a[0] - la * a[2].cos(), a[1] - la * a[2].sin());
            let (bx, by) = (b[0] + lb * b[2].cos(), b[1] + lb * b[2].sin());
            let _ = writeln!(
                o,
                r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="black" stroke-width="1.5"/>"##,
                sx(ax),
                sy(ay),
                sx(bx),
                sy(by)
            );
        }
    }
    o.push_str("</svg>\n");
    o
}

/// Plots of a study: one panel per varied key, every metric normalised to the
/// baseline against the key's value (1 = baseline, dashed), drawn with the
/// project's one chart module (`output::svg::Chart`, legends beside the data).
pub fn study(st: &Study) -> String {
    let charts: Vec<Chart> = st
        .keys()
        .iter()
        .map(|key| {
            let rows: Vec<_> = st.rows.iter().filter(|r| &r.key == key).collect();
            let mut c = Chart::new(key)
                .x_label(key)
                .y_label("output / baseline")
                .size(WIDTH * 0.6, 380.0);
            let (x0, x1) = rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                    (a.min(r.value), b.max(r.value))
                });
            if x1 > x0 {
                c = c.x_range(x0, x1);
            }
            for (mi, (name, _)) in METRICS.iter().enumerate() {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter_map(|r| r.normalised[mi].map(|n| (r.value, n)))
                    .collect();
                // Past the palette, the colours repeat dashed, so no two metrics
                // share a line style.
                let colour = COLOURS[mi % COLOURS.len()];
                if mi < COLOURS.len() {
                    c.line(name, colour, &pts);
                } else {
                    c.dashed_line(name, colour, &pts);
                }
            }
            if x1 > x0 {
                c.dashed_line("", "#000000", &[(x0, 1.0), (x1, 1.0)]);
            }
            c
        })
        .collect();
    stack(
        &format!(
            "{}: one-at-a-time sensitivity, outputs / baseline",
            st.scenario
        ),
        &charts,
    )
}
