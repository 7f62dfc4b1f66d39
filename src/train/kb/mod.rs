//! The knowledge-base file (versioned JSON, schema `schemas/kb.schema.json`): the tuned
//! memberships, the rule base (Mamdani) or the consequents (Takagi-Sugeno), the genome, the
//! seed, the training parameters and the fitness reached; loading with validation and the
//! conversion into a ready-to-run planner.

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

mod controller;
pub mod shipped;

use super::anfis_genome;
use super::ga::Genome;
use super::{TrainingParams, TrainingSummary};
use crate::control::flc::{
    ACCEL_TERMS, ANGLE_TERMS, DEVIATION_TABLE, DEVIATION_TERMS, DISTANCE_TERMS,
};
use crate::control::{Approach, Controller, ManualFlc};
use crate::fuzzy::anfis::Linear;

/// The `format` field of every knowledge base.
pub const KB_FORMAT: &str = "navrec-kb";
/// Version of the knowledge-base format this navrec reads and writes.
pub const KB_VERSION: u32 = 2;

/// A trained knowledge base.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KnowledgeBase {
    /// Always `navrec-kb`.
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// Identifier, e.g. `ga-anfis-n16-s1`.
    pub id: String,
    /// Approach: `nn-flc`, `ga-flc` or `ga-anfis`.
    pub approach: Approach,
    /// Number of obstacles N of the training scenarios.
    pub case: usize,
    /// navrec version that trained it.
    pub navrec_version: String,
    /// The half base-widths of the membership functions.
    pub memberships: Memberships,
    pub planner: PlannerKb,
    /// The GA string as '0'/'1' characters (null for back-propagation).
    pub genome: Option<String>,
    /// Training seed.
    pub seed: u64,
    pub training: TrainingParams,
    pub result: TrainingSummary,
}

/// Half base-widths; the peaks follow from them (docs/MODEL.md, The manual FLC; docs/TRAINING.md): distance peaks 0.1 + i V1 m,
/// angle peaks (j - 2) V2 deg, deviation centres (m - 2) W1 deg, acceleration centres
/// 0.005 + m W2 m/s^2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Memberships {
    /// V1, m (nominal 0.7).
    pub distance_width_m: f64,
    /// V2, deg (nominal 35).
    pub angle_width_deg: f64,
    /// W1, deg (nominal 40; null for the ANFIS, whose outputs are linear).
    pub deviation_width_deg: Option<f64>,
    /// W2, m/s^2 (nominal 0.015; null for the ANFIS).
    pub accel_width_mps2: Option<f64>,
    /// Anchoring of the acceleration terms (null for the ANFIS; missing in knowledge bases
    /// of version 1, which were anchored at the bottom).
    #[serde(default)]
    pub accel_anchor: Option<crate::control::AccelAnchor>,
}

/// The rule base.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PlannerKb {
    /// Mamdani rules over Table 1 and the acceleration table; each is present or not.
    Mamdani { rules: Vec<MamdaniRuleKb> },
    /// First-order Takagi-Sugeno rules y = a distance_m + b angle_deg + c per output.
    TakagiSugeno { rules: Vec<TskRuleKb> },
}

/// One Mamdani rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MamdaniRuleKb {
    /// Index distance * 5 + angle (0-19).
    pub rule: usize,
    /// e.g. `VN&LT->AH,H`.
    pub label: String,
    pub present: bool,
}

/// One linear consequent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinearKb {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

/// One Takagi-Sugeno rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TskRuleKb {
    /// Index distance * 5 + angle (0-19).
    pub rule: usize,
    /// e.g. `VN&LT`.
    pub label: String,
    /// Deviation consequent, deg.
    pub deviation: LinearKb,
    /// Acceleration consequent, m/s^2.
    pub acceleration: LinearKb,
}

/// Why a knowledge base cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum KbError {
    #[error("cannot read knowledge base {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a valid knowledge-base JSON file: {source}")]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{path}: format '{found}' is not a navrec knowledge base (expected '{KB_FORMAT}')")]
    Format { path: PathBuf, found: String },
    #[error("{path}: knowledge-base version {found} is not supported (this navrec reads versions 1 to {KB_VERSION})")]
    Version { path: PathBuf, found: u32 },
    #[error("{path}: knowledge base is for approach '{found}', not {expected}")]
    WrongApproach {
        path: PathBuf,
        found: Approach,
        expected: Approach,
    },
    #[error("{path}: {field} is not a finite number")]
    NonFinite { path: PathBuf, field: String },
    #[error("{path}: {field} = {value} is outside its range [{lo}, {hi}]")]
    OutOfRange {
        path: PathBuf,
        field: String,
        value: f64,
        lo: f64,
        hi: f64,
    },
    #[error("{path}: {detail}")]
    Invalid { path: PathBuf, detail: String },
    #[error(
        "no knowledge base for {approach} with N = {n} is shipped ({path} is not in the binary; N = 4, 8, 12 and 16 are): train one with `navrec train --approach {approach} --obstacles {n}` and pass --kb FILE"
    )]
    NotShipped {
        approach: Approach,
        n: usize,
        path: PathBuf,
    },
}

/// The label of Mamdani rule `r` under the acceleration rule table `accel`.
pub fn mamdani_label(r: usize, accel: &crate::params::AccelRules) -> String {
    let (d, a) = (r / 5, r % 5);
    format!(
        "{}&{}->{},{}",
        DISTANCE_TERMS[d],
        ANGLE_TERMS[a],
        DEVIATION_TERMS[DEVIATION_TABLE[d][a]],
        ACCEL_TERMS[accel.term(d, a)]
    )
}

/// The label of ANFIS rule `r`.
pub fn tsk_label(r: usize) -> String {
    format!("{}&{}", DISTANCE_TERMS[r / 5], ANGLE_TERMS[r % 5])
}

impl KnowledgeBase {
    /// The Mamdani knowledge base of `flc` (Approaches 3 and 4).
    #[allow(clippy::too_many_arguments)]
    pub fn mamdani(
        approach: Approach,
        case: usize,
        id: String,
        flc: &ManualFlc,
        genome: Option<&Genome>,
        seed: u64,
        training: TrainingParams,
        result: TrainingSummary,
    ) -> Self {
        let p = flc.params;
        Self {
            format: KB_FORMAT.into(),
            version: KB_VERSION,
            id,
            approach,
            case,
            navrec_version: env!("CARGO_PKG_VERSION").into(),
            memberships: Memberships {
                distance_width_m: p.v1_distance_m,
                angle_width_deg: p.v2_angle_deg,
                deviation_width_deg: Some(p.w1_deviation_deg),
                accel_width_mps2: Some(p.w2_accel_mps2),
                accel_anchor: Some(p.accel_anchor),
            },
            planner: PlannerKb::Mamdani {
                rules: (0..20)
                    .map(|r| MamdaniRuleKb {
                        rule: r,
                        label: mamdani_label(r, &p.accel_rules),
                        present: flc.present[r],
                    })
                    .collect(),
            },
            genome: genome.map(|g| g.to_string()),
            seed,
            training,
            result,
        }
    }

    /// The Takagi-Sugeno knowledge base (Approach 5) of decoded parameters (V1 m, V2 deg, consequents),
    /// with the string they came from if any (none: the reference optimiser's real values).
    pub fn takagi_sugeno(
        case: usize,
        id: String,
        (v1, v2, cons): (f64, f64, [[Linear; 2]; anfis_genome::RULES]),
        genome: Option<&Genome>,
        seed: u64,
        training: TrainingParams,
        result: TrainingSummary,
    ) -> Self {
        let lin = |l: Linear| LinearKb {
            a: l.a,
            b: l.b,
            c: l.c,
        };
        Self {
            format: KB_FORMAT.into(),
            version: KB_VERSION,
            id,
            approach: Approach::GaAnfis,
            case,
            navrec_version: env!("CARGO_PKG_VERSION").into(),
            memberships: Memberships {
                distance_width_m: v1,
                angle_width_deg: v2,
                deviation_width_deg: None,
                accel_width_mps2: None,
                accel_anchor: None,
            },
            planner: PlannerKb::TakagiSugeno {
                rules: (0..20)
                    .map(|r| TskRuleKb {
                        rule: r,
                        label: tsk_label(r),
                        deviation: lin(cons[r][0]),
                        acceleration: lin(cons[r][1]),
                    })
                    .collect(),
            },
            genome: genome.map(|g| g.to_string()),
            seed,
            training,
            result,
        }
    }

    /// The file's JSON text.
    pub fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self).map(|s| s + "\n")
    }
}

/// A loaded and validated knowledge base.
pub struct Loaded {
    pub kb: KnowledgeBase,
    pub controller: Controller,
    /// SHA-256 of the file, hex.
    pub digest: String,
    pub path: PathBuf,
}

/// SHA-256 of bytes, lowercase hex.
pub fn digest(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Reads and validates a knowledge-base file for `approach`.
pub fn load(path: &Path, approach: Approach) -> Result<Loaded, KbError> {
    let bytes = std::fs::read(path).map_err(|source| KbError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    load_bytes(&bytes, path, approach)
}

/// Loads the knowledge base `approach` uses at N = `n` by default: the shipped one, compiled
/// into the binary ([`shipped`]).
pub fn load_shipped(approach: Approach, n: usize) -> Result<Loaded, KbError> {
    let s = shipped::default_for(approach, n).ok_or_else(|| KbError::NotShipped {
        approach,
        n,
        path: shipped_path(approach, n),
    })?;
    load_bytes(s.json, &s.json_path(), approach)
}

/// Parses and checks a knowledge base's bytes; `path` names it.
fn load_bytes(bytes: &[u8], path: &Path, approach: Approach) -> Result<Loaded, KbError> {
    let kb: KnowledgeBase = serde_json::from_slice(bytes).map_err(|source| KbError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    let controller = kb.controller(approach, path)?;
    Ok(Loaded {
        kb,
        controller,
        digest: digest(bytes),
        path: path.to_path_buf(),
    })
}

/// Relative path of the shipped knowledge base of an approach and case.
pub fn shipped_path(approach: Approach, n: usize) -> PathBuf {
    PathBuf::from("recordings")
        .join("kb")
        .join(file_name(approach, n))
}

/// The file name of `approach`'s knowledge base for N = `n` in a folder of them:
/// `<approach>-n<N>.json`.
pub fn file_name(approach: Approach, n: usize) -> String {
    format!("{}-n{n}.json", approach.name())
}
