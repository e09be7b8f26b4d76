//! `derail bench-contact`: times every contact kernel on a fixed, seeded pose set
//! and reports each geometric kernel's error against the brute-force reference
//! search (library side: [`crate::contact::bench`]).

use crate::contact::bench::{self, BenchConfig, BenchReport, Stat};
use crate::contact::loader::load_profile;
use crate::contact::profile::{builtin, ProfileKind};
use crate::contact::wheelset::WheelRailModel;
use crate::error::Error;
use crate::spec::wheel_rail::WheelRailSpec;
use std::path::PathBuf;
use std::time::Duration;

/// Default timing budget, s.
pub const DEFAULT_BUDGET_S: f64 = 12.0;
/// Poses per class by default.
pub const POSES_PER_CLASS: usize = 64;
/// Poses per class with `--quick`.
pub const QUICK_POSES_PER_CLASS: usize = 8;
/// Timing budget with `--quick`, s.
pub const QUICK_BUDGET_S: f64 = 1.0;

/// Arguments of `derail bench-contact`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Wheel profile file (two-column mm, or SIMPACK .prw); with --rail.
    /// Default: the built-in S1002.
    #[arg(long)]
    pub wheel: Option<PathBuf>,
    /// Rail profile file (two-column mm, or SIMPACK .prr); with --wheel.
    /// Default: the built-in 60E1.
    #[arg(long)]
    pub rail: Option<PathBuf>,
    /// Seed of the pose set.
    #[arg(long, default_value_t = 14)]
    pub seed: u64,
    /// Timing budget for all kernels together, s (set-up and the error pass
    /// come on top). Default 12, with --quick 1.
    #[arg(long)]
    pub budget_s: Option<f64>,
    /// A short run: 8 poses per class instead of 64, 1 s of timing (a smoke
    /// test; the figures are rough).
    #[arg(long)]
    pub quick: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn input_err(key: &str, reason: impl Into<String>) -> anyhow::Error {
    Error::input(key, "-", reason).into()
}

/// Run `derail bench-contact`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let budget_s = args.budget_s.unwrap_or(if args.quick {
        QUICK_BUDGET_S
    } else {
        DEFAULT_BUDGET_S
    });
    if !(budget_s.is_finite() && budget_s > 0.0 && budget_s <= 600.0) {
        return Err(input_err(
            "--budget-s",
            format!("must be above 0 and at most 600 s, got {budget_s}"),
        ));
    }
    let (wheel, rail) = match (&args.wheel, &args.rail) {
        (Some(w), Some(r)) => (
            load_profile(w, ProfileKind::Wheel)?,
            load_profile(r, ProfileKind::Rail)?,
        ),
        (None, None) => (
            builtin("S1002").expect("built-in"),
            builtin("60E1").expect("built-in"),
        ),
        (Some(_), None) => {
            return Err(input_err(
                "--rail",
                "needed with --wheel (give both profiles, or neither for S1002 on 60E1)",
            ))
        }
        (None, Some(_)) => {
            return Err(input_err(
                "--wheel",
                "needed with --rail (give both profiles, or neither for S1002 on 60E1)",
            ))
        }
    };
    let spec = WheelRailSpec::default();
    let progress = |msg: &str| eprintln!("bench-contact: {msg}");
    progress(&format!(
        "{} on {}: building the model and its contact table",
        wheel.name, rail.name
    ));
    let model = WheelRailModel::from_profiles(&spec, &wheel, &rail, "the default track set-up")?;
    let cfg = BenchConfig {
        seed: args.seed,
        per_class: if args.quick {
            QUICK_POSES_PER_CLASS
        } else {
            POSES_PER_CLASS
        },
        budget: Duration::from_secs_f64(budget_s),
    };
    let mut p = progress;
    let report = bench::run(&model, &wheel.name, &rail.name, &cfg, &mut p)?;
    progress(&format!("done in {:.1} s", report.elapsed_s));
    // Assembled first and written once (a closed pipe ends the command quietly).
    let text = if args.json {
        format!("{}\n", serde_json::to_string_pretty(&report)?)
    } else {
        format_report(&report)
    };
    super::print_stdout(&text)
}

/// A figure with about three significant digits (exponent form below 0.01).
fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() {
        "-".into()
    } else if x.abs() < 0.01 {
        format!("{x:.1e}")
    } else if x.abs() < 1.0 {
        format!("{x:.3}")
    } else if x.abs() < 100.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.0}")
    }
}

fn stat(s: &Option<Stat>) -> String {
    match s {
        Some(s) => format!("{} / {}", num(s.max), num(s.median)),
        None => "-".into(),
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), num)
}

/// The text report: the kernel table, then the pose classes.
pub fn format_report(r: &BenchReport) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {} on {}: {} classes x {} poses (seed {}), both wheels each; timing budget {} s, {:.1} s in all",
        r.wheel,
        r.rail,
        r.classes.len(),
        r.poses_per_class,
        r.seed,
        r.budget_s,
        r.elapsed_s
    );
    let _ = writeln!(
        s,
        "# errors against the reference (0.1 mm brute-force search), as max / median: contact position, contact angle, normal force per wheel"
    );
    let _ = writeln!(
        s,
        "{:<16} {:>9} {:<8} {:>19} {:>19} {:>19} {:>8}  notes",
        "kernel", "ns/call", "per", "position mm", "angle deg", "normal force %", "miss/add"
    );
    for k in &r.kernels {
        let miss = match (k.missed_patches, k.extra_patches) {
            (Some(m), Some(e)) => format!("{m}/{e}"),
            _ => "-".into(),
        };
        let _ = writeln!(
            s,
            "{:<16} {:>9} {:<8} {:>19} {:>19} {:>19} {:>8}  {}",
            k.name,
            num(k.median_ns),
            k.per,
            stat(&k.position_error_mm),
            stat(&k.angle_error_deg),
            stat(&k.normal_force_error_pct),
            miss,
            k.notes
        );
    }
    let m = &r.mesh;
    let _ = writeln!(
        s,
        "# mesh: wheel band ±{} rad about the bottom ({} triangles per wheel), rail ±{} m ({} triangles), {} mm sampling, built in {:.2} s; depth error mm (max / median): contact query {}, vertices {}",
        m.band_half_angle_rad,
        m.wheel_triangles,
        m.rail_half_length_m,
        m.rail_triangles,
        m.step_mm,
        m.build_s,
        stat(&m.depth_error_mm),
        stat(&m.vertices_depth_error_mm)
    );
    let w = &r.wheel_on_rail;
    let shares: Vec<String> = w
        .by_geometry
        .iter()
        .map(|g| format!("{} {} wheels {} ns", g.geometry, g.wheels, num(g.median_ns)))
        .collect();
    let by_class: Vec<String> = w
        .by_class
        .iter()
        .map(|(c, n, m)| format!("{c} {n} wheels {} ns", num(*m)))
        .collect();
    let _ = writeln!(
        s,
        "# wheel on the rail ({}), timed wheel by wheel: median {} ns over {} wheels; by geometry: {}; by class: {}",
        w.classes.join(", "),
        num(w.median_ns),
        w.wheels,
        shares.join(", "),
        by_class.join(", ")
    );
    let _ = writeln!(
        s,
        "# contact table: covers {:.0} % of the wheels (built in {:.2} s)",
        100.0 * r.table_coverage,
        r.table_build_s
    );
    let _ = writeln!(
        s,
        "# per class: poses of the class by the reference, table coverage, largest errors (mesh: the contact query; vertex: mesh vertices)"
    );
    let _ = writeln!(
        s,
        "{:<10} {:>6} {:>9} {:>11} {:>8} {:>13} {:>14} {:>15} {:>15} {:>16}",
        "class",
        "poses",
        "matching",
        "ref patches",
        "table %",
        "search pos mm",
        "mesh pos mm",
        "mesh force %",
        "vertex pos mm",
        "vertex force %"
    );
    for c in &r.classes {
        let _ = writeln!(
            s,
            "{:<10} {:>6} {:>9} {:>11} {:>8.0} {:>13} {:>14} {:>15} {:>15} {:>16}",
            c.name,
            c.poses,
            c.matching,
            c.reference_patches,
            100.0 * c.table_coverage,
            opt(c.search_position_max_mm),
            opt(c.mesh_position_max_mm),
            opt(c.mesh_normal_force_max_pct),
            opt(c.vertices_position_max_mm),
            opt(c.vertices_normal_force_max_pct)
        );
    }
    s
}
