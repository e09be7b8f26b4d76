//! `derail run`: one collision of the scenario's train with its obstacle at a
//! given angle and speed; readable summary or JSON, optional MCAP log.

use crate::cli::progress::TimeTicker;
use crate::collision::forces::CollisionForces;
use crate::collision::mcap_log::McapObserver;
use crate::collision::run::{NoObserver, Observer, RunOptions, RunSummary};
use crate::collision::{run as run_collision, Scenario};
use crate::criteria::{Monitor, WheelSample};
use crate::state::{State, Workspace};
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (scenarios/*.toml).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Collision angle θ0, degrees (0 = obstacle face square to the track;
    /// positive turns the obstacle counter-clockwise seen from above).
    #[arg(long, allow_hyphen_values = true)]
    pub angle_deg: f64,
    /// Initial speed, km/h.
    #[arg(long)]
    pub speed_kmh: f64,
    /// Simulated duration, s (default: the scenario's `run.duration_s`).
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Write the time series to this MCAP file (via FILE.partial).
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Print JSON instead of a readable summary.
    #[arg(long)]
    pub json: bool,
    /// Override a scenario key by dotted path, e.g. `--set obstacle.mass_kg=20000`
    /// (repeatable; values are TOML).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

/// Progress on stderr ([`TimeTicker`]: a redrawn line on a terminal, plain
/// lines with an ETA otherwise), then delegates.
struct Progress<'a> {
    inner: &'a mut dyn Observer,
    ticker: TimeTicker,
}

impl Observer for Progress<'_> {
    fn sample(
        &mut self,
        sc: &Scenario,
        state: &State,
        ws: &Workspace,
        forces: &CollisionForces,
        wheels: &[WheelSample],
        monitor: &Monitor,
        due: bool,
    ) -> crate::Result<()> {
        let note = if monitor.derailed { "  (derailed)" } else { "" };
        self.ticker.tick(state.t, note);
        self.inner
            .sample(sc, state, ws, forces, wheels, monitor, due)
    }
}

fn print_summary(s: &RunSummary) -> anyhow::Result<()> {
    outln!(
        "collision {}: θ0 = {}°, v0 = {} km/h",
        s.scenario,
        s.angle_deg,
        s.speed_kmh
    );
    if s.derailed {
        outln!(
            "  DERAILED: mode {} (of the first derailed wheelset), first {} at t = {:.4} s",
            s.mode.as_str(),
            s.first_derailed.as_deref().unwrap_or("?"),
            s.derail_time_s.unwrap_or(f64::NAN)
        );
    } else {
        outln!("  not derailed (mode none)");
    }
    outln!("  wheel             max DC  max lift mm  max lateral mm");
    for w in &s.wheels {
        let dc = w
            .max_dc
            .map(|d| format!("{d:6.3}"))
            .unwrap_or_else(|| "     -".into());
        outln!(
            "  {:<16} {dc}  {:>10.2}  {:>13.2}",
            w.id,
            w.max_lift_mm,
            w.max_lateral_mm
        );
    }
    for w in &s.wheelsets {
        let verdict = match (&w.derail_time_s, &w.mode_wheel) {
            (Some(t), Some(mw)) => format!(
                "  derailed at t = {t:.4} s ({}), {} decided by {mw} (flange contact {:.1} ms in its rise)",
                w.derail_wheel.as_deref().unwrap_or("?"),
                w.mode.as_str(),
                w.mode_flange_contact_ms.unwrap_or(f64::NAN)
            ),
            _ => String::new(),
        };
        outln!(
            "  {:<16} max WLRR {}{verdict}",
            w.id,
            w.max_wlrr
                .map(|d| format!("{d:.3}"))
                .unwrap_or_else(|| "-".into())
        );
    }
    let e = &s.energy;
    outln!("  energy: initial kinetic {:.3} MJ; absorbed train {:.3} MJ (absorbers {:.3}, structure {:.3}), obstacle {:.3} MJ; friction {:.3} MJ (interface {:.3}, ground {:.3}); damping {:.3} MJ; wheel-rail {:.3} MJ; balance error {:.3} %", e.initial_kinetic_j / 1e6, e.absorbed_train_j / 1e6, e.absorbed_absorbers_j / 1e6, e.absorbed_structure_j / 1e6, e.absorbed_obstacle_j / 1e6, e.friction_j / 1e6, e.interface_friction_j / 1e6, e.ground_friction_j / 1e6, e.damping_j / 1e6, e.wheel_rail_j / 1e6, e.balance_error_rel * 100.0);
    let i = &s.impact;
    let strokes: Vec<String> = i
        .regions
        .iter()
        .map(|r| format!("{} {:.3} m", r.name, r.absorber_stroke_m))
        .collect();
    outln!(
        "  crush: absorbers {}; structure {:.3} m ({:.0} % of the cab, {:.3} m of the saloon end); obstacle face up to {:.3} m deep, sides/top {:.3} m",
        strokes.join(", "),
        i.structure_stroke_m,
        i.cab_crushed_fraction * 100.0,
        i.saloon_crush_m,
        i.obstacle_max_crush_m,
        i.obstacle_max_side_crush_m
    );
    outln!(
        "  interface force on the train: peak {:.2} MN (backward {:.2}, lateral {:.2}, up {:.2}, down {:.2} MN), vertical impulse {:.1} kN·s, contact {:.3} s",
        i.peak_force_n / 1e6,
        i.peak_longitudinal_n / 1e6,
        i.peak_lateral_n / 1e6,
        i.peak_vertical_up_n / 1e6,
        i.peak_vertical_down_n / 1e6,
        i.vertical_impulse_n_s / 1e3,
        i.contact_time_s
    );
    outln!(
        "  final speeds: head car {:.2} m/s, obstacle {:.2} m/s",
        s.final_speed_train_m_s,
        s.final_speed_obstacle_m_s
    );
    outln!(
        "  DC > limit: {} samples, WLRR > limit: {} samples",
        s.dc_exceedances,
        s.wlrr_exceedances
    );
    outln!(
        "  {} steps of {:.1e} s, {:.3} s simulated in {:.2} s wall",
        s.steps,
        s.dt_s,
        s.simulated_s,
        s.wall_s
    );
    Ok(())
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::cli::check_out_file(args.out.as_deref(), &["mcap"])?;
    let sc = Scenario::load_with_sets(&args.scenario, &args.sets)?;
    let opts = RunOptions {
        angle_deg: args.angle_deg,
        speed_kmh: args.speed_kmh,
        duration_s: args.duration_s,
        early_stop: false,
    };
    let duration = args.duration_s.unwrap_or(sc.run.duration_s);
    let summary = match &args.out {
        Some(path) => {
            if let Some(dir) = path.parent() {
                if !dir.as_os_str().is_empty() && !dir.exists() {
                    return Err(crate::Error::input(
                        "--out",
                        "-",
                        format!("directory {} does not exist", dir.display()),
                    )
                    .into());
                }
            }
            let forces = CollisionForces::new(&sc);
            // A run refused up front (step limits) leaves no file: check before
            // the log's `.partial` exists (an interrupted run keeps its own).
            crate::collision::run::step_and_duration(&sc, &forces, args.duration_s)?;
            let mut obs = McapObserver::create(path, &sc, &forces)?;
            let summary = {
                let mut p = Progress {
                    inner: &mut obs,
                    ticker: TimeTicker::new(duration),
                };
                let s = run_collision(&sc, &opts, &mut p);
                p.ticker.finish();
                s?
            };
            obs.finish(&summary)?;
            summary
        }
        None => {
            let mut none = NoObserver;
            let mut p = Progress {
                inner: &mut none,
                ticker: TimeTicker::new(duration),
            };
            let s = run_collision(&sc, &opts, &mut p);
            p.ticker.finish();
            s?
        }
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(&summary)?;
    }
    Ok(())
}
