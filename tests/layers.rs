//! The layer map of `src/layers.txt` holds: no module uses a module of a higher layer
//! (outside test code), and every module is on the map.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Layer of every top-level module, from `src/layers.txt`.
fn layers() -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string(root().join("src/layers.txt")).expect("src/layers.txt");
    let mut map = BTreeMap::new();
    for (i, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        for m in line.split_whitespace() {
            assert!(
                map.insert(m.to_string(), i).is_none(),
                "{m} twice in the map"
            );
        }
    }
    map
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The `crate::<module>` paths of a file's non-test, non-comment code, with line numbers.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("#[cfg(test)]") {
            break;
        }
        if code.starts_with("//") {
            continue;
        }
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + 7..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push((n + 1, name));
            }
            rest = after;
        }
    }
    out
}

#[test]
fn no_module_uses_a_higher_layer() {
    let map = layers();
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut violations = Vec::new();
    let mut modules = std::collections::BTreeSet::new();
    for f in &files {
        let rel = f.strip_prefix(&src).expect("under src");
        let first = rel.components().next().expect("component");
        let module = first
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if module == "lib" || module == "main" {
            continue;
        }
        let name = rel.file_name().map(|n| n.to_string_lossy().to_string());
        if matches!(name.as_deref(), Some("tests.rs" | "fixtures.rs")) {
            continue;
        }
        modules.insert(module.clone());
        let Some(&own) = map.get(&module) else {
            violations.push(format!(
                "{}: module `{module}` is not on the map",
                rel.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(f).expect("read");
        for (line, used) in crate_paths(&text) {
            if used == module {
                continue;
            }
            match map.get(&used) {
                Some(&l) if l > own => violations.push(format!(
                    "{}:{line}: `{module}` (layer {own}) uses `crate::{used}` (layer {l})",
                    rel.display()
                )),
                None => violations.push(format!(
                    "{}:{line}: `crate::{used}` is not on the map",
                    rel.display()
                )),
                _ => {}
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layer map broken:\n{}",
        violations.join("\n")
    );
    // The map names no module that does not exist.
    for m in map.keys() {
        assert!(
            modules.contains(m),
            "the map names `{m}`, which src/ does not have"
        );
    }
}

#[test]
fn the_check_sees_an_upward_import() {
    // The scanner itself: an import of a higher layer is found, comments and test code are
    // not.
    let text = "use crate::cli::out;\n// crate::replay in a comment\nfn f() { crate::sim::run(); }\n#[cfg(test)]\nmod tests { use crate::bench; }\n";
    let paths: Vec<String> = crate_paths(text).into_iter().map(|p| p.1).collect();
    assert_eq!(paths, vec!["cli".to_string(), "sim".to_string()]);
}
