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

#: Runs the periscope-depth case and writes its log with a LogWriter, in a fresh process.
#: argv: what to do first ("none"; "sigint", "kill" or "stop" the child; "unpicklable": put a
#: function in the run's metadata; "closed": close fds 1 and 2 first; "interrupt": Ctrl-C once
#: the child's partial file is there; "interrupt-here": the same, the log written in this
#: process), the .rrd path and the run's duration [s].
SCRIPT = """
import json, os, signal, sys, threading, time
from controllers.for_scenario import design_for
from subsim_ctrl import build_model, load_boat
from subsim_ctrl import log_writer
from subsim_ctrl.log_writer import LogWriter, fork_problem
from subsim_ctrl.outputs import partial_path
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import seaway_for, simulate

before, out, duration = sys.argv[1], sys.argv[2], float(sys.argv[3])
report = 1
if before == "closed":                    # as `>&- 2>&-`: the pipes must not take fds 1 and 2
    report = os.dup(1)
    os.close(1)
    os.close(2)
facts = {"problem": fork_problem()}


def ctrl_c(*_):
    raise KeyboardInterrupt


with LogWriter(background=before != "interrupt-here") as logs:
    child = facts["child"] = logs.pid
    s = load_scenario("periscope-depth").replace(duration=duration)
    model = build_model(load_boat(s.boat))
    result = simulate(model, s, design_for(model, s))
    if before == "sigint":
        os.kill(child, signal.SIGINT)
    elif before == "kill":
        os.kill(child, signal.SIGKILL)
    elif before == "stop":
        os.kill(child, signal.SIGSTOP)
        log_writer.REPLY_S = 1.0
    elif before == "unpicklable":
        result.metadata["note"] = lambda: "a function does not pickle"
    elif before.startswith("interrupt"):  # Ctrl-C once the partial file is there
        part = partial_path(os.path.realpath(out), child or os.getpid())
        def watch():
            while not part.exists():
                time.sleep(0.0005)
            os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=watch, daemon=True).start()
    try:
        facts["path"] = str(logs.write(result, out, seaway_for(s)))
        time.sleep(0.5)                   # a Ctrl-C on its way arrives here: not a pass
    except KeyboardInterrupt:
        facts["interrupted"] = True
    except Exception as exc:
        facts["error"] = f"{type(exc).__name__}: {exc}"
    facts["child_after_write"] = logs.pid
    facts["rerun_here"] = "rerun" in sys.modules
try:
    os.waitpid(child if child else -1, os.WNOHANG)
    facts["reaped"] = False
except ChildProcessError:
    facts["reaped"] = True
os.write(report, (json.dumps(facts) + "\\n").encode())
"""

#: The child is forked on Linux with two cores or more (fork_problem in a fresh process).
needs_fork = pytest.mark.skipif(not sys.platform.startswith("linux") or len(os.sched_getaffinity(0)) < 2,
                                reason="the background writer forks on Linux with 2 cores or more")


def fresh(before: str, out: Path, duration: float = DURATION, *extra) -> dict:
    done = subprocess.run([sys.executable, "-c", SCRIPT, before, str(out), str(duration), *map(str, extra)],
                          capture_output=True, text=True, timeout=300)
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


@needs_fork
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


@needs_fork
def test_a_child_that_died_leaves_the_log_to_this_process(reference, tmp_path):
    facts = fresh("kill", tmp_path / "bg.rrd")
    assert facts["child"] and facts["child_after_write"] is None
    assert facts["rerun_here"] and facts["reaped"]
    assert "error" not in facts
    assert logged(facts["path"]) == logged(reference)


@needs_fork
def test_a_child_that_stalls_is_given_up_and_the_log_written_here(reference, tmp_path):
    facts = fresh("stop", tmp_path / "bg.rrd")
    assert facts["child"] and facts["child_after_write"] is None and facts["reaped"]
    assert "error" not in facts and logged(facts["path"]) == logged(reference)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bg.rrd"]


@pytest.mark.parametrize("where", ["interrupt", "interrupt-here"])
def test_ctrl_c_while_the_log_is_written_leaves_the_earlier_log_and_no_partial_file(reference, tmp_path, where):
    """Ctrl-C while a 600 s run's log is being written (the partial file is there), by the child
    or by the run's process: the earlier log (a 30 s run) is still at the path, whole, and the
    partial file is gone."""
    if where == "interrupt" and (not sys.platform.startswith("linux") or len(os.sched_getaffinity(0)) < 2):
        pytest.skip("the background writer forks on Linux with 2 cores or more")
    out = tmp_path / "pd.rrd"
    out.write_bytes(Path(reference).read_bytes())
    facts = fresh(where, out, 600.0)
    assert facts.get("interrupted") and facts["reaped"] and "error" not in facts
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pd.rrd"]
    assert read_run(out).t[-1] == DURATION


@needs_fork
def test_with_the_standard_streams_closed_the_child_still_writes(reference, tmp_path):
    facts = fresh("closed", tmp_path / "bg.rrd")
    assert facts["child"] and facts["child_after_write"] == facts["child"] and not facts["rerun_here"]
    assert logged(facts["path"]) == logged(reference)


@needs_fork
def test_a_run_that_does_not_pickle_is_written_here(tmp_path):
    facts = fresh("unpicklable", tmp_path / "bg.rrd")
    assert facts["child"] and facts["child_after_write"] is None and facts["reaped"]
    assert "error" not in facts and read_run(facts["path"]).t[-1] == DURATION


@needs_fork
def test_a_log_that_cannot_be_written_names_its_path_and_the_child_is_reaped(tmp_path):
    (tmp_path / "notes").write_text("a file, not a folder")
    facts = fresh("none", tmp_path / "notes" / "run.rrd")
    assert facts["child"] and facts["reaped"]
    assert facts["error"].startswith("RecordingError:") and "notes" in facts["error"]


def test_with_rerun_imported_the_log_is_written_here(reference, tmp_path):
    """This test process has imported rerun: forking it could leave rerun's threads' locks held
    in the child, so the writer writes in this process."""
    assert fork_problem() is not None
    if sys.platform.startswith("linux") and len(os.sched_getaffinity(0)) >= 2:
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


@needs_fork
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


@needs_fork
def test_a_process_forked_later_does_not_hold_the_writers_pipes():
    """A pool or a second writer forked after the writer's child must not keep its pipes open:
    the child would then outlive this process (its pipe never closing)."""
    code = ("import os, sys\n"
            "from subsim_ctrl.log_writer import LogWriter\n"
            "logs = LogWriter()\n"
            "fds = (logs._jobs, logs._replies)\n"
            "pid = os.fork()\n"
            "if pid == 0:\n"
            "    closed = 0\n"
            "    for fd in fds:\n"
            "        try:\n"
            "            os.fstat(fd)\n"
            "        except OSError:\n"
            "            closed += 1\n"
            "    os._exit(10 + closed + (logs.pid is None))\n"
            "status = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])\n"
            "logs.close()\n"
            "print(status)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "13", done.stderr
