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

//! The process's one Ctrl-C handler, and [`Stop`], the request to stop that long work
//! (trainings, experiments, sweeps) is handed and honours. The library never reads a global
//! flag: the command line hands its work [`Stop::ctrl_c`], a test or a library user a
//! [`Stop::new`] of its own that it sets itself.
//!
//! Work opens a [`Scope`] of its stop: the first Ctrl-C inside one sets the stop, which the
//! work checks between iterations and runs; a second Ctrl-C, or one outside any scope, removes
//! every temporary output file still open (see [`crate::atomic`]) and exits with 130. A
//! [`Drain`] (a sweep's points) takes one Ctrl-C more: the first only stops new pieces of work
//! from starting.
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
use std::sync::{Arc, Mutex, OnceLock};

/// The state behind a [`Stop`]: whether to stop, whether to drain, and how many scopes and
/// drains are open.
#[derive(Debug)]
struct Flags {
    stop: AtomicBool,
    drain: AtomicBool,
    scopes: AtomicUsize,
    drains: AtomicUsize,
}

impl Flags {
    const fn new() -> Self {
        Flags {
            stop: AtomicBool::new(false),
            drain: AtomicBool::new(false),
            scopes: AtomicUsize::new(0),
            drains: AtomicUsize::new(0),
        }
    }
}

/// The flags Ctrl-C sets: the state of [`Stop::ctrl_c`].
static CTRL_C: Flags = Flags::new();
static TEMPS: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// An interruption (Ctrl-C) that ended a piece of work before it had anything to show: its
/// message says what was finished (exit 130). It is the one way the library reports a stop
/// as an error; work that has something to show returns it, marked as stopped.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

/// Exit code of a process stopped by Ctrl-C.
pub const EXIT_INTERRUPTED: i32 = 130;

/// A request to stop, handed to the work that honours it.
#[derive(Debug, Clone)]
pub struct Stop(Source);

#[derive(Debug, Clone)]
enum Source {
    /// The process's Ctrl-C.
    CtrlC,
    /// The caller's own.
    Own(Arc<Flags>),
}

impl Default for Stop {
    fn default() -> Self {
        Stop::new()
    }
}

impl Stop {
    /// The process's Ctrl-C: a scope of it installs the handler, and the outermost scope
    /// starts cleared (a new training does not inherit an earlier interruption).
    pub fn ctrl_c() -> Self {
        Stop(Source::CtrlC)
    }

    /// A stop of the caller's own, set only by [`Stop::request`] and [`Stop::request_drain`]
    /// (a scope neither clears it nor installs a handler).
    pub fn new() -> Self {
        Stop(Source::Own(Arc::new(Flags::new())))
    }

    fn flags(&self) -> &Flags {
        match &self.0 {
            Source::CtrlC => &CTRL_C,
            Source::Own(f) => f,
        }
    }

    /// Asks the running work to stop after its current step.
    pub fn request(&self) {
        self.flags().stop.store(true, Ordering::SeqCst);
    }

    /// Asks that no new piece of work start (the running ones finish).
    pub fn request_drain(&self) {
        self.flags().drain.store(true, Ordering::SeqCst);
    }

    /// Whether a stop was requested.
    pub fn requested(&self) -> bool {
        self.flags().stop.load(Ordering::SeqCst)
    }

    /// Whether no new piece of work should start (a drain or a stop was requested).
    pub fn draining(&self) -> bool {
        let f = self.flags();
        f.drain.load(Ordering::SeqCst) || f.stop.load(Ordering::SeqCst)
    }

    /// Opens a stretch of work that this stop ends cleanly (nested scopes share it).
    pub fn scope(&self) -> Scope<'_> {
        self.open(|f| &f.scopes, |f| &f.stop);
        Scope(self)
    }

    /// Opens a stretch of independent pieces of work (a sweep's points): the first Ctrl-C
    /// inside it only drains ([`Stop::draining`]), so that no new piece starts while the
    /// running ones finish; the next one stops them as in a [`Scope`], a third quits at once.
    pub fn drain(&self) -> Drain<'_> {
        self.open(|f| &f.drains, |f| &f.drain);
        Drain(self)
    }

    /// Counts a scope or drain in; the process's Ctrl-C also clears its `flag` when it is the
    /// outermost one, and installs the handler.
    fn open(&self, count: fn(&Flags) -> &AtomicUsize, flag: fn(&Flags) -> &AtomicBool) {
        let first = count(self.flags()).fetch_add(1, Ordering::SeqCst) == 0;
        if let Source::CtrlC = self.0 {
            if first {
                flag(&CTRL_C).store(false, Ordering::SeqCst);
            }
            warn_unless_installed();
        }
    }
}

/// An open scope of a [`Stop`] (closed when dropped).
pub struct Scope<'a>(&'a Stop);

impl Drop for Scope<'_> {
    fn drop(&mut self) {
        self.0.flags().scopes.fetch_sub(1, Ordering::SeqCst);
    }
}

/// An open drain of a [`Stop`] (closed when dropped).
pub struct Drain<'a>(&'a Stop);

impl Drop for Drain<'_> {
    fn drop(&mut self) {
        self.0.flags().drains.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Installs the handler (once per process; later calls return the first result).
pub fn install() -> Result<(), String> {
    INSTALLED
        .get_or_init(|| ctrlc::set_handler(on_ctrl_c).map_err(|e| e.to_string()))
        .clone()
}

/// A failure to install is reported on stderr: Ctrl-C then ends the process the default way.
fn warn_unless_installed() {
    if let Err(e) = install() {
        eprintln!("warning: Ctrl-C will not stop cleanly: {e}");
    }
}

fn on_ctrl_c() {
    let f = &CTRL_C;
    if f.drains.load(Ordering::SeqCst) > 0 && !f.drain.swap(true, Ordering::SeqCst) {
        eprintln!("\ninterrupted: no new work starts; finishing what is running (Ctrl-C again to stop it too)");
        return;
    }
    let in_scope = f.scopes.load(Ordering::SeqCst) > 0;
    if in_scope && !f.stop.swap(true, Ordering::SeqCst) {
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
    fn the_outermost_ctrl_c_scope_clears_a_stale_stop() {
        let stop = Stop::ctrl_c();
        stop.request();
        let outer = stop.scope();
        assert!(!stop.requested());
        stop.request();
        let inner = stop.scope();
        assert!(
            stop.requested(),
            "a nested scope must not clear its parent's stop"
        );
        drop(inner);
        drop(outer);
        let again = stop.scope();
        assert!(!stop.requested(), "a new scope starts clear");
        drop(again);
    }

    #[test]
    fn an_own_stop_is_set_only_by_its_owner() {
        let stop = Stop::new();
        let copy = stop.clone();
        assert!(!stop.requested() && !stop.draining());
        copy.request_drain();
        assert!(
            stop.draining() && !stop.requested(),
            "a drain is not a stop"
        );
        copy.request();
        let scope = stop.scope();
        assert!(stop.requested(), "a scope of an own stop does not clear it");
        drop(scope);
        assert!(!Stop::new().draining(), "each new stop is its own");
    }
}
