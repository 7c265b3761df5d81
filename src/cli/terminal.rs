//! Everything the binary prints goes through here, so that a failed write never panics:
//! a write to stdout that fails comes back as a [`StdoutError`], which the binary turns
//! into its exit status (a closed pipe ends quietly with status 0, as ripgrep and the
//! other Unix tools do; any other failure, such as a full disk, is one `error:` line and
//! status 1); a write to stderr that fails is dropped, since there is nowhere left to
//! report it.

use std::fmt;
use std::io::{self, Write};

/// A write to stdout failed.
#[derive(Debug, thiserror::Error)]
#[error("writing to stdout: {0}")]
pub struct StdoutError(pub io::Error);

impl StdoutError {
    /// Whether the reader went away (`| head`, `| grep -q`): the output is no longer
    /// wanted, which is not an error.
    pub fn is_closed_pipe(&self) -> bool {
        self.0.kind() == io::ErrorKind::BrokenPipe
    }
}

/// Writes `text` to stdout and flushes it.
pub fn out(text: impl fmt::Display) -> Result<(), StdoutError> {
    let mut stdout = io::stdout().lock();
    write!(stdout, "{text}").and_then(|()| stdout.flush()).map_err(StdoutError)
}

/// Writes `text` and a newline to stdout and flushes it.
pub fn outln(text: impl fmt::Display) -> Result<(), StdoutError> {
    out(format_args!("{text}\n"))
}

/// Writes `text` and a newline to stderr; a failure is dropped.
pub fn errln(text: impl fmt::Display) {
    let _ = writeln!(io::stderr().lock(), "{text}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_pipe_is_told_apart_from_a_full_disk() {
        assert!(StdoutError(io::ErrorKind::BrokenPipe.into()).is_closed_pipe());
        let full = StdoutError(io::Error::from_raw_os_error(28));
        assert!(!full.is_closed_pipe());
        assert_eq!(full.to_string(), "writing to stdout: No space left on device (os error 28)");
    }
}
