//! What SIGINT, SIGTERM and SIGHUP do, by the phase the run is in, so that either the run
//! completes and says so, or nothing was replaced: while it computes, the temporary files
//! are removed and it exits with status 130; while its outputs are renamed into place the
//! signal waits for the renames (or their undoing) to end; once they are in place it says
//! so and exits with status 130; once the run reports how it ended (the report of a
//! failure, or none: success), it is left to exit with its own status.
//!
//! A reader of stdout that goes away while the recording streams there stops the run the
//! same way, with exit status 1.
//!
//! One lock guards the phase and the list of temporary files: a temporary is created and
//! listed under it, and the handler removes the listed ones under it and exits holding
//! it, so no temporary can appear after the handler's clean-up.

use std::path::{Path, PathBuf};
use std::sync::{Condvar, Mutex, MutexGuard};

/// Where a run is.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Phase {
    /// Computing or writing the temporary files: nothing is replaced yet.
    Running,
    /// Renaming the outputs into place.
    Committing,
    /// The outputs are in place: these, named.
    Committed(String),
    /// Ending with its own status and message.
    Ending,
}

/// What stops a run from outside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stop {
    /// SIGINT, SIGTERM or SIGHUP.
    Signal,
    /// The reader of stdout, where the recording streams, went away.
    StdoutClosed,
}

/// What a stop does in a phase.
#[derive(Debug, PartialEq, Eq)]
enum Action {
    /// Remove the temporary files, say why nothing was written, exit.
    Discard,
    /// Say which outputs were written, exit 130.
    Report(String),
    /// Nothing: the run is about to exit with its own status and message.
    Ignore,
}

struct State {
    phase: Phase,
    temporaries: Vec<PathBuf>,
}

static STATE: Mutex<State> = Mutex::new(State { phase: Phase::Running, temporaries: Vec::new() });
/// Signalled when a commit ends.
static COMMIT_ENDED: Condvar = Condvar::new();

fn lock() -> MutexGuard<'static, State> {
    STATE.lock().unwrap_or_else(|e| e.into_inner())
}

fn action(stop: Stop, phase: &Phase) -> Action {
    match (stop, phase) {
        (_, Phase::Running) => Action::Discard,
        (Stop::Signal, Phase::Committed(what)) => Action::Report(what.clone()),
        // Once committed, stdout had the whole recording before its reader went.
        (Stop::StdoutClosed, Phase::Committed(_)) | (_, Phase::Ending | Phase::Committing) => Action::Ignore,
    }
}

/// The handler of SIGINT, SIGTERM and SIGHUP (installed by `main`).
pub fn on_signal() {
    stop(Stop::Signal);
}

/// Ends the run because the reader of stdout went away (see [`super::stdout`]).
pub(super) fn on_stdout_closed() {
    stop(Stop::StdoutClosed);
}

fn stop(why: Stop) {
    let mut state = lock();
    while state.phase == Phase::Committing {
        state = COMMIT_ENDED.wait(state).unwrap_or_else(|e| e.into_inner());
    }
    match action(why, &state.phase) {
        Action::Discard => {
            for t in &state.temporaries {
                let _ = std::fs::remove_file(t);
            }
            match why {
                Stop::Signal => say("rotacc: interrupted; no output written"),
                Stop::StdoutClosed => say(&format!("rotacc: {}", crate::record::RecordError::StdoutClosed)),
            }
            std::process::exit(if why == Stop::Signal { 130 } else { 1 });
        }
        Action::Report(what) => {
            say(&format!("rotacc: interrupted after writing {what}"));
            std::process::exit(130);
        }
        Action::Ignore => {}
    }
}

/// `line` on stderr in one write, so that an exit on another thread cannot cut it; nothing
/// if stderr is closed.
pub fn say(line: &str) {
    let _ = std::io::Write::write_all(&mut std::io::stderr(), format!("{line}\n").as_bytes());
}

/// Runs `report` (of how the run ended) so that no signal handler prints or exits
/// meanwhile, nor afterwards: the run exits with its own status.
pub fn end(report: impl FnOnce()) {
    let mut state = lock();
    state.phase = Phase::Ending;
    report();
}

/// Creates a temporary file with `create` and lists it for removal on a signal.
pub(super) fn create_temporary(
    create: impl FnOnce() -> std::io::Result<tempfile::NamedTempFile>,
) -> std::io::Result<tempfile::NamedTempFile> {
    let mut state = lock();
    let file = create()?;
    state.temporaries.push(file.path().to_path_buf());
    Ok(file)
}

/// Takes `path` off the list (it was removed or renamed).
pub(super) fn forget_temporary(path: &Path) {
    lock().temporaries.retain(|t| t != path);
}

/// Runs `commit` (the renames) with signals held until it ends; on success the outputs are
/// `what`, and a later signal says so.
pub(super) fn committing<T, E>(what: String, commit: impl FnOnce() -> Result<T, E>) -> Result<T, E> {
    lock().phase = Phase::Committing;
    let result = commit();
    lock().phase = if result.is_ok() { Phase::Committed(what) } else { Phase::Running };
    COMMIT_ENDED.notify_all();
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stop_discards_only_before_the_commit_and_a_signal_reports_after_it() {
        for stop in [Stop::Signal, Stop::StdoutClosed] {
            assert_eq!(action(stop, &Phase::Running), Action::Discard);
            assert_eq!(action(stop, &Phase::Ending), Action::Ignore);
        }
        assert_eq!(action(Stop::Signal, &Phase::Committed("a.rrd".into())), Action::Report("a.rrd".into()));
        assert_eq!(action(Stop::StdoutClosed, &Phase::Committed("a.rrd".into())), Action::Ignore);
    }
}
