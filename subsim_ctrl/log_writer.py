"""A run's log written by a second process, so that importing rerun overlaps the run.

The main job (``subsim run``) needs rerun only at its end, to write the .rrd, and importing
rerun and pyarrow takes about 0.35 s on the 2-core reference machine: a third of the job.
A :class:`LogWriter` made before the run forks a child that imports
:mod:`subsim_ctrl.recording` while the parent trims, designs and runs on the other core. At the
end the parent computes what the log shows (:func:`subsim_ctrl.log_content.log_content`: the
report and the sea patches use numba's kernels, which the parent has loaded and the child has
not) and sends it down a pipe; the child writes the file and replies with its path.

The child only saves time, it is never the only way to write. The parent writes the log itself,
with the same function (:func:`subsim_ctrl.recording.write_content`), when:

* a child cannot be used (:func:`fork_problem`): not Linux, or one core only, or rerun already
  imported in this process (nothing left to overlap, and rerun's threads would not survive a
  fork);
* or the child fails or dies. Its error is then raised here, with this process's traceback, and
  nothing computed is lost.

The child ignores Ctrl-C (the parent handles it), writes nothing to the terminal, and is
killed and reaped by :meth:`LogWriter.close` (the ``with`` block's end).
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
from pathlib import Path

from .log_content import log_content


def fork_problem() -> str | None:
    """Why a background writer cannot be used in this process, or None when it can."""
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return "a background writer is forked on Linux only"
    if len(os.sched_getaffinity(0)) < 2:
        return "one core: nothing to overlap"
    if "rerun" in sys.modules:
        return "rerun is imported in this process already"
    return None


class LogWriter:
    """Writes run logs, in a forked child when it can (see the module's notes).

    Parameters
    ----------
    background : bool
        Use a child if :func:`fork_problem` allows it (False: always write in this process).

    Use as a context manager, made as early as possible (the child's import runs from then on)::

        with LogWriter() as logs:
            result = simulate(...)
            path = logs.write(result, "runs/pd.rrd", seaway)

    Attributes
    ----------
    pid : int or None
        The child's process id; None when the logs are written in this process.
    """

    def __init__(self, background: bool = True):
        self.pid: int | None = None
        self._jobs = self._replies = None
        if background and fork_problem() is None:
            self._start()

    def _start(self) -> None:
        jobs_r, jobs_w = os.pipe()
        replies_r, replies_w = os.pipe()
        for stream in (sys.stdout, sys.stderr):      # nothing buffered here is written twice
            stream.flush()
        pid = os.fork()
        if pid == 0:
            status = 1
            try:
                os.close(jobs_w)
                os.close(replies_r)
                status = _serve(jobs_r, replies_w)
            finally:
                os._exit(status)
        os.close(jobs_r)
        os.close(replies_w)
        self.pid = pid
        self._jobs, self._replies = os.fdopen(jobs_w, "wb"), os.fdopen(replies_r, "rb")

    def write(self, result, path: str | Path, seaway=None) -> Path:
        """Write ``result``'s log (a RunResult) to ``path`` (.rrd), with the sea-surface frames of
        ``seaway`` (None: calm water). Returns the path once the file is complete."""
        content = log_content(result, seaway)
        if self.pid is not None:
            try:
                job = pickle.dumps((content, str(path)), protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:                # something in the run's metadata does not pickle
                job = None
            if job is not None:
                try:
                    self._jobs.write(job)
                    self._jobs.flush()
                    return Path(pickle.load(self._replies))
                except (OSError, EOFError, pickle.UnpicklingError):
                    pass                     # the child failed or died
            self.close()                     # and the log is written here
        from .recording import write_content

        return write_content(content, path)

    def close(self) -> None:
        """End the child (it has replied to every job sent, so nothing is cut short) and reap it."""
        if self.pid is None:
            return
        for f in (self._jobs, self._replies):
            try:
                f.close()
            except OSError:
                pass
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass
        self.pid = None

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _serve(jobs_fd: int, replies_fd: int) -> int:
    """The child: import the writer, then write each (content, path) job that comes, replying
    with the path, until the parent closes the pipe (status 0). Any failure ends the child
    (status 1) without a word: the parent then writes that log itself and reports the error."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    with os.fdopen(jobs_fd, "rb") as jobs, os.fdopen(replies_fd, "wb") as replies:
        try:
            from .recording import write_content
        except BaseException:
            return 1
        while True:
            try:
                content, path = pickle.load(jobs)
            except EOFError:
                return 0
            try:
                written = str(write_content(content, path))
            except BaseException:
                return 1
            pickle.dump(written, replies)
            replies.flush()
