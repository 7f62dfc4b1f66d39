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

/// The text with comments and the insides of string and char literals blanked out (newlines
/// kept, so that line numbers stay), for a scan that sees only code.
fn mask(text: &str) -> Vec<char> {
    let c: Vec<char> = text.chars().collect();
    let mut out = c.clone();
    let blank = |out: &mut Vec<char>, from: usize, to: usize| {
        for ch in &mut out[from..to.min(c.len())] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
    };
    let ident = |i: usize| i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            let end = (i..c.len()).find(|&j| c[j] == '\n').unwrap_or(c.len());
            blank(&mut out, i, end);
            i = end;
        } else if c[i] == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < c.len() && depth > 0 {
                if c[j] == '/' && c.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 1;
                } else if c[j] == '*' && c.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 1;
                }
                j += 1;
            }
            blank(&mut out, i, j);
            i = j;
        } else if c[i] == 'r'
            && (!ident(i) || (c[i - 1] == 'b' && !ident(i - 1)))
            && matches!(next, Some('"' | '#'))
        {
            // A raw string r"..." or r#"..."#.
            let hashes = (i + 1..c.len()).take_while(|&j| c[j] == '#').count();
            let open = i + 1 + hashes;
            if c.get(open) != Some(&'"') {
                i += 1;
                continue;
            }
            let mut j = open + 1;
            while j < c.len() && !(c[j] == '"' && (1..=hashes).all(|h| c.get(j + h) == Some(&'#')))
            {
                j += 1;
            }
            blank(&mut out, open + 1, j);
            i = j + 1 + hashes;
        } else if c[i] == '"' {
            let mut j = i + 1;
            while j < c.len() && c[j] != '"' {
                j += if c[j] == '\\' { 2 } else { 1 };
            }
            blank(&mut out, i + 1, j);
            i = j + 1;
        } else if c[i] == '\'' && (next == Some('\\') || c.get(i + 2) == Some(&'\'')) {
            // A char literal ('{', '\''); a lifetime ('a) has no closing quote there.
            let mut j = i + 2;
            while j < c.len() && c[j] != '\'' {
                j += 1;
            }
            blank(&mut out, i + 1, j);
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// The char ranges of every item that `#[cfg(test)]` guards (a test module, a `mod
/// fixtures;`, a test helper), and of the whole file after an inner `#![cfg(test)]`, in
/// masked code.
fn test_item_ranges(code: &[char]) -> Vec<(usize, usize)> {
    let find = |pat: &str, from: usize| -> Option<usize> {
        let p: Vec<char> = pat.chars().collect();
        (from..code.len().saturating_sub(p.len() - 1)).find(|&i| code[i..i + p.len()] == p[..])
    };
    let mut ranges = Vec::new();
    if let Some(i) = find("#![cfg(test)]", 0) {
        ranges.push((i, code.len()));
    }
    let mut from = 0;
    while let Some(start) = find("#[cfg(test)]", from) {
        let mut i = start + "#[cfg(test)]".len();
        // The item runs to a `;` outside brackets, or to the brace that closes its body;
        // further attributes before it are part of it.
        let mut depth = 0usize;
        while i < code.len() {
            match code[i] {
                '(' | '[' | '{' => depth += 1,
                ')' | ']' => depth = depth.saturating_sub(1),
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        break;
                    }
                }
                ';' if depth == 0 => break,
                _ => {}
            }
            i += 1;
        }
        let end = (i + 1).min(code.len());
        ranges.push((start, end));
        from = end;
    }
    ranges
}

/// Blanks every item that `#[cfg(test)]` guards ([`test_item_ranges`]).
fn blank_test_items(code: &mut [char]) {
    for (from, to) in test_item_ranges(code) {
        for ch in &mut code[from..to] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
    }
}

/// The `crate::<module>` paths of a file's non-test, non-comment code, with line numbers:
/// `crate::a::b`, and each of `crate::{a, b::c}` (a glob of the crate root gives `*`).
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut code = mask(text);
    blank_test_items(&mut code);
    let line_of = |i: usize| 1 + code[..i].iter().filter(|&&c| c == '\n').count();
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let skip_ws = |mut i: usize| {
        while i < code.len() && code[i].is_whitespace() {
            i += 1;
        }
        i
    };
    let word = |i: usize| -> String {
        if code.get(i) == Some(&'*') {
            return "*".into();
        }
        code[i..].iter().take_while(|&&c| is_ident(c)).collect()
    };
    let pat: Vec<char> = "crate::".chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i + pat.len() <= code.len() {
        if code[i..i + pat.len()] != pat[..] || (i > 0 && is_ident(code[i - 1])) {
            i += 1;
            continue;
        }
        let at = skip_ws(i + pat.len());
        if code.get(at) == Some(&'{') {
            // A group: the first name of every top-level part.
            let (mut depth, mut j, mut part_start) = (1, at + 1, true);
            while j < code.len() && depth > 0 {
                match code[j] {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 1 => part_start = true,
                    c if part_start && !c.is_whitespace() => {
                        part_start = false;
                        let name = word(j);
                        if name != "self" && !name.is_empty() {
                            out.push((line_of(j), name));
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            i = j;
        } else {
            let name = word(at);
            if !name.is_empty() {
                out.push((line_of(at), name));
            }
            i = at;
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

#[test]
fn the_check_reads_on_after_a_test_item() {
    // A scanner that stops at the first `#[cfg(test)]` would check nothing after
    // `#[cfg(test)] mod fixtures;` in src/sim/mod.rs.
    // Only the guarded item is skipped: a one-line `mod x;`, a helper with attributes, a
    // test module whose strings and chars hold unbalanced braces.
    let text = "#[cfg(test)]\nmod fixtures;\nuse crate::cli::out;\n\
        #[cfg(test)]\n#[allow(dead_code)]\nfn helper() -> [u8; 2] { crate::bench::x(); [0; 2] }\n\
        #[cfg(test)]\nmod tests {\n    const OPEN: char = '{';\n    const S: &str = \"}}\";\n    const R: &str = r#\"}\"#;\n    use crate::replay::x;\n}\n\
        fn g<'a>(x: &'a str) -> &'a str { crate::experiment::f(x) }\n\
        /* crate::sweep in a block comment */ const T: &str = \"crate::train in a string\";\n";
    assert_eq!(
        crate_paths(text),
        vec![(3, "cli".to_string()), (14, "experiment".to_string())]
    );
}

#[test]
fn the_check_reads_grouped_imports() {
    // `use crate::{a, b}` must not read as an empty module name, left unchecked. Every top-level part of a group counts, on its own line; `self` does not.
    let text = "use crate::{\n    cli::out,\n    sim::{self, run},\n    self,\n    replay,\n};\nuse crate::*;\n";
    assert_eq!(
        crate_paths(text),
        vec![
            (2, "cli".to_string()),
            (3, "sim".to_string()),
            (5, "replay".to_string()),
            (7, "*".to_string()),
        ]
    );
}

/// The longest non-test function a module may have, in lines (a reader's page).
const MAX_FN_LINES: usize = 80;
/// The most lines a source file may have outside its test items.
const MAX_FILE_LINES: usize = 500;

/// Lines of `text` outside its `#[cfg(test)]` items (comments and blank lines count).
fn non_test_lines(text: &str) -> usize {
    let code = mask(text);
    let line_of = |i: usize| code[..i].iter().filter(|&&c| c == '\n').count();
    let mut in_test = std::collections::BTreeSet::new();
    for (from, to) in test_item_ranges(&code) {
        in_test.extend(line_of(from)..=line_of(to.saturating_sub(1)));
    }
    text.lines().count() - in_test.len()
}

/// Every non-test function of `text` with its first line and length in lines (from `fn` to
/// the brace closing its body).
fn function_lengths(text: &str) -> Vec<(String, usize, usize)> {
    let mut code = mask(text);
    blank_test_items(&mut code);
    let line_of = |i: usize| 1 + code[..i].iter().filter(|&&c| c == '\n').count();
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 <= code.len() {
        let at_fn = code[i..i + 3] == ['f', 'n', ' '] && (i == 0 || !is_ident(code[i - 1]));
        if !at_fn {
            i += 1;
            continue;
        }
        let name: String = code[i + 3..]
            .iter()
            .skip_while(|c| c.is_whitespace())
            .take_while(|&&c| is_ident(c))
            .collect();
        // The body opens at the first `{` outside the signature's brackets; a `;` first is a
        // declaration without a body.
        let (mut depth, mut j) = (0i32, i + 3);
        while j < code.len() {
            match code[j] {
                '(' | '[' | '<' => depth += 1,
                ')' | ']' => depth -= 1,
                '>' if j > 0 && code[j - 1] != '-' => depth -= 1,
                '{' if depth <= 0 => break,
                ';' if depth <= 0 => break,
                _ => {}
            }
            j += 1;
        }
        if code.get(j) != Some(&'{') {
            i = j;
            continue;
        }
        let mut braces = 0;
        let mut k = j;
        while k < code.len() {
            match code[k] {
                '{' => braces += 1,
                '}' => {
                    braces -= 1;
                    if braces == 0 {
                        break;
                    }
                }
                _ => {}
            }
            k += 1;
        }
        out.push((name, line_of(i), line_of(k) - line_of(i) + 1));
        i += 3;
    }
    out
}

/// The source files of `src/` with functions longer than [`MAX_FN_LINES`] or more non-test
/// lines than [`MAX_FILE_LINES`].
fn oversized() -> Vec<String> {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut found = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).expect("under src");
        let name = rel.file_name().map(|n| n.to_string_lossy().to_string());
        if matches!(name.as_deref(), Some("tests.rs" | "fixtures.rs")) {
            continue;
        }
        let text = std::fs::read_to_string(f).expect("read");
        let lines = non_test_lines(&text);
        if lines > MAX_FILE_LINES {
            found.push(format!("{}: {lines} non-test lines", rel.display()));
        }
        for (func, line, len) in function_lengths(&text) {
            if len > MAX_FN_LINES {
                found.push(format!(
                    "{}:{line}: fn {func} is {len} lines",
                    rel.display()
                ));
            }
        }
    }
    found
}

#[test]
fn no_function_over_80_lines_and_no_file_over_500() {
    let found = oversized();
    assert!(
        found.is_empty(),
        "split these (the limits above):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_size_check_measures_functions_and_files() {
    let body = |n: usize| "    let x = 1;\n".repeat(n);
    // `fn` line + body + closing brace.
    let f = format!("fn long(a: Vec<u8>) -> Option<u8> {{\n{}}}\n", body(79));
    assert_eq!(function_lengths(&f), vec![("long".to_string(), 1, 81)]);
    let g = format!(
        "/// fn in a comment {{\nfn short() {{\n{}}}\n#[cfg(test)]\nmod tests {{\n    fn t() {{\n{}    }}\n}}\n",
        body(2),
        body(200)
    );
    assert_eq!(function_lengths(&g), vec![("short".to_string(), 2, 4)]);
    // 5 lines outside the test module (its 204 lines do not count).
    assert_eq!(non_test_lines(&g), 5);
    let h = "trait T {\n    fn declared(&self) -> u8;\n    fn given(&self) -> u8 {\n        1\n    }\n}\n";
    assert_eq!(function_lengths(h), vec![("given".to_string(), 3, 3)]);
}
