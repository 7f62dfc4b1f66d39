//! Message-level comparison: JSON values compared with an absolute tolerance on numbers,
//! topics compared message by message, robot states aligned by simulated time.

use serde::Serialize;
use serde_json::Value;

use super::diff::{MessageDiff, TopicDiff};
use crate::frame::{topics, RobotStateMsg};

/// A difference at a JSON path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PathDiff {
    pub path: String,
    pub a: Value,
    pub b: Value,
}

/// Collects up to `max` differences between two JSON values (numbers within `tol`).
pub(crate) fn json_diff(
    a: &Value,
    b: &Value,
    tol: f64,
    path: &str,
    out: &mut Vec<PathDiff>,
    max: usize,
) {
    if out.len() >= max {
        return;
    }
    let push = |out: &mut Vec<PathDiff>| {
        out.push(PathDiff {
            path: if path.is_empty() {
                ".".into()
            } else {
                path.into()
            },
            a: a.clone(),
            b: b.clone(),
        })
    };
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let same = match (x.as_i64(), y.as_i64()) {
                (Some(i), Some(j)) if tol == 0.0 => i == j,
                _ => match (x.as_f64(), y.as_f64()) {
                    (Some(p), Some(q)) => p == q || (p - q).abs() <= tol,
                    _ => x == y,
                },
            };
            if !same {
                push(out);
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let p = format!("{path}.{k}");
                match y.get(k) {
                    Some(vb) => json_diff(va, vb, tol, &p, out, max),
                    None => out.push(PathDiff {
                        path: p,
                        a: va.clone(),
                        b: Value::Null,
                    }),
                }
                if out.len() >= max {
                    return;
                }
            }
            for (k, vb) in y {
                if !x.contains_key(k) && out.len() < max {
                    out.push(PathDiff {
                        path: format!("{path}.{k}"),
                        a: Value::Null,
                        b: vb.clone(),
                    });
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                push(out);
                return;
            }
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                json_diff(va, vb, tol, &format!("{path}[{i}]"), out, max);
                if out.len() >= max {
                    return;
                }
            }
        }
        _ => {
            if a != b {
                push(out);
            }
        }
    }
}

pub(crate) fn to_value<T: Serialize>(m: &T) -> Value {
    serde_json::to_value(m).unwrap_or(Value::Null)
}

pub(crate) fn strip(mut v: Value, keys: &[&str]) -> Value {
    if let Value::Object(m) = &mut v {
        for k in keys {
            m.remove(*k);
        }
    }
    v
}

pub(crate) fn brief(v: &Value) -> String {
    match v {
        Value::Number(n) => n
            .as_f64()
            .map(|f| format!("{f:.6}"))
            .unwrap_or_else(|| n.to_string())
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string(),
        other => {
            let s = other.to_string();
            if s.chars().count() > 80 {
                // By characters: a byte slice could cut a non-ASCII character in half.
                format!("{}...", s.chars().take(77).collect::<String>())
            } else {
                s
            }
        }
    }
}

/// Compares two message sequences of one topic pairwise.
pub(crate) fn topic_diff<T: Serialize>(
    topic: &str,
    a: &[T],
    b: &[T],
    time: impl Fn(&T) -> f64,
    ignore: &[&str],
    tol: f64,
) -> TopicDiff {
    let mut differing = a.len().abs_diff(b.len());
    let mut first = None;
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let (vx, vy) = (strip(to_value(x), ignore), strip(to_value(y), ignore));
        let mut d = Vec::new();
        json_diff(&vx, &vy, tol, "", &mut d, 1);
        if let Some(p) = d.pop() {
            differing += 1;
            if first.is_none() {
                first = Some(MessageDiff {
                    index: i,
                    t: time(x),
                    path: p.path,
                    a: p.a,
                    b: p.b,
                });
            }
        }
    }
    if first.is_none() && a.len() != b.len() {
        let n = a.len().min(b.len());
        let (t, va, vb) = match (a.get(n), b.get(n)) {
            (Some(x), _) => (time(x), to_value(x), Value::Null),
            (_, Some(y)) => (time(y), Value::Null, to_value(y)),
            _ => (0.0, Value::Null, Value::Null),
        };
        first = Some(MessageDiff {
            index: n,
            t,
            path: ".".into(),
            a: va,
            b: vb,
        });
    }
    TopicDiff {
        topic: topic.into(),
        count_a: a.len(),
        count_b: b.len(),
        differing,
        first,
    }
}

/// Robot states aligned by simulated time (merge on `t` within the tolerance).
pub(crate) fn states_diff(a: &[RobotStateMsg], b: &[RobotStateMsg], tol: f64) -> TopicDiff {
    let (mut i, mut j) = (0, 0);
    let mut differing = 0;
    let mut first: Option<MessageDiff> = None;
    let note = |first: &mut Option<MessageDiff>, index: usize, t: f64, d: PathDiff| {
        if first.is_none() {
            *first = Some(MessageDiff {
                index,
                t,
                path: d.path,
                a: d.a,
                b: d.b,
            });
        }
    };
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if (x.t - y.t).abs() <= tol.max(1e-9) => {
                let mut d = Vec::new();
                json_diff(&to_value(x), &to_value(y), tol, "", &mut d, 1);
                if let Some(p) = d.pop() {
                    differing += 1;
                    note(&mut first, i, x.t, p);
                }
                i += 1;
                j += 1;
            }
            (Some(x), y) if y.is_none_or(|y| x.t < y.t) => {
                differing += 1;
                let p = PathDiff {
                    path: ".".into(),
                    a: to_value(x),
                    b: Value::Null,
                };
                note(&mut first, i, x.t, p);
                i += 1;
            }
            (_, Some(y)) => {
                differing += 1;
                let p = PathDiff {
                    path: ".".into(),
                    a: Value::Null,
                    b: to_value(y),
                };
                note(&mut first, j, y.t, p);
                j += 1;
            }
            _ => break,
        }
    }
    TopicDiff {
        topic: topics::ROBOT_STATE.into(),
        count_a: a.len(),
        count_b: b.len(),
        differing,
        first,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brief_cuts_long_non_ascii_strings_at_a_character_boundary() {
        // Regression: `&s[..77]` panicked when byte 77 fell inside a multi-byte character.
        let v = Value::String("é".repeat(100));
        let b = brief(&v);
        assert!(b.ends_with("..."));
        assert_eq!(b.chars().count(), 80);
        assert_eq!(brief(&Value::String("short".into())), "\"short\"");
    }
}
