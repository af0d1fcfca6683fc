"""The install step's precompile leaves nothing for the main job to compile.

Slow by nature (it compiles every kernel once, into a cache of its own): one test.
"""

import json
import os
import subprocess
import sys

MAIN_JOB = r"""
import json, sys
import numba
from subsim_ctrl.cli import main

# the main job as the command runs it (trim, design, the run, metrics, the .rrd and the summary)
assert main(["run", "periscope-depth", "--duration", "12", "--out", sys.argv[1], "--quiet"]) == 0
misses, hits = [], 0
for name, module in list(sys.modules.items()):
    if not name.startswith(("subsim_ctrl", "controllers")):
        continue
    for attr, obj in vars(module).items():
        if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.signatures:
            hits += sum(obj.stats.cache_hits.values())
            if sum(obj.stats.cache_misses.values()):
                misses.append(f"{name}.{attr}")
print(json.dumps({"hits": hits, "misses": sorted(set(misses))}))
"""


def test_the_main_job_loads_every_kernel_from_the_precompiled_cache(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    subprocess.run([sys.executable, "-m", "subsim_ctrl.precompile"], env=env, check=True, capture_output=True)
    out = subprocess.run([sys.executable, "-c", MAIN_JOB, str(tmp_path / "pd.rrd")], env=env, check=True,
                         capture_output=True, text=True)
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["misses"] == []
    assert report["hits"] >= 10          # the step's kernels came from the cache, not from a fresh compile
    assert (tmp_path / "pd.rrd").is_file()
