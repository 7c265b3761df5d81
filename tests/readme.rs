//! The README shows what some commands print, verbatim; these tests run the commands and
//! compare, so the documentation cannot drift from the program.

use std::process::Command;

/// The README's fenced code blocks.
fn readme_blocks() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<Vec<String>> = None;
    for line in text.lines() {
        if line.starts_with("```") {
            match current.take() {
                Some(block) => blocks.push(block),
                None => current = Some(Vec::new()),
            }
        } else if let Some(block) = current.as_mut() {
            block.push(line.to_string());
        }
    }
    blocks
}

/// Runs `rollsweep args` and checks the README block that starts like its output: every
/// line shown is printed, and, unless the block elides lines with `...`, every line
/// printed is shown.
fn shown_in_readme(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    let printed: Vec<String> = String::from_utf8(out.stdout).unwrap().lines().map(str::to_string).collect();
    let first = &printed[0];
    let blocks = readme_blocks();
    let block = blocks
        .iter()
        .find(|b| b.first() == Some(first))
        .unwrap_or_else(|| panic!("no README block starts with the output of {args:?}:\n{first}"));
    for line in block.iter().filter(|l| l.trim() != "...") {
        assert!(
            printed.contains(line),
            "README shows a line `rollsweep {}` does not print:\n{line}",
            args.join(" ")
        );
    }
    if !block.iter().any(|l| l.trim() == "...") {
        for line in &printed {
            assert!(
                block.contains(line),
                "`rollsweep {}` prints a line the README lacks:\n{line}",
                args.join(" ")
            );
        }
    }
}

#[test]
fn the_handling_table_is_the_one_the_readme_shows() {
    shown_in_readme(&["handling", "--vehicle", "all"]);
}

#[test]
fn the_delta03g_table_is_the_one_the_readme_shows() {
    shown_in_readme(&["delta03g", "--vehicle", "all"]);
}

#[test]
fn the_rollover_report_is_the_one_the_readme_shows() {
    shown_in_readme(&["rollover-test", "--vehicle", "paper_sedan"]);
}
