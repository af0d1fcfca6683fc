"""Benchmark (not a test): campaign throughput and the batched simulator against python-control.

Run:  .venv/bin/python tests/benchmarks/bench_campaign.py

1. Closed-loop periscope-depth cases (sea states 3-6, mixed headings, LQR + Kalman, 300 wave
   components) through the batched simulator: boat-seconds simulated per wall second at batch
   1, 10, 100 and 1,000 (design and compilation excluded).
2. One open-loop case (a prescribed plane and rudder schedule), with and without seaway forcing,
   through the batched simulator's fused RK4 (batch 1 and 1,000) and through python-control's
   input_output_response on model.as_nlsys(); the trajectories are compared.
Targets (issue 8): >= 10,000 boat-s per wall s with seaway at batch 1,000; >= 20 x python-control.
"""

from __future__ import annotations

import math
import time

import control as ct
import numpy as np

import subsim_ctrl as sc
from controllers.for_batch import design_batch
from subsim_ctrl.seaway.loads import StackedSeaways, WaveLoads
from subsim_ctrl.simulation.batch import simulate_batch
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import seaway_for

KN = 1852 / 3600


def closed_loop(model, sizes=(1, 10, 100, 1000)) -> None:
    base = load_scenario("periscope-depth").replace(dt=0.2, controller_rate_hz=5.0)     # the campaign defaults
    cache: dict = {}
    print("closed loop, periscope depth, seaway forcing (300 components), dt 0.2 s, controllers 5 Hz "
          "(campaign defaults)")
    print(f"{'batch':>6} {'sim s':>7} {'wall s':>8} {'boat-s per wall s':>18}")
    for n in sizes:
        duration = 60.0 if n <= 100 else 30.0
        cases = [base.replace(duration=duration, seed=1 + i % 7, sea_state=3 + i % 4,
                              sea_heading=math.radians(45.0 * (i % 5))) for i in range(n)]
        ctl = design_batch(model, cases, cache)
        simulate_batch(model, cases[:1], design_batch(model, cases[:1], cache))     # warm
        t0 = time.perf_counter()
        simulate_batch(model, cases, ctl)
        wall = time.perf_counter() - t0
        print(f"{n:6d} {duration:7.0f} {wall:8.2f} {n * duration / wall:18,.0f}")


def schedule(t):
    return np.array([math.radians(5) * math.sin(2 * math.pi * t / 60), 0.0,
                     math.radians(10) * math.sin(2 * math.pi * t / 90), 5.0])


def ours(model, x0, duration, dt, sea, n):
    seas = StackedSeaways([sea] * n, model.boat) if sea is not None else None
    x = np.tile(x0, (n, 1))
    out = np.empty_like(x)
    f1, f2 = np.zeros((n, 6)), np.zeros((n, 6))
    steps = int(round(duration / dt))
    traj = np.empty((steps + 1, 12))
    traj[0] = x[0]
    for k in range(steps):
        t = k * dt
        u = np.broadcast_to(schedule(t + dt / 2), (n, 4))     # midpoint input: second order in dt
        f = None
        if seas is not None:
            seas.loads(t + dt / 2, x, f1, f2)        # the simulators' hold: loads at the step midpoint
            f = f1 + f2
        model.rk4_step(x, u, f, dt, out)
        x, out = out, x
        traj[k + 1] = x[0]
    return traj


def theirs(model, x0, duration, dt, sea):
    loads = WaveLoads(sea, model.boat) if sea is not None else None

    def update(t, x, u, params):
        f = None
        if loads is not None:
            a, b = loads(t, x)
            f = a + b
        return model.rhs(t, x, u, f)

    sys = ct.nlsys(update, None, states=list(sc.STATES), inputs=list(sc.INPUTS), outputs=list(sc.STATES))
    T = np.arange(int(round(duration / dt)) + 1) * dt
    U = np.array([schedule(t) for t in T]).T
    resp = ct.input_output_response(sys, T, U, x0, solve_ivp_kwargs={"rtol": 1e-6, "atol": 1e-8})
    return np.asarray(resp.states).T


def open_loop(model) -> None:
    x0 = model.straight_state(8 * KN, 30.0)
    x0_u = sc.trim(model, 8, 30.0)
    x0 = x0_u.x
    duration, dt = 120.0, 0.1
    sea_case = load_scenario("periscope-depth").replace(sea_state=4, depth=30.0)
    sea = seaway_for(sea_case)
    print("\nopen loop, prescribed planes and rudder, 120 s at 8 kn (python-control: solve_ivp RK45, rtol 1e-6)")
    print(f"{'case':<16} {'path':<28} {'wall s':>8} {'boat-s per wall s':>18} {'ratio':>8}")
    for label, s in (("calm", None), ("seaway SS4", sea)):
        ours(model, x0, 2.0, dt, s, 1)                              # warm
        t0 = time.perf_counter()
        a = ours(model, x0, duration, dt, s, 1)
        w1 = time.perf_counter() - t0
        t0 = time.perf_counter()
        ours(model, x0, duration, dt, s, 1000)
        w1000 = time.perf_counter() - t0
        t0 = time.perf_counter()
        b = theirs(model, x0, duration, dt, s)
        wc = time.perf_counter() - t0
        pc = duration / wc
        print(f"{label:<16} {'python-control nlsys':<28} {wc:8.2f} {pc:18,.0f} {1.0:8.1f}")
        print(f"{'':<16} {'batched, batch 1':<28} {w1:8.3f} {duration / w1:18,.0f} {duration / w1 / pc:8.1f}")
        print(f"{'':<16} {'batched, batch 1000':<28} {w1000:8.2f} {1000 * duration / w1000:18,.0f} "
              f"{1000 * duration / w1000 / pc:8.1f}")
        dz = np.abs(a[:, 8] - b[:, 8]).max()
        dpsi = np.degrees(np.abs(a[:, 11] - b[:, 11]).max())
        print(f"{'':<16} same trajectory: max |depth difference| {dz:.2e} m, max |heading difference| "
              f"{dpsi:.2e} deg")


if __name__ == "__main__":
    m = sc.build_model(sc.load_boat("generic"))
    closed_loop(m)
    open_loop(m)
