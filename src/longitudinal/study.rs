//! Parameter studies of the crash test: the three parameters of the published
//! study ([CRASH-1D]) — train formation n (cars per train), car mass m (t) and
//! impact speed v (km/h) — varied one at a time about the study's base case
//! (n = 5, m = 45 t, v = 30 km/h, every car of a train the same mass), or
//! run over a design of experiments. Runs go in parallel (rayon) and come back
//! in input order, so a study is the same for any thread count.

use super::crash_test;
use super::crash_test_report::CrashTestResult;
use super::scenario::{CrashTest, MAX_CARS};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::fmt::Write as _;

/// The study's base case ([CRASH-1D]): cars per train, car mass (t), impact
/// speed (km/h).
pub const BASE: [f64; 3] = [5.0, 45.0, 30.0];

/// The varied parameters, by their command-line names, and the short names a
/// design of experiments may use for the same columns.
pub const PARAMETERS: [(&str, &str); 3] =
    [("formation", "n"), ("car-mass-t", "m"), ("impact-kmh", "v")];

/// Reads one response from a result.
pub type Response = fn(&CrashTestResult) -> f64;

/// Responses compared across a study, with their column names.
pub const RESPONSES: [(&str, Response); 15] = [
    ("x1_m", |r| r.phases[0].max_displacement_m),
    ("x2_m", |r| r.phases[1].max_displacement_m),
    ("x3_m", |r| r.phases[2].max_displacement_m),
    ("x4_m", |r| r.phases[3].max_displacement_m),
    ("x5_m", |r| r.phases[4].max_displacement_m),
    ("v1_kmh", |r| r.phases[0].end_speed_kmh),
    ("v3_kmh", |r| r.phases[2].end_speed_kmh),
    ("v4_kmh", |r| r.phases[3].end_speed_kmh),
    ("v5_kmh", |r| r.phases[4].end_speed_kmh),
    ("total_distance_m", |r| r.total_distance_m),
    ("duration_s", |r| r.duration_s),
    ("peak_interface_force_n", |r| r.peak_interface_force_n),
    ("peak_coupler_force_n", |r| r.peak_coupler_force_n),
    ("interface_energy_j", |r| r.links[r.interface].energy_j),
    ("interface_crush_m", |r| r.interface_crush_m),
];

/// Responses left out of the sensitivity ranking: the coasting distance is a
/// scenario input and v5 is zero (at rest) by the phase's definition.
pub const NOT_RANKED: [&str; 2] = ["x2_m", "v5_kmh"];

/// Index of a parameter by its long or short name.
pub fn parameter_index(name: &str) -> Option<usize> {
    PARAMETERS
        .iter()
        .position(|(long, short)| *long == name || *short == name)
}

/// The crash test with n cars of m t per train at v km/h; `origin` names
/// where the values came from in errors (`--vary`, a design file and row).
pub fn with_parameters(base: &CrashTest, p: [f64; 3], origin: &str) -> Result<CrashTest> {
    let [n, m, v] = p;
    let cars = n.round();
    // A design of experiments gives any real n: it runs the nearest whole train.
    if !(1.0..=MAX_CARS as f64).contains(&cars) {
        return Err(Error::input(
            origin,
            "formation",
            format!("cars per train must lie between 1 and {MAX_CARS}, got {n}"),
        ));
    }
    if !(m.is_finite() && (0.1..=1e4).contains(&m)) {
        return Err(Error::input(
            origin,
            "car-mass-t",
            format!("must lie between 0.1 and 10000 t, got {m}"),
        ));
    }
    if !(v.is_finite() && v > 0.0 && v <= 120.0) {
        return Err(Error::input(
            origin,
            "impact-kmh",
            format!("must lie in (0, 120] km/h (the brake law's range), got {v}"),
        ));
    }
    let mut ct = base.clone();
    ct.car_masses = vec![m * 1e3; cars as usize];
    ct.impact_speed = v / 3.6;
    Ok(ct)
}

/// One run of a study: its parameters (formation rounded to whole cars) and
/// responses.
#[derive(Debug, Clone)]
pub struct StudyRow {
    /// Name of the varied parameter (one-at-a-time) or `design`.
    pub varied: String,
    /// n, m (t), v (km/h) as run.
    pub parameters: [f64; 3],
    /// The responses, in [`RESPONSES`] order.
    pub responses: Vec<f64>,
}

/// Run the crash test at each parameter set, in parallel, results in order.
pub fn run_all(base: &CrashTest, sets: &[(String, [f64; 3], String)]) -> Result<Vec<StudyRow>> {
    sets.par_iter()
        .map(|(varied, p, origin)| {
            let ct = with_parameters(base, *p, origin)?;
            let r = crash_test::run(&ct, None)?;
            Ok(StudyRow {
                varied: varied.clone(),
                parameters: [ct.car_masses.len() as f64, p[1], p[2]],
                responses: RESPONSES.iter().map(|(_, f)| f(&r)).collect(),
            })
        })
        .collect()
}

/// A one-at-a-time study: the base run, then each varied parameter's runs.
#[derive(Debug, Clone)]
pub struct Study {
    /// The base case's responses.
    pub base: StudyRow,
    /// Every run, grouped by varied parameter in the order given.
    pub rows: Vec<StudyRow>,
    /// Varied parameter indices, in the order given.
    pub varied: Vec<usize>,
}

/// Run the base case and each `(parameter index, values)` one at a time.
pub fn one_at_a_time(base: &CrashTest, varies: &[(usize, Vec<f64>)]) -> Result<Study> {
    let mut sets = vec![("base".to_string(), BASE, "--vary".to_string())];
    for (k, values) in varies {
        for v in values {
            let mut p = BASE;
            p[*k] = *v;
            sets.push((PARAMETERS[*k].0.to_string(), p, "--vary".to_string()));
        }
    }
    let mut rows = run_all(base, &sets)?;
    let base_row = rows.remove(0);
    Ok(Study {
        base: base_row,
        rows,
        varied: varies.iter().map(|(k, _)| *k).collect(),
    })
}

/// Normalised sensitivity of response `j` to parameter `k` over its runs:
/// the response's change over the parameter's range relative to the base
/// response, divided by the range relative to the base parameter,
/// `(Δy/y_base)/(Δp/p_base)` (an elasticity; NaN when y_base is 0 or the
/// parameter has fewer than two runs).
pub fn sensitivity(study: &Study, k: usize, j: usize) -> f64 {
    let rows: Vec<&StudyRow> = study
        .rows
        .iter()
        .filter(|r| r.varied == PARAMETERS[k].0)
        .collect();
    if rows.len() < 2 {
        return f64::NAN;
    }
    let (first, last) = (rows[0], rows[rows.len() - 1]);
    let dp = (last.parameters[k] - first.parameters[k]) / BASE[k];
    let y0 = study.base.responses[j];
    if y0 == 0.0 || dp == 0.0 {
        return f64::NAN;
    }
    (last.responses[j] - first.responses[j]) / y0 / dp
}

impl Study {
    /// The study as CSV: varied parameter, n, m, v, then every response.
    pub fn csv(&self) -> String {
        csv_of(std::iter::once(&self.base).chain(&self.rows))
    }

    /// Sensitivity table and ranking: for each response the normalised
    /// sensitivity to each varied parameter, then the parameters ranked by
    /// the mean absolute sensitivity over the responses.
    pub fn ranking_text(&self) -> String {
        let mut o = String::new();
        let _ = write!(o, "{:<24}", "sensitivity (dy/y)/(dp/p)");
        for &k in &self.varied {
            let _ = write!(o, " {:>12}", PARAMETERS[k].0);
        }
        o.push('\n');
        let mut sums = vec![(0.0, 0usize); self.varied.len()];
        for (j, (name, _)) in RESPONSES.iter().enumerate() {
            let _ = write!(o, "{name:<24}");
            for (c, &k) in self.varied.iter().enumerate() {
                let s = sensitivity(self, k, j);
                let _ = write!(o, " {s:>12.4}");
                if s.is_finite() && !NOT_RANKED.contains(name) {
                    sums[c].0 += s.abs();
                    sums[c].1 += 1;
                }
            }
            o.push('\n');
        }
        let mut rank: Vec<(usize, f64)> = self
            .varied
            .iter()
            .zip(&sums)
            .map(|(&k, (s, c))| (k, if *c > 0 { s / *c as f64 } else { f64::NAN }))
            .collect();
        rank.sort_by(|a, b| b.1.total_cmp(&a.1));
        let _ = writeln!(
            o,
            "ranking by mean |sensitivity| over the responses (not {}: fixed by the scenario or zero by definition):",
            NOT_RANKED.join(", ")
        );
        for (place, (k, s)) in rank.iter().enumerate() {
            let _ = writeln!(o, "{}. {} ({s:.4})", place + 1, PARAMETERS[*k].0);
        }
        o
    }

    /// One chart per varied parameter: every response divided by its base
    /// value against the parameter.
    pub fn charts(&self) -> Vec<(String, String)> {
        const COLORS: [&str; 8] = [
            "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
        ];
        // The responses worth a line: the displacements, the speeds and the peaks.
        let shown = [0, 1, 2, 3, 4, 6, 7, 9, 11, 12];
        self.varied
            .iter()
            .map(|&k| {
                let (name, _) = PARAMETERS[k];
                let mut c = crate::output::svg::Chart::new(&format!(
                    "Crash test: responses against {name}"
                ))
                .x_label(name)
                .y_label("response / base-case response");
                for (ci, &j) in shown.iter().enumerate() {
                    let y0 = self.base.responses[j];
                    let pts: Vec<(f64, f64)> = self
                        .rows
                        .iter()
                        .filter(|r| r.varied == name)
                        .map(|r| (r.parameters[k], r.responses[j] / y0))
                        .collect();
                    let color = COLORS[ci % COLORS.len()];
                    if ci < COLORS.len() {
                        c.line(RESPONSES[j].0, color, &pts);
                    } else {
                        c.dashed_line(RESPONSES[j].0, color, &pts);
                    }
                }
                (name.to_string(), c.to_svg())
            })
            .collect()
    }
}

/// CSV of rows: `varied,n,m_t,v_kmh,<responses…>`.
pub fn csv_of<'a>(rows: impl Iterator<Item = &'a StudyRow>) -> String {
    let mut o = String::from("varied,n,m_t,v_kmh");
    for (name, _) in RESPONSES {
        o.push(',');
        o.push_str(name);
    }
    o.push('\n');
    for r in rows {
        let _ = write!(
            o,
            "{},{},{},{}",
            r.varied, r.parameters[0], r.parameters[1], r.parameters[2]
        );
        for y in &r.responses {
            let _ = write!(o, ",{y}");
        }
        o.push('\n');
    }
    o
}
