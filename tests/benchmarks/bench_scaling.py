"""Benchmark (not a test): campaign throughput against batch size, with and without the seaway.

Run:  .venv/bin/python tests/benchmarks/bench_scaling.py     (``bench.py`` runs it with the rest)

Closed-loop periscope-depth cases at the campaign defaults (dt 0.2 s, controllers 5 Hz), mixed
sea states 3-6, sea headings 0-180 deg and seeds (or all calm: sea state 0), the same duration
at every batch size, run as a campaign runs them: ``simulate_cases`` with stacked designs,
recording the metrics' signals. For each batch size: boat-seconds simulated per wall second,
the wall split into the compiled tick kernel (``step.run_ticks_*``), the engine's Python side
(``engine.run`` around the kernel: stacking the seaways, padding tables, drawing the sensor
noise) and the per-case Python work of ``simulate_cases`` (plan, finish and metrics), and the
peak memory.

Each (batch size, sea) runs in a fresh subprocess. Memory is read from the kernel's high-water
mark of the process's resident set (``VmHWM`` in /proc/self/status, which ``ru_maxrss`` also
reads; ``ru_maxrss`` itself is not used because a child keeps the peak of the process it was
forked from). The mark is reset (``/proc/self/clear_refs``) after imports, design and a warm-up
run, so the table gives the resident set before the timed runs and their peak. Design and
compilation are excluded from the timings. Wall: the best of ``repeats`` runs in the subprocess.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time

DURATION = 60.0
WARMUP = 20.0           # metrics from 20 s (the scenario's 60 s would leave them an empty window)
SIZES = (1, 10, 100, 1000, 10_000)
REPEATS = {1: 5, 10: 5, 100: 3, 1000: 2, 10_000: 1}


def _status_mb(key: str) -> float:
    """A memory figure of this process from /proc/self/status [MB]: VmRSS (now) or VmHWM (peak)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024
    return math.nan


def _reset_peak() -> bool:
    """Reset the process's resident-set high-water mark to its current size (Linux >= 4.0)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


class _Timer:
    """Wrap ``module.name`` so that its calls' wall time adds up in ``total``."""

    def __init__(self, module, *names):
        self.total = 0.0
        for name in names:
            setattr(module, name, self._wrap(getattr(module, name)))

    def _wrap(self, fn):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.total += time.perf_counter() - t0
        return timed


def one(n: int, seaway: bool, repeats: int) -> dict:
    """Time a batch of n cases in this process (a fresh one: see the module docstring)."""
    import subsim_ctrl as sc
    from controllers.for_batch import design_batch
    from subsim_ctrl.simulation import engine
    from subsim_ctrl.simulation import step as kernels
    from subsim_ctrl.simulation.scenario import load_scenario
    from subsim_ctrl.simulation.simulator import METRIC_SIGNALS, simulate_cases

    model = sc.build_model(sc.load_boat("generic"))
    base = load_scenario("periscope-depth").replace(dt=0.2, controller_rate_hz=5.0, duration=DURATION,
                                                    warmup=WARMUP)
    cases = [base.replace(seed=1 + i % 7, sea_state=(3 + i % 4) if seaway else 0,
                          sea_heading=math.radians(45.0 * (i % 5))) for i in range(n)]
    cache: dict = {}
    ctl = design_batch(model, cases, cache)
    warm = [c.replace(duration=2.0) for c in cases[:min(n, 8)]]          # the kernel this size uses
    simulate_cases(model, warm, design_batch(model, warm, cache), signals=METRIC_SIGNALS)
    kernel = _Timer(kernels, "run_ticks_serial", "run_ticks_parallel")
    run = _Timer(engine, "run")
    reset = _reset_peak()
    rss0 = _status_mb("VmRSS")
    best = None
    for _ in range(repeats):
        kernel.total = run.total = 0.0
        t0 = time.perf_counter()
        results = simulate_cases(model, cases, ctl, signals=METRIC_SIGNALS)
        wall = time.perf_counter() - t0
        if best is None or wall < best["wall"]:
            best = {"wall": wall, "kernel": kernel.total, "engine_python": run.total - kernel.total,
                    "per_case_python": wall - run.total}
        del results
    best.update(n=n, seaway=seaway, repeats=repeats, peak_mb=_status_mb("VmHWM"), rss0_mb=rss0, reset=reset,
                record_mb=engine.record_bytes(n, int(round(DURATION / base.dt)), len(METRIC_SIGNALS)) / 2 ** 20,
                designs=len(cache))
    return best


def measure(n: int, seaway: bool) -> dict:
    """:func:`one` in a fresh subprocess."""
    out = subprocess.run([sys.executable, __file__, "--one", str(n), "sea" if seaway else "calm",
                          str(REPEATS[n])], capture_output=True, text=True, check=False)
    if out.returncode:
        raise RuntimeError(f"bench_scaling --one {n}: exit {out.returncode}\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(sizes=SIZES) -> list[dict]:
    """Print the table; returns its rows (:func:`one`'s figures)."""
    print(f"3. scaling: periscope-depth cases at the campaign defaults (dt 0.2 s, controllers 5 Hz), {DURATION:.0f} s "
          "each at every batch size")
    print(f"   (metrics from {WARMUP:.0f} s), sensor noise on; seaway: sea states 3-6, sea headings 0-180 deg and "
          "seeds 1-7 mixed")
    print("   (300 components); calm: sea state 0. Through simulate_cases (stacked designs, the metrics' signals) on "
          "all cores;")
    print("   each row a fresh subprocess, design and compilation excluded. Wall split: the compiled tick kernel,")
    print("   engine.run's Python side (seaway tables, padding, noise draws), simulate_cases' per-case Python (plan,")
    print("   finish, metrics). Memory [MB]: the subprocess's resident set before the timed runs (after imports, "
          "design,")
    print("   warm-up) and its peak during them (VmHWM, reset before the runs); records: the engine's record buffer "
          "of a run")
    print(f"\n   {'sea':<7} {'batch':>6} {'best of':>7} {'wall [s]':>9} {'boat-s per wall s':>18} "
          f"{'kernel':>7} {'engine py':>9} {'per-case py':>11} {'RSS before':>10} {'peak RSS':>10} "
          f"{'records [MB]':>12}")
    rows = []
    for seaway in (True, False):
        for n in sizes:
            r = measure(n, seaway)
            rows.append(r)
            w = r["wall"]
            # without the reset the peak may be from before the runs (design, warm-up): a bound
            peak = f"{r['peak_mb']:,.0f}" if r["reset"] else f"<={r['peak_mb']:,.0f}"
            print(f"   {'seaway' if seaway else 'calm':<7} {n:6,d} {r['repeats']:7d} {w:9.3f} "
                  f"{n * DURATION / w:18,.0f} {r['kernel'] / w:7.0%} {r['engine_python'] / w:9.0%} "
                  f"{r['per_case_python'] / w:11.0%} {r['rss0_mb']:10,.0f} {peak:>10} "
                  f"{r['record_mb']:12,.1f}", flush=True)
    return rows


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--one":
        print(json.dumps(one(int(sys.argv[2]), sys.argv[3] == "sea", int(sys.argv[4]))))
    else:
        main()
