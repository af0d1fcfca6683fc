"""Where numba caches the compiled kernels: one folder per version of the sources.

numba's own cache checks only the modification time of the file that defines each kernel. A
kernel calls kernels of other files (the engine's step calls the wave loads, the actuators,
the controller steps...) and numba compiles them into it, so an edit to a callee's file would
leave callers' cached machine code running the old callee: numba documents this ("cache
invalidation fails to recognize changes in functions defined in a different file"). Keying the
cache folder by a hash of every source file that uses numba makes any edit to a kernel start a
fresh, consistent cache (about 70 s of compiling on the next run, or ``python -m
subsim_ctrl.precompile``). The hash also covers the modules whose values the kernels read
(:func:`source_digest`).

Imported by ``subsim_ctrl`` and ``controllers`` before any kernel is defined. A user's own
``NUMBA_CACHE_DIR`` is respected (then keeping it consistent is the user's choice).

It also sets the one code-generation choice the kernels need (:func:`configure_vectors`): on
CPUs with AVX-512, LLVM's tuning for recent Intel cores keeps vectors at 256 bits; the wave
kernels (sines, cosines, exponentials and sums over 300 components) run faster at 512. The
results do not change: every sum's order is written in the code (``seaway.loads.LANES``).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
from pathlib import Path

#: The packages whose sources define compiled kernels.
_PACKAGES = ("subsim_ctrl", "controllers")
#: Cache folders of other source versions kept beside the current one (older ones are removed).
KEEP_OLD = 3


#: A line that imports numba (the file defines kernels, overloads or intrinsics).
_USES_NUMBA = re.compile(rb"^[ \t]*(?:import|from)[ \t]+numba\b", re.M)
#: ``from .a.b import x, y`` (relative or absolute; names possibly in parentheses over lines).
#: Not anchored to a line's start, which makes the search fast; a match in a docstring only
#: hashes one file more.
_FROM = re.compile(rb"from[ \t]+(\.*)([\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)")
#: ``import subsim_ctrl.a`` (the same).
_IMPORT = re.compile(rb"import[ \t]+((?:" + "|".join(_PACKAGES).encode() + rb")\b[\w.]*)")


def _module_file(folder: Path, dotted: str, files) -> Path | None:
    """The file of module ``dotted`` (a.b) under ``folder``, a/b.py or a/b/__init__.py, if it is
    one of ``files``."""
    base = folder.joinpath(*dotted.split(".")) if dotted else folder
    for path in ((base.with_suffix(".py"),) if dotted else ()) + (base / "__init__.py",):
        if path in files:
            return path
    return None


def _imported_files(path: Path, text: bytes, top: Path, files) -> set[Path]:
    """Which of ``files`` (this tree's modules) ``path`` imports (``top``: the folder holding
    the packages): a module and, for ``from m import n``, a submodule ``m.n`` if there is one."""
    found = set()
    for dots, module, names in _FROM.findall(text):
        module = module.decode()
        if dots:
            folder = path.parent
            for _ in range(len(dots) - 1):
                folder = folder.parent
        elif module.split(".")[0] in _PACKAGES:
            folder = top
        else:
            continue
        found.add(_module_file(folder, module, files))
        for name in re.findall(rb"\w+", names):          # extra words (as, comments) find no file
            found.add(_module_file(folder, f"{module}.{name.decode()}" if module else name.decode(), files))
    for module in _IMPORT.findall(text):
        found.add(_module_file(top, module.decode(), files))
    found.discard(None)
    return found


def source_digest(roots: list[Path]) -> str:
    """A short hash of the sources the compiled kernels are made of (paths and contents, in
    path order): every .py file under ``roots`` that imports numba, and every module of these
    packages that those import, directly or through one another, for numba compiles the
    globals a kernel reads (the state layout, the signal indices, the stop codes) into it as
    constants. An edit anywhere else keeps the cache. ``roots`` are package folders side by
    side."""
    texts = {}
    for root in roots:
        for folder, subfolders, names in os.walk(root):
            subfolders[:] = [d for d in subfolders if d != "__pycache__"]
            for name in names:
                if name.endswith(".py"):
                    path = Path(folder, name)
                    texts[path] = path.read_bytes()
    top = Path(roots[0]).parent if roots else Path()
    todo = [p for p, text in texts.items() if b"numba" in text and _USES_NUMBA.search(text)]
    used = set(todo)
    while todo:
        path = todo.pop()
        for dep in _imported_files(path, texts[path], top, texts) - used:
            used.add(dep)
            todo.append(dep)
    h = hashlib.sha256()
    for path in sorted(used):
        h.update(str(path.relative_to(top)).encode())
        h.update(texts[path])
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


#: The LLVM feature that keeps vectors at 256 bits on AVX-512 CPUs, switched off.
WIDE_VECTORS = "-prefer-256-bit"


def configure_vectors() -> str | None:
    """On a CPU with AVX-512, compile with 512-bit vectors: numba's CPU features become the
    host's plus WIDE_VECTORS. Returns the features set, or None: no AVX-512; the user set
    NUMBA_CPU_NAME or NUMBA_CPU_FEATURES (theirs is kept); or numba's code generator exists
    already (something compiled before this module was imported), so the choice is made.

    Set in numba's configuration of this process only, not in the environment: every process
    that imports the workbench (a Dask worker, a pool worker) chooses for its own CPU, and a
    job sent to another machine does not carry this one's features. numba keys its cached
    kernels by the features, so kernels compiled either way never mix."""
    if os.environ.get("NUMBA_CPU_FEATURES") or os.environ.get("NUMBA_CPU_NAME"):
        return None
    import llvmlite.binding as llvm

    host = llvm.get_host_cpu_features().flatten()
    if "+avx512f" not in host.split(","):
        return None
    import numba
    from numba.core import registry

    if "_toplevel_target_context" in vars(registry.cpu_target):      # the code generator is made
        return None
    features = f"{host},{WIDE_VECTORS}"
    # numba re-reads its whole configuration from the environment at a compile when a NUMBA_
    # variable changed since it last read it (configure() may just have set NUMBA_CACHE_DIR):
    # read it now, so that the setting below survives to the code generator
    numba.core.config.reload_config()
    numba.config.CPU_FEATURES = features
    return features


CACHE_DIR = configure()
CPU_FEATURES = configure_vectors()
