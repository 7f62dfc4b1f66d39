//! A recording embeds each topic's JSON Schema without its `description` annotations (the
//! MCAP summary keeps an uncompressed copy of every schema): every embedded schema is its full
//! committed file (`schemas/`, `schemas/foxglove/`) with the descriptions taken out, nothing
//! else, and the recording still validates against the full files.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;

use navrec::control::Approach;
use serde_json::Value;

/// The committed full schema of a topic.
fn full_schema(topic: &str, name: &str) -> Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    let path = if topic.starts_with("/foxglove/") {
        root.join("foxglove")
            .join(format!("{}.json", name.trim_start_matches("foxglove.")))
    } else {
        root.join(format!(
            "{}.schema.json",
            topic.trim_start_matches('/').replace('/', ".")
        ))
    };
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn has_description(v: &Value, names: bool) -> bool {
    match v {
        Value::Object(m) => m.iter().any(|(k, x)| {
            (!names && k == "description" && x.is_string())
                || has_description(
                    x,
                    !names && matches!(k.as_str(), "properties" | "$defs" | "definitions"),
                )
        }),
        Value::Array(a) => a.iter().any(|x| has_description(x, false)),
        _ => false,
    }
}

#[test]
fn every_embedded_schema_is_its_full_file_without_the_descriptions() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    common::record(&common::setup(Approach::Flc, 8, 1_000_000), &path);
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::read::Summary::read(&bytes)
        .unwrap()
        .expect("a summary");
    let mut seen = BTreeMap::new();
    let (mut embedded_bytes, mut full_bytes) = (0, 0);
    for ch in summary.channels.values() {
        let schema = ch.schema.as_ref().expect("every channel has a schema");
        let embedded: Value = serde_json::from_slice(&schema.data).unwrap();
        let full = full_schema(&ch.topic, &schema.name);
        assert!(
            has_description(&full, false),
            "{}: the full file has descriptions",
            ch.topic
        );
        assert!(
            !has_description(&embedded, false),
            "{}: a description is embedded",
            ch.topic
        );
        assert_eq!(
            embedded,
            navrec::record::without_descriptions(&full),
            "{}",
            ch.topic
        );
        embedded_bytes += schema.data.len();
        full_bytes += serde_json::to_vec(&full).unwrap().len();
        seen.insert(ch.topic.clone(), schema.name.clone());
    }
    assert_eq!(seen.len(), 11, "{seen:?}");
    assert!(
        embedded_bytes * 10 < full_bytes * 6,
        "embedded {embedded_bytes} bytes of schema against {full_bytes}"
    );
}

#[test]
fn a_field_called_description_is_not_an_annotation() {
    let schema = serde_json::json!({
        "description": "a message",
        "type": "object",
        "properties": {
            "description": { "type": "string", "description": "the field's text" },
            "x": { "type": "number", "description": "a number" }
        },
        "$defs": { "description": { "type": "integer" } }
    });
    let want = serde_json::json!({
        "type": "object",
        "properties": { "description": { "type": "string" }, "x": { "type": "number" } },
        "$defs": { "description": { "type": "integer" } }
    });
    assert_eq!(navrec::record::without_descriptions(&schema), want);
}
