//! `derail critical-speed`: the hunting speed of a vehicle on straight, perfect
//! track, by simulation (disturb, run, judge decay, bisect on speed).

use crate::analysis::running::{critical_speed, CriticalSpeedOptions, Disturbance, RunningSetup};
use crate::contact::WheelRailModel;
use crate::error::Error;
use crate::model::compile::load_model;
use crate::spec::scenario::ScenarioSpec;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Vehicle file (vehicles/*.toml) or consist file.
    #[arg(long)]
    pub vehicle: PathBuf,
    /// Scenario file whose `[wheel_rail]` tables (profiles, track, contact laws)
    /// are used. Default: S1002 on 60E1 with every default of `WheelRailSpec` and
    /// the vehicle's wheel radius.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Lateral velocity kick given to every wheelset at t = 0, m/s (0.05 ≈ 0.1 mm
    /// of initial wheelset amplitude: the small-disturbance, near-linear
    /// boundary; 0.5 starts in flange contact: the large-amplitude boundary).
    #[arg(long, default_value_t = 0.05)]
    pub kick_m_s: f64,
    /// Simulated time per speed, s.
    #[arg(long, default_value_t = 3.0)]
    pub duration_s: f64,
    /// Lower end of the speed bracket, km/h.
    #[arg(long, default_value_t = 36.0)]
    pub min_kmh: f64,
    /// Upper end of the speed bracket, km/h.
    #[arg(long, default_value_t = 360.0)]
    pub max_kmh: f64,
    /// Bracket width at which the bisection stops, km/h.
    #[arg(long, default_value_t = 3.6)]
    pub tol_kmh: f64,
    /// A run decays when its late peak is below this fraction of its early peak.
    #[arg(long, default_value_t = 0.8)]
    pub decay_ratio: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn input_err(key: &str, reason: String) -> anyhow::Error {
    Error::input(key, "-", reason).into()
}

/// The wheel–rail model: the scenario's `[wheel_rail]`, or the default pair at the
/// vehicle's wheel radius. The radius must match the vehicle's.
fn contact_model(args: &Args, radius: f64) -> anyhow::Result<WheelRailModel> {
    let (m, file) = match &args.scenario {
        Some(p) => {
            let spec: ScenarioSpec = crate::spec::load_toml(p)?;
            let base = p.parent().unwrap_or(Path::new("."));
            let file = p.display().to_string();
            (
                WheelRailModel::from_spec(&spec.wheel_rail, base, &file)?,
                file,
            )
        }
        None => (
            WheelRailModel::default_with_radius(radius)?,
            "<default wheel_rail>".to_string(),
        ),
    };
    if (m.geometry.r0 - radius).abs() > 1e-3 {
        return Err(Error::input(
            &file,
            "wheel_rail.wheel.nominal_radius_mm",
            format!(
                "{} mm does not match the vehicle's wheel radius {} mm",
                m.geometry.r0 * 1e3,
                radius * 1e3
            ),
        )
        .into());
    }
    Ok(m)
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    for (key, v) in [
        ("--duration-s", args.duration_s),
        ("--min-kmh", args.min_kmh),
        ("--max-kmh", args.max_kmh),
        ("--tol-kmh", args.tol_kmh),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(input_err(
                key,
                format!("must be a positive number, got {v}"),
            ));
        }
    }
    if args.max_kmh <= args.min_kmh || args.max_kmh > 600.0 {
        return Err(input_err(
            "--max-kmh",
            format!(
                "must exceed --min-kmh ({}) and be at most 600, got {}",
                args.min_kmh, args.max_kmh
            ),
        ));
    }
    if !(args.kick_m_s.is_finite() && args.kick_m_s > 0.0 && args.kick_m_s <= 2.0) {
        return Err(input_err(
            "--kick-m-s",
            format!("must be in (0, 2] m/s, got {}", args.kick_m_s),
        ));
    }
    if args.duration_s < 1.0 {
        return Err(input_err(
            "--duration-s",
            format!(
                "must be at least 1 s (two 0.5 s windows after the transient), got {}",
                args.duration_s
            ),
        ));
    }
    if !(args.decay_ratio > 0.0 && args.decay_ratio <= 1.0) {
        return Err(input_err(
            "--decay-ratio",
            format!("must be in (0, 1], got {}", args.decay_ratio),
        ));
    }
    let model = load_model(&args.vehicle)?;
    let radius = model
        .vehicles
        .first()
        .map(|v| v.wheel_radius)
        .ok_or_else(|| input_err("--vehicle", "the file defines no vehicle".into()))?;
    let contact = contact_model(&args, radius)?;
    let setup = RunningSetup::new(model, contact)?;
    // Each run is duration/dt steps: beyond 1e8 (as every model) it would not end.
    if args.duration_s / setup.dt > crate::collision::run::MAX_STEPS {
        return Err(input_err(
            "--duration-s",
            format!(
                "{} s at the {:.1e} s step is more than {:e} steps per run",
                args.duration_s,
                setup.dt,
                crate::collision::run::MAX_STEPS
            ),
        ));
    }
    let window = (args.duration_s / 3.0).min(1.0);
    let opts = CriticalSpeedOptions {
        disturbance: Disturbance {
            wheelset_lateral_speed_m_s: args.kick_m_s,
            body_lateral_speed_m_s: 0.0,
        },
        duration_s: args.duration_s,
        window_s: window,
        settle_s: (0.3f64).min(args.duration_s - 2.0 * window),
        bracket_m_s: (args.min_kmh / 3.6, args.max_kmh / 3.6),
        tolerance_m_s: args.tol_kmh / 3.6,
        decay_ratio: args.decay_ratio,
    };
    let res = critical_speed(&setup, &opts)?;
    let kmh = |v: Option<f64>| v.map(|v| v * 3.6);
    if args.json {
        let trials: Vec<_> = res
            .trials
            .iter()
            .map(|t| {
                json!({
                    "speed_kmh": t.speed * 3.6,
                    "early_amplitude_mm": t.early_amplitude * 1e3,
                    "late_amplitude_mm": t.late_amplitude * 1e3,
                    "decays": t.decays,
                })
            })
            .collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "vehicle": args.vehicle.display().to_string(),
                "kick_m_s": args.kick_m_s,
                "dt_s": setup.dt,
                "highest_stable_kmh": kmh(res.stable_m_s),
                "lowest_unstable_kmh": kmh(res.unstable_m_s),
                "critical_speed_kmh": kmh(res.estimate_m_s()),
                "trials": trials,
            }))?
        );
        return Ok(());
    }
    outln!(
        "critical speed of {} (kick {} m/s per wheelset, {} s runs, dt {} s)",
        args.vehicle.display(),
        args.kick_m_s,
        args.duration_s,
        setup.dt
    );
    outln!(
        "  {:>9}  {:>10}  {:>10}  verdict",
        "km/h",
        "early mm",
        "late mm"
    );
    for t in &res.trials {
        outln!(
            "  {:>9.1}  {:>10.3}  {:>10.3}  {}",
            t.speed * 3.6,
            t.early_amplitude * 1e3,
            t.late_amplitude * 1e3,
            if t.decays { "decays" } else { "sustained" }
        );
    }
    match (res.stable_m_s, res.unstable_m_s) {
        (Some(a), Some(b)) => outln!(
            "critical speed {:.1} km/h (decays at {:.1}, sustained at {:.1} km/h)",
            0.5 * (a + b) * 3.6,
            a * 3.6,
            b * 3.6
        ),
        (None, Some(b)) => outln!(
            "below the bracket: already sustained at {:.1} km/h",
            b * 3.6
        ),
        (Some(a), None) => outln!("above the bracket: still decays at {:.1} km/h", a * 3.6),
        (None, None) => outln!("no result"),
    }
    Ok(())
}
