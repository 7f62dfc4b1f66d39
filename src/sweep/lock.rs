//! The lock of a point being run, so that two runners of one folder never run one point at
//! once.

use std::path::{Path, PathBuf};

/// A point being run by this process: `DIR/points/<id>.lock` (beside the point's folder,
/// which is emptied) holds its pid, created exclusively, so that two runners of one folder
/// (two `sweep run`s, or a `sweep run` beside Slurm tasks) never run the same point at once.
/// The lock holds `host pid`; a lock of this host whose process is gone (Linux's /proc) is
/// stale and taken over; one of another host is left alone (remove it by hand if its node
/// died). Removed on drop.
pub(super) struct PointLock(PathBuf);

/// This machine's name (Linux's /proc; `localhost` where it cannot be read).
pub(super) fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty() && !h.contains(char::is_whitespace))
        .unwrap_or_else(|| "localhost".into())
}

/// Whether process `pid` is alive (None where that cannot be told: no /proc).
fn pid_alive(pid: u32) -> Option<bool> {
    let proc_ = Path::new("/proc");
    proc_.is_dir().then(|| proc_.join(pid.to_string()).exists())
}

impl PointLock {
    /// Takes the lock of point `id`, or None when a live process holds it.
    pub(super) fn take(dir: &Path, id: &str) -> anyhow::Result<Option<Self>> {
        let path = dir.join("points").join(format!("{id}.lock"));
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    write!(f, "{} {}", host(), std::process::id())?;
                    return Ok(Some(PointLock(path)));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    // A lock that cannot be read, or is empty (its taker has not written it
                    // yet), names no process: it is held, not stale.
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut words = text.split_whitespace();
                    let (h, pid) = (words.next(), words.next().and_then(|p| p.parse().ok()));
                    let here = h == Some(host().as_str());
                    match pid.filter(|_| here).and_then(pid_alive) {
                        Some(false) => {
                            // Stale: its process is gone.
                            let _ = std::fs::remove_file(&path);
                        }
                        _ => return Ok(None),
                    }
                }
                Err(e) => return Err(anyhow::anyhow!("cannot create {}: {e}", path.display())),
            }
        }
        Ok(None)
    }
}

impl Drop for PointLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}
