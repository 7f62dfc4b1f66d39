//! `cargo run` and `cargo test` must build the dependencies with one feature set, or a fresh
//! clone compiles the Rerun SDK twice. Cargo.toml switches on, in the normal
//! dependencies, the features the test-only dependencies would add; this test compares the
//! two resolved feature sets package by package (`cargo tree` with and without dev edges).

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

fn features(edges: &str) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "tree",
            "--offline",
            "--prefix",
            "none",
            "-e",
            edges,
            "-f",
            "{p}|{f}",
        ])
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let line = line.trim().trim_end_matches(" (*)");
        let Some((pkg, f)) = line.split_once('|') else {
            continue;
        };
        let pkg = pkg.replace(" (proc-macro)", "").trim().to_string();
        map.entry(pkg).or_default().insert(f.to_string());
    }
    map
}

#[test]
fn test_only_dependencies_do_not_change_the_feature_set() {
    let normal = features("normal,build");
    let all = features("normal,build,dev");
    assert!(
        normal.len() > 100,
        "cargo tree printed {} packages",
        normal.len()
    );
    let differ: Vec<String> = normal
        .iter()
        .filter(|(p, f)| all.get(*p) != Some(*f))
        .map(|(p, f)| format!("{p}: {f:?} vs {:?}", all.get(p)))
        .collect();
    assert!(
        differ.is_empty(),
        "the dev-dependencies change these features (add them to [dependencies]):\n{}",
        differ.join("\n")
    );
}
