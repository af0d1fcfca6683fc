"""Benchmark (not a test): wall time of the default 600 s periscope-depth run, side by side.

Run:  .venv/bin/python tests/benchmarks/bench_run.py

Rows, each the best of REPEATS runs with the rows taking turns (warm: compiled, designed once):

* ``simulate``: the default run (generic, SS5 head seas, 6 kn, 16 m, LQR on the Kalman
  estimate, 600 s at dt 0.1 s, 10 Hz controllers) through the engine's compiled path;
* ``batch of 1``: the same case through ``simulate_cases`` with stacked designs (a campaign
  chunk of one case);
* ``calm water``: the same run without the seaway (what the plant, sensors and controllers cost
  without the wave loads);
* ``Python ticks``: the same run with the controllers wrapped so that they have no compiled
  step (the path a user's own Python controller takes);
* ``log``: writing the .rrd.

Target (issue 12): simulate <= 0.25 s; a batch of 1 no slower than the single run.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import subsim_ctrl as sc
from controllers.for_batch import design_batch
from controllers.for_scenario import design_for
from subsim_ctrl.recording import write_run
from subsim_ctrl.simulation.engine import python_ticked
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import METRIC_SIGNALS, seaway_for, simulate, simulate_cases

REPEATS = 5


def main() -> dict:
    """Print the table; returns the best wall [s] of each row."""
    scenario = load_scenario("periscope-depth")
    model = sc.build_model(sc.load_boat(scenario.boat))
    t0 = time.perf_counter()
    controllers = design_for(model, scenario)
    design = time.perf_counter() - t0
    stacked = design_batch(model, [scenario])
    python = python_ticked(controllers)
    calm = scenario.replace(sea_state=0)
    tmp = tempfile.TemporaryDirectory()
    result = None

    def log():
        write_run(result, Path(tmp.name) / "pd.rrd", seaway_for(scenario))

    rows = {
        "simulate": lambda: simulate(model, scenario, controllers),
        "batch of 1": lambda: simulate_cases(model, [scenario], stacked, signals=METRIC_SIGNALS),
        "calm water": lambda: simulate(model, calm, controllers),
        "Python ticks": lambda: simulate(model, scenario, python),
    }
    for run in rows.values():          # compile and warm up
        run()
    best = {k: math.inf for k in rows}
    for _ in range(REPEATS):
        for name, run in rows.items():
            t0 = time.perf_counter()
            out = run()
            best[name] = min(best[name], time.perf_counter() - t0)
            if name == "simulate":
                result = out
    t0 = time.perf_counter()
    log()
    best["log"] = time.perf_counter() - t0
    tmp.cleanup()
    print(f"600 s periscope-depth run (generic, SS5, 6 kn, 16 m), best of {REPEATS}; design {design:.2f} s (once)")
    for name, wall in best.items():
        print(f"  {name:<14} {wall:6.3f} s  {wall / best['simulate']:5.2f} x simulate")
    return best


if __name__ == "__main__":
    main()
