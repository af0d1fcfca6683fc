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
  fork), or other Python threads running; or the fork itself fails;
* the run does not pickle;
* or the child fails, dies, or has not replied within :func:`reply_deadline`. Its error is then
  raised here, with this process's traceback, and nothing computed is lost.

Either way the log is filled as a hidden file beside the path and renamed into place when it is
complete (:func:`subsim_ctrl.outputs.written_whole`), so a log at the path is never a part of
one (an earlier log there stays until then). The child ignores Ctrl-C (the parent handles it),
writes nothing to the terminal and holds none of its streams, and is killed and reaped by
:meth:`LogWriter.close` (the ``with`` block's end), which removes what an interrupted write of
the child's left.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import select
import signal
import sys
import threading
import time
import warnings
import weakref
from pathlib import Path

from .log_content import log_content
from .outputs import partial_path, remove_quietly

#: Seconds the child may take to write a log: this, plus REPLY_S_PER_MB per MB of the job
#: (about 2 MB for the 600 s periscope-depth run, written in 0.05 s).
REPLY_S = 30.0
REPLY_S_PER_MB = 1.0

#: The writers with a child: a process forked later from this one closes their pipes, so that
#: a child of theirs always sees its pipe close when this process ends.
_LIVE: "weakref.WeakSet[LogWriter]" = weakref.WeakSet()


def _close_inherited() -> None:
    for writer in list(_LIVE):
        writer._close_pipes()
        writer.pid = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_inherited)


def fork_problem() -> str | None:
    """Why a background writer cannot be used in this process, or None when it can."""
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return "a background writer is forked on Linux only"
    if len(os.sched_getaffinity(0)) < 2:
        return "one core: nothing to overlap"
    if "rerun" in sys.modules:
        return "rerun is imported in this process already"
    if threading.active_count() > 1:
        return "other Python threads are running: a fork would copy their locks"
    return None


def reply_deadline(job_bytes: int) -> float:
    """Seconds the parent waits for the child to write a log from a job of ``job_bytes``."""
    return REPLY_S + REPLY_S_PER_MB * job_bytes / 1e6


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
        self._jobs = self._replies = -1
        self._pending: Path | None = None      # the partial file of a job sent and not answered
        if background and fork_problem() is None:
            self._start()

    def _start(self) -> None:
        for stream in (sys.stdout, sys.stderr):      # nothing buffered here is written twice
            if stream is not None:
                try:
                    stream.flush()
                except (OSError, ValueError):
                    pass
        # above the standard streams' numbers: with one of them closed (>&-) a pipe would take
        # its place, and the child's redirection of its streams would cut it
        jobs_r, jobs_w, replies_r, replies_w = fds = [_above_stdio(fd) for fd in (*os.pipe(), *os.pipe())]
        # Ctrl-C held back over the fork, until the child ignores it and this side has the child
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            try:
                with warnings.catch_warnings():
                    # Python 3.12+ warns of a fork with other threads: here OpenBLAS's, idle,
                    # which quiesce at a fork (their atfork handlers); no Python thread runs
                    # (fork_problem); the child runs no BLAS and no numba, only the writer and
                    # rerun, whose threads start in the child
                    warnings.simplefilter("ignore", DeprecationWarning)
                    pid = os.fork()
            except Exception:                    # no child (EAGAIN, ENOMEM...): logs written here
                for fd in fds:
                    os.close(fd)
                return
            if pid == 0:
                status = 1
                try:
                    signal.signal(signal.SIGINT, signal.SIG_IGN)
                    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
                    os.close(jobs_w)
                    os.close(replies_r)
                    status = _serve(jobs_r, replies_w)
                finally:
                    os._exit(status)
            os.close(jobs_r)
            os.close(replies_w)
            os.set_blocking(jobs_w, False)
            os.set_blocking(replies_r, False)
            self.pid, self._jobs, self._replies = pid, jobs_w, replies_r
            _LIVE.add(self)
        finally:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})

    def write(self, result, path: str | Path, seaway=None) -> Path:
        """Write ``result``'s log (a RunResult) to ``path`` (.rrd), with the sea-surface frames of
        ``seaway`` (None: calm water). Returns the path once the file is complete."""
        path = Path(path).resolve()                 # as the child will see it, whatever its cwd
        content = log_content(result, seaway)
        if self.pid is not None:
            try:
                job = pickle.dumps((content, str(path)), protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:                # something in the run's metadata does not pickle
                job = None
            if job is not None:
                self._pending = partial_path(path, self.pid)
                deadline = time.monotonic() + reply_deadline(len(job))
                if self._send(len(job).to_bytes(8, "little") + job, deadline):
                    if self._reply(deadline) == str(path):
                        self._pending = None
                        return path
            self.close()                     # the child failed, died or stalled: write here
        from .recording import write_content

        return write_content(content, path)

    def _send(self, data: bytes, deadline: float) -> bool:
        """All of ``data`` down the jobs pipe by ``deadline``; False if the child is gone or
        has not taken it by then."""
        view = memoryview(data)
        while view:
            if not _ready(self._jobs, deadline, write=True):
                return False
            try:
                view = view[os.write(self._jobs, view):]
            except BlockingIOError:
                continue
            except OSError:                  # the child closed its end: it ended
                return False
        return True

    def _reply(self, deadline: float) -> str | None:
        """The child's reply (the path it wrote) by ``deadline``; None if it ended without one
        or is late."""
        data = b""
        while not data.endswith(b"\n"):
            if not _ready(self._replies, deadline):
                return None
            try:
                chunk = os.read(self._replies, 4096)
            except BlockingIOError:
                continue
            except OSError:
                return None
            if not chunk:
                return None
            data += chunk
        return data[:-1].decode()

    def close(self) -> None:
        """End the child and reap it; remove the file of a write it had not finished."""
        if self.pid is None:
            return
        _LIVE.discard(self)
        self._close_pipes()
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass
        if self._pending is not None:
            remove_quietly(self._pending)
            self._pending = None
        self.pid = None

    def _close_pipes(self) -> None:
        for fd in (self._jobs, self._replies):
            try:
                os.close(fd)
            except OSError:
                pass

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _ready(fd: int, deadline: float, write: bool = False) -> bool:
    """Wait until ``fd`` can be read (or written), or has hung up, or ``deadline``
    (time.monotonic) passes (False)."""
    poller = select.poll()
    poller.register(fd, select.POLLOUT if write else select.POLLIN)
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return False
        try:
            if poller.poll(left * 1000):
                return True
        except InterruptedError:
            continue


def _above_stdio(fd: int) -> int:
    """``fd`` moved to a number above 2 (close-on-exec, as os.pipe makes them)."""
    if fd > 2:
        return fd
    moved = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 3)
    os.close(fd)
    return moved


def _leave(*_) -> None:
    raise SystemExit(1)


def _serve(jobs_fd: int, replies_fd: int) -> int:
    """The child: import the writer, then write each job that comes (8 bytes of length, then the
    pickled (content, path)) and reply with the path and a newline, until the parent closes the
    pipe (status 0). write_content fills a partial file named for this process and renames it to
    the path; a SIGTERM or SIGHUP ends the child through the same clean-up. Any failure ends the
    child (status 1) without a word: the parent then writes that log itself and reports the
    error."""
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _leave)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    with os.fdopen(jobs_fd, "rb") as jobs, os.fdopen(replies_fd, "wb") as replies:
        try:
            from .recording import write_content
        except BaseException:
            return 1
        while True:
            size = jobs.read(8)
            if len(size) < 8:
                return 0
            content, path = pickle.loads(jobs.read(int.from_bytes(size, "little")))
            try:
                written = str(write_content(content, path))
            except BaseException:
                return 1
            replies.write(f"{written}\n".encode())
            replies.flush()
