//! `derail replay`: the verdict recomputed from a run log's wheel series and
//! checked against the summary it stores, for hand-written logs (valid,
//! tampered, truncated and corrupted files, recovery past a bad chunk) and for a
//! real collision run's log.

#[path = "support/scratch.rs"]
mod scratch;
use derail::criteria::Mode;
use derail::output::{flat_schema, McapLog, McapOptions};
use scratch::Scratch;
use serde_json::json;
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_derail");

/// A fresh scratch directory for test `name`, removed when dropped.
fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("replay-{name}"))
}

fn derail(args: &[&str]) -> std::process::Output {
    Command::new(EXE).args(args).output().unwrap()
}

/// Writes a run log by the replay contract: one wheelset, 200 steps of 1 ms. The
/// left wheel climbs with its flange (DC 78/60 = 1.3, lift 0.625 mm per step from
/// step 50) to 31.25 mm, leaves the rail at step 100 and drifts 3 mm per step
/// sideways to 125 mm; lateral passes 55 mm at step 118 (57 mm). Hand-derived
/// summary: derailed (climbing) at 0.118 s; max DC 1.3 (left), 0 (right); max
/// lift 31.25 mm; max lateral 125 mm; WLRR 20/140 before step 100 and 1 after
/// (max 1, 100 exceedances); DC exceedances 50. Per wheelset (see
/// [`per_wheelset_summary`]): the left wheel's rise starts at step 52 (1.25 mm)
/// and passes 28 mm at step 95, in flange contact all along: 44 ms.
fn write_log(path: &Path, summary: serde_json::Value) {
    let opts = McapOptions {
        flush_every_s: 0.02,
        ..Default::default()
    };
    let mut log = McapLog::create(path, opts).unwrap();
    let fields = [
        ("p_n", "number"),
        ("q_n", "number"),
        ("lift_m", "number"),
        ("lateral_m", "number"),
        ("rail_contact", "boolean"),
        ("flange_contact", "boolean"),
    ];
    let schema = flat_schema("derail.Wheel", &fields);
    let l = log
        .add_json_channel("/wheels/car1.ws1.left", "derail.Wheel", &schema)
        .unwrap();
    let r = log
        .add_json_channel("/wheels/car1.ws1.right", "derail.Wheel", &schema)
        .unwrap();
    let ws = log
        .add_json_channel(
            "/wheelsets/car1.ws1",
            "derail.Wheelset",
            &flat_schema("derail.Wheelset", &[("wlrr", "number|null")]),
        )
        .unwrap();
    for k in 0..200u32 {
        let t = k as f64 * 1e-3;
        let (p, q, lift, lat, rc, fc) = match k {
            0..=49 => (60e3, 24e3, 0.0, 0.0, true, false),
            50..=99 => (60e3, 78e3, (k - 50) as f64 * 0.000625, 0.0, true, true),
            _ => (
                0.0,
                0.0,
                0.03125,
                (0.003 * (k - 99) as f64).min(0.125),
                false,
                false,
            ),
        };
        log.write(l, t, &json!({"p_n": p, "q_n": q, "lift_m": lift, "lateral_m": lat, "rail_contact": rc, "flange_contact": fc})).unwrap();
        log.write(r, t, &json!({"p_n": 80e3, "q_n": 0.0, "lift_m": 0.0, "lateral_m": 0.0, "rail_contact": true, "flange_contact": false})).unwrap();
        let wlrr = if k < 100 { 20.0 / 140.0 } else { 1.0 };
        log.write(ws, t, &json!({"wlrr": wlrr})).unwrap();
    }
    log.write_metadata_json("summary", &summary).unwrap();
    log.finish().unwrap();
}

fn hand_summary() -> serde_json::Value {
    json!({
        "derailed": true, "mode": "climbing", "derail_time_s": 0.118, "first_derailed": "car1.ws1",
        "wheels": [
            {"id": "car1.ws1.left", "max_dc": 1.3, "max_lift_mm": 31.25, "max_lateral_mm": 125.0},
            {"id": "car1.ws1.right", "max_dc": 0.0, "max_lift_mm": 0.0, "max_lateral_mm": 0.0}
        ],
        "wheelsets": [{"id": "car1.ws1", "max_wlrr": 1.0}],
        "dc_exceedances": 50, "wlrr_exceedances": 100
    })
}

/// [`hand_summary`] as the run writes it since the per-wheelset verdict: met by
/// the left wheel at 0.118 s, climbing, decided by the left wheel with 44 ms of
/// flange (and rail) contact in its rise; the right wheel stayed on the rail.
fn per_wheelset_summary() -> serde_json::Value {
    let mut s = hand_summary();
    s["wheelsets"][0] = json!({
        "id": "car1.ws1", "max_wlrr": 1.0, "derail_time_s": 0.118,
        "derail_wheel": "car1.ws1.left", "mode": "climbing", "mode_wheel": "car1.ws1.left",
        "mode_flange_contact_ms": 44.0, "mode_rail_contact_ms": 44.0
    });
    s
}

/// Contract: a summary with the per-wheelset verdict agrees with the series
/// field by field (the older summary without those keys agrees too, see
/// `replay_recomputes_the_stored_summary`); a wrong `mode_wheel` or flange
/// contact time in it is reported under the wheelset's key and fails the
/// command with exit code 1.
#[test]
fn replay_checks_the_per_wheelset_verdict() {
    let dir = tmp("replay-wheelset");
    let path = dir.join("run.mcap");
    write_log(&path, per_wheelset_summary());
    let o = derail(&["replay", path.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ws = &v["recomputed_summary"]["wheelsets"][0];
    assert_eq!(ws["mode_wheel"], "car1.ws1.left");
    // Wheels are objects with the keys `derail run --json` uses.
    let w = &v["recomputed_summary"]["wheels"][0];
    let mut keys: Vec<&str> = w.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(keys, ["id", "max_dc", "max_lateral_mm", "max_lift_mm"]);
    assert_eq!(ws["mode_flange_contact_ms"], 44.0);
    let bad = dir.join("bad.mcap");
    let mut s = per_wheelset_summary();
    s["wheelsets"][0]["mode_wheel"] = json!("car1.ws1.right");
    s["wheelsets"][0]["mode_flange_contact_ms"] = json!(43.0);
    write_log(&bad, s);
    let o = derail(&["replay", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("wheelsets[car1.ws1].mode_wheel: stored \"car1.ws1.right\", recomputed \"car1.ws1.left\"")
            && out.contains("wheelsets[car1.ws1].mode_flange_contact_ms: stored 43.0, recomputed 44.0"),
        "{out}"
    );
}

/// Contract: replay lists the three topics with 200 messages over 0–0.199 s,
/// recomputes the hand-derived summary from the series and reports agreement;
/// --csv writes one CSV per topic with a header and 200 rows.
#[test]
fn replay_recomputes_the_stored_summary() {
    let dir = tmp("replay-ok");
    let path = dir.join("run.mcap");
    write_log(&path, hand_summary());
    let csv = dir.join("csv");
    let o = derail(&[
        "replay",
        path.to_str().unwrap(),
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["messages"], 600);
    assert_eq!(v["topics"].as_array().unwrap().len(), 3);
    assert_eq!(v["topics"][0]["messages"], 200);
    assert_eq!(v["time_range_s"][1].as_f64().unwrap(), 0.199);
    assert_eq!(
        v["summary_check"]["agrees"], true,
        "{:#}",
        v["summary_check"]
    );
    assert_eq!(v["recomputed_summary"]["samples"], 200);
    let files = v["csv"].as_array().unwrap();
    assert_eq!(files.len(), 3);
    let text = std::fs::read_to_string(files[0].as_str().unwrap()).unwrap();
    assert_eq!(text.lines().count(), 201);
}

/// Contract: a stored summary that disagrees with the series (a max DC of 1.2
/// instead of 1.3, a jumping mode) is reported field by field and the command
/// fails with exit code 1. In a summary from before the per-wheelset verdict
/// (no `mode` per wheelset) the mode mismatch is marked as the older rule's.
#[test]
fn replay_reports_a_wrong_summary() {
    let dir = tmp("replay-bad");
    for (name, mut s, mode_field) in [
        ("run.mcap", per_wheelset_summary(), "mode"),
        (
            "old.mcap",
            hand_summary(),
            "mode (stored by the older per-wheel rule)",
        ),
    ] {
        let path = dir.join(name);
        s["wheels"][0]["max_dc"] = json!(1.2);
        s["mode"] = json!("jumping");
        write_log(&path, s);
        let o = derail(&["replay", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("DISAGREES")
                && out.contains("wheels[car1.ws1.left].max_dc: stored 1.2, recomputed 1.3"),
            "{out}"
        );
        assert!(
            out.contains(&format!(
                "  {mode_field}: stored \"jumping\", recomputed \"climbing\""
            )),
            "{out}"
        );
        assert_eq!(out.matches("stored \"jumping\"").count(), 1, "{out}");
    }
}

/// Contract: a truncated log (no footer, no summary) is a clean input error
/// (exit 2, names the file, no panic); --recover salvages the complete chunks
/// into a valid file that replay reads, with the summary check marked as not
/// stored; a corrupted byte inside a chunk is a clean input error too.
#[test]
fn replay_of_truncated_and_corrupted_files() {
    let dir = tmp("replay-damaged");
    let path = dir.join("run.mcap");
    write_log(&path, hand_summary());
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let o = derail(&["replay", cut.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cut.mcap") && !err.contains("panicked"),
        "{err}"
    );
    let fixed = dir.join("fixed.mcap");
    let o = derail(&[
        "replay",
        cut.to_str().unwrap(),
        "--recover",
        fixed.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let n = v["messages"].as_u64().unwrap();
    assert!(n > 0 && n < 600, "{n}");
    // Whole steps replayed; a step cut between its wheel messages is left out.
    let steps = v["recomputed_summary"]["samples"].as_u64().unwrap();
    assert!(
        steps > 0 && steps * 3 <= n && n < steps * 3 + 3,
        "{steps} steps, {n} messages"
    );
    assert_eq!(v["summary_check"]["stored"], false);
    assert!(derail(&["replay", fixed.to_str().unwrap()])
        .status
        .success());
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x5a;
    let corrupt = dir.join("corrupt.mcap");
    std::fs::write(&corrupt, &bad).unwrap();
    let o = derail(&["replay", corrupt.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
}

/// Contract: a flipped byte inside one chunk of a ten-chunk log (flushes every
/// 20 ms of 200 ms) costs only that chunk: `--recover` resynchronises past it,
/// keeps every other chunk's messages (at least 80 % of the 600, at most one
/// chunk's 60 lost, at least one chunk after the damage kept: the last message
/// time is the log's end), names the skipped byte range, and writes a valid file.
/// Bytes appended after the end magic are an input error for `replay`
/// (naming the count), and `--recover` copies the whole valid file.
#[test]
fn recover_resynchronises_past_a_corrupt_chunk_and_reports_trailing_bytes() {
    let dir = tmp("replay-resync");
    let path = dir.join("run.mcap");
    write_log(&path, hand_summary());
    let bytes = std::fs::read(&path).unwrap();
    let total = derail::output::McapFile::open(&path)
        .unwrap()
        .message_count();
    // The fifth chunk record (opcode 0x06), walking top-level record lengths.
    let mut chunks = Vec::new();
    let mut pos = 8;
    while pos + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if bytes[pos] == 0x06 {
            chunks.push((pos, pos + 9 + len));
        }
        if bytes[pos] == 0x0f {
            break;
        }
        pos += 9 + len;
    }
    assert!(chunks.len() >= 8, "{} chunks", chunks.len());
    let (start, end) = chunks[4];
    let mut bad = bytes.clone();
    bad[(start + end) / 2] ^= 0x5a;
    let corrupt = dir.join("corrupt.mcap");
    std::fs::write(&corrupt, &bad).unwrap();
    let fixed = dir.join("fixed.mcap");
    let o = derail(&[
        "replay",
        corrupt.to_str().unwrap(),
        "--recover",
        fixed.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rec = &v["recovered"];
    let n = rec["messages"].as_u64().unwrap();
    assert!(
        n >= total * 8 / 10 && n >= total - 60 && n < total,
        "{n} of {total}"
    );
    assert_eq!(rec["skipped"].as_array().unwrap().len(), 1, "{rec}");
    assert!(rec["skipped"][0].as_str().unwrap().starts_with("bytes "));
    assert!(
        (rec["last_time_s"].as_f64().unwrap() - 0.199).abs() < 1e-9,
        "{rec}"
    );
    let o = derail(&["replay", fixed.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rs = &v["recomputed_summary"];
    let (steps, missing) = (
        rs["samples"].as_u64().unwrap(),
        rs["steps_missing_on_some_wheels"].as_u64().unwrap(),
    );
    // 200 steps logged; the lost chunk's steps are either gone from every
    // wheel or left out and counted.
    assert!(
        (160..200).contains(&steps) && steps + missing <= 200,
        "{steps} {missing}"
    );

    let mut appended = bytes.clone();
    appended.extend_from_slice(b"garbage after the end");
    let tail = dir.join("tail.mcap");
    std::fs::write(&tail, &appended).unwrap();
    let o = derail(&["replay", tail.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("21 bytes after the end magic"), "{err}");
    let fixed_tail = dir.join("fixed-tail.mcap");
    let o = derail(&[
        "replay",
        tail.to_str().unwrap(),
        "--recover",
        fixed_tail.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["recovered"]["messages"].as_u64(), Some(total));
    assert!(v["recovered"]["input_stopped_early"]
        .as_str()
        .unwrap()
        .contains("after the end magic"));
}

/// Contract: the collision run's own MCAP log (default scenario, 40°, 70 km/h,
/// which derails by climbing in about 0.23 s and stops early) satisfies the replay contract:
/// replay recomputes a derailed verdict from the logged wheel series and every
/// field agrees with the summary the run stored, the per-wheelset verdict
/// included. The first derailed wheelset climbs while its unloaded partner
/// wheel meets the verdict (the case the per-wheelset mode exists for). The
/// same run made again on another thread writes a bit-identical file (no wall
/// time in the stored summary), as `--mcap all` promises across threads and
/// shards; every time-series topic of it exports to CSV (`/scene`, geometry,
/// is left out).
#[test]
fn replay_agrees_with_a_real_collision_log() {
    use derail::sweep::collision::collision_runner;
    let dir = tmp("replay-real");
    let path = dir.join("run.mcap");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml");
    let mut runner = collision_runner(&scenario, true).unwrap();
    runner.duration_s = Some(0.5);
    let again = dir.join("again.mcap");
    let s = std::thread::scope(|scope| {
        let other = scope.spawn(|| runner.summary(40.0, 70.0, Some(&again)).unwrap());
        let s = runner.summary(40.0, 70.0, Some(&path)).unwrap();
        other.join().unwrap();
        s
    });
    assert!(std::fs::read(&path).unwrap() == std::fs::read(&again).unwrap());
    assert!(s.derailed && s.stopped_early);
    let file = derail::output::McapFile::open(&path).unwrap();
    let r = derail::replay::recompute(&file).unwrap().unwrap();
    assert!(r.derailed);
    assert_eq!(r.mode, s.mode);
    assert_eq!(s.mode, Mode::Climbing);
    let first = s
        .wheelsets
        .iter()
        .find(|w| Some(&w.id) == s.first_derailed.as_ref())
        .unwrap();
    assert_ne!(first.mode_wheel, first.derail_wheel);
    // Every time-series topic exports to CSV (the scene geometry does not);
    // a wheel's CSV has a row per logged step.
    let csv_dir = dir.join("csv");
    let written = derail::output::csv::export_all(&file, &csv_dir).unwrap();
    assert_eq!(written.len(), file.topics().len() - 1);
    assert!(!csv_dir.join("scene.csv").exists());
    let wheel = &file
        .topics()
        .iter()
        .find(|t| t.topic.starts_with("/wheels/"))
        .unwrap();
    let rows =
        std::fs::read_to_string(csv_dir.join(derail::output::csv::csv_file_name(&wheel.topic)))
            .unwrap()
            .lines()
            .count() as u64;
    assert_eq!(rows, 1 + wheel.message_count);
    let stored = file.metadata_json("summary").unwrap();
    assert!(stored.get("wall_s").is_none());
    for key in [
        "derail_wheel",
        "mode",
        "mode_wheel",
        "mode_flange_contact_ms",
    ] {
        assert!(stored["wheelsets"][0].get(key).is_some(), "{key}");
    }
    let mismatches = derail::replay::compare(&stored, &r);
    assert!(mismatches.is_empty(), "{mismatches:?}");
    for (a, b) in r.wheelsets.iter().zip(&s.wheelsets) {
        let a = &a.summary;
        assert_eq!(
            (&a.mode, &a.mode_wheel, &a.mode_flange_contact_ms),
            (&b.mode, &b.mode_wheel, &b.mode_flange_contact_ms)
        );
    }
}
