"""The open-loop straight run of a boat: the interim main job (replaced by the periscope-depth test)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .boats.records import KNOT
from .integrators import Trajectory, simulate_rk4
from .layout import INPUT_INDEX


@dataclass(frozen=True)
class OpenLoopRun:
    """Parameters of an open-loop run (SI inside; the constructor takes knots and degrees)."""

    speed: float            # m/s, initial and command speed
    depth: float            # m
    duration: float         # s
    dt: float = 0.1         # s
    delta_s: float = 0.0    # rad, stern-plane step ...
    delta_r: float = 0.0    # rad, rudder step ...
    step_at: float = 60.0   # s, ... applied from this time


def run_open_loop(model, run: OpenLoopRun) -> Trajectory:
    """Simulate straight running at ``run.speed`` with optional plane and rudder steps."""
    x0 = model.straight_state(run.speed, run.depth)
    base = np.zeros(4)
    base[INPUT_INDEX["u_c"]] = run.speed
    stepped = base.copy()
    stepped[INPUT_INDEX["delta_s"]] = run.delta_s
    stepped[INPUT_INDEX["delta_r"]] = run.delta_r

    def inputs(t, x):
        return stepped if t >= run.step_at else base

    return simulate_rk4(model, x0, run.duration, run.dt, inputs)


def summary_table(traj: Trajectory, every: float = 30.0) -> str:
    """A short fixed-width table: time, speed [kn], depth [m], pitch, heading [deg], track [m]."""
    stride = max(1, int(round(every / (traj.t[1] - traj.t[0])))) if len(traj.t) > 1 else 1
    lines = ["   t [s]  u [kn]  depth [m]  theta [deg]  psi [deg]   x [m]    y [m]",
             "  ------  ------  ---------  -----------  ---------  -------  -------"]
    for k in list(range(0, len(traj.t), stride)) + ([len(traj.t) - 1] if (len(traj.t) - 1) % stride else []):
        lines.append(f"  {traj.t[k]:6.0f}  {traj.state('u')[k] / KNOT:6.2f}  {traj.state('z')[k]:9.2f}  "
                     f"{math.degrees(traj.state('theta')[k]):11.2f}  "
                     f"{math.degrees(traj.state('psi')[k]):9.2f}  {traj.state('x')[k]:7.0f}  "
                     f"{traj.state('y')[k]:7.0f}")
    return "\n".join(lines)
