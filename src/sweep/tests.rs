use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use super::lock::host;
use super::*;
use crate::interrupt::Stop;

/// The syntax of a job with the options `a`, `b`, `c` (values) and `flag`: `c = "bad"` does
/// not parse; every other point parses into the same small training (never run here).
struct Fake;

impl JobSyntax for Fake {
    fn options(&self, _: Job) -> Vec<String> {
        ["a", "b", "c", "flag", "out"].map(String::from).to_vec()
    }
    fn reserved(&self, _: Job) -> Vec<String> {
        ["out", "output", "force", "quiet", "threads", "help"]
            .map(String::from)
            .to_vec()
    }
    fn parse(&self, _: Job, o: &BTreeMap<String, OptValue>) -> anyhow::Result<PointJob> {
        if o.get("c") == Some(&OptValue::Text("bad".into())) {
            anyhow::bail!("c must not be bad");
        }
        let t = crate::train::TrainOptions::paper(crate::control::Approach::GaFlc, 0, 1);
        Ok(PointJob::Train(Box::new(t)))
    }
    fn command(&self, _: Job, _: &BTreeMap<String, OptValue>, _: &Path) -> String {
        "fake".into()
    }
}

fn fake() -> Fake {
    Fake
}

/// The manifest of the sweep file `text` (a training job with the fake syntax).
fn manifest(text: &str) -> Manifest {
    plan(text, &fake()).expect("a valid sweep file").manifest
}

/// The work of one point: fails when its `b` is "fail", else writes `out.txt` with its
/// options; each run is counted in `ran`.
struct Writes<'a> {
    options: &'a BTreeMap<String, OptValue>,
    ran: &'a Mutex<Vec<String>>,
}

impl Work for Writes<'_> {
    fn run(
        &self,
        dir: &Path,
        _: bool,
        _: &dyn crate::experiment::Observer,
        _: &Stop,
    ) -> anyhow::Result<()> {
        self.ran
            .lock()
            .unwrap()
            .push(point_id(Job::Train, self.options));
        if self.options.get("b") == Some(&OptValue::Text("fail".into())) {
            anyhow::bail!("b said fail");
        }
        std::fs::write(dir.join("out.txt"), format!("{:?}", self.options))?;
        Ok(())
    }
}

/// The work of every point of `m`.
fn works<'a>(m: &'a Manifest, ran: &'a Mutex<Vec<String>>) -> Vec<Writes<'a>> {
    m.points
        .iter()
        .map(|p| Writes {
            options: &p.options,
            ran,
        })
        .collect()
}

/// The points `indices` with their work, to run.
fn jobs<'a>(w: &'a [Writes<'a>], indices: &[usize]) -> Vec<(usize, &'a dyn Work)> {
    indices.iter().map(|&i| (i, &w[i] as &dyn Work)).collect()
}

fn parse(text: &str) -> Result<SweepSpec, SweepError> {
    file::parse(text, &fake())
}

#[test]
fn axes_form_a_product_and_zips_go_together() {
    let s = parse(
        "job = \"train\"\n[base]\nc = 3\n[axes]\na = [1, 2, 3]\n[zip.pair]\nb = [\"x\", \"y\"]\nflag = [true, false]\n",
    )
    .unwrap();
    let p = points(&s).unwrap();
    assert_eq!(p.len(), 6, "3 values of a x 2 pairs");
    let pairs: std::collections::BTreeSet<(String, String)> = p
        .iter()
        .map(|p| (p.options["b"].to_string(), p.options["flag"].to_string()))
        .collect();
    assert_eq!(
        pairs,
        [("x", "true"), ("y", "false")]
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .into_iter()
            .collect(),
        "a zip pairs its values, never crosses them"
    );
    assert!(p
        .iter()
        .all(|p| p.options["c"] == OptValue::Text("3".into())));
}

#[test]
fn a_point_id_is_its_options_not_its_position() {
    let small = points(&parse("job = \"train\"\n[axes]\na = [1, 2]\n").unwrap()).unwrap();
    let grown = points(&parse("job = \"train\"\n[axes]\na = [0, 2, 1, 5]\n").unwrap()).unwrap();
    for p in &small {
        assert!(
            grown.iter().any(|g| g.id == p.id && g.options == p.options),
            "point a={} keeps its id when the grid grows",
            p.options["a"]
        );
    }
    // A flag that is off is the same point as no flag at all.
    let mut o = small[0].options.clone();
    let id = point_id(Job::Train, &o);
    o.insert("flag".into(), OptValue::Flag(false));
    assert_eq!(point_id(Job::Train, &o), id);
    o.insert("flag".into(), OptValue::Flag(true));
    assert_ne!(point_id(Job::Train, &o), id);
    assert_ne!(
        point_id(Job::Experiment, &small[0].options),
        id,
        "the job is part of the id"
    );
}

#[test]
fn bad_files_are_errors_with_the_key_and_its_line() {
    let cases = [
        ("job = \"train\"\n[base]\na = 1\nzzz = 2\n", 4, "zzz"),
        ("job = \"train\"\n[axes]\na = []\n", 3, "empty"),
        ("job = \"train\"\n[axes]\na = [1, 1]\n", 0, "same options"),
        (
            "job = \"train\"\n[base]\na = 1\n[axes]\na = [1, 2]\n",
            5,
            "both",
        ),
        (
            "job = \"train\"\n[zip.z]\na = [1, 2]\nb = [1]\n",
            4,
            "equal lengths",
        ),
        (
            "job = \"train\"\n[base]\nout = \"x\"\n",
            3,
            "set by the sweep",
        ),
        ("job = \"nope\"\n", 1, "experiment"),
        (
            "job = \"train\"\ncommand = \"rm -rf /\"\n",
            2,
            "unknown key",
        ),
        ("job = \"train\"\n[axes\n", 2, ""),
    ];
    for (text, line, word) in cases {
        let e = parse(text).and_then(|s| points(&s).map(|_| ()));
        let e = match e {
            Err(e) => e.to_string(),
            Ok(()) => panic!("{text:?} was accepted"),
        };
        assert!(e.contains(word), "{text:?}: {e}");
        if line > 0 {
            assert!(e.starts_with(&format!("line {line}:")), "{text:?}: {e}");
        }
    }
}

#[test]
fn an_invalid_value_stops_the_plan_before_anything_runs() {
    let e = plan("job = \"train\"\n[axes]\nc = [\"ok\", \"bad\"]\n", &fake()).unwrap_err();
    assert!(format!("{e:#}").contains("c must not be bad"), "{e:#}");
    // The error names the point by its axes, as a person finds it in the sweep file.
    assert!(format!("{e:#}").contains("(c=bad)"), "{e:#}");
    let mut axes = BTreeMap::new();
    assert_eq!(axes_text(&axes), "no axes");
    axes.insert("seed".to_string(), "3".to_string());
    axes.insert("obstacle-speed".to_string(), "0.1,0.3".to_string());
    assert_eq!(axes_text(&axes), "obstacle-speed=0.1,0.3, seed=3");
}

#[test]
fn points_resume_and_a_failure_does_not_stop_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest("job = \"train\"\n[axes]\nb = [\"1\", \"fail\", \"3\"]\n");
    write_manifest(dir.path(), &m, false).unwrap();
    let ran_list = Mutex::new(Vec::new());
    let w = works(&m, &ran_list);
    let all = jobs(&w, &[0, 1, 2]);
    let silent = crate::experiment::Silent;
    let run_all = || {
        run_points(
            dir.path(),
            &m,
            &all,
            false,
            &silent,
            &|_, _| {},
            &Stop::new(),
        )
    };
    let ran = run_all().unwrap();
    assert_eq!((ran.done, ran.failed.len(), ran.skipped), (2, 1, 0));
    let st = status(dir.path(), &m);
    assert_eq!(
        (st.done.len(), st.failed.len(), st.missing.len()),
        (2, 1, 0)
    );
    assert!(st.failed[0].error.contains("b said fail"));
    // What `sweep status` and a failed run print of it, and its JSON: the id, then the error.
    let failed = &st.failed[0];
    assert_eq!(failed.id, m.points[1].id);
    assert_eq!(
        failed.to_string(),
        format!("{}: {}", m.points[1].id, failed.error)
    );
    assert_eq!(
        serde_json::to_value(failed).unwrap(),
        serde_json::json!([m.points[1].id, failed.error])
    );
    assert_eq!(
        st.tasks_to_rerun,
        vec![1],
        "one task per point; the failed one reruns"
    );
    // A second run reruns only the failed point.
    ran_list.lock().unwrap().clear();
    let ran = run_all().unwrap();
    assert_eq!((ran.done, ran.failed.len(), ran.skipped), (0, 1, 2));
    assert_eq!(*ran_list.lock().unwrap(), vec![m.points[1].id.clone()]);
    // A marker removed by hand makes the point missing, and it runs again.
    std::fs::remove_file(point_dir(dir.path(), &m.points[0].id).join(DONE)).unwrap();
    assert_eq!(status(dir.path(), &m).missing, vec![m.points[0].id.clone()]);
}

#[test]
fn a_folder_of_another_sweep_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let a = manifest("job = \"train\"\n[axes]\na = [1, 2]\n");
    let b = manifest("job = \"train\"\n[axes]\na = [1, 2, 3]\n");
    write_manifest(dir.path(), &a, false).unwrap();
    write_manifest(dir.path(), &a, false).unwrap();
    let e = write_manifest(dir.path(), &b, false).unwrap_err();
    assert!(e.to_string().contains("another sweep"), "{e}");
    write_manifest(dir.path(), &b, true).unwrap();
    assert_eq!(read_manifest(dir.path()).unwrap(), b);
    let other = tempfile::tempdir().unwrap();
    std::fs::write(other.path().join("x"), "").unwrap();
    assert!(
        write_manifest(other.path(), &a, false).is_err(),
        "a foreign non-empty folder"
    );
}

#[test]
fn arrays_split_at_the_max_size_and_lists_compress() {
    let b = slurm::blocks(10, 4);
    assert_eq!(
        b.iter().map(|b| (b.offset, b.tasks)).collect::<Vec<_>>(),
        vec![(0, 4), (4, 4), (8, 2)]
    );
    assert_eq!(slurm::blocks(0, 4), vec![]);
    assert_eq!(slurm::array_list(&[0, 1, 2, 3], Some(2)), "0-3%2");
    assert_eq!(slurm::array_list(&[1, 3, 4, 5, 9], None), "1,3-5,9");
    assert_eq!(
        slurm::parse_max_array_size(
            "AuthType = auth/munge\nMaxArraySize            = 4\nMaxJobCount = 10000\n"
        ),
        Some(4)
    );
    assert_eq!(slurm::parse_max_array_size("nothing"), None);
    assert_eq!(slurm::shell_quote("/tmp/a b/it's"), "'/tmp/a b/it'\\''s'");
    assert_eq!(slurm::shell_quote("/plain/path-1.x"), "/plain/path-1.x");
}

#[test]
fn packing_by_minutes_keeps_cheap_points_together() {
    let m = manifest("job = \"train\"\n[axes]\na = [1, 2, 3, 4, 5]\n");
    assert_eq!(
        slurm::pack(&m, slurm::Packing::PointsPerTask(2)),
        vec![vec![0, 1], vec![2, 3], vec![4]]
    );
    // A point of the fake job costs a ga-flc training at the paper's budget (540,000 runs,
    // 108 s at the planning rate): 5 minutes hold two of them.
    let t = slurm::pack(
        &m,
        slurm::Packing::TaskMinutes {
            minutes: 5.0,
            cpus: 1,
        },
    );
    assert_eq!(t, vec![vec![0, 1], vec![2, 3], vec![4]]);
    let t = slurm::pack(
        &m,
        slurm::Packing::TaskMinutes {
            minutes: 0.1,
            cpus: 1,
        },
    );
    assert_eq!(
        t.len(),
        5,
        "a point larger than the budget is a task of its own"
    );
}

#[test]
fn a_point_locked_by_a_live_process_is_left_to_it_and_a_stale_lock_is_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest("job = \"train\"\n[axes]\nb = [\"1\", \"2\"]\n");
    let ran_list = Mutex::new(Vec::new());
    let w = works(&m, &ran_list);
    let silent = crate::experiment::Silent;
    write_manifest(dir.path(), &m, false).unwrap();
    // This test's own process holds point 0 (as another runner would); point 1 has the lock
    // of a process that is gone.
    let lock = |i: usize| {
        dir.path()
            .join("points")
            .join(format!("{}.lock", m.points[i].id))
    };
    let run = || {
        run_points(
            dir.path(),
            &m,
            &jobs(&w, &[0, 1]),
            false,
            &silent,
            &|_, _| {},
            &Stop::new(),
        )
    };
    std::fs::write(lock(0), format!("{} {}", host(), std::process::id())).unwrap();
    std::fs::write(lock(1), format!("{} 4294967294", host())).unwrap();
    let ran = run().unwrap();
    assert_eq!((ran.busy, ran.done), (1, 1), "{ran:?}");
    assert_eq!(status(dir.path(), &m).missing, vec![m.points[0].id.clone()]);
    assert!(lock(0).exists(), "another runner's lock is never removed");
    assert!(!lock(1).exists(), "a lock is removed when its point ends");
    std::fs::remove_file(lock(0)).unwrap();
    let ran = run().unwrap();
    assert_eq!((ran.done, ran.skipped, ran.busy), (1, 1, 0));
}

#[test]
fn a_manifest_of_another_format_a_newer_version_or_a_task_without_its_point_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest("job = \"train\"\n[axes]\na = [1, 2, 3]\n");
    write_manifest(dir.path(), &m, false).unwrap();
    assert_eq!(read_manifest(dir.path()).unwrap(), m);
    let refused = |edit: &dyn Fn(&mut Manifest), says: &str| {
        let mut bad = m.clone();
        edit(&mut bad);
        let d = tempfile::tempdir().unwrap();
        std::fs::write(
            d.path().join(MANIFEST),
            serde_json::to_string(&bad).unwrap(),
        )
        .unwrap();
        let e = read_manifest(d.path()).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    };
    refused(&|m| m.format = "navrec-other".into(), "format navrec-other");
    refused(&|m| m.version = MANIFEST_VERSION + 1, "version 2 is not");
    refused(
        &|m| m.tasks[1] = vec![3],
        "a task names a point that does not exist",
    );
    refused(
        &|m| m.tasks.push(vec![0, 5]),
        "a task names a point that does not exist",
    );
    // The current version and the last point are fine.
    let mut ok = m.clone();
    ok.tasks = vec![vec![0, 1, 2]];
    write_manifest(dir.path(), &ok, false).unwrap();
    assert_eq!(read_manifest(dir.path()).unwrap().tasks, [vec![0, 1, 2]]);
    // Not a sweep folder, and not JSON.
    let empty = tempfile::tempdir().unwrap();
    let e = read_manifest(empty.path()).unwrap_err().to_string();
    assert!(e.contains("is not a sweep folder"), "{e}");
    std::fs::write(empty.path().join(MANIFEST), "{").unwrap();
    let e = read_manifest(empty.path()).unwrap_err().to_string();
    assert!(e.contains("is not a valid sweep manifest"), "{e}");
}

#[test]
fn points_and_tasks_are_found_by_id_and_number_and_a_file_is_not_a_folder() {
    let m = manifest("job = \"train\"\n[axes]\na = [1, 2, 3]\n");
    let dir = Path::new("/sweeps/s");
    for (i, p) in m.points.iter().enumerate() {
        assert_eq!(point_index(&m, dir, &p.id).unwrap(), i);
        assert_eq!(task_points(&m, i).unwrap(), [i]);
    }
    let e = point_index(&m, dir, "nope").unwrap_err().to_string();
    assert_eq!(e, "no point nope in /sweeps/s");
    let e = task_points(&m, 3).unwrap_err().to_string();
    assert_eq!(e, "task 3 does not exist: this sweep has 3 tasks (0 to 2)");
    assert_eq!(point_dir(dir, "p-1"), Path::new("/sweeps/s/points/p-1"));
    // A file where the folder should be; a foreign non-empty folder with --force.
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("f");
    std::fs::write(&file, "x").unwrap();
    let e = write_manifest(&file, &m, true).unwrap_err().to_string();
    assert!(e.contains("is not a folder"), "{e}");
    let other = tempfile::tempdir().unwrap();
    std::fs::write(other.path().join("x"), "").unwrap();
    let e = write_manifest(other.path(), &m, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("is not empty and not a sweep folder"), "{e}");
    write_manifest(other.path(), &m, true).unwrap();
    assert!(other.path().join("points").is_dir());
    assert_eq!(read_manifest(other.path()).unwrap(), m);
    // The manifest is written as pretty JSON with a final newline.
    let text = std::fs::read_to_string(other.path().join(MANIFEST)).unwrap();
    assert!(
        text.ends_with("}\n") && text.contains("\n  \"format\""),
        "{text}"
    );
}

/// Work that asks its stop to stop (a second Ctrl-C arriving while it runs), then succeeds.
struct StopsIt;

impl Work for StopsIt {
    fn run(
        &self,
        dir: &Path,
        _: bool,
        _: &dyn crate::experiment::Observer,
        stop: &Stop,
    ) -> anyhow::Result<()> {
        stop.request();
        std::fs::write(dir.join("out.txt"), "partial")?;
        Ok(())
    }
}

/// Keeps this thread busy until the process has used `cpu_s` seconds of CPU time, or 20 s
/// have passed; returns the process's CPU time then.
fn use_cpu_until(cpu_s: f64) -> f64 {
    let started = std::time::Instant::now();
    let mut x = 0u64;
    let mut used = process_cpu_s().expect("Linux's /proc/self/stat");
    while used < cpu_s && started.elapsed().as_secs_f64() < 20.0 {
        for i in 0..100_000u64 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
        }
        used = process_cpu_s().unwrap();
    }
    std::hint::black_box(x);
    used
}

#[test]
fn a_point_runs_in_its_emptied_folder_and_a_stop_leaves_it_neither_done_nor_failed() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest("job = \"train\"\n[axes]\nb = [\"1\", \"2\"]\n");
    write_manifest(dir.path(), &m, false).unwrap();
    let ran_list = Mutex::new(Vec::new());
    let w = works(&m, &ran_list);
    let silent = crate::experiment::Silent;
    // A file left by an earlier, killed run of point 0 is removed before it runs again.
    let d0 = point_dir(dir.path(), &m.points[0].id);
    std::fs::create_dir_all(&d0).unwrap();
    std::fs::write(d0.join("stale.mcap"), "old").unwrap();
    let seen = Mutex::new(Vec::new());
    let progress = |p: &Point, r: &PointRun| seen.lock().unwrap().push((p.id.clone(), r.clone()));
    // The run's CPU time is what the process used during it, not since it started: make
    // the process have used some before.
    use_cpu_until(0.1);
    let before = process_cpu_s().unwrap();
    let ran = run_points(
        dir.path(),
        &m,
        &jobs(&w, &[0]),
        false,
        &silent,
        &progress,
        &Stop::new(),
    )
    .unwrap();
    let after = process_cpu_s().unwrap();
    assert_eq!(ran.done, 1);
    assert!(
        ran.cpu_s
            .is_some_and(|c| c >= 0.0 && c <= after - before + 1e-9),
        "{ran:?}: {before} -> {after}"
    );
    assert!(!d0.join("stale.mcap").exists());
    assert!(d0.join("out.txt").exists());
    // The point's own description, and its marker with what it cost.
    let written: Point =
        serde_json::from_str(&std::fs::read_to_string(d0.join("point.json")).unwrap()).unwrap();
    assert_eq!(written, m.points[0]);
    let PointState::Done(marker) = state(dir.path(), &m.points[0].id) else {
        panic!("point 0 is not done");
    };
    assert_eq!(marker.id, m.points[0].id);
    assert!(
        marker.wall_s >= 0.0 && marker.wall_s <= ran.wall_s,
        "{marker:?} {ran:?}"
    );
    {
        let seen = seen.lock().unwrap();
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].0, m.points[0].id);
        assert!(matches!(seen[0].1, PointRun::Done { wall_s } if wall_s == marker.wall_s));
    }
    // Draining (a first Ctrl-C): no point starts, and none is marked.
    let drained = Stop::new();
    drained.request_drain();
    let ran = run_points(
        dir.path(),
        &m,
        &jobs(&w, &[0, 1]),
        false,
        &silent,
        &|_, _| {},
        &drained,
    )
    .unwrap();
    assert_eq!((ran.skipped, ran.stopped, ran.done), (1, 1, 0), "{ran:?}");
    assert!(!point_dir(dir.path(), &m.points[1].id).exists());
    // Stopped while it ran: it ran, returned, and is still not done (it runs again).
    let stop = Stop::new();
    let r = run_point(dir.path(), &m, 1, &StopsIt, false, &silent, &stop).unwrap();
    assert_eq!(r, PointRun::Stopped);
    assert_eq!(state(dir.path(), &m.points[1].id), PointState::Missing);
    assert_eq!(status(dir.path(), &m).missing, vec![m.points[1].id.clone()]);
    assert_eq!(*ran_list.lock().unwrap(), vec![m.points[0].id.clone()]);
}

#[test]
fn the_process_cpu_time_grows_with_work_done() {
    let before = process_cpu_s().expect("Linux's /proc/self/stat");
    // Work until the process has used 0.2 s more (ticks of 10 ms), or 20 s have passed.
    let started = std::time::Instant::now();
    let after = use_cpu_until(before + 0.2);
    let wall = started.elapsed().as_secs_f64();
    let used = after - before;
    // At least what was asked (compared as the loop compares it: `after - before` can round
    // below 0.2, e.g. 4.13 - 3.93), and at most what every core (this test's thread and the
    // other tests' threads of the process) could do in that time.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    assert!(before >= 0.0, "{before}");
    assert!(after >= before + 0.2, "{before} -> {after} in {wall} s");
    assert!(
        used <= cores * wall + 0.05,
        "{before} -> {after} in {wall} s"
    );
    // The same count, read from the stat line's 14th and 15th fields (utime, stime).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap();
    let fields: Vec<&str> = stat.split(") ").nth(1).unwrap().split(' ').collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    let now = process_cpu_s().unwrap();
    assert!(
        ticks / 100.0 >= after && ticks / 100.0 <= now,
        "{ticks} {after} {now}"
    );
    assert!(wall > 0.0);
}

#[test]
fn only_an_experiments_run_recordings_are_removed_from_a_point() {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "default_n4_s1.mcap",
        "ga-flc.train.mcap",
        "ga-flc.json",
        "table.csv",
    ] {
        std::fs::write(dir.path().join(f), "x").unwrap();
    }
    remove_run_recordings(dir.path()).unwrap();
    let mut left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["ga-flc.json", "ga-flc.train.mcap", "table.csv"]);
    let e = remove_run_recordings(&dir.path().join("nowhere")).unwrap_err();
    assert!(format!("{e:#}").starts_with("cannot read "), "{e:#}");
}
