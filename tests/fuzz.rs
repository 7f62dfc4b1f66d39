//! Fuzz-style robustness test on stable Rust: a seeded mutator turns the real recordings in
//! `recordings/` into at least 10,000 damaged or hand-edited files (bit flips, truncation at
//! any offset, valid MCAP files whose JSON values are NaN, huge, negative, of the wrong type,
//! missing or duplicated, non-ASCII strings, duplicated or missing config and summary) and
//! feeds each to what `inspect`, `explain`, `diff`, `replay --save`, `report` and (for the
//! damaged containers) `recover` call, in process. None may panic (caught with `catch_unwind`), hang (a watchdog), or allocate more
//! than a fixed bound (a counting global allocator); each ends in success, warnings or a
//! clear error. A handful of cases also go through the binary.
//!
//! `NAVREC_FUZZ_INPUTS` (default 10000) and `NAVREC_FUZZ_SEED` (default 12) change the run;
//! a failure prints the seed and the input's description, so it can be replayed.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use navrec::analysis::{diff, explain, DiffOptions};
use navrec::record::scan::{scan, FileEnd};
use navrec::record::{McapWriter, Recording, TopicSpec};

/// Largest single allocation any input may cause, bytes.
const MAX_ALLOCATION: usize = 256 << 20;
/// Largest total of live allocations, bytes.
const MAX_LIVE: usize = 2 << 30;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK_ALLOCATION: AtomicUsize = AtomicUsize::new(0);

/// Counts live bytes; refuses (and reports) an allocation above the bounds, which then
/// aborts the test with the input being processed on stderr.
struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !admit(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc(layout);
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !admit(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc_zeroed(layout);
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() && !admit(new_size - layout.size()) {
            return std::ptr::null_mut();
        }
        if new_size > MAX_ALLOCATION {
            LIVE.fetch_sub(new_size - layout.size(), Ordering::Relaxed);
            over_bound(new_size);
            return std::ptr::null_mut();
        }
        let p = System.realloc(ptr, layout, new_size);
        if p.is_null() {
            if new_size > layout.size() {
                LIVE.fetch_sub(new_size - layout.size(), Ordering::Relaxed);
            }
        } else if new_size < layout.size() {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        p
    }
}

fn admit(size: usize) -> bool {
    PEAK_ALLOCATION.fetch_max(size, Ordering::Relaxed);
    let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
    if size > MAX_ALLOCATION || live > MAX_LIVE {
        LIVE.fetch_sub(size, Ordering::Relaxed);
        over_bound(size);
        return false;
    }
    true
}

/// Writes the message without allocating (the allocator is the one refusing).
fn over_bound(size: usize) {
    use std::io::Write;
    let mut buf = [0u8; 160];
    let mut w = &mut buf[..];
    let _ = write!(
        w,
        "\nfuzz: allocation of {size} bytes is above the bound ({MAX_ALLOCATION} single, {MAX_LIVE} live)\n"
    );
    let n = 160 - w.len();
    let _ = std::io::stderr().write_all(&buf[..n]);
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// One base recording: its bytes and its decoded messages.
struct Base {
    name: String,
    bytes: Vec<u8>,
    specs: Vec<TopicSpec>,
    messages: Vec<(String, u64, Vec<u8>)>,
    recording: Recording,
}

fn bases() -> Vec<Base> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::root().join("recordings"))
        .expect("recordings/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    files.sort();
    assert!(files.len() >= 2, "need real recordings in recordings/");
    files
        .iter()
        .map(|p| {
            let bytes = std::fs::read(p).unwrap();
            let s = scan(&bytes, FileEnd::Closed);
            assert!(s.error.is_none(), "{}: {:?}", p.display(), s.error);
            let specs = s
                .channel_order
                .iter()
                .map(|id| {
                    let c = &s.channels[id];
                    let sc = &s.schemas[&c.schema_id];
                    TopicSpec {
                        topic: c.topic.clone(),
                        schema_name: sc.name.clone(),
                        schema: serde_json::from_slice(&sc.data).unwrap(),
                    }
                })
                .collect();
            let messages = s
                .messages
                .iter()
                .map(|m| (m.topic.clone(), m.log_time, m.data.clone()))
                .collect();
            Base {
                name: p.file_name().unwrap().to_string_lossy().into_owned(),
                bytes,
                specs,
                messages,
                recording: Recording::read(p).unwrap(),
            }
        })
        .collect()
}

/// Writes messages as a valid navrec MCAP file: navrec's profile and channels, chunked and
/// indexed like the pinned writer but uncompressed (three times faster to write and read;
/// the reader's zstd path is exercised by the byte-level mutations of the real files).
fn write_mcap(path: &Path, specs: &[TopicSpec], messages: &[(String, u64, Vec<u8>)]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .profile(navrec::record::PROFILE)
        .library("navrec fuzz")
        .create(file)
        .unwrap();
    let mut ids = BTreeMap::new();
    for t in specs {
        let sid = w
            .add_schema(
                &t.schema_name,
                "jsonschema",
                &serde_json::to_vec(&t.schema).unwrap(),
            )
            .unwrap();
        let cid = w
            .add_channel(sid, &t.topic, "json", &BTreeMap::new())
            .unwrap();
        ids.insert(t.topic.clone(), cid);
    }
    for (k, (topic, t, data)) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: ids[topic],
            sequence: k as u32,
            log_time: *t,
            publish_time: *t,
        };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
}

/// The pinned writer keeps working for a copy of a base (and is what `recover` uses).
#[test]
fn the_pinned_writer_round_trips_a_base() {
    let b = &bases()[0];
    let d = common::tmpdir();
    let p = d.path().join("copy.mcap");
    let mut w = McapWriter::create(&p, &b.specs).unwrap();
    for (topic, t, data) in &b.messages {
        w.write_at_ns(topic, *t, data).unwrap();
    }
    w.finish().unwrap();
    assert_eq!(Recording::read(&p).unwrap().frames, b.recording.frames);
}

/// Every path (object keys and array indexes) to a node of `v`.
fn node_paths(v: &Value, prefix: &mut Vec<PathPart>, out: &mut Vec<Vec<PathPart>>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                prefix.push(PathPart::Key(k.clone()));
                out.push(prefix.clone());
                node_paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate().take(6) {
                prefix.push(PathPart::Index(i));
                out.push(prefix.clone());
                node_paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

#[derive(Debug, Clone)]
enum PathPart {
    Key(String),
    Index(usize),
}

fn parent_mut<'a>(v: &'a mut Value, path: &[PathPart]) -> Option<&'a mut Value> {
    let mut cur = v;
    for p in &path[..path.len() - 1] {
        cur = match p {
            PathPart::Key(k) => cur.get_mut(k)?,
            PathPart::Index(i) => cur.get_mut(*i)?,
        };
    }
    Some(cur)
}

const NON_ASCII: &str = "é漢字🎉ß";

/// Mutates one JSON value; returns the message text (which may not be valid JSON) and what
/// was done.
fn mutate_json(data: &[u8], rng: &mut ChaCha8Rng) -> (Vec<u8>, String) {
    let mut v: Value = serde_json::from_slice(data).unwrap();
    let mut paths = Vec::new();
    node_paths(&v, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return (b"{}".to_vec(), "emptied".into());
    }
    let path = paths[rng.random_range(0..paths.len())].clone();
    let at = format!("{path:?}");
    let kind = rng.random_range(0..14);
    // Raw-text mutations: NaN / Infinity tokens and a duplicated key.
    if kind == 0 || kind == 1 {
        let token = if kind == 0 { "NaN" } else { "-Infinity" };
        if let Some(parent) = parent_mut(&mut v, &path) {
            set(parent, &path, Value::String("\u{1}MARK\u{1}".into()));
        }
        let text = serde_json::to_string(&v)
            .unwrap()
            .replace("\"\\u0001MARK\\u0001\"", token);
        return (text.into_bytes(), format!("{token} at {at}"));
    }
    if kind == 2 {
        let text = serde_json::to_string(&v).unwrap();
        if let Some(PathPart::Key(k)) = path.first() {
            let dup = text.replacen('{', &format!("{{\"{k}\":0,"), 1);
            return (dup.into_bytes(), format!("duplicated field {k}"));
        }
    }
    let (new, what): (Option<Value>, &str) = match kind {
        3 => (Some(serde_json::json!(1e308)), "huge"),
        4 => (Some(serde_json::json!(-1e300)), "huge negative"),
        5 => {
            let x = get(&v, &path).and_then(|x| x.as_f64()).unwrap_or(1.0);
            (Some(serde_json::json!(-x - 1.0)), "negative")
        }
        6 => (Some(Value::String("x".into())), "wrong type (string)"),
        7 => (Some(Value::Bool(true)), "wrong type (bool)"),
        8 => (Some(serde_json::json!([])), "wrong type (array)"),
        9 => (Some(Value::Null), "null"),
        10 => (None, "missing"),
        11 => (
            Some(Value::String(NON_ASCII.repeat(rng.random_range(1..40)))),
            "non-ASCII string",
        ),
        12 => (Some(serde_json::json!(u64::MAX)), "u64::MAX"),
        _ => (
            Some(serde_json::json!(rng.random_range(-1e9..1e9))),
            "random number",
        ),
    };
    if let Some(parent) = parent_mut(&mut v, &path) {
        match new {
            Some(x) => set(parent, &path, x),
            None => remove(parent, &path),
        }
    }
    (serde_json::to_vec(&v).unwrap(), format!("{what} at {at}"))
}

fn get<'a>(v: &'a Value, path: &[PathPart]) -> Option<&'a Value> {
    let mut cur = v;
    for p in path {
        cur = match p {
            PathPart::Key(k) => cur.get(k)?,
            PathPart::Index(i) => cur.get(*i)?,
        };
    }
    Some(cur)
}

fn set(parent: &mut Value, path: &[PathPart], x: Value) {
    match path.last() {
        Some(PathPart::Key(k)) => {
            if let Some(m) = parent.as_object_mut() {
                m.insert(k.clone(), x);
            }
        }
        Some(PathPart::Index(i)) => {
            if let Some(slot) = parent.get_mut(*i) {
                *slot = x;
            }
        }
        None => {}
    }
}

fn remove(parent: &mut Value, path: &[PathPart]) {
    match path.last() {
        Some(PathPart::Key(k)) => {
            if let Some(m) = parent.as_object_mut() {
                m.remove(k);
            }
        }
        Some(PathPart::Index(i)) => {
            if let Some(a) = parent.as_array_mut() {
                if *i < a.len() {
                    a.remove(*i);
                }
            }
        }
        None => {}
    }
}

/// A mutated input: a file on disk and what was done to it.
struct Input {
    path: PathBuf,
    what: String,
    /// Whether the file went through the MCAP writer (so the container is valid).
    valid_container: bool,
}

fn make_input(i: usize, base: &Base, dir: &Path, rng: &mut ChaCha8Rng) -> Input {
    let path = dir.join(format!("input-{}.mcap", i % 64));
    let len = base.bytes.len();
    let kind = rng.random_range(0..10);
    let (bytes, what, valid) = match kind {
        // Bit flips anywhere (1 to 4 bits).
        0 | 1 => {
            let mut b = base.bytes.clone();
            let flips = rng.random_range(1..=4);
            let mut at = Vec::new();
            for _ in 0..flips {
                let k = rng.random_range(0..len);
                b[k] ^= 1 << rng.random_range(0..8);
                at.push(k);
            }
            (b, format!("bit flips at {at:?}"), false)
        }
        // Bit flips in the first 4 KiB (header, schemas, the first chunk's header).
        2 => {
            let mut b = base.bytes.clone();
            let k = rng.random_range(0..len.min(4096));
            b[k] ^= 1 << rng.random_range(0..8);
            (b, format!("bit flip at {k} (header area)"), false)
        }
        // Truncation at any offset.
        3 => {
            let k = rng.random_range(0..len);
            (
                base.bytes[..k].to_vec(),
                format!("truncated to {k} bytes"),
                false,
            )
        }
        // A random byte overwritten with 0xff (large lengths).
        4 => {
            let mut b = base.bytes.clone();
            let k = rng.random_range(0..len);
            b[k] = 0xff;
            (b, format!("byte {k} set to 0xff"), false)
        }
        // Valid MCAP, one JSON value mutated (most likely in a config or summary).
        5..=7 => {
            let mut msgs = base.messages.clone();
            let pick = if rng.random_bool(0.4) {
                let wanted = if rng.random_bool(0.5) {
                    "/run/config"
                } else {
                    "/run/summary"
                };
                msgs.iter().position(|m| m.0 == wanted).unwrap_or(0)
            } else {
                rng.random_range(0..msgs.len())
            };
            let (data, what) = mutate_json(&msgs[pick].2, rng);
            msgs[pick].2 = data;
            let topic = msgs[pick].0.clone();
            write_mcap(&path, &base.specs, &msgs);
            return Input {
                path,
                what: format!("{} {topic} message {pick}: {what}", base.name),
                valid_container: true,
            };
        }
        // Valid MCAP, messages duplicated, dropped or reordered.
        _ => {
            let mut msgs = base.messages.clone();
            let what = match rng.random_range(0..7) {
                0 => dup(&mut msgs, "/run/config"),
                1 => dup(&mut msgs, "/run/summary"),
                2 => drop_topic(&mut msgs, "/run/config"),
                3 => drop_topic(&mut msgs, "/run/summary"),
                4 => {
                    let t = msgs[rng.random_range(0..msgs.len())].0.clone();
                    drop_topic(&mut msgs, &t)
                }
                5 => {
                    let a = rng.random_range(0..msgs.len());
                    let b = rng.random_range(0..msgs.len());
                    msgs.swap(a, b);
                    format!("messages {a} and {b} swapped")
                }
                _ => {
                    let a = rng.random_range(0..msgs.len());
                    let m = msgs[a].clone();
                    msgs.insert(rng.random_range(0..msgs.len()), m);
                    format!("message {a} duplicated")
                }
            };
            write_mcap(&path, &base.specs, &msgs);
            return Input {
                path,
                what: format!("{}: {what}", base.name),
                valid_container: true,
            };
        }
    };
    std::fs::write(&path, bytes).unwrap();
    Input {
        path,
        what: format!("{}: {what}", base.name),
        valid_container: valid,
    }
}

fn dup(msgs: &mut Vec<(String, u64, Vec<u8>)>, topic: &str) -> String {
    if let Some(m) = msgs.iter().find(|m| m.0 == topic).cloned() {
        msgs.push(m);
    }
    format!("{topic} duplicated")
}

fn drop_topic(msgs: &mut Vec<(String, u64, Vec<u8>)>, topic: &str) -> String {
    msgs.retain(|m| m.0 != topic);
    format!("every {topic} removed")
}

/// Counts of how inputs ended.
#[derive(Debug, Default)]
struct Tally {
    read_ok: usize,
    read_err: BTreeMap<String, usize>,
    with_warnings: usize,
    replayed: usize,
    reported: usize,
    plotted: usize,
    /// Seconds spent making inputs, reading, analysing, reporting, replaying.
    secs: [f64; 5],
}

/// The kind of an error message, for the tally (its text up to the first detail).
fn error_kind(e: &str) -> String {
    let e = e.split_once(": ").map_or(e, |x| x.1);
    e.chars().filter(|c| !c.is_ascii_digit()).take(48).collect()
}

/// Feeds one input to every reader; `Err` describes a failure of the test's contract.
fn exercise(
    input: &Input,
    base: &Base,
    i: usize,
    dir: &Path,
    rng: &mut ChaCha8Rng,
    tally: &mut Tally,
) -> Result<(), String> {
    let clock = std::time::Instant::now();
    let lap = |tally: &mut Tally, k: usize, since: &mut std::time::Instant| {
        tally.secs[k] += since.elapsed().as_secs_f64();
        *since = std::time::Instant::now();
    };
    let mut since = clock;
    if !input.valid_container {
        // What `navrec recover` reads: a pass that keeps what precedes the damage.
        let bytes = std::fs::read(&input.path).map_err(|e| e.to_string())?;
        let s = scan(&bytes, FileEnd::MaybeCutOff);
        if s.messages.len() > base.messages.len() + 1 {
            return Err(format!("recover scan found {} messages", s.messages.len()));
        }
    }
    let read = Recording::read(&input.path);
    lap(tally, 1, &mut since);
    let r = match read {
        Ok(r) => r,
        Err(e) => {
            let msg = e.to_string();
            if !msg.contains(&*input.path.to_string_lossy()) {
                return Err(format!("error does not name the file: {msg}"));
            }
            if input.valid_container && msg.contains("corrupt MCAP") {
                return Err(format!("a valid container was called corrupt: {msg}"));
            }
            *tally.read_err.entry(error_kind(&msg)).or_default() += 1;
            return Ok(());
        }
    };
    tally.read_ok += 1;
    if !r.warnings.is_empty() {
        tally.with_warnings += 1;
    }
    // inspect --json
    let _ = serde_json::to_string_pretty(&serde_json::json!({
        "summary": r.summary, "events": r.events, "config": r.config,
    }))
    .map_err(|e| format!("inspect JSON: {e}"))?;
    // explain, whole and one step (sometimes a step that does not exist)
    let step = match rng.random_range(0..3) {
        0 => None,
        1 => Some(rng.random_range(0..r.decisions.len().max(1) as u32 + 2)),
        _ => Some(u32::MAX),
    };
    if let Ok(e) = explain(&r, step) {
        let _ = explain::render(&e);
        let _ = serde_json::to_string(&e);
    }
    // diff both ways against the original
    for (a, b) in [(&base.recording, &r), (&r, &base.recording)] {
        if let Ok(d) = diff(a, b, &DiffOptions::default().force(rng.random_bool(0.5))) {
            let _ = diff::render(&d);
            let _ = serde_json::to_string(&d);
        }
    }
    lap(tally, 2, &mut since);
    // report of a directory holding the input (plots for a few)
    let rdir = dir.join(format!("report-{}", i % 8));
    let _ = std::fs::remove_dir_all(&rdir);
    std::fs::create_dir_all(&rdir).unwrap();
    std::fs::copy(&input.path, rdir.join("run.mcap")).unwrap();
    if i.is_multiple_of(400) {
        let _ = navrec::experiment::write_report(&rdir);
        tally.plotted += 1;
    } else {
        let _ = navrec::experiment::report::build(&rdir);
    }
    tally.reported += 1;
    lap(tally, 3, &mut since);
    // replay to a file (for a sample: a Rerun stream costs tens of ms)
    if i.is_multiple_of(50) || (!r.warnings.is_empty() && i.is_multiple_of(5)) {
        let rrd = dir.join(format!("replay-{}.rrd", i % 8));
        let target = navrec::replay::Target::Save(rrd.clone());
        let _ = navrec::replay::replay(std::slice::from_ref(&r), &target);
        let _ = std::fs::remove_file(rrd);
        tally.replayed += 1;
    }
    lap(tally, 4, &mut since);
    Ok(())
}

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn mutated_recordings_never_panic_hang_or_allocate_without_bound() {
    let inputs = env_or("NAVREC_FUZZ_INPUTS", 10_000) as usize;
    let seed = env_or("NAVREC_FUZZ_SEED", 12);
    let bases = bases();
    let threads = 2;
    let failures: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let tallies: Mutex<Vec<Tally>> = Mutex::new(Vec::new());
    let current: Vec<Mutex<String>> = (0..threads).map(|_| Mutex::new(String::new())).collect();
    let (done_tx, done_rx) = mpsc::channel::<()>();
    let started = std::time::Instant::now();
    std::thread::scope(|s| {
        for t in 0..threads {
            let (bases, failures, tallies, current) = (&bases, &failures, &tallies, &current);
            let done_tx = done_tx.clone();
            s.spawn(move || {
                let dir = common::tmpdir();
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (t as u64) << 32);
                let mut tally = Tally::default();
                for i in (t..inputs).step_by(threads) {
                    let base = &bases[i % bases.len()];
                    let made = std::time::Instant::now();
                    let input = make_input(i, base, dir.path(), &mut rng);
                    tally.secs[0] += made.elapsed().as_secs_f64();
                    *current[t].lock().unwrap() = format!("input {i}: {}", input.what);
                    let r = catch_unwind(AssertUnwindSafe(|| {
                        exercise(&input, base, i, dir.path(), &mut rng, &mut tally)
                    }));
                    let fail = match r {
                        Ok(Ok(())) => None,
                        Ok(Err(e)) => Some(e),
                        Err(p) => Some(format!(
                            "panic: {}",
                            p.downcast_ref::<String>()
                                .cloned()
                                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                                .unwrap_or_default()
                        )),
                    };
                    if let Some(f) = fail {
                        failures
                            .lock()
                            .unwrap()
                            .push(format!("input {i} ({}): {f}", input.what));
                    }
                    let _ = done_tx.send(());
                }
                tallies.lock().unwrap().push(tally);
            });
        }
        drop(done_tx);
        // Watchdog: every input must finish within a generous bound (a hang, not a speed
        // check: inputs take milliseconds).
        loop {
            match done_rx.recv_timeout(Duration::from_secs(60)) {
                Ok(()) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    let now: Vec<String> =
                        current.iter().map(|c| c.lock().unwrap().clone()).collect();
                    eprintln!("fuzz: no input finished for 60 s (seed {seed}): {now:?}");
                    std::process::exit(101);
                }
            }
        }
    });
    let mut total = Tally::default();
    for t in tallies.into_inner().unwrap() {
        total.read_ok += t.read_ok;
        total.with_warnings += t.with_warnings;
        total.replayed += t.replayed;
        total.reported += t.reported;
        total.plotted += t.plotted;
        for k in 0..5 {
            total.secs[k] += t.secs[k];
        }
        for (k, n) in t.read_err {
            *total.read_err.entry(k).or_default() += n;
        }
    }
    eprintln!(
        "fuzz: {inputs} inputs (seed {seed}) in {:.1} s: {} read ({} with warnings; {} reported, {} with plots, {} replayed), errors: {:#?}; largest allocation {} bytes; seconds making, reading, analysing, reporting, replaying: {:.1?}",
        started.elapsed().as_secs_f64(),
        total.read_ok,
        total.with_warnings,
        total.reported,
        total.plotted,
        total.replayed,
        total.read_err,
        PEAK_ALLOCATION.load(Ordering::Relaxed),
        total.secs
    );
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {inputs} inputs broke the contract (seed {seed}); the first ones:\n{}",
        failures.len(),
        failures
            .iter()
            .take(15)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    // The mutator must reach both sides: files that read and files that are refused.
    assert!(
        total.read_ok > inputs / 50,
        "too few inputs read: {total:?}"
    );
    assert!(
        total.read_err.values().sum::<usize>() > inputs / 4,
        "too few inputs refused: {total:?}"
    );
}

/// A few damaged files through the binary: a clear error and exit code 2, never a crash.
#[test]
fn the_binary_refuses_damaged_files_with_exit_code_2() {
    let d = common::tmpdir();
    let base = std::fs::read(common::root().join("recordings/flc-n8-s1000011.mcap")).unwrap();
    let mut flipped = base.clone();
    // The high byte of the first chunk's uncompressed size (u64 before the u32 CRC and the
    // compression string's length): the flipped bit claims exabytes.
    let k = base
        .windows(4)
        .position(|w| w == b"zstd")
        .expect("a zstd chunk")
        - 9;
    flipped[k] ^= 0x80;
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated", base[..base.len() / 2].to_vec()),
        ("flipped", flipped),
        ("empty", Vec::new()),
    ];
    for (name, bytes) in cases {
        let p = d.path().join(format!("{name}.mcap"));
        std::fs::write(&p, bytes).unwrap();
        let f = p.to_str().unwrap();
        for args in [
            vec!["inspect", f],
            vec!["explain", f],
            vec!["diff", f, f],
            vec!["replay", f, "--save", "/dev/null/x.rrd"],
        ] {
            let o = common::navrec(&args);
            assert_eq!(
                common::code(&o),
                2,
                "{name} {args:?}: {}",
                common::stderr(&o)
            );
            assert!(
                common::stderr(&o).contains(f),
                "{name} {args:?}: {}",
                common::stderr(&o)
            );
        }
    }
    let o = common::navrec(&["report", d.path().to_str().unwrap()]);
    assert_eq!(common::code(&o), 2, "{}", common::stderr(&o));
    assert!(
        common::stderr(&o).contains("none of the 3 recordings"),
        "{}",
        common::stderr(&o)
    );
}
