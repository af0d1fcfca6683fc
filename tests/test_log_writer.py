"""The background log writer (``subsim_ctrl.log_writer``): a forked child writes the same .rrd
as the run's own process would; when the child cannot be used, fails or dies, the run's process
writes the log itself, and an error names the path. Ctrl-C is the parent's, and the child is
always reaped.

The child is only forked in a process that has not imported rerun, so the child's side is tested
in fresh interpreters (this test process imports rerun)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pytest
import rerun as rr

from controllers.for_scenario import design_for
from subsim_ctrl import build_model, load_boat
from subsim_ctrl.log_writer import LogWriter, fork_problem
from subsim_ctrl.recording import RecordingError, read_run, write_run
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import seaway_for, simulate

DURATION = 30.0

#: Runs the 30 s periscope-depth case and writes its log with a LogWriter, in a fresh process.
#: argv: what to do first ("none"; "sigint" or "kill" the child; "unpicklable": put a function in
#: the run's metadata), the .rrd path.
SCRIPT = f"""
import json, os, signal, sys
from controllers.for_scenario import design_for
from subsim_ctrl import build_model, load_boat
from subsim_ctrl.log_writer import LogWriter, fork_problem
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import seaway_for, simulate

before, out = sys.argv[1], sys.argv[2]
facts = {{"problem": fork_problem()}}
with LogWriter() as logs:
    child = facts["child"] = logs.pid
    s = load_scenario("periscope-depth").replace(duration={DURATION})
    model = build_model(load_boat(s.boat))
    result = simulate(model, s, design_for(model, s))
    if before == "sigint":
        os.kill(child, signal.SIGINT)
    elif before == "kill":
        os.kill(child, signal.SIGKILL)
    elif before == "unpicklable":
        result.metadata["note"] = lambda: "a function does not pickle"
    try:
        facts["path"] = str(logs.write(result, out, seaway_for(s)))
    except Exception as exc:
        facts["error"] = f"{{type(exc).__name__}}: {{exc}}"
    facts["child_after_write"] = logs.pid
    facts["rerun_here"] = "rerun" in sys.modules
try:
    os.waitpid(child, os.WNOHANG)
    facts["reaped"] = False
except ChildProcessError:
    facts["reaped"] = True
print(json.dumps(facts))
"""


def fresh(before: str, out: Path) -> dict:
    done = subprocess.run([sys.executable, "-c", SCRIPT, before, str(out)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The same run's log written in this process by write_run."""
    s = load_scenario("periscope-depth").replace(duration=DURATION)
    model = build_model(load_boat(s.boat))
    path = tmp_path_factory.mktemp("ref") / "ref.rrd"
    return write_run(simulate(model, s, design_for(model, s)), path, seaway_for(s))


def logged(path) -> dict:
    """Every logged column of an .rrd, by (entity, column), without what differs between two
    writes of the same run (row ids, log times, the recording's start time)."""
    columns = {}
    for chunk in rr.chunk.RrdReader(str(path)).stream().collect().stream():
        rb = chunk.to_record_batch()
        for name in rb.schema.names:
            if "RowId" in name or "log_time" in name or name.endswith("start_time"):
                continue
            values = rb.column(name)
            if pa.types.is_timestamp(values.type) or pa.types.is_duration(values.type):
                values = values.cast(pa.int64())
            columns.setdefault((str(chunk.entity_path), name), []).extend(values.to_pylist())
    return columns


def test_the_child_writes_the_log_this_process_would_and_ignores_ctrl_c(reference, tmp_path):
    facts = fresh("sigint", tmp_path / "bg.rrd")
    assert facts["problem"] is None and facts["child"]
    assert facts["child_after_write"] == facts["child"]          # the child wrote it, after a SIGINT
    assert not facts["rerun_here"]                               # the run's process never imported rerun
    assert facts["reaped"]
    mine, theirs = logged(facts["path"]), logged(reference)
    assert mine.keys() == theirs.keys()
    assert ("/world/sea", "Mesh3D:vertex_positions") in mine      # the sea patches came across
    different = [k for k in mine if mine[k] != theirs[k]]
    assert different == []
    assert len(read_run(facts["path"]).t) == int(DURATION / 0.1) + 1


def test_a_child_that_died_leaves_the_log_to_this_process(reference, tmp_path):
    facts = fresh("kill", tmp_path / "bg.rrd")
    assert facts["child"] and facts["child_after_write"] is None
    assert facts["rerun_here"] and facts["reaped"]
    assert "error" not in facts
    assert logged(facts["path"]) == logged(reference)


def test_a_run_that_does_not_pickle_is_written_here(tmp_path):
    facts = fresh("unpicklable", tmp_path / "bg.rrd")
    assert facts["child"] and facts["child_after_write"] is None and facts["reaped"]
    assert "error" not in facts and read_run(facts["path"]).t[-1] == DURATION


def test_a_log_that_cannot_be_written_names_its_path_and_the_child_is_reaped(tmp_path):
    (tmp_path / "notes").write_text("a file, not a folder")
    facts = fresh("none", tmp_path / "notes" / "run.rrd")
    assert facts["child"] and facts["reaped"]
    assert facts["error"].startswith("RecordingError:") and "notes" in facts["error"]


def test_with_rerun_imported_the_log_is_written_here(reference, tmp_path):
    """This test process has imported rerun: forking it could leave rerun's threads' locks held
    in the child, so the writer writes in this process."""
    assert fork_problem() == "rerun is imported in this process already"
    s = load_scenario("periscope-depth").replace(duration=DURATION)
    model = build_model(load_boat(s.boat))
    result = simulate(model, s, design_for(model, s))
    with LogWriter() as logs:
        assert logs.pid is None
        path = logs.write(result, tmp_path / "here.rrd", seaway_for(s))
    assert logged(path) == logged(reference)
    with pytest.raises(RecordingError, match="must end in .rrd"):
        LogWriter(background=False).write(result, tmp_path / "here.txt")


def test_a_bad_scenario_ends_the_waiting_child_at_once(tmp_path):
    """``subsim run`` forks its writer first; bad input then ends the run, and its child with it
    (no child of the process is left, running or unreaped)."""
    code = ("import json, os, sys; from subsim_ctrl.cli import main\n"
            "status = main(['run', 'periscope-depth', '--depth', '-5'])\n"
            "try:\n    os.waitpid(-1, os.WNOHANG); left = True\n"
            "except ChildProcessError:\n    left = False\n"
            "print(json.dumps([status, left]))\n")
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert json.loads(done.stdout.strip().splitlines()[-1]) == [2, False], done.stderr
    assert "depth" in done.stderr
    assert not list(tmp_path.iterdir())
