//! `derail severity --case FILE.toml [--json] [--out FILE.csv|FILE.mcap]`: one
//! residual-train ride-down and the predicted number of cars derailed.

use crate::error::Error;
use crate::severity::{case, model::RideDown};
use std::path::{Path, PathBuf};

/// Arguments of `derail severity`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Case file (TOML), e.g. scenarios/severity/aliceville.toml.
    #[arg(long)]
    pub case: PathBuf,
    /// Print the result as JSON (cars_derailed, stop_time_s, stop_distance_m, ride_down arrays).
    #[arg(long)]
    pub json: bool,
    /// Write the ride-down profile to FILE.csv, or FILE.mcap (topic /severity/ride_down, metadata `summary`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Write `bytes` to `path` through `path.partial` and a rename, so a failed
/// run never leaves a half-written output.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> crate::Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(|e| Error::output(path, e))?;
        }
    }
    crate::output::write_atomic(path, bytes)
}

/// What `--out` asks for, checked before the run so bad options fail fast.
enum OutKind {
    Csv,
    Mcap,
}

fn out_kind(p: &Path) -> crate::Result<OutKind> {
    match p.extension().and_then(|e| e.to_str()) {
        Some("csv") => Ok(OutKind::Csv),
        Some("mcap") => Ok(OutKind::Mcap),
        _ => Err(Error::input(
            "--out",
            "-",
            format!("`{}`: expected a .csv or .mcap file", p.display()),
        )),
    }
}

/// Run `derail severity`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let kind = args.out.as_deref().map(out_kind).transpose()?;
    let c = case::load(&args.case)?;
    let m = &c.model;
    let cap = (m.max_time_s / m.dt_s / c.record_every as f64)
        .ceil()
        .min(1e6) as usize
        + 2;
    let mut rd = RideDown::with_capacity(cap);
    let out = m.run(Some((&mut rd, c.record_every)))?;
    let summary = serde_json::json!({
        "name": c.name,
        "cars_derailed": out.cars_derailed,
        "cars_available": m.n_cars,
        "cars_past_pod": out.cars_past_pod,
        "stop_time_s": out.stop_time_s,
        "stop_distance_m": out.stop_distance_m,
        "end": out.end,
        "brake_delay_s": c.brake_delay_s,
        "blockage": c.blockage.map(|(d, r, f)| serde_json::json!({"delay_s": d, "ramp_s": r, "force_kip": f})),
    });
    match (&args.out, kind) {
        (Some(p), Some(OutKind::Csv)) => write_atomic(p, rd.to_csv().as_bytes())?,
        (Some(p), Some(OutKind::Mcap)) => write_mcap(p, &rd, &summary)?,
        _ => {}
    }
    if args.json {
        let mut j = summary;
        j["ride_down"] = serde_json::to_value(&rd)?;
        outln!("{}", serde_json::to_string(&j)?);
    } else {
        outln!("{}", c.name);
        outln!(
            "  cars derailed (past the POD): {} of {}",
            out.cars_derailed,
            m.n_cars
        );
        outln!(
            "  stop time: {:.2} s, stop distance: {:.1} m",
            out.stop_time_s,
            out.stop_distance_m
        );
        outln!("  end: {:?}; brake delay {:.2} s", out.end, c.brake_delay_s);
        if let Some((d, r, f)) = c.blockage {
            outln!("  blockage: {f:.1} kip after {d:.2} s, {r:.2} s ramp");
        }
        if let Some(p) = &args.out {
            outln!("  ride-down written to {}", p.display());
        }
    }
    Ok(())
}

/// Fields of the `/severity/ride_down` topic (SI; unit in each name).
const RIDE_DOWN_FIELDS: [&str; 10] = [
    "time_s",
    "speed_m_per_s",
    "distance_m",
    "brake_force_n",
    "blockage_force_n",
    "resistance_force_n",
    "grade_force_n",
    "cars_past_pod",
    "mass_kg",
    "accel_m_per_s2",
];

/// Write the ride-down as MCAP through the shared writer: one flat JSON topic
/// `/severity/ride_down` (one message per recorded sample, x forward along the
/// track) and the run summary as the metadata record `summary`.
fn write_mcap(path: &Path, rd: &RideDown, summary: &serde_json::Value) -> crate::Result<()> {
    use crate::output::{flat_schema, McapLog, McapOptions};
    let fields: Vec<(&str, &str)> = RIDE_DOWN_FIELDS.iter().map(|f| (*f, "number")).collect();
    let schema = flat_schema("derail.severity.RideDown", &fields);
    let mut log = McapLog::create(path, McapOptions::default())?;
    let ch = log.add_json_channel("/severity/ride_down", "derail.severity.RideDown", &schema)?;
    for i in 0..rd.len() {
        let values = [
            rd.time_s[i],
            rd.speed_m_per_s[i],
            rd.distance_m[i],
            rd.brake_force_n[i],
            rd.blockage_force_n[i],
            rd.resistance_force_n[i],
            rd.grade_force_n[i],
            rd.cars_past_pod[i],
            rd.mass_kg[i],
            rd.accel_m_per_s2[i],
        ];
        let msg: serde_json::Map<String, serde_json::Value> = RIDE_DOWN_FIELDS
            .iter()
            .zip(values)
            .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
            .collect();
        log.write(ch, rd.time_s[i], &msg)?;
    }
    log.write_metadata_json("summary", summary)?;
    log.finish()?;
    Ok(())
}
