//! The manual FLC's acceleration rule table as data (docs/MODEL.md, The manual FLC). The
//! paper's table was lost in extraction; the principle it states is kept by every preset but
//! `max`: "when it finds the most critical obstacle at a distance very far (VF) irrespective
//! of the angular position of the obstacle, it will try to move faster ... with maximum
//! acceleration", "when the most critical obstacle is seen to move towards the robot from a
//! distance very near (VN), the robot will again try to move faster but with greater
//! deviation", and its rule 1 is "IF distance is VN AND angle is LT, THEN deviation is AH,
//! acceleration is H" (section 3.2).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Distance terms, the table's rows.
pub const RULE_ROWS: [&str; 4] = ["VN", "NR", "FR", "VF"];
/// Acceleration terms, the table's entries (indices 0-3).
pub const RULE_TERMS: [&str; 4] = ["VL", "L", "H", "VH"];

/// The consequent acceleration term of each of the 20 rules: rows distance VN NR FR VF,
/// columns angle LT AL AH AR RT, as indices into [`RULE_TERMS`]. Recorded as an object of
/// four rows, e.g. `{"VN": "H H H H H", ...}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(
    try_from = "BTreeMap<String, String>",
    into = "BTreeMap<String, String>"
)]
pub struct AccelRules(pub [[usize; 5]; 4]);

/// The named tables of `--accel-rules`.
pub const ACCEL_PRESETS: [(&str, AccelRules, &str); 4] = [
    (
        "ours",
        AccelRules::OURS,
        "the default: slower where an obstacle near or far lies ahead",
    ),
    (
        "max",
        AccelRules([[3; 5]; 4]),
        "every consequent VH: the planners always ask for a_max",
    ),
    (
        "deviation",
        AccelRules([
            [2, 3, 3, 3, 2], // VN: H VH VH VH H
            [2, 3, 3, 3, 2], // NR: H VH VH VH H
            [2, 2, 3, 2, 2], // FR: H H VH H H
            [3, 3, 3, 3, 3], // VF: VH VH VH VH VH
        ]),
        "faster the greater the rule's deviation (Table 1), VF at a_max",
    ),
    (
        "cautious",
        AccelRules([
            [2, 2, 3, 2, 2], // VN: H H VH H H
            [1, 1, 0, 1, 1], // NR: L L VL L L
            [2, 1, 0, 1, 2], // FR: H L VL L H
            [3, 3, 3, 3, 3], // VF: VH VH VH VH VH
        ]),
        "VN faster with the deviation, slow at NR and FR, VF at a_max",
    ),
];

impl AccelRules {
    /// The default table (our choice, docs/MODEL.md): H at VN, slower the more nearly an
    /// obstacle at NR or FR lies ahead, VH at VF.
    pub const OURS: AccelRules = AccelRules([
        [2, 2, 2, 2, 2], // VN: H H H H H
        [2, 1, 0, 1, 2], // NR: H L VL L H
        [3, 2, 1, 2, 3], // FR: VH H L H VH
        [3, 3, 3, 3, 3], // VF: VH VH VH VH VH
    ]);

    /// Whether this is the default table (which a recording leaves out).
    pub fn is_ours(&self) -> bool {
        *self == Self::OURS
    }

    /// The preset of this name.
    pub fn preset(name: &str) -> Option<AccelRules> {
        ACCEL_PRESETS
            .iter()
            .find(|(n, ..)| *n == name)
            .map(|(_, r, _)| *r)
    }

    /// The preset's name, if the table is one.
    pub fn preset_name(&self) -> Option<&'static str> {
        ACCEL_PRESETS
            .iter()
            .find(|(_, r, _)| r == self)
            .map(|(n, ..)| *n)
    }

    /// The consequent term of the rule (distance term `d`, angle term `a`).
    #[inline]
    pub fn term(&self, d: usize, a: usize) -> usize {
        self.0[d][a]
    }

    /// A row as its five term names separated by spaces.
    pub fn row_text(&self, d: usize) -> String {
        self.0[d]
            .iter()
            .map(|&t| RULE_TERMS[t])
            .collect::<Vec<_>>()
            .join(" ")
    }
}

impl Default for AccelRules {
    fn default() -> Self {
        Self::OURS
    }
}

impl From<AccelRules> for BTreeMap<String, String> {
    fn from(r: AccelRules) -> Self {
        RULE_ROWS
            .iter()
            .enumerate()
            .map(|(d, row)| (row.to_string(), r.row_text(d)))
            .collect()
    }
}

impl TryFrom<BTreeMap<String, String>> for AccelRules {
    type Error = String;

    /// Four rows VN NR FR VF, each five of VL L H VH separated by spaces.
    fn try_from(m: BTreeMap<String, String>) -> Result<Self, String> {
        if let Some(k) = m.keys().find(|k| !RULE_ROWS.contains(&k.as_str())) {
            return Err(format!(
                "acceleration rules: unknown row '{k}' (the rows are VN NR FR VF)"
            ));
        }
        let mut table = [[0; 5]; 4];
        for (d, row) in RULE_ROWS.iter().enumerate() {
            let text = m
                .get(*row)
                .ok_or_else(|| format!("acceleration rules: row {row} is missing"))?;
            let terms: Vec<&str> = text.split_whitespace().collect();
            if terms.len() != 5 {
                return Err(format!(
                    "acceleration rules: row {row} has {} terms, not 5 (angle LT AL AH AR RT)",
                    terms.len()
                ));
            }
            for (a, t) in terms.iter().enumerate() {
                table[d][a] = RULE_TERMS.iter().position(|x| x == t).ok_or_else(|| {
                    format!("acceleration rules: '{t}' in row {row} is not one of VL L H VH")
                })?;
            }
        }
        Ok(AccelRules(table))
    }
}

impl JsonSchema for AccelRules {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "AccelRules".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let row = serde_json::json!({
            "type": "string",
            "pattern": "^\\s*(VL|L|H|VH)(\\s+(VL|L|H|VH)){4}\\s*$",
        });
        schemars::json_schema!({
            "description": "The acceleration consequent of each rule: rows distance VN NR FR VF, each five terms (VL L H VH) for angle LT AL AH AR RT.",
            "type": "object",
            "properties": { "VN": row, "NR": row, "FR": row, "VF": row },
            "required": ["VN", "NR", "FR", "VF"],
            "additionalProperties": false,
        })
    }
}

/// `--accel-rules`: a preset's name, or a JSON file of the four rows.
pub fn parse_accel_rules(arg: &str) -> Result<AccelRules, String> {
    if let Some(r) = AccelRules::preset(arg) {
        return Ok(r);
    }
    let names: Vec<&str> = ACCEL_PRESETS.iter().map(|(n, ..)| *n).collect();
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(format!(
            "'{arg}' is neither a preset ({}) nor an existing file",
            names.join(", ")
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {arg}: {e}"))?;
    serde_json::from_str(&text).map_err(|e| format!("{arg}: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_but_max_keeps_the_papers_stated_principle() {
        for (name, r, _) in ACCEL_PRESETS {
            assert_eq!(r.0[3], [3; 5], "{name}: VF is VH");
            if name != "max" {
                assert_eq!(r.term(0, 0), 2, "{name}: rule 1 VN & LT -> H");
            }
        }
    }

    #[test]
    fn a_table_round_trips_through_its_recorded_form() {
        for (name, r, _) in ACCEL_PRESETS {
            let j = serde_json::to_string(&r).unwrap();
            let back: AccelRules = serde_json::from_str(&j).unwrap();
            assert_eq!(back, r, "{name}: {j}");
            assert_eq!(back.preset_name(), Some(name));
        }
        let j = serde_json::to_value(AccelRules::OURS).unwrap();
        assert_eq!(j["NR"], "H L VL L H");
        assert_eq!(j["FR"], "VH H L H VH");
    }

    #[test]
    fn malformed_tables_are_refused_with_the_row_named() {
        let bad = [
            (
                r#"{"VN":"H H H H","NR":"H H H H H","FR":"H H H H H","VF":"H H H H H"}"#,
                "row VN has 4 terms",
            ),
            (
                r#"{"VN":"H H H H X","NR":"H H H H H","FR":"H H H H H","VF":"H H H H H"}"#,
                "'X' in row VN",
            ),
            (
                r#"{"NR":"H H H H H","FR":"H H H H H","VF":"H H H H H"}"#,
                "row VN is missing",
            ),
            (
                r#"{"VN":"H H H H H","NR":"H H H H H","FR":"H H H H H","VF":"H H H H H","XX":"H"}"#,
                "unknown row 'XX'",
            ),
        ];
        for (text, want) in bad {
            let e = serde_json::from_str::<AccelRules>(text)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
        let e = parse_accel_rules("no-such-preset").unwrap_err();
        assert!(
            e.contains("neither a preset (ours, max, deviation, cautious)"),
            "{e}"
        );
    }

    #[test]
    fn accel_rules_are_a_preset_or_a_file_of_four_rows() {
        assert_eq!(parse_accel_rules("max").unwrap(), AccelRules([[3; 5]; 4]));
        assert_eq!(parse_accel_rules("ours").unwrap(), AccelRules::default());
        assert!(AccelRules::default().is_ours());
        assert!(!AccelRules::preset("cautious").unwrap().is_ours());
        assert_eq!(AccelRules::preset("fastest"), None);
        // A table of the user's own is no preset.
        let mut own = AccelRules::OURS;
        own.0[1][2] = 3;
        assert_eq!(own.preset_name(), None);
        assert_eq!(own.row_text(1), "H L VH L H");
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("rules.json");
        std::fs::write(&file, serde_json::to_string(&own).unwrap()).unwrap();
        let arg = file.to_str().unwrap();
        assert_eq!(parse_accel_rules(arg).unwrap(), own);
        std::fs::write(&file, r#"{"VN":"H H H H H"}"#).unwrap();
        let e = parse_accel_rules(arg).unwrap_err();
        assert!(
            e.starts_with(&format!("{arg}: ")) && e.contains("row NR is missing"),
            "{e}"
        );
        // A folder exists but cannot be read as a file.
        let e = parse_accel_rules(dir.path().to_str().unwrap()).unwrap_err();
        assert!(e.starts_with("cannot read "), "{e}");
        // The schema names the four rows, each five terms.
        let schema = serde_json::to_value(schemars::schema_for!(AccelRules)).unwrap();
        assert_eq!(
            schema["required"],
            serde_json::json!(["VN", "NR", "FR", "VF"])
        );
        let pattern =
            regex::Regex::new(schema["properties"]["NR"]["pattern"].as_str().unwrap()).unwrap();
        assert!(pattern.is_match("H L VL L H"));
        assert!(!pattern.is_match("H L VL L"));
    }
}
