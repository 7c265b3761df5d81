//! A hook for the crash-safety tests: with `ROLLSWEEP_EXIT_AT_FILE_OP=N` in the
//! environment, the process ends abruptly — status 137, as after `kill -9`: no destructor
//! runs, nothing is cleaned up, data not yet handed to the kernel is lost — just before
//! its N-th operation that changes a results directory (create, write, rename, remove).
//! The tests run a sweep for every N and check that the next run finishes it with files
//! identical to an uninterrupted run's. Unset, an operation costs one atomic load.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The environment variable naming the operation to stop at (1-based).
pub const EXIT_AT_FILE_OP: &str = "ROLLSWEEP_EXIT_AT_FILE_OP";

static DONE: AtomicU64 = AtomicU64::new(0);
static EXIT_AT: OnceLock<Option<u64>> = OnceLock::new();

/// Marks one file operation about to happen; ends the process here if it is the one
/// [`EXIT_AT_FILE_OP`] names.
#[inline]
pub fn file_op() {
    let at = *EXIT_AT.get_or_init(|| std::env::var(EXIT_AT_FILE_OP).ok().and_then(|v| v.trim().parse().ok()));
    if let Some(at) = at {
        if DONE.fetch_add(1, Ordering::SeqCst) + 1 == at {
            std::process::exit(137);
        }
    }
}
