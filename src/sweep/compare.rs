//! Finished sweeps side by side (`derail compare`): the critical speed and mode
//! per angle in each, their spread, and the cells run in every sweep whose
//! verdict or mode differ. Made for sensitivity checks: the same sweep with a
//! key changed (`--set`), a perturbation that should not matter, or a tighter
//! integration tolerance. Reads only the files a sweep writes; writes nothing.

use super::grid::distinct;
use super::store::{self, Run, BOUNDARY_CSV, GRID, REFINE};
use crate::criteria::Mode;
use crate::error::{Error, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One angle's row of a sweep's `boundary.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Critical {
    /// Critical speed, km/h; None: no derailment in the speed range.
    pub critical_speed_kmh: Option<f64>,
    /// Mode at the critical speed (`none` without one).
    pub mode: String,
    /// `exact`, `at_or_below` (the range's lowest speed derails already) or
    /// `none_up_to`, as in `boundary.csv`.
    pub censored: String,
}

/// What one finished sweep holds.
#[derive(Debug, Clone)]
pub struct SweepFiles {
    /// The directory.
    pub dir: PathBuf,
    /// Critical speed per angle (keyed by the angle's bits, ascending angle).
    pub boundary: Vec<(f64, Critical)>,
    /// Every run, grid and refinement, by (angle, speed).
    pub runs: BTreeMap<(u64, u64), Run>,
    /// The grid runs alone, sorted by (angle, speed) as in `grid.csv`.
    pub grid: Vec<Run>,
}

/// One angle across the sweeps.
#[derive(Debug, Clone, Serialize)]
pub struct AngleComparison {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// Per sweep, in the order given (None: the angle is not in that sweep).
    pub critical: Vec<Option<Critical>>,
    /// Lowest and highest critical speed over the sweeps that derail there, km/h.
    pub range_kmh: Option<[f64; 2]>,
    /// Some sweeps derail at this angle and others not at all.
    pub derails_in_some_only: bool,
    /// The modes at the critical speed are not all the same.
    pub modes_differ: bool,
    /// Per sweep, its grid row at this angle: one character per grid speed in
    /// ascending order, `.` safe, `J` jumping, `C` climbing.
    pub grid_outcomes: Vec<String>,
    /// The grid speeds of those rows, km/h (of the first sweep that has the angle).
    pub grid_speeds_kmh: Vec<f64>,
}

/// One cell whose outcome differs between sweeps.
#[derive(Debug, Clone, Serialize)]
pub struct CellDifference {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// v0, km/h.
    pub speed_kmh: f64,
    /// Per sweep: `safe`, `jumping` or `climbing`.
    pub outcome: Vec<String>,
    /// Per sweep: largest lateral wheel displacement, mm.
    pub max_lateral_mm: Vec<f64>,
}

/// The comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The sweep directories, in the order given.
    pub sweeps: Vec<String>,
    /// Per angle present in any sweep, ascending.
    pub angles: Vec<AngleComparison>,
    /// Cells (angle, speed) run in every sweep.
    pub common_cells: usize,
    /// Of those, the ones whose verdict or mode is not the same in all sweeps.
    pub differing_cells: Vec<CellDifference>,
}

/// Read a finished sweep's `boundary.csv`, `grid.csv` and `refine.csv`.
pub fn read_sweep(dir: &Path) -> Result<SweepFiles> {
    let grid = dir.join(GRID);
    if !grid.exists() {
        return Err(Error::input(
            grid.display().to_string(),
            "-",
            "missing: not a finished sweep (a running or interrupted one has only its journal)",
        ));
    }
    let mut runs = BTreeMap::new();
    let grid_rows = store::read_rows(&grid)?;
    let refine = dir.join(REFINE);
    let refine_rows = if refine.exists() {
        store::read_rows(&refine)?
    } else {
        Vec::new()
    };
    for r in grid_rows.iter().chain(&refine_rows) {
        runs.insert((r.angle_deg.to_bits(), r.speed_kmh.to_bits()), r.clone());
    }
    Ok(SweepFiles {
        dir: dir.to_path_buf(),
        boundary: store::read_boundary(&dir.join(BOUNDARY_CSV))?
            .into_iter()
            .map(|r| {
                (
                    r.angle_deg,
                    Critical {
                        critical_speed_kmh: r.critical_speed_kmh,
                        mode: r.mode,
                        censored: r.censored,
                    },
                )
            })
            .collect(),
        runs,
        grid: grid_rows,
    })
}

fn outcome_label(r: &Run) -> String {
    if r.outcome.derailed {
        r.outcome.mode.as_str().to_string()
    } else {
        "safe".to_string()
    }
}

/// One grid cell as a character: `.` safe, else its mode's letter.
fn outcome_char(r: &Run) -> &'static str {
    if r.outcome.derailed {
        mode_letter(r.outcome.mode.as_str())
    } else {
        "."
    }
}

/// Compare finished sweeps (at least two).
pub fn compare(sweeps: &[SweepFiles]) -> Comparison {
    let angles = distinct(
        sweeps
            .iter()
            .flat_map(|s| s.boundary.iter().map(|(a, _)| *a)),
    )
    .into_iter()
    .map(|a| {
        let critical: Vec<Option<Critical>> = sweeps
            .iter()
            .map(|s| {
                s.boundary
                    .iter()
                    .find(|(b, _)| *b == a)
                    .map(|(_, c)| c.clone())
            })
            .collect();
        let present: Vec<&Critical> = critical.iter().flatten().collect();
        let speeds: Vec<f64> = present
            .iter()
            .filter_map(|c| c.critical_speed_kmh)
            .collect();
        let range_kmh = (!speeds.is_empty()).then(|| {
            [
                speeds.iter().copied().fold(f64::INFINITY, f64::min),
                speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ]
        });
        let rows: Vec<Vec<&Run>> = sweeps
            .iter()
            .map(|s| s.grid.iter().filter(|r| r.angle_deg == a).collect())
            .collect();
        let grid_outcomes = rows
            .iter()
            .map(|row| row.iter().map(|r| outcome_char(r)).collect())
            .collect();
        let grid_speeds_kmh = rows
            .iter()
            .find(|row| !row.is_empty())
            .map(|row| row.iter().map(|r| r.speed_kmh).collect())
            .unwrap_or_default();
        AngleComparison {
            angle_deg: a,
            grid_outcomes,
            grid_speeds_kmh,
            derails_in_some_only: !speeds.is_empty() && speeds.len() < present.len(),
            modes_differ: present.windows(2).any(|w| w[0].mode != w[1].mode),
            critical,
            range_kmh,
        }
    })
    .collect();
    let mut common_cells = 0;
    let mut differing_cells = Vec::new();
    if let Some((first, rest)) = sweeps.split_first() {
        for (key, r0) in &first.runs {
            let all: Option<Vec<&Run>> = std::iter::once(Some(r0))
                .chain(rest.iter().map(|s| s.runs.get(key)))
                .collect();
            let Some(all) = all else { continue };
            common_cells += 1;
            let labels: Vec<String> = all.iter().map(|r| outcome_label(r)).collect();
            if labels.windows(2).any(|w| w[0] != w[1]) {
                differing_cells.push(CellDifference {
                    angle_deg: r0.angle_deg,
                    speed_kmh: r0.speed_kmh,
                    outcome: labels,
                    max_lateral_mm: all.iter().map(|r| r.outcome.max_lateral_mm).collect(),
                });
            }
        }
    }
    differing_cells.sort_by(|a, b| {
        (a.angle_deg, a.speed_kmh)
            .partial_cmp(&(b.angle_deg, b.speed_kmh))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Comparison {
        sweeps: sweeps.iter().map(|s| s.dir.display().to_string()).collect(),
        angles,
        common_cells,
        differing_cells,
    }
}

/// Short label of a mode (`jumping` J, `climbing` C, else empty), for the
/// critical speeds and the grid rows.
fn mode_letter(mode: &str) -> &'static str {
    match mode {
        m if m == Mode::Jumping.as_str() => "J",
        m if m == Mode::Climbing.as_str() => "C",
        _ => "",
    }
}

/// The comparison as readable text (what `derail compare` prints).
pub fn to_text(c: &Comparison) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    for (i, d) in c.sweeps.iter().enumerate() {
        let _ = writeln!(s, "[{}] {d}", i + 1);
    }
    let _ = writeln!(
        s,
        "\ncritical speed per angle, km/h (J jumping, C climbing; ≤ the range's lowest speed derails; - no derailment in the range)"
    );
    let mut head = format!("{:>7}", "angle");
    for i in 0..c.sweeps.len() {
        let _ = write!(head, " {:>10}", format!("[{}]", i + 1));
    }
    let _ = writeln!(s, "{head}   spread");
    for a in &c.angles {
        let mut line = format!("{:>6}°", a.angle_deg);
        for cr in &a.critical {
            let cell = match cr {
                None => "n/a".to_string(),
                Some(Critical {
                    critical_speed_kmh: None,
                    ..
                }) => "-".to_string(),
                Some(Critical {
                    critical_speed_kmh: Some(v),
                    mode,
                    censored,
                }) => {
                    let at_or_below = if censored == "at_or_below" { "≤" } else { "" };
                    format!("{at_or_below}{v} {}", mode_letter(mode))
                }
            };
            let _ = write!(line, " {cell:>10}");
        }
        let mut notes = Vec::new();
        if let Some([lo, hi]) = a.range_kmh {
            let mut spread = format!("{} km/h", hi - lo);
            // The lowest is what a speed limit over these cases would take.
            if hi > lo || a.derails_in_some_only {
                let _ = write!(spread, ", lowest {lo}");
            }
            notes.push(spread);
        }
        if a.derails_in_some_only {
            notes.push("derails in some only".into());
        }
        if a.modes_differ {
            notes.push("modes differ".into());
        }
        let _ = writeln!(s, "{line}   {}", notes.join(", "));
    }
    let _ = writeln!(
        s,
        "\ngrid outcomes per angle, one character per grid speed (. safe, J jumping, C climbing)"
    );
    for a in &c.angles {
        if let (Some(lo), Some(hi)) = (a.grid_speeds_kmh.first(), a.grid_speeds_kmh.last()) {
            let _ = writeln!(s, "{:>6}°  {lo}–{hi} km/h", a.angle_deg);
        }
        for (i, row) in a.grid_outcomes.iter().enumerate() {
            let _ = writeln!(s, "{:>12} {row}", format!("[{}]", i + 1));
        }
    }
    let _ = writeln!(
        s,
        "\n{} of {} cells run in every sweep differ in verdict or mode",
        c.differing_cells.len(),
        c.common_cells
    );
    for d in &c.differing_cells {
        let cells: Vec<String> = d
            .outcome
            .iter()
            .zip(&d.max_lateral_mm)
            .map(|(o, l)| format!("{o} ({l:.1} mm)"))
            .collect();
        let _ = writeln!(
            s,
            "{:>6}° {:>8} km/h  {}",
            d.angle_deg,
            d.speed_kmh,
            cells.join("  ")
        );
    }
    s
}
