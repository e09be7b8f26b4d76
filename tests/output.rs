//! Integration tests of the MCAP output layer (`derail::output`): writer, reader,
//! recovery, Foxglove types.

use std::collections::BTreeMap;

use derail::output::{flat_schema, McapLog, McapOptions};

#[path = "support/output_checks.rs"]
mod checks;
use checks::{check_schema, noisy, scratch, small_file, split_csv, wheel_schema};

/// Contract: a finished log is at `<path>` (no `.partial` left), and the mcap crate's
/// own independent reader sees every written message with the same topic, time (ns)
/// and JSON payload, in write order, plus the metadata record.
#[test]
fn writer_output_reads_back_with_the_mcap_crate() {
    let dir = scratch("crate-reader");
    let path = dir.join("run.mcap");
    let mut log = McapLog::create(&path, McapOptions::default()).unwrap();
    let a = log
        .add_json_channel("/wheels/a", "derail.Wheel", &wheel_schema())
        .unwrap();
    let b = log
        .add_json_channel("/wheels/b", "derail.Wheel", &wheel_schema())
        .unwrap();
    let mut expected = Vec::new();
    for i in 0..500u32 {
        let t = i as f64 * 1e-3;
        for (ch, topic) in [(a, "/wheels/a"), (b, "/wheels/b")] {
            let v = serde_json::json!({"t_s": t, "fz_n": 1e5 + i as f64, "dc": if i % 7 == 0 { None } else { Some(0.1 * i as f64) }});
            assert!(log.write(ch, t, &v).unwrap());
            expected.push((topic.to_string(), (t * 1e9).round() as u64, v));
        }
    }
    let mut meta = BTreeMap::new();
    meta.insert("derailed".to_string(), "false".to_string());
    log.write_metadata("summary", &meta).unwrap();
    let stats = log.finish().unwrap();
    assert_eq!(stats.messages, 1000);
    assert!(path.exists());
    assert!(!dir.join("run.mcap.partial").exists());

    let bytes = std::fs::read(&path).unwrap();
    let got: Vec<(String, u64, serde_json::Value)> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            assert_eq!(m.channel.message_encoding, "json");
            assert_eq!(m.channel.schema.as_ref().unwrap().name, "derail.Wheel");
            assert_eq!(m.log_time, m.publish_time);
            (
                m.channel.topic.clone(),
                m.log_time,
                serde_json::from_slice(&m.data).unwrap(),
            )
        })
        .collect();
    assert_eq!(got.len(), expected.len());
    for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
        assert!(g == e, "message {i}: got {g:?}, expected {e:?}");
    }
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, 1000);
    let meta_index = &summary.metadata_indexes[0];
    let rec = summary_metadata(&bytes, meta_index);
    assert_eq!(rec.name, "summary");
    assert_eq!(rec.metadata, meta);
}

fn summary_metadata(bytes: &[u8], index: &mcap::records::MetadataIndex) -> mcap::records::Metadata {
    mcap::read::metadata(bytes, index).unwrap()
}

// ------------------------------------------------------------------ Foxglove types

use derail::output::foxglove::{
    Color, FrameTransform, FrameTransforms, LinePrimitive, Log, LogLevel, Pose, Quaternion,
    SceneEntity, SceneUpdate, Vector3,
};
use derail::output::FoxgloveSchema;
use serde_json::Value;

fn schema_of<T: FoxgloveSchema>() -> Value {
    serde_json::from_str(T::schema_text()).unwrap()
}

/// Contract: a FrameTransforms message built with the builders serialises to JSON
/// that satisfies the embedded `foxglove.FrameTransforms` schema (every required
/// field present, JSON types and integer bounds right), and the schema itself has
/// the published shape: title, and FrameTransform's required fields
/// (timestamp, parent_frame_id, child_frame_id, translation, rotation).
#[test]
fn frame_transforms_match_embedded_schema() {
    let schema = schema_of::<FrameTransforms>();
    assert_eq!(FrameTransforms::SCHEMA_NAME, "foxglove.FrameTransforms");
    assert_eq!(schema["title"], "foxglove.FrameTransforms");
    let item = &schema["properties"]["transforms"]["items"];
    assert_eq!(item["title"], "foxglove.FrameTransform");
    let req: Vec<&str> = item["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        req,
        [
            "timestamp",
            "parent_frame_id",
            "child_frame_id",
            "translation",
            "rotation"
        ]
    );
    assert_eq!(
        item["properties"]["rotation"]["title"],
        "foxglove.Quaternion"
    );
    assert_eq!(
        item["properties"]["timestamp"]["properties"]["nsec"]["maximum"],
        999_999_999
    );

    let iso = nalgebra::Isometry3::new(
        nalgebra::Vector3::new(12.5, -0.1, 1.8),
        nalgebra::Vector3::new(0.01, 0.02, 0.3),
    );
    let msg = FrameTransforms {
        transforms: vec![
            FrameTransform::from_isometry(1.234_567_891, "track", "car1.body", &iso),
            FrameTransform::new(
                1.234_567_891,
                "car1.body",
                "car1.bogie1",
                [9.5, 0.0, -1.0],
                Quaternion::default(),
            ),
        ],
    };
    let v = serde_json::to_value(&msg).unwrap();
    check_schema(&schema, &v, "$").unwrap();
    assert_eq!(
        v["transforms"][0]["timestamp"],
        serde_json::json!({"sec": 1, "nsec": 234_567_891})
    );
    // A value of the wrong type is caught by the same checker (the check can fail).
    let mut bad = v.clone();
    bad["transforms"][0]["translation"]["x"] = serde_json::json!("12.5");
    assert!(check_schema(&schema, &bad, "$").is_err());
    let mut missing = v.clone();
    missing["transforms"][1]
        .as_object_mut()
        .unwrap()
        .remove("rotation");
    assert!(check_schema(&schema, &missing, "$").is_err());
}

/// Contract: the quaternion builders follow Foxglove's convention (components
/// x, y, z, w; translation = child origin in the parent frame, so a child point p is
/// at R·p + t in the parent): `from_rpy(0, 0, π/2)` is (0, 0, sin 45°, cos 45°), and
/// with translation (1, 2, 0) the child origin is at (1, 2, 0) and the child point
/// (1, 0, 0) at (1, 3, 0) in the parent.
#[test]
fn frame_transform_follows_foxglove_convention() {
    let q = Quaternion::from_rpy(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((q.x).abs() < 1e-15 && (q.y).abs() < 1e-15);
    assert!((q.z - s).abs() < 1e-15 && (q.w - s).abs() < 1e-15);
    let tf = FrameTransform::new(0.0, "track", "body", [1.0, 2.0, 0.0], q);
    let nq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        tf.rotation.w,
        tf.rotation.x,
        tf.rotation.y,
        tf.rotation.z,
    ));
    let t = nalgebra::Vector3::new(tf.translation.x, tf.translation.y, tf.translation.z);
    let origin = nq * nalgebra::Vector3::zeros() + t;
    assert!((origin - nalgebra::Vector3::new(1.0, 2.0, 0.0)).norm() < 1e-12);
    let p = nq * nalgebra::Vector3::new(1.0, 0.0, 0.0) + t;
    assert!((p - nalgebra::Vector3::new(1.0, 3.0, 0.0)).norm() < 1e-12);
    // from_isometry keeps the same meaning for a nalgebra pose.
    let iso = nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(1.0, 2.0, 0.0), nq);
    let tf2 = FrameTransform::from_isometry(0.0, "track", "body", &iso);
    assert_eq!(tf2.translation, tf.translation);
    assert!((tf2.rotation.z - s).abs() < 1e-15 && (tf2.rotation.w - s).abs() < 1e-15);
}

/// Contract: a SceneUpdate with a box entity and a polyline, and a Log message,
/// satisfy their embedded schemas (SceneEntity's 14 required fields, LineType and
/// LogLevel enum values); the schemas carry the published titles.
#[test]
fn scene_update_and_log_match_embedded_schemas() {
    let schema = schema_of::<SceneUpdate>();
    assert_eq!(schema["title"], "foxglove.SceneUpdate");
    let entity = &schema["properties"]["entities"]["items"];
    assert_eq!(entity["title"], "foxglove.SceneEntity");
    assert_eq!(entity["required"].as_array().unwrap().len(), 14);
    assert_eq!(
        entity["properties"]["cubes"]["items"]["title"],
        "foxglove.CubePrimitive"
    );
    assert_eq!(
        entity["properties"]["lines"]["items"]["title"],
        "foxglove.LinePrimitive"
    );

    let body = SceneEntity::box_entity(
        0.5,
        "car1.body",
        "car1.body",
        Pose::default(),
        [24.0, 2.9, 3.5],
        Color::rgba(0.2, 0.4, 0.8, 0.9),
    )
    .with_metadata("mass_kg", "54000");
    let obstacle = SceneEntity::new(0.5, "track", "obstacle")
        .with_box(
            Pose::new([30.0, 0.0, 1.0], Quaternion::from_rpy(0.0, 0.0, 0.3)),
            [1.0, 3.0, 2.0],
            Color::rgb(0.8, 0.3, 0.1),
        )
        .with_line(LinePrimitive::strip(
            vec![
                Vector3::new(0.0, 0.7175, 0.0),
                Vector3::new(100.0, 0.7175, 0.0),
            ],
            0.05,
            Color::rgb(0.5, 0.5, 0.5),
        ));
    let update = SceneUpdate {
        deletions: vec![],
        entities: vec![body, obstacle],
    };
    let v = serde_json::to_value(&update).unwrap();
    check_schema(&schema, &v, "$").unwrap();
    assert_eq!(v["entities"][1]["lines"][0]["type"], 0);
    assert_eq!(v["entities"][0]["spheres"], serde_json::json!([]));
    let back: SceneUpdate = serde_json::from_value(v).unwrap();
    assert_eq!(back, update);

    let log_schema = schema_of::<Log>();
    assert_eq!(log_schema["title"], "foxglove.Log");
    let log = Log::new(
        0.731,
        LogLevel::Error,
        "derail.criteria",
        "car1.ws1 derailed (climbing)",
    );
    let lv = serde_json::to_value(&log).unwrap();
    check_schema(&log_schema, &lv, "$").unwrap();
    assert_eq!(lv["level"], 4);
    let mut bad = lv.clone();
    bad["level"] = serde_json::json!(9);
    assert!(check_schema(&log_schema, &bad, "$").is_err());
}

// ------------------------------------------------------------------ reader, recovery

use derail::output::{recover, McapFile, ReadOptions};

/// Contract: our reader reports exactly what was written: topics in declaration
/// order with schema names, message counts, per-topic and file time ranges, the
/// payloads in time order, decimation (every 3rd sample of one topic: ⌈n/3⌉
/// messages, the 1st, 4th, …), and the run summary metadata rebuilt bit-exactly as
/// JSON. Chunks follow the flush rule: a 0.05 s flush period over 0–0.499 s gives
/// flushes at 0.05, 0.10, …, 0.45 s, hence 10 chunks. `recover` of a complete file
/// is a faithful copy (same topics, counts, ranges, metadata).
#[test]
fn round_trip_through_our_reader() {
    let dir = scratch("round-trip");
    let path = dir.join("run.mcap");
    let opts = McapOptions {
        flush_every_s: 0.05,
        flush_every_messages: 0,
        ..McapOptions::default()
    };
    let mut log = McapLog::create(&path, opts).unwrap();
    let tf = log.add_foxglove_channel::<FrameTransforms>("/tf").unwrap();
    let w = log
        .add_json_channel("/wheel/car1.ws1.left", "derail.Wheel", &wheel_schema())
        .unwrap();
    let e = log
        .add_json_channel(
            "/energy",
            "derail.Energy",
            &flat_schema("derail.Energy", &[("kinetic_j", "number")]),
        )
        .unwrap();
    log.set_decimation(e, 3);
    let mut rng = derail::util::rng::Rng::new(7);
    let (mut want_tf, mut want_w, mut want_e) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..500u32 {
        let t = i as f64 * 1e-3;
        let msg = FrameTransforms {
            transforms: vec![FrameTransform::new(
                t,
                "track",
                "car1.body",
                [t * 30.0, 0.0, 1.8],
                Quaternion::from_rpy(0.0, 0.0, rng.uniform() * 1e-3),
            )],
        };
        log.write(tf, t, &msg).unwrap();
        want_tf.push(serde_json::to_value(&msg).unwrap());
        let v = serde_json::json!({"t_s": t, "fz_n": rng.uniform() * 1e5, "dc": (i % 5 != 0).then(|| rng.uniform())});
        log.write(w, t, &v).unwrap();
        want_w.push(v);
        let ev = serde_json::json!({"kinetic_j": 1e7 - i as f64 * 1234.5678});
        if log.write(e, t, &ev).unwrap() {
            want_e.push((i, ev));
        }
    }
    let summary = serde_json::json!({"derailed": true, "mode": "climbing", "derail_time_s": 0.123_456_789_012_345_6, "first_derailed": null, "energy": {"balance_error_rel": 1.234_567e-3}});
    log.write_metadata_json("summary", &summary).unwrap();
    let stats = log.finish().unwrap();
    assert_eq!(stats.chunks, 10);

    let file = McapFile::open(&path).unwrap();
    let names: Vec<&str> = file.topics().iter().map(|t| t.topic.as_str()).collect();
    assert_eq!(names, ["/tf", "/wheel/car1.ws1.left", "/energy"]);
    assert_eq!(
        file.topic("/tf").unwrap().schema_name,
        "foxglove.FrameTransforms"
    );
    assert_eq!(file.topic("/tf").unwrap().message_encoding, "json");
    assert_eq!(file.topic("/tf").unwrap().message_count, 500);
    assert_eq!(file.topic("/energy").unwrap().message_count, 167); // ceil(500 / 3)
    assert_eq!(file.message_count(), 1167);
    assert_eq!(file.time_range_ns(), Some((0, 499_000_000)));
    assert_eq!(
        file.topic("/energy").unwrap().time_range_ns,
        Some((0, 498_000_000))
    );
    assert_eq!(file.stopped_early(), None);

    let got_tf: Vec<Value> = file
        .messages("/tf")
        .unwrap()
        .map(|m| m.unwrap().value)
        .collect();
    assert!(got_tf == want_tf, "/tf payloads differ");
    let got_w: Vec<_> = file
        .messages("/wheel/car1.ws1.left")
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(got_w.len(), 500);
    for (i, (g, want)) in got_w.iter().zip(&want_w).enumerate() {
        assert!(g.value == *want, "wheel message {i} differs");
        assert_eq!(g.log_time_ns, (i as f64 * 1e-3 * 1e9).round() as u64);
        assert_eq!(g.sequence, i as u32);
    }
    let got_e: Vec<_> = file
        .messages("/energy")
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(got_e.len(), want_e.len());
    for (g, (i, want)) in got_e.iter().zip(&want_e) {
        assert_eq!(i % 3, 0);
        assert_eq!(g.log_time_ns, *i as u64 * 1_000_000);
        assert!(g.value == *want);
    }
    // All topics interleaved: non-decreasing time.
    let times: Vec<u64> = file
        .all_messages()
        .unwrap()
        .map(|m| m.unwrap().log_time_ns)
        .collect();
    assert_eq!(times.len(), 1167);
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(file.metadata_json("summary").unwrap(), summary);
    assert_eq!(file.metadata("summary").unwrap()["mode"], "\"climbing\"");
    assert!(file.messages("/nope").is_err());

    // Recovering a complete file copies everything, metadata included.
    let copy = dir.join("copy.mcap");
    let report = recover(&path, &copy).unwrap();
    assert_eq!(report.stopped_early, None);
    assert_eq!(
        (report.messages, report.channels, report.metadata_records),
        (1167, 3, 1)
    );
    let copied = McapFile::open(&copy).unwrap();
    assert_eq!(copied.topics(), file.topics());
    assert_eq!(copied.metadata_json("summary").unwrap(), summary);
}

/// Contract: the same messages give a bit-identical file (single-threaded zstd,
/// no wall-clock times in the file), so identical runs give identical logs.
#[test]
fn same_input_gives_identical_bytes() {
    let dir = scratch("identical");
    let make = |name: &str| {
        let path = dir.join(name);
        let mut log = McapLog::create(&path, McapOptions::default()).unwrap();
        let a = log.add_json_channel("/a", "derail.Noisy", "{}").unwrap();
        let mut rng = derail::util::rng::Rng::new(5);
        for i in 0..3000 {
            let t = i as f64 * 1e-4;
            log.write(a, t, &noisy(&mut rng, t)).unwrap();
        }
        log.write_metadata_json("summary", &serde_json::json!({"ok": true}))
            .unwrap();
        log.finish().unwrap();
        std::fs::read(path).unwrap()
    };
    let (x, y) = (make("x.mcap"), make("y.mcap"));
    assert!(x.len() > 10_000);
    assert!(x == y, "two identical runs wrote different bytes");
}

/// Contract: the writer refuses what would break the file's conventions: a message
/// earlier than the last one on any topic, a negative or NaN time, a topic
/// registered twice; the refused message is not written.
#[test]
fn writer_enforces_time_order() {
    let dir = scratch("time-order");
    let path = dir.join("run.mcap");
    let mut log = McapLog::create(&path, McapOptions::default()).unwrap();
    let a = log
        .add_json_channel("/a", "derail.Wheel", &wheel_schema())
        .unwrap();
    let b = log
        .add_json_channel("/b", "derail.Wheel", &wheel_schema())
        .unwrap();
    assert!(log
        .add_json_channel("/a", "derail.Wheel", &wheel_schema())
        .is_err());
    let v = serde_json::json!({"t_s": 0.0, "fz_n": 1.0, "dc": null});
    log.write(a, 0.002, &v).unwrap();
    log.write(b, 0.002, &v).unwrap(); // same time on another topic: fine
    let err = log.write(b, 0.001, &v).unwrap_err().to_string();
    assert!(err.contains("time order"), "{err}");
    assert!(log.write(a, -1.0, &v).is_err());
    assert!(log.write(a, f64::NAN, &v).is_err());
    log.write(a, 0.003, &v).unwrap();
    log.finish().unwrap();
    assert_eq!(McapFile::open(&path).unwrap().message_count(), 3);
}

/// Contract: a killed writer leaves recoverable data. The bytes on disk at the
/// moment of a kill (a copy of `.partial` taken while the writer is alive, after a
/// flush and with a later chunk half written) do not open as a complete file
/// (clean Input error, exit code 2), open with `allow_truncated` showing exactly the
/// flushed messages, and `recover` turns them into a valid file holding exactly the
/// flushed messages with their payloads. Dropping the writer without `finish`
/// leaves `.partial` (never the final name) with every message recoverable.
#[test]
fn killed_writer_is_recovered() {
    let dir = scratch("killed");
    let path = dir.join("run.mcap");
    let opts = McapOptions {
        flush_every_s: 0.0,
        flush_every_messages: 0,
        ..McapOptions::default()
    };
    let mut log = McapLog::create(&path, opts).unwrap();
    let a = log.add_json_channel("/a", "derail.Noisy", "{}").unwrap();
    let b = log.add_json_channel("/b", "derail.Noisy", "{}").unwrap();
    let mut rng = derail::util::rng::Rng::new(11);
    let mut written = Vec::new();
    let mut step = 0u32;
    let mut write_steps = |log: &mut McapLog, n: u32, written: &mut Vec<Value>| {
        for _ in 0..n {
            let t = step as f64 * 1e-4;
            for ch in [a, b] {
                let v = noisy(&mut rng, t);
                log.write(ch, t, &v).unwrap();
                written.push(v);
            }
            step += 1;
        }
    };
    write_steps(&mut log, 100, &mut written);
    log.flush().unwrap();
    let partial = dir.join("run.mcap.partial");
    let size_at_flush = std::fs::metadata(&partial).unwrap().len();
    write_steps(&mut log, 1500, &mut written); // ~1 MB of JSON, not flushed
    let kill_image = dir.join("killed.mcap");
    std::fs::copy(&partial, &kill_image).unwrap();
    // The kill image really holds a half-written chunk after the flushed one.
    assert!(std::fs::metadata(&kill_image).unwrap().len() > size_at_flush + 64 * 1024);

    let err = McapFile::open(&kill_image).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("ends early"), "{err}");
    let lenient = McapFile::open_with(
        &kill_image,
        &ReadOptions {
            allow_truncated: true,
            ..ReadOptions::default()
        },
    )
    .unwrap();
    assert_eq!(lenient.message_count(), 200);
    assert!(lenient.stopped_early().is_some());
    assert_eq!(lenient.all_messages().unwrap().count(), 200);

    let recovered = dir.join("recovered.mcap");
    let report = recover(&kill_image, &recovered).unwrap();
    assert_eq!(report.messages, 200);
    assert_eq!(report.channels, 2);
    assert!(report.stopped_early.is_some());
    assert_eq!(report.last_time_s, Some(99e-4));
    let file = McapFile::open(&recovered).unwrap();
    assert_eq!(file.topic("/a").unwrap().message_count, 100);
    assert_eq!(file.topic("/b").unwrap().message_count, 100);
    let got: Vec<Value> = file
        .all_messages()
        .unwrap()
        .map(|m| m.unwrap().value)
        .collect();
    assert!(got == written[..200], "recovered payloads differ");
    assert!(!dir.join("recovered.mcap.partial").exists());

    drop(log); // an unfinished run: .partial stays, no file at the final name
    assert!(!path.exists());
    let report = recover(&partial, dir.join("dropped.mcap")).unwrap();
    assert_eq!(report.messages, 3200);
    let got: Vec<Value> = McapFile::open(dir.join("dropped.mcap"))
        .unwrap()
        .all_messages()
        .unwrap()
        .map(|m| m.unwrap().value)
        .collect();
    assert!(got == written, "payloads after drop differ");
}

/// Contract: one corrupted byte inside a chunk's compressed data gives a clean
/// `Error::Input` (exit code 2) naming the file, never a panic; `recover` on the
/// damaged file skips that chunk only and keeps the messages of the chunks
/// before and after it (40 of 60), listing one skipped byte range.
#[test]
fn corrupted_chunk_is_a_clean_error() {
    let dir = scratch("corrupt");
    let path = small_file(&dir, true);
    let mut bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let second = &summary.chunk_indexes[1];
    let at =
        (second.chunk_start_offset + second.chunk_length - second.compressed_size / 2) as usize;
    bytes[at] ^= 0x40;
    let bad = dir.join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let err = McapFile::open(&bad).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    let text = err.to_string();
    assert!(
        text.contains("bad.mcap") && text.contains("corrupt"),
        "{text}"
    );
    let report = recover(&bad, dir.join("salvaged.mcap")).unwrap();
    assert_eq!(report.messages, 40);
    assert_eq!(report.skipped.len(), 1, "{:?}", report.skipped);
    let salvaged = McapFile::open(dir.join("salvaged.mcap")).unwrap();
    assert_eq!(salvaged.message_count(), 40);
    assert_eq!(salvaged.time_range_s(), Some((0.0, 0.059)));
}

/// Contract: flipping any single byte of a small valid file never panics or
/// aborts the reader, and every flip is detected (CRCs cover the data section,
/// the summary and the footer; magic bytes are checked): `open` returns an error
/// for each of them.
#[test]
fn every_single_byte_corruption_is_detected() {
    let dir = scratch("flips");
    let path = small_file(&dir, false);
    let bytes = std::fs::read(&path).unwrap();
    assert!(McapFile::open(&path).is_ok());
    // Flip in place and restore: rewriting whole files is slow on some filesystems.
    let mut file = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    let mut put = |at: usize, byte: u8| {
        use std::io::{Seek, SeekFrom, Write};
        file.seek(SeekFrom::Start(at as u64)).unwrap();
        file.write_all(&[byte]).unwrap();
    };
    let mut undetected = Vec::new();
    for (i, &orig) in bytes.iter().enumerate() {
        put(i, orig ^ 0x5A);
        if McapFile::open(&path).is_ok() {
            undetected.push(i);
        }
        put(i, orig);
    }
    assert!(
        undetected.is_empty(),
        "flips not detected at offsets {undetected:?} of {}",
        bytes.len()
    );
}

/// Contract: the record-length limit is enforced: a file whose chunks are larger
/// than the limit is refused with a clean error instead of being buffered.
#[test]
fn record_length_limit_is_enforced() {
    let dir = scratch("limit");
    let path = small_file(&dir, true);
    assert!(McapFile::open(&path).is_ok());
    let err = McapFile::open_with(
        &path,
        &ReadOptions {
            record_length_limit: 256,
            ..ReadOptions::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("limit"), "{err}");
}

// ------------------------------------------------------------------ allocation

/// Counts allocations made by the current thread (tests run in parallel threads).
struct CountingAlloc;

thread_local! {
    static ALLOCS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

/// Contract: the per-step write path does not allocate per message. Writing 2000
/// steps of a `/tf` message (10 borrowed frame names, reused vector) and 10 flat
/// messages after a warm-up costs fewer than 0.02 allocations per message: only
/// the amortised growth of the mcap crate's per-chunk message index remains
/// (about log2(n) per channel per chunk), no serialisation buffer, no strings.
#[test]
fn write_path_allocates_nothing_per_message() {
    let dir = scratch("alloc");
    let opts = McapOptions {
        flush_every_s: 0.0,
        flush_every_messages: 0,
        ..McapOptions::default()
    };
    let mut log = McapLog::create(dir.join("run.mcap"), opts).unwrap();
    let tf = log.add_foxglove_channel::<FrameTransforms>("/tf").unwrap();
    let names: Vec<String> = (0..10).map(|i| format!("body{i}")).collect();
    let flat: Vec<_> = (0..10)
        .map(|i| {
            log.add_json_channel(&format!("/w{i}"), "derail.Wheel", &wheel_schema())
                .unwrap()
        })
        .collect();
    #[derive(serde::Serialize)]
    struct W {
        t_s: f64,
        fz_n: f64,
        dc: Option<f64>,
    }
    let mut msg = FrameTransforms::default();
    let mut step = |log: &mut McapLog, k: u32| {
        let t = k as f64 * 1e-4;
        msg.transforms.clear();
        for (i, n) in names.iter().enumerate() {
            msg.transforms.push(FrameTransform::new(
                t,
                "track",
                n.as_str(),
                [t, i as f64, 1.0],
                Quaternion::from_rpy(0.0, 0.0, t),
            ));
        }
        log.write(tf, t, &msg).unwrap();
        for (i, &ch) in flat.iter().enumerate() {
            log.write(
                ch,
                t,
                &W {
                    t_s: t,
                    fz_n: 1e5 * t,
                    dc: Some(i as f64 * t),
                },
            )
            .unwrap();
        }
    };
    for k in 0..200 {
        step(&mut log, k);
    }
    let before = ALLOCS.with(|c| c.get());
    for k in 200..2200 {
        step(&mut log, k);
    }
    let allocs = ALLOCS.with(|c| c.get()) - before;
    let messages = 2000.0 * 11.0;
    eprintln!("write path: {allocs} allocations for {messages} messages");
    assert!(
        (allocs as f64) / messages < 0.02,
        "{allocs} allocations for {messages} messages"
    );
    log.finish().unwrap();
}

// ------------------------------------------------------------------ CSV export

/// Contract: a topic exports to one CSV row per message: `time_s` then one column
/// per JSON leaf (nested with `.`, arrays by index, object keys sorted);
/// numbers parse back to exactly the logged f64; `null` is an empty cell; a string
/// with a comma or quote is RFC 4180-quoted; a message with a new field adds a
/// column (the union), empty in the rows before; an unknown topic is an error.
#[test]
fn csv_export_round_trips_values() {
    use derail::output::csv::{csv_file_name, export_all, export_topic};
    let dir = scratch("csv");
    let path = dir.join("run.mcap");
    let mut log = McapLog::create(&path, McapOptions::default()).unwrap();
    let w = log
        .add_json_channel("/wheel/car1.ws1.left", "derail.Wheel", &wheel_schema())
        .unwrap();
    let tf = log.add_foxglove_channel::<FrameTransforms>("/tf").unwrap();
    let bad = log.add_json_channel("/bad", "derail.X", "{}").unwrap();
    let mut rng = derail::util::rng::Rng::new(9);
    let mut want = Vec::new();
    for i in 0..50 {
        let t = i as f64 * 1e-3;
        let (fz, dc) = (rng.uniform() * 1e5, (i % 4 != 0).then(|| rng.uniform()));
        log.write(
            w,
            t,
            &serde_json::json!({"t_s": t, "fz_n": fz, "dc": dc, "note": "a, \"b\""}),
        )
        .unwrap();
        want.push((t, fz, dc));
        let m = FrameTransforms {
            transforms: vec![FrameTransform::new(
                t,
                "track",
                "car1.body",
                [t, 0.0, 1.0],
                Quaternion::default(),
            )],
        };
        log.write(tf, t, &m).unwrap();
        let v = if i == 0 {
            serde_json::json!({"x": 1})
        } else {
            serde_json::json!({"x": 1, "y": 2})
        };
        log.write(bad, t, &v).unwrap();
    }
    log.finish().unwrap();
    let file = McapFile::open(&path).unwrap();

    assert_eq!(
        csv_file_name("/wheel/car1.ws1.left"),
        "wheel_car1.ws1.left.csv"
    );
    let csv_path = dir.join("w.csv");
    assert_eq!(
        export_topic(&file, "/wheel/car1.ws1.left", &csv_path).unwrap(),
        50
    );
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time_s,dc,fz_n,note,t_s");
    for (line, (t, fz, dc)) in lines.zip(&want) {
        let cells = split_csv(line);
        assert_eq!(cells.len(), 5);
        // time_s is the log time: t rounded to the nanosecond.
        assert_eq!(cells[0].parse::<f64>().unwrap(), (t * 1e9).round() / 1e9);
        match dc {
            Some(d) => assert_eq!(cells[1].parse::<f64>().unwrap().to_bits(), d.to_bits()),
            None => assert_eq!(cells[1], ""),
        }
        assert_eq!(cells[2].parse::<f64>().unwrap().to_bits(), fz.to_bits());
        assert_eq!(cells[3], "a, \"b\"");
        assert_eq!(cells[4].parse::<f64>().unwrap().to_bits(), t.to_bits());
    }
    assert!(text.contains(",\"a, \"\"b\"\"\","), "quoting per RFC 4180");
    // A topic whose later messages have a field the first lacks: the columns
    // are the union, the first row's `y` empty.
    assert_eq!(
        export_topic(&file, "/bad", dir.join("bad.csv")).unwrap(),
        50
    );
    let grows = std::fs::read_to_string(dir.join("bad.csv")).unwrap();
    let mut g = grows.lines();
    assert_eq!(g.next(), Some("time_s,x,y"));
    assert_eq!(g.next(), Some("0,1,"));
    assert_eq!(g.next(), Some("0.001,1,2"));
    assert!(!dir.join("bad.csv.partial").exists());
    assert!(export_topic(&file, "/none", dir.join("none.csv")).is_err());

    let out = dir.join("all");
    assert_eq!(export_all(&file, &out).unwrap().len(), 3);
    let tf_csv = std::fs::read_to_string(out.join("tf.csv")).unwrap();
    assert!(tf_csv.starts_with(
        "time_s,transforms.0.child_frame_id,transforms.0.parent_frame_id,transforms.0.rotation.w,"
    ));
    assert_eq!(tf_csv.lines().count(), 51);
}
