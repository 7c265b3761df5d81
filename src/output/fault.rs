//! Hooks for the crash-safety tests, counting the operations that change a results
//! directory (create, write, rename, remove):
//! - `ROLLSWEEP_EXIT_AT_FILE_OP=N` ends the process abruptly just before its N-th — status
//!   137, as after `kill -9`: no destructor runs, nothing is cleaned up, data not yet
//!   handed to the kernel is lost. The tests run a sweep for every N and check that the
//!   next run finishes it with files identical to an uninterrupted run's.
//! - `ROLLSWEEP_PAUSE_AT_FILE_OP=N` stops there instead, for good, after saying so on
//!   stderr: a test waits for that line and then acts (a real `kill -9`, a second
//!   writer) at a known point, with no race against the clock.
//!
//! Unset, an operation costs one atomic load.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The environment variable naming the operation to stop at (1-based).
pub const EXIT_AT_FILE_OP: &str = "ROLLSWEEP_EXIT_AT_FILE_OP";

/// The environment variable naming the operation to pause before (1-based).
pub const PAUSE_AT_FILE_OP: &str = "ROLLSWEEP_PAUSE_AT_FILE_OP";

/// What a paused process prints on stderr, followed by the operation's number.
pub const PAUSED: &str = "rollsweep: paused before file operation";

static DONE: AtomicU64 = AtomicU64::new(0);
static HOOKS: OnceLock<Option<(Option<u64>, Option<u64>)>> = OnceLock::new();

fn from_env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.trim().parse().ok())
}

/// Marks one file operation about to happen; ends the process here if it is the one
/// [`EXIT_AT_FILE_OP`] names.
#[inline]
pub fn file_op() {
    let hooks = HOOKS.get_or_init(|| {
        let (exit, pause) = (from_env(EXIT_AT_FILE_OP), from_env(PAUSE_AT_FILE_OP));
        (exit.is_some() || pause.is_some()).then_some((exit, pause))
    });
    let Some((exit_at, pause_at)) = *hooks else { return };
    let n = DONE.fetch_add(1, Ordering::SeqCst) + 1;
    if exit_at == Some(n) {
        std::process::exit(137);
    }
    if pause_at == Some(n) {
        eprintln!("{PAUSED} {n}");
        loop {
            std::thread::sleep(std::time::Duration::from_secs(3600));
        }
    }
}
