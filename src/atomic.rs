//! Atomic file output, the one way navrec writes a file: a temporary file in the destination's
//! folder, fsynced, renamed over the destination, then the folder fsynced. A reader (or a
//! crash, or Ctrl-C) sees either the old file or the complete new one, never half of one.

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
        let dir = dir_of(dest);
        if !dir.is_dir() {
            return Err(err(
                std::io::ErrorKind::NotFound,
                format!("directory {} does not exist", dir.display()),
            ));
        }
        if dest.is_dir() {
            return Err(err(
                std::io::ErrorKind::IsADirectory,
                "the output path is a directory".into(),
            ));
        }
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
        })
    }

    /// The temporary path to write to.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The destination.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Creates (truncates) the temporary file.
    pub fn create(&self) -> Result<File, WriteError> {
        File::create(&self.tmp).map_err(|e| WriteError::new(&self.tmp, e))
    }

    /// Fsyncs the temporary file, renames it over the destination and fsyncs the folder.
    pub fn commit(mut self) -> Result<PathBuf, WriteError> {
        sync_file(&self.tmp)?;
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| WriteError::new(&self.dest, e))?;
        self.done = true;
        crate::interrupt::unregister_temp(&self.tmp);
        sync_dir(&dir_of(&self.dest))?;
        Ok(self.dest.clone())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
            crate::interrupt::unregister_temp(&self.tmp);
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
    if !t.path().is_file() {
        anyhow::bail!("{} was not written", path.display());
    }
    t.commit()?;
    Ok(v)
}

/// Commits several temporary files: all of them are complete before the first rename, so
/// the destinations are replaced together (a failure part-way is reported, naming what was
/// already replaced).
pub fn commit_all(files: Vec<TempFile>) -> Result<Vec<PathBuf>, WriteError> {
    for t in &files {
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
    }

    #[test]
    fn a_missing_folder_is_a_clear_error() {
        let e = write(Path::new("/nonexistent-navrec-dir/x.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
    }
}
