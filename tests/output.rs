//! Integration tests of the MCAP output layer (`derail::output`): writer, reader,
//! recovery, Foxglove types.

use std::collections::BTreeMap;
use std::path::PathBuf;

use derail::output::{flat_schema, McapLog, McapOptions};

/// A fresh scratch directory per test (under the target dir, removed first).
fn scratch(name: &str) -> PathBuf {
    let base = std::env::var_os("CARGO_TARGET_TMPDIR")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let dir = base.join(format!("derail-output-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn wheel_schema() -> String {
    flat_schema(
        "derail.Wheel",
        &[("t_s", "number"), ("fz_n", "number"), ("dc", "number|null")],
    )
}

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

/// A small JSON-schema checker for the subset Foxglove's schemas use: `type`
/// (object, array, number, integer, boolean, string), `properties`, `required`,
/// `items`, `oneOf` of `const`s, `minimum`/`maximum`. Returns the first violation.
fn check_schema(schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    if let Some(t) = schema.get("type").and_then(Value::as_str) {
        let ok = match t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "number" => v.is_number(),
            "integer" => v.is_u64() || v.is_i64(),
            "boolean" => v.is_boolean(),
            "string" => v.is_string(),
            other => return Err(format!("{at}: checker does not know type {other}")),
        };
        if !ok {
            return Err(format!("{at}: expected {t}, got {v}"));
        }
    }
    if let Some(one_of) = schema.get("oneOf").and_then(Value::as_array) {
        if !one_of.iter().any(|alt| alt.get("const") == Some(v)) {
            return Err(format!("{at}: {v} is none of the enum values"));
        }
    }
    if let Some(min) = schema.get("minimum").and_then(Value::as_f64) {
        if v.as_f64().is_some_and(|x| x < min) {
            return Err(format!("{at}: {v} below minimum {min}"));
        }
    }
    if let Some(max) = schema.get("maximum").and_then(Value::as_f64) {
        if v.as_f64().is_some_and(|x| x > max) {
            return Err(format!("{at}: {v} above maximum {max}"));
        }
    }
    if let Some(req) = schema.get("required").and_then(Value::as_array) {
        for k in req {
            let k = k.as_str().unwrap();
            if v.get(k).is_none() {
                return Err(format!("{at}: required field `{k}` missing"));
            }
        }
    }
    if let (Some(props), Some(obj)) = (
        schema.get("properties").and_then(Value::as_object),
        v.as_object(),
    ) {
        for (k, val) in obj {
            let sub = props
                .get(k)
                .ok_or_else(|| format!("{at}: field `{k}` not in schema"))?;
            check_schema(sub, val, &format!("{at}.{k}"))?;
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, val) in arr.iter().enumerate() {
            check_schema(items, val, &format!("{at}[{i}]"))?;
        }
    }
    Ok(())
}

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
