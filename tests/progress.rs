//! Guards the progress bar: shown on a terminal, hidden with `--quiet`, and hidden when
//! stderr is not a terminal (a pipe, a log file, CI). The terminal is a real
//! pseudo-terminal, from util-linux's `script`, which every Debian system has.

use std::process::Command;

const SPEC: &str = "name = \"bar\"\n[manoeuvre]\nkind = \"case2\"\n[[axis]]\nparam = \"speed_kmh\"\n\
    start = 40\nstop = 130\nstep = 10\n[[axis]]\nparam = \"height_m\"\nstart = 0.5\nstop = 0.95\nstep = 0.05\n";

/// Runs `rollsweep ARGS` under a pseudo-terminal; returns everything it wrote there.
fn on_a_terminal(args: &str) -> String {
    let cmd = format!("{} {args}", env!("CARGO_BIN_EXE_rollsweep"));
    let out = Command::new("script")
        .args(["-qefc", &cmd, "/dev/null"])
        .env("TERM", "xterm")
        .output()
        .expect("util-linux's script runs (it gives the test a pseudo-terminal)");
    assert!(out.status.success(), "{cmd}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn the_bar_is_drawn_on_a_terminal_and_only_there() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("bar.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let run = |out: &str, extra: &str| {
        format!("sweep {} --out {} --threads 1 {extra}", spec.display(), tmp.path().join(out).display())
    };

    let shown = on_a_terminal(&run("a", ""));
    assert!(shown.contains("/100 runs") && shown.contains("ETA"), "no bar on a terminal:\n{shown}");
    assert!(shown.contains("bar: 100 runs"), "the final line follows:\n{shown}");

    let quiet = on_a_terminal(&run("b", "--quiet"));
    assert!(!quiet.contains("ETA") && quiet.contains("bar: 100 runs"), "--quiet still drew a bar:\n{quiet}");

    let piped =
        Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(run("c", "").split_whitespace()).output().unwrap();
    assert!(piped.status.success());
    let err = String::from_utf8_lossy(&piped.stderr);
    assert!(!err.contains("ETA") && !err.contains('\u{1b}'), "a bar on a pipe:\n{err}");
}
