//! `derail planar`: the planar pile-up after a derailment (issue 7).

use crate::error::Error;
use crate::output::write_atomic;
use crate::planar::{self, svg, vary, Recording, Sim};
use std::path::PathBuf;

/// Planar pile-up: rigid cars in the plane, couplers, friction, car–car impacts, rollover.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (scenarios/planar/*.toml).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Override a scenario key by dotted path, e.g. `--set initial.speed_mph=30`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write poses to an MCAP file (foxglove.FrameTransforms + SceneUpdate).
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Draw the pile-up (car outlines at `run.snapshot_times_s`) to an SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    /// One-at-a-time sensitivity study, repeatable: `--vary coupler.dead_band_ft=0:0.5:0.125`.
    #[arg(long = "vary", value_name = "KEY=FROM:TO:STEP")]
    pub varies: Vec<String>,
    /// Output prefix of a study: writes PREFIX.csv and PREFIX.svg.
    #[arg(long, value_name = "PREFIX", default_value = "planar-vary")]
    pub vary_out: PathBuf,
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::cli::check_out_file(args.out.as_deref(), &["mcap"])?;
    let file = args.scenario.display().to_string();
    let text = std::fs::read_to_string(&args.scenario)
        .map_err(|e| Error::input(&file, "-", format!("cannot read file: {e}")))?;
    if !args.varies.is_empty() {
        if args.json || args.out.is_some() || args.svg.is_some() {
            return Err(Error::input(
                "--vary",
                "-",
                "a study writes PREFIX.csv and PREFIX.svg (--vary-out); --json, --out and --svg apply to single runs",
            )
            .into());
        }
        let varies = args
            .varies
            .iter()
            .map(|v| vary::Vary::parse(v))
            .collect::<crate::Result<Vec<_>>>()?;
        let st = vary::study(&text, &file, &args.sets, &varies)?;
        let csv_path = args.vary_out.with_extension("csv");
        let svg_path = args.vary_out.with_extension("svg");
        let csv = st.csv();
        write_atomic(&csv_path, csv.as_bytes())?;
        write_atomic(&svg_path, svg::study(&st).as_bytes())?;
        out!("{csv}");
        eprintln!("wrote {} and {}", csv_path.display(), svg_path.display());
        return Ok(());
    }
    let model = planar::load_text(&text, &file, &args.sets)?;
    let mut rec = Recording::default();
    let want_rec = args.svg.is_some() || args.out.is_some();
    let sim = Sim::new(&model);
    let x_pod = sim.state.x_pod;
    let summary = sim.run(if want_rec { Some(&mut rec) } else { None })?;
    if let Some(path) = &args.svg {
        write_atomic(
            path,
            svg::pileup(&model, &rec, &model.run.snapshot_times_s, x_pod).as_bytes(),
        )?;
    }
    if let Some(path) = &args.out {
        planar::mcap::write(path, &model, &rec, &summary)?;
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        out!("{}", summary.text());
    }
    Ok(())
}
