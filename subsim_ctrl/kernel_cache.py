"""Where numba caches the compiled kernels: one folder per version of the sources.

numba's own cache checks only the modification time of the file that defines each kernel. A
kernel calls kernels of other files (the engine's step calls the wave loads, the actuators,
the controller steps...) and numba compiles them into it, so an edit to a callee's file would
leave callers' cached machine code running the old callee: numba documents this ("cache
invalidation fails to recognize changes in functions defined in a different file"). Keying the
cache folder by a hash of every source file that uses numba makes any edit to a kernel start a
fresh, consistent cache (about 30 s of compiling on the next run, or ``python -m
subsim_ctrl.precompile``).

Imported by ``subsim_ctrl`` and ``controllers`` before any kernel is defined. A user's own
``NUMBA_CACHE_DIR`` is respected (then keeping it consistent is the user's choice).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from pathlib import Path

#: The packages whose sources define compiled kernels.
_PACKAGES = ("subsim_ctrl", "controllers")
#: Cache folders of other source versions kept beside the current one (older ones are removed).
KEEP_OLD = 3


def source_digest(roots: list[Path]) -> str:
    """A short hash of every .py file under ``roots`` that uses numba (paths and contents), in
    path order: the files that define kernels; an edit elsewhere keeps the cache."""
    h = hashlib.sha256()
    for root in roots:
        paths = []
        for folder, subfolders, files in os.walk(root):
            subfolders[:] = [d for d in subfolders if d != "__pycache__"]
            paths += [Path(folder) / f for f in files if f.endswith(".py")]
        for path in sorted(paths):
            text = path.read_bytes()
            if b"numba" in text:
                h.update(str(path.relative_to(root.parent)).encode())
                h.update(text)
    return h.hexdigest()[:16]


def _base() -> Path:
    cache_home = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache_home) / "subsim-ctrl" / "numba"


def _prune(base: Path, current: Path) -> None:
    others = sorted((p for p in base.iterdir() if p.is_dir() and p != current), key=lambda p: p.stat().st_mtime)
    for old in others[:max(0, len(others) - KEEP_OLD)]:
        shutil.rmtree(old, ignore_errors=True)


def configure() -> Path | None:
    """Point numba's cache at this source version's folder; returns it (None if the user set one)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    here = Path(__file__).resolve().parent
    roots = [here.parent / p for p in _PACKAGES if (here.parent / p).is_dir()]
    folder = _base() / f"{sys.implementation.cache_tag}-{source_digest(roots)}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        _prune(folder.parent, folder)
    except OSError:
        return None                      # no writable cache home: numba's default (beside the sources)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    if "numba" in sys.modules:           # numba read its configuration on import
        import numba

        numba.config.CACHE_DIR = str(folder)
    return folder


CACHE_DIR = configure()
