//! Hooks for the crash-safety tests, counting the operations that change a results
//! directory (create, write, rename, remove):
//! - `ROLLSWEEP_EXIT_AT_FILE_OP=N` ends the process abruptly just before its N-th — status
//!   137, as after `kill -9`: no destructor runs, nothing is cleaned up, data not yet
//!   handed to the kernel is lost. The tests run a sweep for every N and check that the
//!   next run finishes it with files identical to an uninterrupted run's.
//! - `ROLLSWEEP_PAUSE_AT_FILE_OP=N[,M...]` stops there instead, after saying so on
//!   stderr, until the process is interrupted (Ctrl-C, SIGTERM: [`release`]); the k-th
//!   listed pause waits for the k-th interrupt. A test waits for the line and then acts
//!   (a real `kill -9`, a second writer, an interrupt, a second interrupt) at a known
//!   point, with no race against the clock.
//!
//! - `ROLLSWEEP_PANIC_AT_FILE_OP=N` panics just before the N-th instead, so that a test
//!   can show what a panic inside the engine does (the Python module raises it as an
//!   error; it never crosses into the interpreter).
//!
//! Unset, an operation costs one atomic load.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The environment variable naming the operation to stop at (1-based).
pub const EXIT_AT_FILE_OP: &str = "ROLLSWEEP_EXIT_AT_FILE_OP";

/// The environment variable naming the operation to panic before (1-based).
pub const PANIC_AT_FILE_OP: &str = "ROLLSWEEP_PANIC_AT_FILE_OP";

/// The environment variable naming the operation to pause before (1-based).
pub const PAUSE_AT_FILE_OP: &str = "ROLLSWEEP_PAUSE_AT_FILE_OP";

/// What a paused process prints on stderr, followed by the operation's number.
pub const PAUSED: &str = "rollsweep: paused before file operation";

static DONE: AtomicU64 = AtomicU64::new(0);
static RELEASED: AtomicU64 = AtomicU64::new(0);
/// The hooks set: exit at, pause at, panic at.
type Hooks = (Option<u64>, Vec<u64>, Option<u64>);

static HOOKS: OnceLock<Option<Hooks>> = OnceLock::new();

fn from_env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.trim().parse().ok())
}

/// The operation numbers of a comma-separated list (what does not parse is left out;
/// [`crate::engine::environment`] refuses it before anything runs).
pub fn op_list(text: &str) -> Option<Vec<u64>> {
    text.split(',').map(|n| n.trim().parse::<u64>().ok().filter(|&n| n > 0)).collect()
}

/// Ends the next pause of [`PAUSE_AT_FILE_OP`] (or the one under way): an interrupt
/// calls it, so that a sweep paused at a known point can be interrupted there.
pub fn release() {
    RELEASED.fetch_add(1, Ordering::SeqCst);
}

/// Marks one file operation about to happen; ends the process here if it is the one
/// [`EXIT_AT_FILE_OP`] names.
#[inline]
pub fn file_op() {
    let hooks = HOOKS.get_or_init(|| {
        let exit = from_env(EXIT_AT_FILE_OP);
        let pause = std::env::var(PAUSE_AT_FILE_OP).ok().and_then(|v| op_list(&v)).unwrap_or_default();
        let panic = from_env(PANIC_AT_FILE_OP);
        (exit.is_some() || !pause.is_empty() || panic.is_some()).then_some((exit, pause, panic))
    });
    let Some((exit_at, pause_at, panic_at)) = hooks else { return };
    let n = DONE.fetch_add(1, Ordering::SeqCst) + 1;
    if *exit_at == Some(n) {
        std::process::exit(137);
    }
    if *panic_at == Some(n) {
        panic!("{PANIC_AT_FILE_OP}: panicking before file operation {n}, as asked");
    }
    if let Some(k) = pause_at.iter().position(|&p| p == n) {
        eprintln!("{PAUSED} {n}");
        while RELEASED.load(Ordering::SeqCst) <= k as u64 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }
}
