//! The README shows what some commands print, verbatim; these tests run the commands and
//! compare, so the documentation cannot drift from the program.

use std::process::Command;

/// The README's fenced code blocks.
fn readme_blocks() -> Vec<Vec<String>> {
    fenced_blocks().into_iter().map(|(_, b)| b).collect()
}

/// The README's fenced code blocks with their language tags.
fn fenced_blocks() -> Vec<(String, Vec<String>)> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<(String, Vec<String>)> = None;
    for line in text.lines() {
        if let Some(lang) = line.strip_prefix("```") {
            match current.take() {
                Some(block) => blocks.push(block),
                None => current = Some((lang.trim().to_string(), Vec::new())),
            }
        } else if let Some((_, block)) = current.as_mut() {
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
    compare_with_readme(args, &String::from_utf8(out.stdout).unwrap());
}

/// As [`shown_in_readme`], for a command that fails and says why on stderr.
fn error_shown_in_readme(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    compare_with_readme(args, &String::from_utf8(out.stderr).unwrap());
}

fn compare_with_readme(args: &[&str], output: &str) {
    let printed: Vec<String> = output.lines().map(str::to_string).collect();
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

#[test]
fn the_validation_example_is_what_plan_prints() {
    error_shown_in_readme(&["plan", "tests/fixtures/typos.toml"]);
}

/// Every TOML snippet of the README is a complete, valid sweep spec (or vehicle file):
/// a user can paste it into a file and run it.
#[test]
fn every_toml_snippet_in_the_readme_is_valid() {
    let tmp = tempfile::tempdir().unwrap();
    let toml_blocks: Vec<Vec<String>> =
        fenced_blocks().into_iter().filter(|(lang, _)| lang == "toml").map(|(_, b)| b).collect();
    assert!(toml_blocks.len() >= 4, "the README's TOML snippets were not found");
    for (i, block) in toml_blocks.iter().enumerate() {
        let text = block.join("\n") + "\n";
        let path = tmp.path().join(format!("snippet{i}.toml"));
        std::fs::write(&path, &text).unwrap();
        let is_spec = block.iter().any(|l| l.starts_with("name ="));
        if is_spec {
            if let Err(e) = rollsweep::sweep::load(&path, rollsweep::sweep::plan::DEFAULT_MAX_RUNS) {
                panic!("README TOML snippet {i} is not a valid spec:\n{text}\n{e}");
            }
        } else {
            assert!(
                block.iter().any(|l| l.starts_with("base =")),
                "snippet {i} is neither a spec nor a vehicle file:\n{text}"
            );
            if let Err(e) = rollsweep::scenario::vehicles::read_file(&path) {
                panic!("README TOML snippet {i} is not a valid vehicle file:\n{text}\n{e}");
            }
        }
    }
}
