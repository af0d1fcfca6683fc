"""Benchmark (not a test): right-hand-side evaluations and RK4 steps per second.

Run:  .venv/bin/python tests/benchmarks/bench_rhs.py
Targets (issue 2): one boat's rhs <= 25 us per call; >= 2 million boat rhs per second at
batch 10,000.
"""

from __future__ import annotations

import time

import numpy as np

import subsim_ctrl as sc
from subsim_ctrl.integrators import RK4


def per_call(fn, min_time=0.5) -> float:
    fn()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < min_time:
        fn()
        n += 1
    return (time.perf_counter() - start) / n


def main() -> None:
    model = sc.build_model(sc.load_boat("generic"))
    x1 = model.straight_state(4.0, 50.0)
    x1[1:6] = [0.1, -0.05, 0.01, 0.005, -0.01]
    u1 = np.array([0.05, -0.02, 0.1, 4.2])
    print(f"{'batch':>7} {'us per call':>12} {'boat rhs per s':>15}")
    for n in (1, 100, 10_000):
        x = x1 if n == 1 else np.tile(x1, (n, 1))
        u = u1 if n == 1 else np.tile(u1, (n, 1))
        out = np.empty((n, 12))
        dt = per_call(lambda: model.rhs(0.0, x, u, out=out))
        print(f"{n:7d} {dt * 1e6:12.2f} {n / dt:15,.0f}")
    stepper = RK4(model)
    out = np.empty(12)
    dt = per_call(lambda: stepper.step(0.0, x1, u1, 0.1, out=out))
    print(f"RK4 steps per second, one boat: {1 / dt:,.0f} ({dt * 1e6:.1f} us per step)")


if __name__ == "__main__":
    main()
