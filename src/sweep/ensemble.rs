//! Ensembles of sweeps (`derail ensemble`): the same sweep repeated with scenario
//! keys varied over the values a user is unsure of (where the obstacle stands,
//! its mass, a friction coefficient), and per grid cell the fraction of members
//! that derail there; per angle the lowest critical speed over the members
//! (what a speed limit covering every case would take), the speed by which half
//! of them derail, and the highest.
//!
//! Why: at small angles the verdict of a cell can turn on millimetres of where a
//! wheel lands after the impact (docs/validation.md, "How sure the boundary is"),
//! so one sweep's critical speed there is one sample of a spread. The members
//! here are plain sweeps in `DIR/members/NN` (each resumable on its own); this
//! module turns their results into the ensemble's tables.

use super::boundary::Censoring;
use super::grid::{distinct, spacing};
use super::outcome::num;
use super::store::SweepResult;
use crate::criteria::Mode;
use crate::error::{Error, Result};
use crate::output::svg::{Chart, Marker};
use crate::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plan an ensemble directory holds (`ensemble-plan.json`): a `--resume`
/// must give the same.
pub const PLAN: &str = "ensemble-plan.json";
/// Per grid cell: how many members derail there (`ensemble-cells.csv`).
pub const CELLS_CSV: &str = "ensemble-cells.csv";
/// Per angle: lowest, half and highest critical speed (`ensemble-boundary.csv`).
pub const BOUNDARY_CSV: &str = "ensemble-boundary.csv";
/// Everything, as JSON (`ensemble.json`).
pub const JSON: &str = "ensemble.json";
/// The members' sweeps, one directory each.
pub const MEMBERS: &str = "members";
/// Every file and directory an ensemble owns in its directory (what `--force`
/// clears; anything else is left alone).
pub const OWNED: [&str; 7] = [
    PLAN,
    CELLS_CSV,
    BOUNDARY_CSV,
    JSON,
    "ensemble.svg",
    "ensemble.png",
    MEMBERS,
];

/// One varied key and its values (`--vary KEY=V1,V2,…`; values are TOML).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Dotted scenario key.
    pub key: String,
    /// TOML values, in the order given.
    pub values: Vec<String>,
}

impl Vary {
    /// Parse `KEY=V1,V2,…` or `KEY=FROM:TO:STEP` (numbers, as `--speeds`).
    /// Commas inside `[…]`, `{…}` or quotes belong to a value (a TOML array or
    /// string), not to the list.
    pub fn parse(spec: &str) -> Result<Vary> {
        let bad = |why: &str| Error::input("--vary", spec, why.to_string());
        let (key, list) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=V1,V2,… or KEY=FROM:TO:STEP (values are TOML)"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key is empty"));
        }
        if !list.contains([',', '"', '\'', '[', '{']) && list.matches(':').count() == 2 {
            // How many members that makes is checked over all keys together.
            let values: Vec<String> = super::grid::Range::parse(&format!("--vary {key}"), list)?
                .values()
                .into_iter()
                .map(num)
                .collect();
            return Ok(Vary {
                key: key.to_string(),
                values,
            });
        }
        let mut values = Vec::new();
        let (mut depth, mut quote, mut start) = (0i32, None::<char>, 0usize);
        for (i, c) in list.char_indices() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '"' | '\'') => quote = Some(c),
                (None, '[' | '{') => depth += 1,
                (None, ']' | '}') => depth -= 1,
                (None, ',') if depth == 0 => {
                    values.push(list[start..i].trim().to_string());
                    start = i + 1;
                }
                _ => {}
            }
        }
        values.push(list[start..].trim().to_string());
        if values.iter().any(String::is_empty) {
            return Err(bad("an empty value in the list"));
        }
        let mut seen = values.clone();
        seen.sort();
        if seen.windows(2).any(|w| w[0] == w[1]) {
            return Err(bad(
                "a value is given twice (the members would be the same)",
            ));
        }
        Ok(Vary {
            key: key.to_string(),
            values,
        })
    }
}

/// At most this many members (every one is a whole sweep).
pub const MAX_MEMBERS: usize = 1000;

/// One member: its label, the `--set`s it adds to the base sweep, its directory
/// (relative to the ensemble's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Member {
    /// `key=value; key=value`.
    pub label: String,
    /// The member's own `KEY=VALUE` overrides, applied after the base sweep's.
    pub sets: Vec<String>,
    /// `members/NN`.
    pub dir: String,
}

/// The members of `vary`: every combination of their values (the first key
/// varies slowest), numbered from 01.
pub fn members(vary: &[Vary]) -> Vec<Member> {
    let mut combos: Vec<Vec<String>> = vec![Vec::new()];
    for v in vary {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                v.values.iter().map(move |x| {
                    let mut c = c.clone();
                    c.push(format!("{}={x}", v.key));
                    c
                })
            })
            .collect();
    }
    let width = combos.len().to_string().len().max(2);
    combos
        .into_iter()
        .enumerate()
        .map(|(i, sets)| Member {
            label: sets.join("; "),
            dir: format!("{MEMBERS}/{:0width$}", i + 1),
            sets,
        })
        .collect()
}

/// What an ensemble is: everything that decides its results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnsemblePlan {
    /// File format version.
    pub format: u32,
    /// The scenario path as given.
    pub scenario: String,
    /// The varied keys.
    pub vary: Vec<Vary>,
    /// The base sweep's `--set`s (every member has them).
    pub sets: Vec<String>,
    /// `--angles`.
    pub angles: String,
    /// `--speeds`.
    pub speeds: String,
    /// `--refine-kmh`.
    pub refine_kmh: f64,
    /// `--start-kmh`.
    pub start_kmh: f64,
    /// Runs stop early on a settled outcome.
    pub early_stop: bool,
    /// The members, in order.
    pub members: Vec<Member>,
}

/// One grid cell over the members.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellFraction {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// v0, km/h.
    pub speed_kmh: f64,
    /// Members that ran the cell.
    pub members: usize,
    /// Of those, the ones that derail (jumping + climbing).
    pub derailed: usize,
    /// Derailed by jumping.
    pub jumping: usize,
    /// Derailed by climbing.
    pub climbing: usize,
    /// derailed / members.
    pub fraction: f64,
}

/// One angle over the members.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AngleSpread {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// Members.
    pub members: usize,
    /// Members with a critical speed in the range.
    pub derailing_members: usize,
    /// Per member, its critical speed (km/h; null: none in the range) and mode.
    pub critical_kmh: Vec<Option<f64>>,
    /// Per member, the mode at its critical speed (`none` without one).
    pub modes: Vec<String>,
    /// The lowest critical speed over the members, km/h (null: none derails).
    pub lowest_kmh: Option<f64>,
    /// The member with the lowest critical speed is censored: the range's lowest
    /// speed derails already, so the true value is at or below it.
    pub lowest_at_or_below: bool,
    /// The lowest speed by which at least half of the members have their
    /// critical speed, km/h (null: fewer than half derail in the range).
    pub half_kmh: Option<f64>,
    /// The highest critical speed of the members that derail, km/h.
    pub highest_kmh: Option<f64>,
}

/// The ensemble's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleResult {
    /// The plan.
    pub plan: EnsemblePlan,
    /// Per angle, ascending.
    pub angles: Vec<AngleSpread>,
    /// Per grid cell, by (angle, speed).
    pub cells: Vec<CellFraction>,
}

/// The ensemble of `plan` from its members' sweeps, in the plan's order. Every
/// member ran the same grid; a cell or angle missing from some member (a
/// different grid) counts only the members that have it.
pub fn combine(plan: &EnsemblePlan, sweeps: &[SweepResult]) -> EnsembleResult {
    let mut cells: Vec<CellFraction> = Vec::new();
    let mut keys: Vec<(f64, f64)> = sweeps
        .iter()
        .flat_map(|s| s.grid.iter().map(|r| (r.angle_deg, r.speed_kmh)))
        .collect();
    keys.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    keys.dedup();
    for (a, v) in keys {
        let mut c = CellFraction {
            angle_deg: a,
            speed_kmh: v,
            members: 0,
            derailed: 0,
            jumping: 0,
            climbing: 0,
            fraction: 0.0,
        };
        for s in sweeps {
            if let Some(r) = s.grid.iter().find(|r| r.angle_deg == a && r.speed_kmh == v) {
                c.members += 1;
                if r.outcome.derailed {
                    c.derailed += 1;
                    match r.outcome.mode {
                        Mode::Climbing => c.climbing += 1,
                        _ => c.jumping += 1,
                    }
                }
            }
        }
        c.fraction = c.derailed as f64 / c.members as f64;
        cells.push(c);
    }
    let angles = distinct(
        sweeps
            .iter()
            .flat_map(|s| s.boundaries.iter().map(|b| b.angle_deg)),
    )
    .into_iter()
    .map(|a| {
        let of: Vec<_> = sweeps
            .iter()
            .filter_map(|s| s.boundaries.iter().find(|b| b.angle_deg == a))
            .collect();
        let critical_kmh: Vec<Option<f64>> = of.iter().map(|b| b.critical_speed_kmh).collect();
        // (speed, boundary) of the member with the lowest critical speed.
        let lowest = of
            .iter()
            .filter_map(|b| b.critical_speed_kmh.map(|v| (v, b)))
            .min_by(|x, y| x.0.total_cmp(&y.0));
        let mut sorted: Vec<f64> = critical_kmh
            .iter()
            .map(|c| c.unwrap_or(f64::INFINITY))
            .collect();
        sorted.sort_by(f64::total_cmp);
        // At least half: the ⌈n/2⌉-th smallest.
        let half = sorted
            .get(sorted.len().div_ceil(2).saturating_sub(1))
            .copied()
            .filter(|x| x.is_finite());
        AngleSpread {
            angle_deg: a,
            members: of.len(),
            derailing_members: critical_kmh.iter().flatten().count(),
            modes: of.iter().map(|b| b.mode.as_str().to_string()).collect(),
            lowest_kmh: lowest.map(|(v, _)| v),
            lowest_at_or_below: lowest.is_some_and(|(_, b)| b.censored == Censoring::AtOrBelow),
            half_kmh: half,
            highest_kmh: critical_kmh.iter().flatten().copied().reduce(f64::max),
            critical_kmh,
        }
    })
    .collect();
    EnsembleResult {
        plan: plan.clone(),
        angles,
        cells,
    }
}

/// Header of `ensemble-cells.csv`.
pub const CELLS_HEADER: &str =
    "angle_deg,speed_kmh,members,derailed,jumping,climbing,fraction_derailed";
/// Header of `ensemble-boundary.csv`.
pub const BOUNDARY_HEADER: &str =
    "angle_deg,members,derailing_members,lowest_kmh,lowest_censored,half_kmh,highest_kmh";

/// `ensemble-cells.csv`: [`CELLS_HEADER`].
pub fn cells_csv(r: &EnsembleResult) -> String {
    let mut s = format!("{CELLS_HEADER}\n");
    for c in &r.cells {
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            num(c.angle_deg),
            num(c.speed_kmh),
            c.members,
            c.derailed,
            c.jumping,
            c.climbing,
            num(c.fraction)
        ));
    }
    s
}

/// `ensemble-boundary.csv`: [`BOUNDARY_HEADER`]; an empty speed field means
/// none (no member, or fewer than half, derail in the range); `lowest_censored`
/// is `at_or_below` when the lowest member's critical speed is the range's
/// lowest speed and already derails, else `exact` (empty without one).
pub fn boundary_csv(r: &EnsembleResult) -> String {
    let opt = |x: Option<f64>| x.map(num).unwrap_or_default();
    let mut s = format!("{BOUNDARY_HEADER}\n");
    for a in &r.angles {
        let censored = match (a.lowest_kmh, a.lowest_at_or_below) {
            (None, _) => "",
            (Some(_), true) => Censoring::AtOrBelow.as_str(),
            (Some(_), false) => Censoring::Exact.as_str(),
        };
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            num(a.angle_deg),
            a.members,
            a.derailing_members,
            opt(a.lowest_kmh),
            censored,
            opt(a.half_kmh),
            opt(a.highest_kmh)
        ));
    }
    s
}

/// The readable summary `derail ensemble` prints.
pub fn to_text(r: &EnsembleResult) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    for m in &r.plan.members {
        let _ = writeln!(s, "{:>12}  {}", m.dir, m.label);
    }
    let n = r.plan.members.len();
    let _ = writeln!(
        s,
        "\ncritical speed over {n} members, km/h (lowest: what a limit covering every member takes; half: by which half derail)"
    );
    let _ = writeln!(
        s,
        "{:>7} {:>10} {:>10} {:>10} {:>10}",
        "angle", "derailing", "lowest", "half", "highest"
    );
    let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| v.to_string());
    for a in &r.angles {
        let lowest = match a.lowest_kmh {
            Some(v) if a.lowest_at_or_below => format!("≤{v}"),
            x => opt(x),
        };
        let _ = writeln!(
            s,
            "{:>6}° {:>10} {:>10} {:>10} {:>10}",
            a.angle_deg,
            format!("{}/{}", a.derailing_members, a.members),
            lowest,
            opt(a.half_kmh),
            opt(a.highest_kmh)
        );
    }
    let _ = writeln!(
        s,
        "\nderailed members per grid cell, one character per speed (. none, 1-9 members, * ten or more, # all)"
    );
    let mut angle = f64::NAN;
    let mut row = String::new();
    let flush = |s: &mut String, angle: f64, row: &str| {
        if !row.is_empty() {
            let _ = writeln!(s, "{angle:>6}°  {row}");
        }
    };
    for c in &r.cells {
        if c.angle_deg != angle {
            flush(&mut s, angle, &row);
            row.clear();
            angle = c.angle_deg;
        }
        row.push(match c.derailed {
            0 => '.',
            d if d == c.members => '#',
            d if d < 10 => char::from_digit(d as u32, 10).expect("below 10"),
            _ => '*',
        });
    }
    flush(&mut s, angle, &row);
    s
}

/// `ensemble.json`: the plan, the angles and the cells.
pub fn json(r: &EnsembleResult) -> Result<String> {
    super::store::pretty_json(r)
}

const NONE_DERAIL: &str = "#cfe8cf";
const SOME_DERAIL: &str = "#f9d9a6";
const HALF_DERAIL: &str = "#f4b183";
const ALL_DERAIL: &str = "#e06666";
const LOWEST: &str = "#1f4e9c";
const HALF: &str = "#2c3e50";
const HIGHEST: &str = "#7f8c8d";

/// The labelled SVG: grid cells shaded by the fraction of members that derail,
/// and the lowest, half and highest critical speed per angle (lines broken at
/// angles without one).
pub fn svg(r: &EnsembleResult) -> String {
    let w = spacing(&distinct(r.cells.iter().map(|c| c.angle_deg)), 5.0);
    let h = spacing(&distinct(r.cells.iter().map(|c| c.speed_kmh)), 10.0);
    let bin = |lo: f64, hi: f64| -> Vec<(f64, f64)> {
        r.cells
            .iter()
            .filter(|c| c.fraction >= lo && c.fraction < hi)
            .map(|c| (c.angle_deg, c.speed_kmh))
            .collect()
    };
    let line = |f: &dyn Fn(&AngleSpread) -> Option<f64>| -> Vec<(f64, f64)> {
        r.angles
            .iter()
            .map(|a| (a.angle_deg, f(a).unwrap_or(f64::NAN)))
            .collect()
    };
    let n = r.plan.members.len();
    let mut c = Chart::new(&format!("Derailment over an ensemble of {n} sweeps"))
        .x_label("collision angle θ0, deg")
        .y_label("speed, km/h");
    c.cells("no member derails", NONE_DERAIL, w, h, &bin(0.0, 1e-12));
    c.cells(
        "fewer than half derail",
        SOME_DERAIL,
        w,
        h,
        &bin(1e-12, 0.5),
    );
    c.cells("half or more derail", HALF_DERAIL, w, h, &bin(0.5, 1.0));
    c.cells("every member derails", ALL_DERAIL, w, h, &bin(1.0, 2.0));
    c.line("lowest critical speed", LOWEST, &line(&|a| a.lowest_kmh));
    c.dashed_line("speed by which half derail", HALF, &line(&|a| a.half_kmh));
    c.dashed_line("highest critical speed", HIGHEST, &line(&|a| a.highest_kmh));
    let censored: Vec<(f64, f64)> = r
        .angles
        .iter()
        .filter(|a| a.lowest_at_or_below)
        .filter_map(|a| a.lowest_kmh.map(|v| (a.angle_deg, v)))
        .collect();
    c.scatter(
        "lowest at or below the range's lowest speed (censored)",
        LOWEST,
        Marker::OpenDownTriangle,
        &censored,
    );
    c.to_svg()
}

/// Write the ensemble's files into `dir`: the data first (cells, boundary,
/// JSON), then the plots, so a plot that fails leaves the data intact.
pub fn write(dir: &Path, r: &EnsembleResult) -> Result<()> {
    write_atomic(&dir.join(CELLS_CSV), cells_csv(r).as_bytes())?;
    write_atomic(&dir.join(BOUNDARY_CSV), boundary_csv(r).as_bytes())?;
    write_atomic(&dir.join(JSON), json(r)?.as_bytes())?;
    let svg = svg(r);
    write_atomic(&dir.join("ensemble.svg"), svg.as_bytes())?;
    crate::output::png::write(&dir.join("ensemble.png"), &svg)
}

/// Write the plan (`ensemble-plan.json`).
pub fn write_plan(dir: &Path, p: &EnsemblePlan) -> Result<()> {
    write_atomic(&dir.join(PLAN), super::store::pretty_json(p)?.as_bytes())
}

/// Read the plan an ensemble directory holds.
pub fn read_plan(dir: &Path) -> Result<EnsemblePlan> {
    super::store::read_json(&dir.join(PLAN))
}

/// Remove what an ensemble owns in `dir` (see [`OWNED`]), with `.partial`
/// leftovers.
pub fn clear_owned(dir: &Path) -> Result<()> {
    super::store::remove_named(dir, &OWNED)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::boundary::{search, BoundaryParams};
    use crate::sweep::outcome::CellOutcome;
    use crate::sweep::store::{Manifest, Run};

    fn outcome(derailed: bool, mode: Mode) -> CellOutcome {
        CellOutcome::for_tests(derailed, if derailed { mode } else { Mode::None })
    }

    fn manifest() -> Manifest {
        Manifest {
            format: 1,
            runner: "synthetic:test".into(),
            angles: "10:10:5".into(),
            speeds: "50:80:10".into(),
            refine_kmh: 10.0,
            start_kmh: 60.0,
            mcap: "none".into(),
            early_stop: true,
            shard: None,
            sets: vec![],
            inputs: vec![],
        }
    }

    /// A one-angle sweep whose cells derail from `from` km/h up (None: never),
    /// with the boundary found by the sweep's own search on the grid alone.
    fn sweep(from: Option<f64>, mode: Mode) -> SweepResult {
        let speeds = [50.0, 60.0, 70.0, 80.0];
        let row: Vec<CellOutcome> = speeds
            .iter()
            .map(|&v| outcome(from.is_some_and(|f| v >= f), mode))
            .collect();
        let params = BoundaryParams {
            start_kmh: 60.0,
            refine_kmh: 10.0,
        };
        let b = search(10.0, &speeds, &row, &params, |_| {
            panic!("no refinement at a 10 km/h bracket")
        })
        .unwrap();
        SweepResult {
            manifest: manifest(),
            grid: speeds
                .iter()
                .zip(row)
                .map(|(&v, o)| Run {
                    angle_deg: 10.0,
                    speed_kmh: v,
                    outcome: o,
                })
                .collect(),
            refine: vec![],
            boundaries: vec![b],
        }
    }

    /// Contract: `--vary` lists split at top-level commas only (TOML arrays and
    /// strings keep theirs), refuse empty and repeated values, and the members
    /// are every combination, the first key slowest.
    #[test]
    fn vary_lists_and_their_combinations() {
        let v = Vary::parse("obstacle.lateral_offset_m=-0.005, 0,0.005").unwrap();
        assert_eq!(v.key, "obstacle.lateral_offset_m");
        assert_eq!(v.values, ["-0.005", "0", "0.005"]);
        let r = Vary::parse("obstacle.mass_kg=10000:20000:2500").unwrap();
        assert_eq!(r.values, ["10000", "12500", "15000", "17500", "20000"]);
        let a = Vary::parse("x.y=[1, 2],\"a,b\",[3]").unwrap();
        assert_eq!(a.values, ["[1, 2]", "\"a,b\"", "[3]"]);
        for bad in [
            "novalue",
            "=1,2",
            "k=1,,2",
            "k=1,1",
            "k=3:1:1",
            "k=0:1e9:1e-3",
        ] {
            assert!(Vary::parse(bad).is_err(), "{bad} accepted");
        }
        let m = members(&[
            Vary::parse("a=1,2").unwrap(),
            Vary::parse("b=x,y,z").unwrap(),
        ]);
        let labels: Vec<&str> = m.iter().map(|m| m.label.as_str()).collect();
        assert_eq!(
            labels,
            ["a=1; b=x", "a=1; b=y", "a=1; b=z", "a=2; b=x", "a=2; b=y", "a=2; b=z"]
        );
        assert_eq!(m[0].dir, "members/01");
        assert_eq!(m[5].sets, ["a=2", "b=z"]);
    }

    /// Contract: per cell the fraction is the count of derailing members over
    /// the members, split by mode; per angle `lowest` and `highest` are the
    /// extreme critical speeds, and `half` the ⌈n/2⌉-th smallest with "none"
    /// above every speed (hand-counted for four and for three members).
    #[test]
    fn fractions_and_spreads_are_counted_over_the_members() {
        let plan = |n: usize| EnsemblePlan {
            format: 1,
            scenario: "s.toml".into(),
            vary: vec![],
            sets: vec![],
            angles: "10:10:5".into(),
            speeds: "50:80:10".into(),
            refine_kmh: 10.0,
            start_kmh: 60.0,
            early_stop: true,
            members: members(&[Vary {
                key: "k".into(),
                values: (0..n).map(|i| i.to_string()).collect(),
            }]),
        };
        let four = [
            sweep(Some(60.0), Mode::Jumping),
            sweep(Some(70.0), Mode::Climbing),
            sweep(None, Mode::None),
            sweep(Some(80.0), Mode::Jumping),
        ];
        let r = combine(&plan(4), &four);
        let derailed: Vec<usize> = r.cells.iter().map(|c| c.derailed).collect();
        assert_eq!(derailed, [0, 1, 2, 3]);
        let c70 = &r.cells[2];
        assert_eq!((c70.jumping, c70.climbing, c70.members), (1, 1, 4));
        assert_eq!(c70.fraction, 0.5);
        let a = &r.angles[0];
        assert_eq!(a.critical_kmh, [Some(60.0), Some(70.0), None, Some(80.0)]);
        assert_eq!(a.derailing_members, 3);
        assert_eq!(a.lowest_kmh, Some(60.0));
        // Sorted 60, 70, 80, none: the second (⌈4/2⌉) is 70.
        assert_eq!(a.half_kmh, Some(70.0));
        assert_eq!(a.highest_kmh, Some(80.0));
        assert!(!a.lowest_at_or_below);
        let text = to_text(&r);
        assert!(text.contains("    10°  .123\n"), "{text}");
        let all = [
            sweep(Some(70.0), Mode::Jumping),
            sweep(Some(70.0), Mode::Jumping),
        ];
        let text = to_text(&combine(&plan(2), &all));
        assert!(text.contains("    10°  ..##\n"), "{text}");
        // Three members, two never derailing: half is the second, none.
        let three = [
            sweep(Some(50.0), Mode::Jumping),
            sweep(None, Mode::None),
            sweep(None, Mode::None),
        ];
        let r = combine(&plan(3), &three);
        let a = &r.angles[0];
        assert_eq!((a.lowest_kmh, a.half_kmh), (Some(50.0), None));
        // 50 km/h is the range's lowest speed and derails: censored.
        assert!(a.lowest_at_or_below);
        let csv = boundary_csv(&r);
        assert_eq!(csv.lines().nth(1), Some("10,3,1,50,at_or_below,,50"));
        assert_eq!(
            cells_csv(&r).lines().nth(1),
            Some("10,50,3,1,1,0,0.3333333333333333")
        );
        // One member of three derails in every cell.
        let text = to_text(&r);
        assert!(text.contains("    10°  1111\n"), "{text}");
    }
}
