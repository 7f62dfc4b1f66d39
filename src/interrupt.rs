//! The process's one Ctrl-C handler. Long commands (training, experiments) open a
//! [`Scope`]: the first Ctrl-C inside one sets the stop flag, which they check between
//! iterations and runs; a second Ctrl-C, or one outside any scope, removes every temporary
//! output file still open (see [`crate::atomic`]) and exits with 130.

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
    remove_temps();
    std::process::exit(EXIT_INTERRUPTED);
}

/// Removes every registered temporary file.
fn remove_temps() {
    let temps = match TEMPS.lock() {
        Ok(t) => t.clone(),
        Err(p) => p.into_inner().clone(),
    };
    for t in temps {
        let _ = std::fs::remove_file(t);
    }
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
    if let Ok(mut t) = TEMPS.lock() {
        t.insert(path.to_path_buf());
    }
}

/// Forgets a temporary file (committed or removed).
pub fn unregister_temp(path: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.remove(path);
    }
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
