"""Benchmark (not a test): wall time of the default 600 s periscope-depth run and its split.

Run:  .venv/bin/python tests/benchmarks/bench_run.py
Target (issue 6): at most 1 s wall for the run (simulation plus logging), after start-up.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import subsim_ctrl as sc
from controllers.for_scenario import design_for
from subsim_ctrl.recording import write_run
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import seaway_for, simulate


def main(repeats: int = 3) -> None:
    scenario = load_scenario("periscope-depth")
    model = sc.build_model(sc.load_boat(scenario.boat))
    t0 = time.perf_counter()
    controllers = design_for(model, scenario)
    design = time.perf_counter() - t0
    simulate(model, scenario.replace(duration=5.0), controllers)        # compile and warm up
    best = None
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeats):
            timings: dict = {}
            t0 = time.perf_counter()
            result = simulate(model, scenario, controllers, timings=timings)
            t1 = time.perf_counter()
            write_run(result, Path(tmp) / "pd.rrd", seaway_for(scenario))
            t2 = time.perf_counter()
            row = dict(timings, logging=t2 - t1, simulate=t1 - t0, total=t2 - t0)
            if best is None or row["total"] < best["total"]:
                best = row
    print(f"600 s periscope-depth run (generic, SS5, 6 kn), best of {repeats}; design {design:.2f} s (once)")
    for key in ("plant", "forcing", "estimator", "control", "other", "logging"):
        print(f"  {key:<10} {best[key]:6.3f} s  {100 * best[key] / best['total']:5.1f} %")
    print(f"  {'total':<10} {best['total']:6.3f} s  (simulate {best['simulate']:.3f} s + log {best['logging']:.3f} s)")


if __name__ == "__main__":
    main()
