//! Atomic file output, the one way navrec writes a file: a temporary file in the destination's
//! folder, fsynced, renamed over the destination, then the folder fsynced. A reader (or a
//! crash, or Ctrl-C) sees either the old file or the complete new one, never half of one.
//!
//! What is not a regular file is never replaced: a symbolic link is written through (the
//! temporary file goes next to the link's final target, which is replaced), and a FIFO, a
//! character device or `-` (standard output) is written directly as a stream, a failed write
//! reported (`/dev/full`: "No space left on device"). A writer that needs to seek asks
//! [`TempFile::is_stream`]. Stale temporary files of processes that are gone (a `kill -9`)
//! are removed from a folder the first time this process writes into it.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A write that failed, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

impl WriteError {
    fn new(path: &Path, source: std::io::Error) -> Self {
        Self {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A temporary file that becomes `dest` on [`TempFile::commit`]. Dropped without a commit
/// (an error, a panic, Ctrl-C), it is removed and `dest` is left as it was. While it exists
/// it is registered with [`crate::interrupt`], so an immediate exit still removes it.
#[derive(Debug)]
pub struct TempFile {
    tmp: PathBuf,
    dest: PathBuf,
    done: bool,
    target: Target,
}

/// Where the bytes go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    /// A temporary file renamed over the destination (a regular file or a new path).
    Replace,
    /// The destination itself, written as a stream (a FIFO, a character device, a socket).
    Stream,
    /// Standard output (`-`).
    Stdout,
}

/// The path that names standard output.
pub const STDOUT: &str = "-";

/// Follows symbolic links to the final target (which need not exist yet).
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = if to.is_absolute() {
                    to
                } else {
                    dir_of(&p).join(to)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// Removes `.<name>.<pid>.<n>.partial*` files in `dir` whose process is gone, once per
/// folder and process (Linux: a process is alive while /proc/<pid> exists; elsewhere
/// nothing is removed).
fn remove_stale_partials(dir: &Path) {
    use std::collections::HashSet;
    use std::sync::Mutex;
    static CLEANED: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);
    if !Path::new("/proc/self").exists() {
        return;
    }
    let key = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    {
        let mut g = CLEANED.lock().unwrap_or_else(|e| e.into_inner());
        if !g.get_or_insert_with(HashSet::new).insert(key) {
            return;
        }
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if let Some(pid) = partial_pid(&name) {
            if pid != me && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// The process id in a temporary file's name `.<name>.<pid>.<n>.partial[.<ext>]`.
fn partial_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let at = rest.rfind(".partial")?;
    let mut parts = rest[..at].rsplitn(3, '.');
    let _n: u64 = parts.next()?.parse().ok()?;
    let pid = parts.next()?.parse().ok()?;
    parts.next().filter(|n| !n.is_empty())?;
    Some(pid)
}

fn dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

impl TempFile {
    /// Reserves `.<name>.<pid>.<n>.partial` next to `dest` (the file is not created here).
    /// Fails if the folder does not exist or `dest` is a directory.
    pub fn new(dest: &Path) -> Result<Self, WriteError> {
        Self::reserve(dest, false)
    }

    /// Like [`TempFile::new`], with `dest`'s extension kept at the end
    /// (`.<name>.<pid>.<n>.partial.<ext>`) for writers that choose the format by extension.
    pub fn new_keeping_extension(dest: &Path) -> Result<Self, WriteError> {
        Self::reserve(dest, true)
    }

    fn reserve(dest: &Path, keep_extension: bool) -> Result<Self, WriteError> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let err = |kind, msg: String| WriteError::new(dest, std::io::Error::new(kind, msg));
        if dest.as_os_str() == STDOUT {
            return Ok(Self {
                tmp: PathBuf::from("/dev/stdout"),
                dest: dest.to_path_buf(),
                done: false,
                target: Target::Stdout,
            });
        }
        let dest = &resolve_links(dest).map_err(|e| WriteError::new(dest, e))?;
        match std::fs::metadata(dest) {
            Ok(m) if m.is_dir() => {
                return Err(err(
                    std::io::ErrorKind::IsADirectory,
                    "the output path is a directory".into(),
                ))
            }
            Ok(m) if !m.is_file() => {
                return Ok(Self {
                    tmp: dest.clone(),
                    dest: dest.clone(),
                    done: false,
                    target: Target::Stream,
                })
            }
            _ => {}
        }
        let dir = dir_of(dest);
        if !dir.is_dir() {
            return Err(err(
                std::io::ErrorKind::NotFound,
                format!("directory {} does not exist", dir.display()),
            ));
        }
        remove_stale_partials(&dir);
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_else(|| "output".into());
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let ext = match dest.extension() {
            Some(e) if keep_extension => format!(".{}", e.to_string_lossy()),
            _ => String::new(),
        };
        let tmp = dir.join(format!(".{name}.{}.{n}.partial{ext}", std::process::id()));
        crate::interrupt::register_temp(&tmp);
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            done: false,
            target: Target::Replace,
        })
    }

    /// Whether the output is a stream (a FIFO, a device, standard output), which cannot seek
    /// and is written in place.
    pub fn is_stream(&self) -> bool {
        self.target != Target::Replace
    }

    /// The temporary path to write to.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The destination.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Creates (truncates) the temporary file, or opens the stream.
    pub fn create(&self) -> Result<File, WriteError> {
        let e = |e| WriteError::new(&self.dest, e);
        match self.target {
            // Created with the registry locked: Ctrl-C's removal comes before or never.
            Target::Replace => crate::interrupt::with_temps(|_| File::create(&self.tmp))
                .map_err(|e| WriteError::new(&self.tmp, e)),
            Target::Stream => std::fs::OpenOptions::new()
                .write(true)
                .open(&self.dest)
                .map_err(e),
            Target::Stdout => stdout_file().map_err(e),
        }
    }

    /// Fsyncs the temporary file, renames it over the destination and fsyncs the folder (a
    /// stream: nothing more to do once written and flushed).
    pub fn commit(mut self) -> Result<PathBuf, WriteError> {
        if self.is_stream() {
            self.done = true;
            return Ok(self.dest.clone());
        }
        sync_file(&self.tmp)?;
        crate::interrupt::with_temps(|temps| {
            std::fs::rename(&self.tmp, &self.dest).map_err(|e| WriteError::new(&self.dest, e))?;
            self.done = true;
            temps.remove(&self.tmp);
            Ok::<_, WriteError>(())
        })?;
        sync_dir(&dir_of(&self.dest))?;
        Ok(self.dest.clone())
    }
}

/// Standard output as a file (the same open file, so `>>` and pipes behave).
#[cfg(unix)]
fn stdout_file() -> std::io::Result<File> {
    use std::os::fd::AsFd;
    Ok(File::from(std::io::stdout().as_fd().try_clone_to_owned()?))
}

#[cfg(not(unix))]
fn stdout_file() -> std::io::Result<File> {
    Err(std::io::Error::other(
        "writing to standard output (-) needs a Unix system",
    ))
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.done && self.target == Target::Replace {
            crate::interrupt::with_temps(|temps| {
                let _ = std::fs::remove_file(&self.tmp);
                temps.remove(&self.tmp);
            });
        }
    }
}

fn sync_file(path: &Path) -> Result<(), WriteError> {
    File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(|e| WriteError::new(path, e))
}

/// Fsyncs a folder so that a rename in it survives a crash (a no-op where folders cannot be
/// opened, e.g. on Windows).
fn sync_dir(dir: &Path) -> Result<(), WriteError> {
    #[cfg(unix)]
    {
        File::open(dir)
            .and_then(|f| f.sync_all())
            .map_err(|e| WriteError::new(dir, e))
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let t = TempFile::new(path)?;
    let mut f = t.create()?;
    f.write_all(bytes)
        .and_then(|_| f.flush())
        .map_err(|e| WriteError::new(t.path(), e))?;
    drop(f);
    t.commit()?;
    Ok(())
}

/// Lets `produce` write the file through a path (for libraries that want a path, like the
/// plotters backends or Rerun's file sink; the temporary path keeps the extension), then
/// commits it. `produce` must have finished and
/// closed the file when it returns. On an error nothing is left behind.
pub fn write_with<T, E>(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<T, E>,
) -> anyhow::Result<T>
where
    E: Into<anyhow::Error>,
{
    let t = TempFile::new_keeping_extension(path)?;
    let v = produce(t.path()).map_err(Into::into)?;
    if !t.is_stream() && !t.path().is_file() {
        anyhow::bail!("{} was not written", path.display());
    }
    t.commit()?;
    Ok(v)
}

/// Commits several temporary files: all of them are complete before the first rename, so
/// the destinations are replaced together (a failure part-way is reported, naming what was
/// already replaced).
pub fn commit_all(files: Vec<TempFile>) -> Result<Vec<PathBuf>, WriteError> {
    for t in files.iter().filter(|t| !t.is_stream()) {
        sync_file(&t.tmp)?;
    }
    let mut done = Vec::new();
    for t in files {
        let dest = t.dest.clone();
        match t.commit() {
            Ok(p) => done.push(p),
            Err(e) if done.is_empty() => return Err(e),
            Err(e) => {
                return Err(WriteError {
                    path: dest,
                    source: std::io::Error::other(format!(
                        "{} (after {} of the files were already replaced)",
                        e.source,
                        done.len()
                    )),
                })
            }
        }
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_replaces_and_leaves_no_temporary_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        write(&p, b"one").unwrap();
        write(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_failed_producer_leaves_the_old_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        write(&p, b"old").unwrap();
        let r = write_with(&p, |tmp| -> anyhow::Result<()> {
            std::fs::write(tmp, b"half")?;
            anyhow::bail!("boom")
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
        // A producer that says it wrote the file but did not: the error says so.
        let e = write_with(&p, |_| anyhow::Ok(())).unwrap_err();
        assert_eq!(e.to_string(), format!("{} was not written", p.display()));
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        // To standard output (`-`) there is no file to find: what it wrote went out.
        assert_eq!(write_with(Path::new(STDOUT), |_| anyhow::Ok(7)).unwrap(), 7);
    }

    #[test]
    fn a_symlink_is_written_through_to_its_target() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("sub/real.txt");
        std::fs::create_dir(d.path().join("sub")).unwrap();
        std::fs::write(&target, b"old").unwrap();
        let link = d.path().join("link.txt");
        std::os::unix::fs::symlink("sub/real.txt", &link).unwrap();
        write(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        // A dangling link creates its target.
        let dangling = d.path().join("dangling.txt");
        std::os::unix::fs::symlink("sub/new.txt", &dangling).unwrap();
        write(&dangling, b"x").unwrap();
        assert_eq!(std::fs::read(d.path().join("sub/new.txt")).unwrap(), b"x");
        assert!(std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[test]
    fn a_fifo_is_written_as_a_stream_and_stays_a_fifo() {
        let d = tempfile::tempdir().unwrap();
        let fifo = d.path().join("pipe");
        let ok = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(ok.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write(&fifo, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    /// A node in `dir` like the device `/dev/NAME` (character device 1, `minor`), of the
    /// test's own where mknod is allowed (as root), so that code that wrongly replaces its
    /// output replaces this one, not the system's, which other tests write to meanwhile (a
    /// mutation run replaced /dev/full once); the system's elsewhere.
    fn device(dir: &Path, name: &str, minor: u32) -> PathBuf {
        let node = dir.join(name);
        let own = std::process::Command::new("mknod")
            .arg("-m666")
            .arg(&node)
            .args(["c", "1", &minor.to_string()])
            .status()
            .is_ok_and(|s| s.success());
        if own {
            node
        } else {
            Path::new("/dev").join(name)
        }
    }

    #[test]
    fn a_full_device_is_an_error_and_is_not_replaced() {
        let d = tempfile::tempdir().unwrap();
        let full = device(d.path(), "full", 7);
        let e = write(&full, &[0u8; 100_000]).unwrap_err();
        assert!(e.to_string().contains("No space left"), "{e}");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&full)
            .unwrap()
            .file_type()
            .is_char_device());
    }

    #[test]
    fn a_bare_file_name_is_in_the_current_folder() {
        assert_eq!(dir_of(Path::new("out.mcap")), PathBuf::from("."));
        assert_eq!(dir_of(Path::new("a/out.mcap")), PathBuf::from("a"));
        assert_eq!(dir_of(Path::new("/out.mcap")), PathBuf::from("/"));
    }

    #[test]
    fn stale_partials_of_dead_processes_are_removed() {
        let d = tempfile::tempdir().unwrap();
        // pid 4194304 is above Linux's pid_max, so never a live process.
        let dead = d.path().join(".a.mcap.4194304.0.partial");
        let dead_ext = d.path().join(".b.png.4194304.3.partial.png");
        let mine = d
            .path()
            .join(format!(".c.{}.9.partial", std::process::id()));
        let other = d.path().join(".notes.partial");
        // pid 1 (init) is alive for as long as the system is: its file is another live
        // writer's, never removed.
        let live = d.path().join(".d.mcap.1.0.partial");
        for p in [&dead, &dead_ext, &mine, &other, &live] {
            std::fs::write(p, b"x").unwrap();
        }
        write(&d.path().join("out.txt"), b"y").unwrap();
        assert!(!dead.exists() && !dead_ext.exists());
        assert!(mine.exists() && other.exists());
        assert!(
            live.exists(),
            "a live process's temporary file is left alone"
        );
        assert_eq!(partial_pid(".a.mcap.12.0.partial"), Some(12));
        assert_eq!(partial_pid(".x.12.0.partial.rrd"), Some(12));
        assert_eq!(partial_pid(".12.0.partial"), None);
        assert_eq!(partial_pid("a.12.0.partial"), None);
    }

    /// A temporary file written for `dest` whose rename must fail: `dest` became a folder
    /// with a file in it after the reservation. Returns the file and its temporary path.
    fn blocked(dest: &Path, bytes: &[u8]) -> (TempFile, PathBuf) {
        let t = TempFile::new(dest).unwrap();
        let mut f = t.create().unwrap();
        f.write_all(bytes).unwrap();
        drop(f);
        std::fs::create_dir(dest).unwrap();
        std::fs::write(dest.join("inside"), b"x").unwrap();
        let tmp = t.path().to_path_buf();
        assert!(tmp.is_file());
        (t, tmp)
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_rename_returns_the_error_and_leaves_no_temporary_file() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("out.txt");
        let (t, tmp) = blocked(&dest, b"new");
        let e = t.commit().unwrap_err();
        assert_eq!(e.path, dest, "{e}");
        assert!(!tmp.exists(), "{} left behind", tmp.display());
        assert_eq!(names(d.path()), ["out.txt"]);
        assert_eq!(std::fs::read(dest.join("inside")).unwrap(), b"x");
        assert!(
            !crate::interrupt::is_registered(&tmp),
            "still registered for removal"
        );
    }

    #[test]
    fn commit_all_with_a_failed_rename_returns_the_error_and_leaves_no_temporary_file() {
        // The first rename fails: nothing is replaced.
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.txt"), d.path().join("b.txt"));
        write(&b, b"old b").unwrap();
        let (ta, tmp_a) = blocked(&a, b"new a");
        let tb = TempFile::new(&b).unwrap();
        std::fs::write(tb.path(), b"new b").unwrap();
        let tmp_b = tb.path().to_path_buf();
        let e = commit_all(vec![ta, tb]).unwrap_err();
        assert_eq!(e.path, a, "{e}");
        assert!(!e.to_string().contains("already replaced"), "{e}");
        assert!(!tmp_a.exists() && !tmp_b.exists());
        assert_eq!(std::fs::read(&b).unwrap(), b"old b");
        assert_eq!(names(d.path()), ["a.txt", "b.txt"]);
        // The second rename fails: the error says what was already replaced.
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.txt"), d.path().join("b.txt"));
        let ta = TempFile::new(&a).unwrap();
        std::fs::write(ta.path(), b"new a").unwrap();
        let (tb, tmp_b) = blocked(&b, b"new b");
        let e = commit_all(vec![ta, tb]).unwrap_err();
        assert_eq!(e.path, b, "{e}");
        assert!(e.to_string().contains("after 1 of the files"), "{e}");
        assert!(!tmp_b.exists(), "{} left behind", tmp_b.display());
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        assert_eq!(names(d.path()), ["a.txt", "b.txt"]);
    }

    #[test]
    fn commit_all_writes_a_device_in_place_beside_the_files_it_renames() {
        // A device cannot be synced (EINVAL): it is written in place, only the files are.
        let d = tempfile::tempdir().unwrap();
        let null = device(d.path(), "null", 3);
        let a = d.path().join("a.txt");
        let (tn, ta) = (TempFile::new(&null).unwrap(), TempFile::new(&a).unwrap());
        assert!(tn.is_stream() && !ta.is_stream());
        std::fs::write(ta.path(), b"new a").unwrap();
        std::fs::write(tn.path(), b"gone").unwrap();
        let done = commit_all(vec![tn, ta]).unwrap();
        assert_eq!(done, [null.clone(), a.clone()]);
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&null)
            .unwrap()
            .file_type()
            .is_char_device());
    }

    #[test]
    fn a_missing_folder_is_a_clear_error() {
        let e = write(Path::new("/nonexistent-navrec-dir/x.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
    }

    #[test]
    fn a_temporary_name_keeps_the_extension_only_when_asked() {
        let d = tempfile::tempdir().unwrap();
        let name = |t: &TempFile| t.path().file_name().unwrap().to_string_lossy().to_string();
        let plain = TempFile::new(&d.path().join("a.mcap")).unwrap();
        assert!(name(&plain).starts_with(".a.mcap."), "{}", name(&plain));
        assert!(name(&plain).ends_with(".partial"), "{}", name(&plain));
        let kept = TempFile::new_keeping_extension(&d.path().join("plot.svg")).unwrap();
        assert!(name(&kept).ends_with(".partial.svg"), "{}", name(&kept));
        // A writer that picks its format by the extension sees the destination's.
        let svg = write_with(&d.path().join("p.svg"), |p| {
            std::fs::write(p, b"<svg/>").map(|_| p.extension().map(|e| e.to_owned()))
        })
        .unwrap();
        assert_eq!(svg.as_deref(), Some(std::ffi::OsStr::new("svg")));
    }

    #[test]
    fn a_folder_as_the_output_is_refused_before_anything_is_written() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("out.mcap");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("kept.txt"), b"kept").unwrap();
        let Err(e) = TempFile::new(&out) else {
            panic!("a folder is not an output file");
        };
        assert!(
            e.to_string().contains("the output path is a directory"),
            "{e}"
        );
        assert_eq!(e.source.kind(), std::io::ErrorKind::IsADirectory);
        let e = write(&out, b"x").unwrap_err();
        assert!(
            e.to_string().contains("the output path is a directory"),
            "{e}"
        );
        assert_eq!(std::fs::read(out.join("kept.txt")).unwrap(), b"kept");
        assert_eq!(
            std::fs::read_dir(d.path()).unwrap().count(),
            1,
            "no temporary file"
        );
    }
}
