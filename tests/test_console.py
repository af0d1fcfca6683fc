"""The installed ``subsim`` command (``cli.console_main``) as a user's shell runs it: a process
that ends at once after ``main`` returns must still leave every output complete."""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

from subsim_ctrl.recording import read_run

ROOT = Path(__file__).resolve().parents[1]


def command(argv) -> list[str]:
    """``subsim ARGV`` in a fresh interpreter through the console entry."""
    code = f"import sys; from subsim_ctrl.cli import console_main; sys.argv = ['subsim', *{list(argv)!r}]; console_main()"
    return [sys.executable, "-c", code]


#: Python's own buffering (a pipe is block-buffered): without this a missing flush would go unseen
#: on a machine that sets PYTHONUNBUFFERED.
BUFFERED = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}


def console(*argv: str, cwd: Path) -> subprocess.CompletedProcess:
    """``subsim ARGV`` through the console entry, its output captured (a pipe)."""
    return subprocess.run(command(argv), cwd=cwd, env=BUFFERED, capture_output=True, text=True, timeout=300)


def test_the_installed_command_is_the_console_entry():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["subsim"] == "subsim_ctrl.cli:console_main"


def test_a_run_through_the_console_entry_leaves_a_complete_log_summary_and_output(tmp_path):
    done = console("run", "periscope-depth", "--duration", "40", "--out", "pd.rrd", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.rstrip().endswith("pd.rrd")                # the last line reached the pipe
    summary = (tmp_path / "pd.txt").read_text()
    assert "depth error RMS [m]" in summary
    run = read_run(tmp_path / "pd.rrd")                          # rerun flushed the whole file
    assert run.t[-1] == 40.0 and len(run.t) == 401


def test_bad_input_through_the_console_entry_exits_2_with_one_line(tmp_path):
    done = console("run", "periscope-depth", "--boat", "genric", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "genric" in done.stderr
    assert not list(tmp_path.iterdir())                           # nothing written


def test_a_reader_that_leaves_early_gives_141_as_main_does(tmp_path):
    """``subsim scenarios | true``: the reader is gone when the buffered listing is flushed at the
    end; the status is main's 141 for a broken pipe, and nothing is printed about it."""
    line = " ".join(shlex.quote(a) for a in command(["scenarios"])) + ' | true; exit "${PIPESTATUS[0]}"'
    done = subprocess.run(["bash", "-c", line], cwd=tmp_path, env=BUFFERED, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 141
    assert done.stderr == ""


def test_a_run_started_with_stdout_closed_still_leaves_its_log_and_summary(tmp_path):
    """``subsim run ... >&-``: Python has no sys.stdout then; the run, its log (from the log
    writer's child) and its summary are all there, and the status is 0."""
    argv = ["run", "periscope-depth", "--duration", "20", "--out", "pd.rrd", "--quiet"]
    line = " ".join(shlex.quote(a) for a in command(argv)) + " >&-"
    done = subprocess.run(["bash", "-c", line], cwd=tmp_path, env=BUFFERED, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert read_run(tmp_path / "pd.rrd").t[-1] == 20.0
    assert "depth error RMS [m]" in (tmp_path / "pd.txt").read_text()
