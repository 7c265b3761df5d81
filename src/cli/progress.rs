//! The progress bar of long work: indicatif on stderr, hidden when stderr is not a
//! terminal or when asked to be quiet.

use crate::engine::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// An indicatif bar: items done/total, rate and ETA.
pub struct Bar {
    bar: ProgressBar,
    unit: &'static str,
}

impl Bar {
    /// A bar counting `unit`s (e.g. "runs"), drawn only if `visible` and stderr is a terminal.
    pub fn new(unit: &'static str, visible: bool) -> Self {
        let target = if visible && std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(Some(0), target);
        Self { bar, unit }
    }
}

impl Progress for Bar {
    fn begin(&self, todo: u64, done: u64) {
        let resumed = if done > 0 { format!(" ({done} already done)") } else { String::new() };
        let template = format!(
            "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {}{} ({{per_sec}}, ETA {{eta}})",
            self.unit, resumed
        );
        self.bar.set_style(
            ProgressStyle::with_template(&template).expect("valid template").progress_chars("=> "),
        );
        self.bar.set_length(todo);
        self.bar.reset_eta();
    }

    fn advance(&self, n: u64) {
        self.bar.inc(n);
    }

    fn end(&self) {
        self.bar.finish_and_clear();
    }
}
