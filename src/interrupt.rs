//! The process's one Ctrl-C handler. Long commands (training, experiments) open a
//! [`Scope`]: the first Ctrl-C inside one sets the stop flag, which they check between
//! iterations and runs; a second Ctrl-C, or one outside any scope, removes every temporary
//! output file still open (see [`crate::atomic`]) and exits with 130.
//!
//! The handler runs on its own thread while the work goes on, so the removal and the work's
//! file operations exclude each other: the registry of temporary files is locked while a
//! temporary file is registered, created, committed or removed ([`with_temps`]), and the
//! handler keeps it locked from the removal until the process has ended. A temporary file is
//! then either created before the removal (and removed) or never; a thread that would end the
//! process its own way first ([`settle`]) waits for the exit with 130.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

static STOP: AtomicBool = AtomicBool::new(false);
static SCOPES: AtomicUsize = AtomicUsize::new(0);
static DRAIN: AtomicBool = AtomicBool::new(false);
static DRAINS: AtomicUsize = AtomicUsize::new(0);
static TEMPS: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// An interruption (Ctrl-C) that ended a piece of work before it had anything to show: its
/// message says what was finished (exit 130).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

/// Exit code of a process stopped by Ctrl-C.
pub const EXIT_INTERRUPTED: i32 = 130;

/// Installs the handler (once per process; later calls return the first result).
pub fn install() -> Result<(), String> {
    INSTALLED
        .get_or_init(|| ctrlc::set_handler(on_ctrl_c).map_err(|e| e.to_string()))
        .clone()
}

fn on_ctrl_c() {
    if DRAINS.load(Ordering::SeqCst) > 0 && !DRAIN.swap(true, Ordering::SeqCst) {
        eprintln!("\ninterrupted: no new work starts; finishing what is running (Ctrl-C again to stop it too)");
        return;
    }
    let in_scope = SCOPES.load(Ordering::SeqCst) > 0;
    if in_scope && !STOP.swap(true, Ordering::SeqCst) {
        eprintln!("\ninterrupted: finishing the current step (Ctrl-C again to quit at once)");
        return;
    }
    quit();
}

/// Removes every registered temporary file and exits with 130, the registry locked until
/// the process has ended (the lock is never released: `exit` runs no destructor), so that no
/// temporary file is registered, created or committed after the removal.
fn quit() -> ! {
    let temps = lock_temps();
    for t in temps.iter() {
        let _ = std::fs::remove_file(t);
    }
    std::process::exit(EXIT_INTERRUPTED);
}

fn lock_temps() -> std::sync::MutexGuard<'static, BTreeSet<PathBuf>> {
    TEMPS.lock().unwrap_or_else(|p| p.into_inner())
}

/// Runs `f` (an operation on a temporary file: creating, renaming or removing it) with the
/// registry of temporary files locked, so that Ctrl-C's removal never falls inside it; after
/// a Ctrl-C that quits, `f` never runs (the call waits for the exit).
pub(crate) fn with_temps<T>(f: impl FnOnce(&mut BTreeSet<PathBuf>) -> T) -> T {
    f(&mut lock_temps())
}

/// To call before the process ends its own way (an exit code, an error): waits for the exit
/// with 130 of a Ctrl-C that is removing the temporary files, if any, so that an error its
/// removal causes (a temporary file gone) does not end the process with another code first.
pub fn settle() {
    drop(lock_temps());
}

/// The stop flag (set by the first Ctrl-C inside a scope).
pub fn flag() -> &'static AtomicBool {
    &STOP
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// A stretch of work that Ctrl-C stops cleanly. The outermost scope starts with a cleared
/// flag (so a new training does not inherit an earlier interruption); nested scopes share it.
pub struct Scope(());

impl Scope {
    /// Opens a scope and installs the handler if needed (a failure to install is reported
    /// on stderr: Ctrl-C then ends the process the default way).
    pub fn begin() -> Self {
        if SCOPES.fetch_add(1, Ordering::SeqCst) == 0 {
            STOP.store(false, Ordering::SeqCst);
        }
        if let Err(e) = install() {
            eprintln!("warning: Ctrl-C will not stop cleanly: {e}");
        }
        Scope(())
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        SCOPES.fetch_sub(1, Ordering::SeqCst);
    }
}

/// A stretch of independent pieces of work (a sweep's points): the first Ctrl-C inside it
/// only sets the drain flag ([`draining`]), so that no new piece starts while the running
/// ones finish; the next Ctrl-C acts as in a [`Scope`] (the running pieces stop cleanly),
/// a third quits at once.
pub struct Drain(());

impl Drain {
    /// Opens a drain (the outermost one starts with a cleared flag).
    pub fn begin() -> Self {
        if DRAINS.fetch_add(1, Ordering::SeqCst) == 0 {
            DRAIN.store(false, Ordering::SeqCst);
        }
        if let Err(e) = install() {
            eprintln!("warning: Ctrl-C will not stop cleanly: {e}");
        }
        Drain(())
    }
}

impl Drop for Drain {
    fn drop(&mut self) {
        DRAINS.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Whether a drain was requested (no new piece of work should start).
pub fn draining() -> bool {
    DRAIN.load(Ordering::SeqCst) || STOP.load(Ordering::SeqCst)
}

/// Registers a temporary file to remove on an immediate exit.
pub fn register_temp(path: &Path) {
    with_temps(|t| t.insert(path.to_path_buf()));
}

/// Forgets a temporary file (committed or removed).
pub fn unregister_temp(path: &Path) {
    with_temps(|t| t.remove(path));
}

/// Whether a temporary file is registered (for tests of what a failure leaves behind).
#[cfg(test)]
pub(crate) fn is_registered(path: &Path) -> bool {
    with_temps(|t| t.contains(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outermost_scope_clears_a_stale_flag() {
        STOP.store(true, Ordering::SeqCst);
        let outer = Scope::begin();
        assert!(!requested());
        STOP.store(true, Ordering::SeqCst);
        let inner = Scope::begin();
        assert!(
            requested(),
            "a nested scope must not clear its parent's stop"
        );
        drop(inner);
        drop(outer);
        let again = Scope::begin();
        assert!(!requested(), "a new scope starts clear");
        drop(again);
    }
}
