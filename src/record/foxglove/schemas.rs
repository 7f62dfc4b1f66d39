//! The official Foxglove JSON Schemas vendored in `schemas/foxglove/` (MIT, Foxglove's SDK;
//! `schemas/foxglove/README.md` names the commit), compiled in and written, minified, as the
//! schema data of the Foxglove topics.

use super::topics;

/// One Foxglove topic: its name, the schema name (the file's `title`, which is what
/// Foxglove recognises), the vendored file's name and its text.
#[derive(Debug, Clone, Copy)]
pub struct FoxgloveSchema {
    pub topic: &'static str,
    pub name: &'static str,
    pub file: &'static str,
    pub text: &'static str,
}

/// Every Foxglove topic of a recording, in channel order.
pub const SCHEMAS: [FoxgloveSchema; 4] = [
    FoxgloveSchema {
        topic: topics::SCENE,
        name: "foxglove.SceneUpdate",
        file: "SceneUpdate.json",
        text: include_str!("../../../schemas/foxglove/SceneUpdate.json"),
    },
    FoxgloveSchema {
        topic: topics::TF,
        name: "foxglove.FrameTransforms",
        file: "FrameTransforms.json",
        text: include_str!("../../../schemas/foxglove/FrameTransforms.json"),
    },
    FoxgloveSchema {
        topic: topics::PATH,
        name: "foxglove.PosesInFrame",
        file: "PosesInFrame.json",
        text: include_str!("../../../schemas/foxglove/PosesInFrame.json"),
    },
    FoxgloveSchema {
        topic: topics::LOG,
        name: "foxglove.Log",
        file: "Log.json",
        text: include_str!("../../../schemas/foxglove/Log.json"),
    },
];

/// The schema data of each entry of [`SCHEMAS`]: the file without its descriptions
/// ([`crate::record::writer::without_descriptions`]), minified (computed once).
pub fn schema_data() -> &'static [Vec<u8>; 4] {
    static DATA: std::sync::OnceLock<[Vec<u8>; 4]> = std::sync::OnceLock::new();
    DATA.get_or_init(|| {
        SCHEMAS.map(|s| {
            let full: serde_json::Value =
                serde_json::from_str(s.text).expect("a vendored schema is JSON (a unit test)");
            let text = serde_json::to_string(&super::super::writer::without_descriptions(&full))
                .expect("a JSON value serialises");
            minify(&text)
        })
    })
}

/// JSON text without the whitespace between tokens (strings, escapes included, untouched):
/// the same JSON, in the same key order, in a third of the bytes.
pub fn minify(json: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(json.len());
    let (mut in_string, mut escaped) = (false, false);
    for &b in json.as_bytes() {
        if in_string {
            out.push(b);
            if escaped {
                escaped = false;
            } else if b == b'\\' {
                escaped = true;
            } else if b == b'"' {
                in_string = false;
            }
        } else if !b.is_ascii_whitespace() {
            in_string = b == b'"';
            out.push(b);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minifying_keeps_the_json_and_its_strings() {
        let text = "{\n  \"a b\": [1, 2],\n  \"c\": \"x \\\" y\"\n}\n";
        assert_eq!(minify(text), br#"{"a b":[1,2],"c":"x \" y"}"#.to_vec());
        for (s, data) in SCHEMAS.iter().zip(schema_data()) {
            let a: serde_json::Value = serde_json::from_str(s.text).unwrap();
            let b: serde_json::Value = serde_json::from_slice(data).unwrap();
            assert_eq!(
                crate::record::writer::without_descriptions(&a),
                b,
                "{}",
                s.file
            );
            assert_eq!(a["title"], s.name, "{}", s.file);
            assert!(data.len() < s.text.len(), "{}", s.file);
        }
    }
}
