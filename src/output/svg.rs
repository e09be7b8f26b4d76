//! A minimal, dependency-free SVG chart writer for result plots (derailment
//! boundaries, time histories): linear axes with "nice" ticks and labels,
//! polylines, scatter markers, filled cells in data units, and a legend.
//!
//! ```
//! use derail::output::svg::{Chart, Marker};
//! let mut c = Chart::new("Critical speed").x_label("angle (deg)").y_label("speed (km/h)");
//! c.line("boundary", "#c0392b", &[(0.0, 180.0), (10.0, 150.0), (20.0, 120.0)]);
//! c.scatter("climbing", "#2c3e50", Marker::Triangle, &[(10.0, 150.0)]);
//! let svg = c.to_svg();
//! assert!(svg.starts_with("<svg"));
//! ```
//!
//! Non-finite points are skipped; in a polyline they split it into separate
//! pieces, so NaN marks a gap.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Result;

/// Marker shapes for scatter series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled upward triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// An × (stroked).
    Cross,
    /// An open, downward-pointing triangle (stroked): a value censored from
    /// above ("at or below").
    OpenDownTriangle,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Line { width_px: f64, dashed: bool },
    Scatter { marker: Marker, size_px: f64 },
    Cells { width: f64, height: f64 },
}

#[derive(Debug, Clone, PartialEq)]
struct Series {
    name: String,
    color: String,
    kind: Kind,
    points: Vec<(f64, f64)>,
}

/// A 2-D chart with linear axes. Build it, then [`Chart::to_svg`] or [`Chart::write`].
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    title: String,
    x_label: String,
    y_label: String,
    width_px: f64,
    height_px: f64,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    series: Vec<Series>,
}

/// Plot-area margins, px: room for the title (top), tick labels and axis labels.
const MARGIN_LEFT: f64 = 72.0;
const MARGIN_RIGHT: f64 = 24.0;
const MARGIN_TOP: f64 = 40.0;
const MARGIN_BOTTOM: f64 = 56.0;

impl Chart {
    /// An empty 800 × 500 px chart with a title.
    pub fn new(title: &str) -> Self {
        Chart {
            title: title.to_string(),
            x_label: String::new(),
            y_label: String::new(),
            width_px: 800.0,
            height_px: 500.0,
            x_range: None,
            y_range: None,
            series: Vec::new(),
        }
    }

    /// Label under the x axis (put the unit in it).
    pub fn x_label(mut self, label: &str) -> Self {
        self.x_label = label.to_string();
        self
    }

    /// Label left of the y axis (put the unit in it).
    pub fn y_label(mut self, label: &str) -> Self {
        self.y_label = label.to_string();
        self
    }

    /// Image size, px (at least 200 × 150).
    pub fn size(mut self, width_px: f64, height_px: f64) -> Self {
        self.width_px = width_px.max(200.0);
        self.height_px = height_px.max(150.0);
        self
    }

    /// Fix the x range instead of fitting the data.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fix the y range instead of fitting the data.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    fn push(&mut self, name: &str, color: &str, kind: Kind, points: &[(f64, f64)]) -> &mut Self {
        self.series.push(Series {
            name: name.to_string(),
            color: color.to_string(),
            kind,
            points: points.to_vec(),
        });
        self
    }

    /// A solid polyline, 2 px wide. An empty `name` keeps it out of the legend.
    /// `color` is any SVG colour (`#c0392b`, `steelblue`).
    pub fn line(&mut self, name: &str, color: &str, points: &[(f64, f64)]) -> &mut Self {
        let kind = Kind::Line {
            width_px: 2.0,
            dashed: false,
        };
        self.push(name, color, kind, points)
    }

    /// A dashed polyline, 1.5 px wide (reference curves, limits).
    pub fn dashed_line(&mut self, name: &str, color: &str, points: &[(f64, f64)]) -> &mut Self {
        let kind = Kind::Line {
            width_px: 1.5,
            dashed: true,
        };
        self.push(name, color, kind, points)
    }

    /// Markers at `points`, 9 px across.
    pub fn scatter(
        &mut self,
        name: &str,
        color: &str,
        marker: Marker,
        points: &[(f64, f64)],
    ) -> &mut Self {
        let kind = Kind::Scatter {
            marker,
            size_px: 9.0,
        };
        self.push(name, color, kind, points)
    }

    /// Filled rectangles centred on `points`, `width` × `height` in data units
    /// (grid cells of a sweep coloured by outcome), drawn below lines and markers.
    pub fn cells(
        &mut self,
        name: &str,
        color: &str,
        width: f64,
        height: f64,
        points: &[(f64, f64)],
    ) -> &mut Self {
        self.push(name, color, Kind::Cells { width, height }, points)
    }

    /// Data bounds of all series (cells include their extent), or the fixed ranges.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
        let mut ys = xs;
        for s in &self.series {
            let (hw, hh) = match s.kind {
                Kind::Cells { width, height } => (width.abs() / 2.0, height.abs() / 2.0),
                _ => (0.0, 0.0),
            };
            for &(x, y) in s
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
            {
                xs = (xs.0.min(x - hw), xs.1.max(x + hw));
                ys = (ys.0.min(y - hh), ys.1.max(y + hh));
            }
        }
        let fix = |fixed: Option<(f64, f64)>, data: (f64, f64)| {
            let (lo, hi) = fixed.unwrap_or(data);
            if !(lo.is_finite() && hi.is_finite()) {
                (0.0, 1.0)
            } else if hi > lo {
                (lo, hi)
            } else {
                // A single value (or reversed range): widen so it sits mid-axis.
                let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
                (lo.min(hi) - pad, lo.max(hi) + pad)
            }
        };
        (fix(self.x_range, xs), fix(self.y_range, ys))
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = (self.width_px, self.height_px);
        let ((x0, x1), (y0, y1)) = self.ranges();
        // The legend sits right of the plot area, never over the data.
        let legend_w = self.legend_size().map_or(0.0, |(bw, _)| bw + 16.0);
        let (pl, pr, pt, pb) = (
            MARGIN_LEFT,
            w - MARGIN_RIGHT - legend_w,
            MARGIN_TOP,
            h - MARGIN_BOTTOM,
        );
        let px = |x: f64| pl + (x - x0) / (x1 - x0) * (pr - pl);
        let py = |y: f64| pb - (y - y0) / (y1 - y0) * (pb - pt);
        let mut o = String::with_capacity(4096);
        let _ = writeln!(
            o,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(
            o,
            r#"<rect x="0" y="0" width="{w}" height="{h}" fill="white"/>"#
        );
        let _ = writeln!(
            o,
            r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
            f(w / 2.0),
            esc(&self.title)
        );
        // Grid and ticks.
        let _ = writeln!(o, r##"<g stroke="#dddddd" stroke-width="1">"##);
        let xt = nice_ticks(x0, x1, 8);
        let yt = nice_ticks(y0, y1, 6);
        for &t in &xt {
            let _ = writeln!(
                o,
                r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}"/>"#,
                f(px(t)),
                f(pt),
                f(pb)
            );
        }
        for &t in &yt {
            let _ = writeln!(
                o,
                r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}"/>"#,
                f(py(t)),
                f(pl),
                f(pr)
            );
        }
        let _ = writeln!(o, "</g>");
        let _ = writeln!(o, r#"<g text-anchor="middle">"#);
        for &t in &xt {
            let _ = writeln!(
                o,
                r#"<text x="{}" y="{}">{}</text>"#,
                f(px(t)),
                f(pb + 16.0),
                tick_label(t, &xt)
            );
        }
        let _ = writeln!(o, "</g>");
        let _ = writeln!(o, r#"<g text-anchor="end">"#);
        for &t in &yt {
            let _ = writeln!(
                o,
                r#"<text x="{}" y="{}">{}</text>"#,
                f(pl - 6.0),
                f(py(t) + 4.0),
                tick_label(t, &yt)
            );
        }
        let _ = writeln!(o, "</g>");
        // Series, clipped to the plot area; cells first so lines stay visible.
        let _ = writeln!(
            o,
            r#"<clipPath id="plot"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            f(pl),
            f(pt),
            f(pr - pl),
            f(pb - pt)
        );
        let _ = writeln!(o, r#"<g clip-path="url(#plot)">"#);
        let order = |s: &&Series| !matches!(s.kind, Kind::Cells { .. });
        let mut ordered: Vec<&Series> = self.series.iter().collect();
        ordered.sort_by_key(order);
        for s in ordered {
            let color = esc(&s.color);
            let finite = s
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            match s.kind {
                Kind::Cells { width, height } => {
                    let (cw, ch) = (
                        width.abs() / (x1 - x0) * (pr - pl),
                        height.abs() / (y1 - y0) * (pb - pt),
                    );
                    for &(x, y) in finite {
                        let _ = writeln!(
                            o,
                            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{color}"/>"#,
                            f(px(x) - cw / 2.0),
                            f(py(y) - ch / 2.0),
                            f(cw),
                            f(ch)
                        );
                    }
                }
                Kind::Line { width_px, dashed } => {
                    let dash = if dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    };
                    for piece in s.points.split(|(x, y)| !(x.is_finite() && y.is_finite())) {
                        if piece.is_empty() {
                            continue;
                        }
                        let pts: Vec<String> = piece
                            .iter()
                            .map(|&(x, y)| format!("{},{}", f(px(x)), f(py(y))))
                            .collect();
                        let _ = writeln!(
                            o,
                            r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="{width_px}"{dash}/>"#,
                            pts.join(" ")
                        );
                    }
                }
                Kind::Scatter { marker, size_px } => {
                    for &(x, y) in finite {
                        marker_svg(&mut o, marker, px(x), py(y), size_px, &color);
                    }
                }
            }
        }
        let _ = writeln!(o, "</g>");
        // Axes box and labels.
        let _ = writeln!(
            o,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black"/>"#,
            f(pl),
            f(pt),
            f(pr - pl),
            f(pb - pt)
        );
        let _ = writeln!(
            o,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            f((pl + pr) / 2.0),
            f(h - 14.0),
            esc(&self.x_label)
        );
        let _ = writeln!(
            o,
            r#"<text x="16" y="{0}" text-anchor="middle" transform="rotate(-90 16 {0})">{1}</text>"#,
            f((pt + pb) / 2.0),
            esc(&self.y_label)
        );
        self.legend(&mut o, pr + 12.0, pt);
        o.push_str("</svg>\n");
        o
    }

    /// Width and height of the legend box, px (None without named series).
    fn legend_size(&self) -> Option<(f64, f64)> {
        let named: Vec<&Series> = self.series.iter().filter(|s| !s.name.is_empty()).collect();
        let longest = named.iter().map(|s| s.name.chars().count()).max()? as f64;
        Some((longest * 7.0 + 44.0, named.len() as f64 * 18.0 + 8.0))
    }

    /// Legend box with its top-left corner at (`left`, `top`): right of the
    /// plot area, one row per named series.
    fn legend(&self, o: &mut String, left: f64, top: f64) {
        let named: Vec<&Series> = self.series.iter().filter(|s| !s.name.is_empty()).collect();
        let Some((bw, bh)) = self.legend_size() else {
            return;
        };
        let (bx, by) = (left, top);
        let _ = writeln!(
            o,
            r#"<g><rect x="{}" y="{}" width="{}" height="{}" fill="white" fill-opacity="0.85" stroke="gray"/>"#,
            f(bx),
            f(by),
            f(bw),
            f(bh)
        );
        for (i, s) in named.iter().enumerate() {
            let cy = by + 13.0 + i as f64 * 18.0;
            let color = esc(&s.color);
            match s.kind {
                Kind::Line { width_px, dashed } => {
                    let dash = if dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        o,
                        r#"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="{color}" stroke-width="{width_px}"{dash}/>"#,
                        f(bx + 8.0),
                        f(cy),
                        f(bx + 30.0)
                    );
                }
                Kind::Scatter { marker, size_px } => {
                    marker_svg(o, marker, bx + 19.0, cy, size_px, &color)
                }
                Kind::Cells { .. } => {
                    let _ = writeln!(
                        o,
                        r#"<rect x="{}" y="{}" width="14" height="10" fill="{color}"/>"#,
                        f(bx + 12.0),
                        f(cy - 5.0)
                    );
                }
            }
            let _ = writeln!(
                o,
                r#"<text x="{}" y="{}">{}</text>"#,
                f(bx + 36.0),
                f(cy + 4.0),
                esc(&s.name)
            );
        }
        let _ = writeln!(o, "</g>");
    }

    /// Write the SVG to `path` (via `path.partial`, renamed when complete).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        super::write_atomic(path.as_ref(), self.to_svg().as_bytes())
    }

    /// The chart's size, px.
    pub fn size_px(&self) -> (f64, f64) {
        (self.width_px, self.height_px)
    }
}

/// Several charts stacked top to bottom in one SVG document (each a nested
/// `<svg>` at its offset), under a common title.
pub fn stack(title: &str, charts: &[Chart]) -> String {
    let width = charts.iter().map(|c| c.width_px).fold(400.0, f64::max);
    let height = 36.0 + charts.iter().map(|c| c.height_px).sum::<f64>();
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#,
        w = f(width),
        h = f(height)
    );
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="{}" y="24" text-anchor="middle" font-size="16">{}</text>"#,
        f(width / 2.0),
        esc(title)
    );
    let mut y = 36.0;
    for c in charts {
        let inner = c.to_svg();
        // Nested document: the inner <svg> placed at (0, y).
        let inner = inner.replacen("<svg ", &format!(r#"<svg x="0" y="{}" "#, f(y)), 1);
        o.push_str(&inner);
        y += c.height_px;
    }
    o.push_str("</svg>\n");
    o
}

fn marker_svg(o: &mut String, marker: Marker, x: f64, y: f64, size: f64, color: &str) {
    let r = size / 2.0;
    let _ = match marker {
        Marker::Circle => writeln!(
            o,
            r#"<circle cx="{}" cy="{}" r="{}" fill="{color}"/>"#,
            f(x),
            f(y),
            f(r)
        ),
        Marker::Square => writeln!(
            o,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{color}"/>"#,
            f(x - r),
            f(y - r),
            f(size),
            f(size)
        ),
        Marker::Triangle => writeln!(
            o,
            r#"<polygon points="{},{} {},{} {},{}" fill="{color}"/>"#,
            f(x),
            f(y - r),
            f(x + r),
            f(y + r),
            f(x - r),
            f(y + r)
        ),
        Marker::Diamond => writeln!(
            o,
            r#"<polygon points="{},{} {},{} {},{} {},{}" fill="{color}"/>"#,
            f(x),
            f(y - r),
            f(x + r),
            f(y),
            f(x),
            f(y + r),
            f(x - r),
            f(y)
        ),
        Marker::OpenDownTriangle => writeln!(
            o,
            r#"<polygon points="{},{} {},{} {},{}" fill="white" stroke="{color}" stroke-width="2"/>"#,
            f(x),
            f(y + r),
            f(x + r),
            f(y - r),
            f(x - r),
            f(y - r)
        ),
        Marker::Cross => writeln!(
            o,
            r#"<path d="M{} {} L{} {} M{} {} L{} {}" stroke="{color}" stroke-width="2"/>"#,
            f(x - r),
            f(y - r),
            f(x + r),
            f(y + r),
            f(x - r),
            f(y + r),
            f(x + r),
            f(y - r)
        ),
    };
}

/// Pixel coordinate text: two decimals, no trailing zeros.
fn f(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Escape text and attribute values for XML (the one escaper of every SVG
/// we write: `&`, `<`, `>`, both quotes).
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => {}
            c => out.push(c),
        }
    }
    out
}

/// Tick values inside `[lo, hi]`, spaced 1, 2 or 5 × 10ⁿ so that about `target`
/// ticks appear (Heckbert's "nice numbers", Graphics Gems, 1990; see
/// [`nice_step`] for the one change).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let step = nice_step(lo, hi, target);
    let (first, last) = tick_span(lo, hi, step);
    (first..=last)
        .map(|i| clean(i as f64 * step, step))
        .collect()
}

/// Indices of the first and last multiple of `step` inside `[lo, hi]`.
fn tick_span(lo: f64, hi: f64, step: f64) -> (i64, i64) {
    (
        (lo / step - 1e-9).ceil() as i64,
        (hi / step + 1e-9).floor() as i64,
    )
}

/// The tick spacing [`nice_ticks`] uses: Heckbert's, then the next smaller
/// 1-2-5 step while fewer than `target / 2` ticks fall inside the range.
/// (Heckbert rounds the range up first, 210 → 500 for 45–255 km/h, which left
/// two ticks 100 km/h apart.)
pub fn nice_step(lo: f64, hi: f64, target: usize) -> f64 {
    let range = nice_num(hi - lo, false);
    let mut step = nice_num(range / (target.max(2) - 1) as f64, true);
    for _ in 0..4 {
        let (first, last) = tick_span(lo, hi, step);
        if last - first + 1 >= (target / 2) as i64 {
            break;
        }
        let exp = step.log10().floor();
        let mant = (step / 10f64.powf(exp)).round();
        step = match mant as i64 {
            1 => 0.5,
            2 => 1.0,
            _ => 2.0,
        } * 10f64.powf(exp);
    }
    step
}

/// A 1, 2, 5 × 10ⁿ number near `x`: rounded when `round`, else the ceiling.
fn nice_num(x: f64, round: bool) -> f64 {
    let exp = x.log10().floor();
    let frac = x / 10f64.powf(exp);
    let nice = if round {
        match frac {
            f if f < 1.5 => 1.0,
            f if f < 3.0 => 2.0,
            f if f < 7.0 => 5.0,
            _ => 10.0,
        }
    } else {
        match frac {
            f if f <= 1.0 => 1.0,
            f if f <= 2.0 => 2.0,
            f if f <= 5.0 => 5.0,
            _ => 10.0,
        }
    };
    nice * 10f64.powf(exp)
}

/// Round a tick to the spacing's decimal precision (0.6000000000000001 → 0.6).
fn clean(v: f64, step: f64) -> f64 {
    let digits = decimals(step) as i32;
    let scale = 10f64.powi(digits);
    (v * scale).round() / scale
}

fn decimals(step: f64) -> usize {
    (-step.log10().floor()).max(0.0) as usize
}

/// Label of tick `t` with the decimals the tick spacing needs.
fn tick_label(t: f64, ticks: &[f64]) -> String {
    let step = if ticks.len() > 1 {
        ticks[1] - ticks[0]
    } else {
        1.0
    };
    let d = decimals(step);
    let s = format!("{t:.d$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests;
