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
