//! The sweep file (TOML): `job`, `[base]` fixed options, `[axes]` lists of values forming a
//! full product, and `[zip.NAME]` tables of equal-length lists whose values go together.
//! Keys are the job's own long option names, as on its command line; a sweep file sets
//! options, never commands.

use std::collections::BTreeMap;

use super::{Axis, Job, JobSyntax, OptValue, SweepError, SweepSpec};

/// The top-level keys a sweep file may have.
const TOP_KEYS: [&str; 5] = ["name", "job", "base", "axes", "zip"];

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Line of `key` inside the table that starts at `header` (or at the top when `header` is
/// None), found by reading the text (toml's spans cover values, not keys).
fn key_line(text: &str, header: Option<&str>, key: &str) -> usize {
    let mut in_table = header.is_none();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            let name = t.trim_start_matches('[').trim_end_matches(']').trim();
            in_table = header == Some(name);
            continue;
        }
        if !in_table {
            continue;
        }
        let k = t.split('=').next().unwrap_or("").trim().trim_matches('"');
        if t.contains('=') && k == key {
            return i + 1;
        }
    }
    0
}

/// One scalar of a sweep file as an option value: a string, number or boolean (a flag).
fn scalar(
    v: &toml::Value,
    key: &str,
    line: usize,
    allow_array: bool,
) -> Result<OptValue, SweepError> {
    let bad = |what: &str| SweepError::File {
        line,
        message: format!("`{key}`: {what}"),
    };
    Ok(match v {
        toml::Value::String(s) => OptValue::Text(s.trim().to_string()),
        toml::Value::Integer(i) => OptValue::Text(i.to_string()),
        toml::Value::Float(f) => {
            if !f.is_finite() {
                return Err(bad("a value must be a finite number"));
            }
            OptValue::Text(format!("{f}"))
        }
        toml::Value::Boolean(b) => OptValue::Flag(*b),
        toml::Value::Array(items) if allow_array => {
            // A list in [base] is the option's comma-separated value (`obstacles = [4, 8]`).
            let parts = items
                .iter()
                .map(|x| match scalar(x, key, line, false)? {
                    OptValue::Text(t) => Ok(t),
                    OptValue::Flag(_) => Err(bad("a list of booleans is not an option value")),
                })
                .collect::<Result<Vec<_>, _>>()?;
            OptValue::Text(parts.join(","))
        }
        toml::Value::Array(_) => {
            return Err(bad(
                "a value inside a list must be a string, number or boolean",
            ))
        }
        _ => return Err(bad("a value must be a string, number, boolean or list")),
    })
}

/// A table of the file, or an error naming it.
fn table<'a>(
    v: &'a toml::Value,
    name: &str,
    text: &str,
) -> Result<&'a toml::map::Map<String, toml::Value>, SweepError> {
    v.as_table().ok_or_else(|| SweepError::File {
        line: key_line(text, None, name),
        message: format!("`{name}` must be a table ([{name}])"),
    })
}

/// The values of one axis key (a non-empty list).
fn axis_values(v: &toml::Value, key: &str, line: usize) -> Result<Vec<OptValue>, SweepError> {
    let items = v.as_array().ok_or_else(|| SweepError::File {
        line,
        message: format!("axis `{key}` must be a list of values, e.g. {key} = [1, 2]"),
    })?;
    if items.is_empty() {
        return Err(SweepError::File {
            line,
            message: format!("axis `{key}` is empty: give it at least one value"),
        });
    }
    items.iter().map(|x| scalar(x, key, line, false)).collect()
}

/// The TOML document of a sweep file, its top-level keys checked.
fn document(text: &str) -> Result<toml::Table, SweepError> {
    let doc: toml::Table = toml::from_str(text).map_err(|e| SweepError::File {
        line: e.span().map(|s| line_of(text, s.start)).unwrap_or(0),
        message: e.message().to_string(),
    })?;
    for k in doc.keys() {
        if !TOP_KEYS.contains(&k.as_str()) {
            return Err(SweepError::File {
                line: key_line(text, None, k),
                message: format!(
                    "unknown key `{k}` (a sweep file has {})",
                    TOP_KEYS.join(", ")
                ),
            });
        }
    }
    Ok(doc)
}

/// The `job` of a sweep file.
fn job(doc: &toml::Table, text: &str) -> Result<Job, SweepError> {
    match doc.get("job") {
        None => Err(SweepError::File {
            line: 1,
            message: "missing `job` (\"experiment\" or \"train\")".into(),
        }),
        Some(toml::Value::String(s)) if s == "experiment" => Ok(Job::Experiment),
        Some(toml::Value::String(s)) if s == "train" => Ok(Job::Train),
        Some(other) => Err(SweepError::File {
            line: key_line(text, None, "job"),
            message: format!("`job` must be \"experiment\" or \"train\", not {other:?}"),
        }),
    }
}

/// The optional `name` of a sweep file.
fn name(doc: &toml::Table, text: &str) -> Result<Option<String>, SweepError> {
    match doc.get("name") {
        None => Ok(None),
        Some(toml::Value::String(s)) => Ok(Some(s.clone())),
        Some(_) => Err(SweepError::File {
            line: key_line(text, None, "name"),
            message: "`name` must be a string".into(),
        }),
    }
}

/// The option keys a sweep file may set for its job, and the keys set so far: each key at
/// most once, in `[base]` or on one axis.
struct Keys {
    job: Job,
    options: Vec<String>,
    reserved: Vec<String>,
    /// Each axis key and the table that holds it.
    on_axes: BTreeMap<String, String>,
}

impl Keys {
    /// Checks that `key` is one of the job's options and not one the sweep sets itself.
    fn check(&self, key: &str, line: usize) -> Result<(), SweepError> {
        if self.reserved.iter().any(|r| r == key) {
            return Err(SweepError::File {
                line,
                message: format!(
                    "`{key}` is set by the sweep itself (each point writes into its own folder)"
                ),
            });
        }
        if !self.options.iter().any(|o| o == key) {
            return Err(SweepError::File {
                line,
                message: format!(
                    "unknown option `{key}` for job \"{}\" (see `navrec {} --help`)",
                    self.job.name(),
                    self.job.name()
                ),
            });
        }
        Ok(())
    }

    /// Checks `key` and claims it for the axis table `owner` (neither in `base` nor on
    /// another axis).
    fn claim(
        &mut self,
        key: &str,
        line: usize,
        owner: String,
        base: &BTreeMap<String, OptValue>,
    ) -> Result<(), SweepError> {
        self.check(key, line)?;
        if base.contains_key(key) {
            return Err(SweepError::File {
                line,
                message: format!("`{key}` is both in [base] and an axis"),
            });
        }
        if let Some(first) = self.on_axes.insert(key.to_string(), owner.clone()) {
            return Err(SweepError::File {
                line,
                message: format!("`{key}` is on two axes ({first} and {owner})"),
            });
        }
        Ok(())
    }
}

/// The `[base]` table: fixed options.
fn base(
    doc: &toml::Table,
    text: &str,
    keys: &Keys,
) -> Result<BTreeMap<String, OptValue>, SweepError> {
    let mut base = BTreeMap::new();
    if let Some(b) = doc.get("base") {
        for (k, v) in table(b, "base", text)? {
            let line = key_line(text, Some("base"), k);
            keys.check(k, line)?;
            base.insert(k.clone(), scalar(v, k, line, true)?);
        }
    }
    Ok(base)
}

/// The `[axes]` table: one axis per key.
fn single_axes(
    doc: &toml::Table,
    text: &str,
    keys: &mut Keys,
    base: &BTreeMap<String, OptValue>,
) -> Result<Vec<Axis>, SweepError> {
    let mut axes = Vec::new();
    if let Some(a) = doc.get("axes") {
        for (k, v) in table(a, "axes", text)? {
            let line = key_line(text, Some("axes"), k);
            keys.claim(k, line, "[axes]".into(), base)?;
            let values = axis_values(v, k, line)?;
            axes.push(Axis {
                name: k.clone(),
                keys: vec![k.clone()],
                values: values.into_iter().map(|v| vec![v]).collect(),
            });
        }
    }
    Ok(axes)
}

/// The table `[zip.GROUP]` as one axis whose values go together (equal-length lists).
fn zip_axis(
    group: &str,
    t: &toml::Value,
    text: &str,
    keys: &mut Keys,
    base: &BTreeMap<String, OptValue>,
) -> Result<Axis, SweepError> {
    let header = format!("zip.{group}");
    let t = t.as_table().ok_or_else(|| SweepError::File {
        line: key_line(text, Some("zip"), group),
        message: format!("`zip.{group}` must be a table ([zip.{group}])"),
    })?;
    if t.is_empty() {
        return Err(SweepError::File {
            line: key_line(text, None, &header),
            message: format!("[zip.{group}] is empty"),
        });
    }
    let mut names = Vec::new();
    let mut columns: Vec<Vec<OptValue>> = Vec::new();
    for (k, v) in t {
        let line = key_line(text, Some(&header), k);
        keys.claim(k, line, format!("[zip.{group}]"), base)?;
        let values = axis_values(v, k, line)?;
        if let Some(first) = columns.first().map(Vec::len) {
            if values.len() != first {
                return Err(SweepError::File {
                    line,
                    message: format!(
                        "[zip.{group}]: `{k}` has {} values, `{}` has {first}; zipped lists must have equal lengths",
                        values.len(),
                        names[0]
                    ),
                });
            }
        }
        names.push(k.clone());
        columns.push(values);
    }
    let values = (0..columns[0].len())
        .map(|i| columns.iter().map(|c| c[i].clone()).collect())
        .collect();
    Ok(Axis {
        name: group.to_string(),
        keys: names,
        values,
    })
}

/// Parses a sweep file's text; `syntax` lists the option names of each job (the keys a
/// file may use) and the options the sweep sets itself.
pub fn parse(text: &str, syntax: &dyn JobSyntax) -> Result<SweepSpec, SweepError> {
    let doc = document(text)?;
    let job = job(&doc, text)?;
    let name = name(&doc, text)?;
    let mut keys = Keys {
        job,
        options: syntax.options(job),
        reserved: syntax.reserved(job),
        on_axes: BTreeMap::new(),
    };
    let base = base(&doc, text, &keys)?;
    let mut axes = single_axes(&doc, text, &mut keys, &base)?;
    if let Some(z) = doc.get("zip") {
        for (group, t) in table(z, "zip", text)? {
            axes.push(zip_axis(group, t, text, &mut keys, &base)?);
        }
    }
    Ok(SweepSpec {
        name,
        job,
        base,
        axes,
    })
}
