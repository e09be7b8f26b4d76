//! A minimal, dependency-free SVG chart writer for the severity plots
//! (predicted-vs-observed scatter): x–y axes with "nice" ticks, scatter and
//! polyline series, a legend. Kept inside `severity` because the shared
//! `output::svg` writer lives on another branch; switch to it once merged.

use std::fmt::Write;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Circles at the points.
    Scatter,
    /// A polyline through the points in order.
    Line,
    /// A dashed polyline (reference lines such as y = x).
    Dashed,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Points (x, y) in data units.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// CSS colour.
    pub color: String,
}

/// A chart with one pair of linear axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label (with unit).
    pub x_label: String,
    /// y-axis label (with unit).
    pub y_label: String,
    /// Size in px.
    pub width: f64,
    /// Size in px.
    pub height: f64,
    /// Series in drawing order.
    pub series: Vec<Series>,
}

/// "Nice" tick step (1, 2 or 5 × 10^k) giving about `n` ticks over `span`.
pub fn nice_step(span: f64, n: f64) -> f64 {
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        return 1.0;
    }
    let raw = span / n;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Chart {
    /// New empty chart of 640 × 480 px.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            width: 640.0,
            height: 480.0,
            series: Vec::new(),
        }
    }

    /// Add a series.
    pub fn add(&mut self, name: &str, points: Vec<(f64, f64)>, style: Style, color: &str) {
        self.series.push(Series {
            name: name.into(),
            points,
            style,
            color: color.into(),
        });
    }

    /// Data range over all finite points, padded to whole tick steps.
    fn ranges(&self) -> ((f64, f64, f64), (f64, f64, f64)) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let fix = |lo: f64, hi: f64| {
            let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo - 0.5, hi + 0.5)
            };
            let st = nice_step(hi - lo, 6.0);
            ((lo / st).floor() * st, (hi / st).ceil() * st, st)
        };
        (fix(x0, x1), fix(y0, y1))
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = (self.width, self.height);
        let (ml, mr, mt, mb) = (70.0, 20.0, 40.0, 55.0);
        let ((x0, x1, xs), (y0, y1, ys)) = self.ranges();
        let px = |x: f64| ml + (x - x0) / (x1 - x0) * (w - ml - mr);
        let py = |y: f64| h - mb - (y - y0) / (y1 - y0) * (h - mt - mb);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
            w / 2.0,
            esc(&self.title)
        );
        // Grid and ticks.
        let mut t = x0;
        while t <= x1 + 1e-9 * xs {
            let x = px(t);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.2}" y1="{:.2}" x2="{x:.2}" y2="{:.2}" stroke="#ddd"/><text x="{x:.2}" y="{:.2}" text-anchor="middle">{}</text>"##,
                mt,
                h - mb,
                h - mb + 16.0,
                fmt_tick(t, xs)
            );
            t += xs;
        }
        let mut t = y0;
        while t <= y1 + 1e-9 * ys {
            let y = py(t);
            let _ = writeln!(
                s,
                r##"<line x1="{ml:.2}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#ddd"/><text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"##,
                w - mr,
                ml - 6.0,
                y + 4.0,
                fmt_tick(t, ys)
            );
            t += ys;
        }
        let _ = writeln!(
            s,
            r#"<rect x="{ml}" y="{mt}" width="{}" height="{}" fill="none" stroke="black"/>"#,
            w - ml - mr,
            h - mt - mb
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ml + (w - ml - mr) / 2.0,
            h - 12.0,
            esc(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
            mt + (h - mt - mb) / 2.0,
            mt + (h - mt - mb) / 2.0,
            esc(&self.y_label)
        );
        for (k, se) in self.series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = se
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y)| (px(x), py(y)))
                .collect();
            match se.style {
                Style::Scatter => {
                    for (x, y) in &pts {
                        let _ = writeln!(
                            s,
                            r#"<circle cx="{x:.2}" cy="{y:.2}" r="3" fill="{}" fill-opacity="0.6"/>"#,
                            se.color
                        );
                    }
                }
                Style::Line | Style::Dashed => {
                    let d: Vec<String> =
                        pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
                    let dash = if se.style == Style::Dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        s,
                        r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5"{dash}/>"#,
                        d.join(" "),
                        se.color
                    );
                }
            }
            let ly = mt + 14.0 + 16.0 * k as f64;
            let _ = writeln!(
                s,
                r#"<rect x="{:.2}" y="{:.2}" width="10" height="10" fill="{}"/><text x="{:.2}" y="{:.2}">{}</text>"#,
                ml + 10.0,
                ly - 9.0,
                se.color,
                ml + 25.0,
                ly,
                esc(&se.name)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

fn fmt_tick(v: f64, step: f64) -> String {
    let dec = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let v = if v.abs() < 1e-12 * step { 0.0 } else { v };
    format!("{v:.dec$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: nice steps are 1/2/5 × 10^k and the SVG is a closed document
    /// with one circle per scatter point.
    #[test]
    fn ticks_and_document() {
        assert_eq!(nice_step(100.0, 5.0), 20.0);
        assert_eq!(nice_step(7.0, 6.0), 1.0);
        assert!((nice_step(0.3, 6.0) - 0.05).abs() < 1e-15);
        let mut c = Chart::new("t <1>", "x (s)", "y (m)");
        c.add(
            "pts",
            vec![(0.0, 1.0), (2.0, 3.0), (f64::NAN, 1.0)],
            Style::Scatter,
            "steelblue",
        );
        let svg = c.to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<circle").count(), 2);
        assert!(svg.contains("t &lt;1&gt;"));
    }
}
