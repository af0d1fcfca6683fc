"""Output paths, checked before any work starts: never a surprise at the end of a run.

:func:`check_output` refuses a path that is a folder, a path under a file, a folder that cannot
be made or written, a wrong suffix, and an existing file unless ``force`` (never overwrite a
result without being told to).
"""

from __future__ import annotations

import os
import stat
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from .errors import WorkbenchError


class OutputError(WorkbenchError):
    """An output path cannot be used (names the path and why)."""


def _check_parents(path: Path, flag: str) -> None:
    """The nearest existing parent of ``path`` must be a folder (not a file)."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"{flag} {path}: {parent} is a file, not a folder")
            return


def check_output(path: str | Path, suffix: str | None = None, force: bool = False, flag: str = "--out") -> Path:
    """``path`` resolved, after making sure a new file can be written there.

    Parameters
    ----------
    suffix : str, optional
        The suffix the file must have (e.g. ".rrd").
    force : bool
        Allow an existing file to be overwritten.
    flag : str
        The option the path came from, for the message.
    """
    path = Path(path)
    if suffix and path.suffix != suffix:
        raise OutputError(f"{flag} {path}: must end in {suffix}")
    if path.is_dir():
        raise OutputError(f"{flag} {path}: is a folder; give a file name")
    _check_parents(path, flag)
    if path.exists() and not force:
        raise OutputError(f"{flag} {path}: exists; use --force to overwrite it")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot create the folder {path.parent}: {exc.strerror}") from None
    if not os.access(path.parent, os.W_OK):
        raise OutputError(f"{flag} {path}: the folder {path.parent} is not writable")
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot write here: {exc.strerror}") from None
    if not existed:
        os.remove(path)
    return path.resolve()


def check_folder(path: str | Path, flag: str = "--out") -> Path:
    """A folder for outputs (created if needed), refused if it is a file or cannot be written."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{flag} {path}: is a file, not a folder")
    _check_parents(path, flag)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot create the folder: {exc.strerror}") from None
    if not os.access(path, os.W_OK):
        raise OutputError(f"{flag} {path}: the folder is not writable")
    return path.resolve()


def partial_path(path: str | Path, pid: int | None = None) -> Path:
    """The hidden file beside ``path`` that process ``pid`` (default: this one) fills before
    :func:`written_whole` renames it to ``path``."""
    path = Path(path)
    return path.with_name(f".{path.stem}.partial-{os.getpid() if pid is None else pid}{path.suffix}")


@contextmanager
def written_whole(path: str | Path) -> Iterator[Path]:
    """Write a file whole or not at all: yields the partial file to write (:func:`partial_path`);
    when the block ends, renames it to ``path`` (a symlink's target; an existing file's mode
    kept), so that a reader or an interrupted writer never finds part of a file there (an
    earlier one stays until then). On any exception, Ctrl-C included, removes it and re-raises.
    """
    target = Path(os.path.realpath(path))
    part = partial_path(target)
    try:
        yield part
        if target.exists():
            os.chmod(part, stat.S_IMODE(target.stat().st_mode))
        os.replace(part, target)
    except BaseException:
        remove_quietly(part)
        raise


def remove_quietly(path: Path) -> None:
    """Remove a partial file if it is there (its folder may not be one: nothing was made)."""
    try:
        path.unlink(missing_ok=True)
    except OSError:
        pass
