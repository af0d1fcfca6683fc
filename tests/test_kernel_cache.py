"""The kernel cache folder follows the kernel sources: an edit to any of them starts a fresh cache."""

import os
import subprocess
import sys

from subsim_ctrl import kernel_cache


def _tree(tmp_path, body):
    pkg = tmp_path / "src" / "subsim_ctrl"
    (pkg / "__pycache__").mkdir(parents=True, exist_ok=True)
    (pkg / "a.py").write_text("import numba\nx = 1\n")
    (pkg / "c.py").write_text("y = 2\n")
    (pkg / "b.py").write_text(body)
    (pkg / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"ignored")
    return [pkg]


def test_digest_follows_kernel_sources_only_and_ignores_caches(tmp_path):
    roots = _tree(tmp_path, "import numba\ndef f():\n    return 1\n")
    before = kernel_cache.source_digest(roots)
    (roots[0] / "__pycache__" / "other.nbc").write_bytes(b"compiled")
    assert kernel_cache.source_digest(roots) == before
    (roots[0] / "c.py").write_text("y = 3\n")                          # no kernels there: same cache
    assert kernel_cache.source_digest(roots) == before
    (roots[0] / "b.py").write_text("import numba\ndef f():\n    return 2\n")   # a kernel file edited
    assert kernel_cache.source_digest(roots) != before


def test_numba_caches_in_the_folder_of_these_sources(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    code = "import numba, subsim_ctrl.kernel_cache as k; print(k.CACHE_DIR); print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    folder, numba_dir = out.stdout.split()
    assert folder == numba_dir
    assert folder.startswith(str(tmp_path / "subsim-ctrl" / "numba"))
    assert folder.endswith(kernel_cache.source_digest(
        [kernel_cache.Path(kernel_cache.__file__).parent, kernel_cache.Path(kernel_cache.__file__).parent.parent
         / "controllers"]))


def test_a_users_own_cache_folder_is_respected(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "mine"))
    code = "import numba, subsim_ctrl.kernel_cache as k; print(k.CACHE_DIR); print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["None", str(tmp_path / "mine")]
