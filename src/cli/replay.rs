//! `derail replay FILE.mcap [--json] [--csv DIR] [--recover OUT.mcap]`: validate and
//! list a run log (topics, message counts, time range), recompute the run summary
//! from the logged series and check it against the stored one (see
//! `derail::replay` for the log contract), export CSV, salvage a truncated file.

use crate::error::Error;
use crate::output::{csv, recover, McapFile};
use crate::replay::{compare, recompute};
use serde_json::{json, Value};
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// MCAP file to read (chunk CRCs and record lengths are validated).
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Export every topic to `DIR/<topic>.csv`.
    #[arg(long, value_name = "DIR")]
    pub csv: Option<PathBuf>,
    /// Salvage a truncated or damaged FILE into a valid OUT.mcap, then inspect OUT.
    #[arg(long, value_name = "OUT.mcap")]
    pub recover: Option<PathBuf>,
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut report = serde_json::Map::new();
    let path = match &args.recover {
        Some(out) => {
            let r = recover(&args.file, out)?;
            report.insert(
                "recovered".into(),
                json!({
                    "from": args.file.display().to_string(),
                    "to": out.display().to_string(),
                    "messages": r.messages,
                    "channels": r.channels,
                    "metadata_records": r.metadata_records,
                    "last_time_s": r.last_time_s,
                    "input_stopped_early": r.stopped_early,
                    "skipped": r.skipped,
                    "lost_undeclared_messages": r.lost_undeclared,
                }),
            );
            out.clone()
        }
        None => args.file.clone(),
    };
    let file = McapFile::open(&path)?;
    let topics: Vec<Value> = file
        .topics()
        .iter()
        .map(|t| {
            json!({
                "topic": t.topic,
                "schema": t.schema_name,
                "messages": t.message_count,
                "time_range_s": t.time_range_s().map(|(a, b)| [a, b]),
            })
        })
        .collect();
    report.insert("file".into(), path.display().to_string().into());
    report.insert("messages".into(), file.message_count().into());
    report.insert(
        "time_range_s".into(),
        json!(file.time_range_s().map(|(a, b)| [a, b])),
    );
    report.insert("topics".into(), topics.into());
    let mut failed = 0;
    if let Some(r) = recompute(&file)? {
        let stored = file.metadata_json("summary");
        let check = match &stored {
            // With steps missing (a recovered gap) the maxima and counts cover
            // fewer steps than the run's: the comparison is shown, not judged.
            Some(s) => {
                let m = compare(s, &r);
                let conclusive = r.steps_missing_on_some_wheels == 0;
                if conclusive {
                    failed = m.len();
                }
                json!({ "stored": true, "agrees": m.is_empty(), "conclusive": conclusive, "mismatches": m })
            }
            None => json!({ "stored": false }),
        };
        report.insert("recomputed_summary".into(), serde_json::to_value(&r)?);
        report.insert("summary_check".into(), check);
    }
    if let Some(dir) = &args.csv {
        let files = csv::export_all(&file, dir)?;
        report.insert(
            "csv".into(),
            files
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .into(),
        );
    }
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&Value::Object(report.clone()))?
        );
    } else {
        print_text(&report)?;
    }
    if failed > 0 {
        return Err(Error::Run(format!(
            "{}: the stored summary disagrees with the logged series in {failed} field(s)",
            path.display()
        ))
        .into());
    }
    Ok(())
}

fn print_text(r: &serde_json::Map<String, Value>) -> anyhow::Result<()> {
    if let Some(rec) = r.get("recovered") {
        outln!(
            "recovered {} messages into {} (input stopped early: {})",
            rec["messages"],
            rec["to"].as_str().unwrap_or(""),
            rec["input_stopped_early"].as_str().unwrap_or("no")
        );
        for s in rec["skipped"].as_array().into_iter().flatten() {
            outln!("  skipped {}", s.as_str().unwrap_or(""));
        }
        if rec["lost_undeclared_messages"].as_u64().unwrap_or(0) > 0 {
            outln!(
                "  {} messages lost with their channel's declaration",
                rec["lost_undeclared_messages"]
            );
        }
    }
    outln!("{}", r["file"].as_str().unwrap_or(""));
    let range = |v: &Value| match v.as_array() {
        Some(a) if a.len() == 2 => format!("{} .. {} s", a[0], a[1]),
        _ => "-".into(),
    };
    outln!(
        "  {} messages, time {}",
        r["messages"],
        range(&r["time_range_s"])
    );
    if let Some(ts) = r["topics"].as_array() {
        for t in ts {
            outln!(
                "  {:<32} {:>8}  {:<28} {}",
                t["topic"].as_str().unwrap_or(""),
                t["messages"],
                t["schema"].as_str().unwrap_or(""),
                range(&t["time_range_s"])
            );
        }
    }
    if let Some(c) = r.get("summary_check") {
        let rs = &r["recomputed_summary"];
        outln!(
            "  recomputed from {} samples: derailed {}, mode {}",
            rs["samples"],
            rs["derailed"],
            rs["mode"].as_str().unwrap_or("")
        );
        let missing = rs["steps_missing_on_some_wheels"].as_u64().unwrap_or(0);
        if missing > 0 {
            outln!("  {missing} steps left out: not every wheel topic has them (a recovered gap)");
        }
        if c["stored"] == false {
            outln!("  no stored summary to check against (truncated run?)");
        } else if c["agrees"] == true {
            outln!("  stored summary: agrees");
        } else if c["conclusive"] == false {
            outln!(
                "  stored summary: differs in {} field(s), not judged (steps missing)",
                c["mismatches"].as_array().map_or(0, Vec::len)
            );
        } else if let Some(ms) = c["mismatches"].as_array() {
            outln!("  stored summary DISAGREES:");
            for m in ms {
                outln!(
                    "    {}: stored {}, recomputed {}",
                    m["field"].as_str().unwrap_or(""),
                    m["stored"],
                    m["recomputed"]
                );
            }
        }
    }
    if let Some(files) = r.get("csv").and_then(Value::as_array) {
        outln!("  wrote {} CSV file(s)", files.len());
    }
    Ok(())
}
