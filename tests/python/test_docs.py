"""Every chapter of the README and the guide, run as a reader would: in a fresh directory
holding a copy of `sweeps/`, each `rollsweep` command of its shell blocks and each Python
block, in the order written. A command that needs an earlier result fails here unless the
chapter says how to make it first. Run by .ci/run against the installed wheel, with the
command-line program that `cargo test --release` built.

Left out, and why:
- install lines (`pip install`, `cargo install`, `maturin build`): the environment is the
  installed one;
- shell lines with a placeholder (SPEC, DIR, K/N): templates, not commands; tests/docs.rs
  checks that they parse;
- a block right after the comment `<!-- not run: REASON -->`, such as a Dask client that
  connects to a scheduler by its address.
"""
import os
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("TEST_ROLLSWEEP_BIN", ROOT / "target" / "release" / "rollsweep"))
PLACEHOLDERS = {"SPEC", "DIR", "K/N"}
CHAPTERS = [ROOT / "README.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]


def blocks(text):
    """(language, lines, run) of each fenced block; `run` is false after a not-run comment."""
    out, current, previous = [], None, ""
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("```"):
            if current is None:
                current = (stripped[3:].strip(), [], not previous.startswith("<!-- not run:"))
            else:
                out.append(current)
                current = None
            continue
        if current is not None:
            current[1].append(line)
        elif stripped:
            previous = stripped
    return out


def shell_commands(lines):
    """The rollsweep argv of each line of a shell or console block, with the file its
    output is redirected to (`> FILE`), or None."""
    text = "\n".join(l.strip() for l in lines).replace("\\\n", " ")
    for line in text.splitlines():
        line = line.removeprefix("$ ").strip()
        words = shlex.split(line, comments=True)
        if words[:1] == ["rollsweep"]:
            args = words[1:]
        elif words[:4] == ["cargo", "run", "--release", "--"]:
            args = words[4:]
        else:
            continue
        out = None
        if ">" in args:
            at = args.index(">")
            args, out = args[:at], args[at + 1]
        if not PLACEHOLDERS.intersection(args):
            yield args, out


def steps(chapter):
    """The chapter's runnable steps in order: ("sh", (argv, output file or None)) or ("python", source)."""
    for lang, lines, run in blocks(chapter.read_text()):
        if not run:
            continue
        if lang in ("sh", "console"):
            yield from (("sh", command) for command in shell_commands(lines))
        elif lang == "python":
            yield ("python", "\n".join(lines))


def test_the_runner_finds_the_guides_steps():
    counted = {str(c.relative_to(ROOT)): sum(1 for _ in steps(c)) for c in CHAPTERS}
    assert sum(counted.values()) >= 30, counted
    assert any(kind == "python" for c in CHAPTERS for kind, _ in steps(c))


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[str(c.relative_to(ROOT)) for c in CHAPTERS])
def test_the_chapter_runs_in_order_in_a_fresh_directory(chapter, tmp_path, monkeypatch):
    if not BIN.is_file():
        if os.environ.get("CI") == "true":
            pytest.fail(f"no rollsweep program at {BIN}: build it with `cargo build --release`")
        pytest.skip(f"no rollsweep program at {BIN}")
    shutil.copytree(ROOT / "sweeps", tmp_path / "sweeps")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for kind, step in steps(chapter):
        if kind == "sh":
            argv, out = step
            done = subprocess.run([str(BIN), *argv], capture_output=True, text=True)
            assert done.returncode == 0, (
                f"{chapter.name}: `rollsweep {shlex.join(argv)}` exited {done.returncode}:\n{done.stderr}"
            )
            if out is not None:
                Path(out).write_text(done.stdout)
        else:
            try:
                exec(compile(step, f"{chapter.name} (Python block)", "exec"), namespace)
            except Exception as e:  # the block and the error, together
                pytest.fail(f"{chapter.name}: this block raised {type(e).__name__}: {e}\n{step}")
