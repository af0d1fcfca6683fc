"""Open-loop manoeuvre runs: ordered plane and rudder angles through the actuators.

A manoeuvre orders surface angles (and rpm) as functions of time and state, for instance
"reverse the rudder when the heading has changed by 20 deg". The orders pass through the
boat's actuators (lag, rate and angle limits) and the propulsion delays; the plant is the
fused RK4 of the standard equations. An optional depth keeper (any step function with the
depth-autopilot interface, given the true state) holds depth when the study asks for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import SimulationError
from ..integrators import first_non_finite
from ..layout import STATE_INDEX, STATES
from ..signals import DepthMeasurement, DepthReference
from ..simulation.result import SIGNAL_INDEX, SIGNALS, Event, RunResult
from ..submodels.actuators import actuator_specs, actuator_step
from ..submodels.propulsion import Propulsion, RpmOrder

#: orders(t, x, memory) -> (delta_s, delta_b, delta_r) [rad]; None keeps the trim (or the keeper's).
OrderFunction = Callable[[float, np.ndarray, dict], tuple]


@dataclass(frozen=True)
class Manoeuvre:
    """A manoeuvre run: name, duration [s], step [s], the orders, optional stop test and rpm orders."""

    name: str
    duration: float
    orders: OrderFunction
    dt: float = 0.1
    stop: Callable[[float, np.ndarray, dict], bool] | None = None
    rpm_orders: tuple[RpmOrder, ...] = ()
    depth_keeper: object | None = None       # holds the trim depth with delta_s/delta_b if given


def run_manoeuvre(model, trim_point, man: Manoeuvre, propulsion: Propulsion | None = None) -> RunResult:
    """Run ``man`` from ``trim_point``; returns a RunResult (planes, rudder, rpm, states)."""
    boat = model.boat
    n = int(round(man.duration / man.dt))
    specs = actuator_specs(boat)
    x = trim_point.x.copy()
    angles = trim_point.u[:3].copy()
    per_rpm = boat.propulsion.u_c_per_rpm
    rpm0 = trim_point.value("u_c") / per_rpm
    rpm = rpm0
    prop = propulsion or Propulsion(orders=man.rpm_orders)
    if man.rpm_orders and not prop.orders:
        prop = Propulsion(orders=man.rpm_orders, communication_delay=prop.communication_delay,
                          reaction_delay=prop.reaction_delay, machinery_time_constant=prop.machinery_time_constant,
                          max_rate=prop.max_rate)
    data = np.full((n + 1, len(SIGNALS)), np.nan)
    t_arr = np.round(np.arange(n + 1) * man.dt * 1e9) / 1e9
    memory: dict = {"events": []}
    keeper = man.depth_keeper
    k_state = keeper.initial_state() if keeper else None
    orders = angles.copy()
    x_next = np.empty(12)
    I = SIGNAL_INDEX
    last = n

    def record(row, x, u, rpm):
        row[:12] = x
        row[12:16] = u
        row[I["rpm"]] = rpm
        row[I["depth_order"]] = trim_point.depth
        row[I["heading_order"]] = trim_point.value("psi")
    for k in range(n):
        t = t_arr[k]
        if keeper is not None:
            depth_rate = float(model.rhs(0.0, x, np.array([*angles, rpm * per_rpm]))[STATE_INDEX["z"]])
            k_state, cmd = keeper.step(k_state, DepthMeasurement(x[8], depth_rate, x[10], x[4], x[0]),
                                       DepthReference(trim_point.depth))
            orders[0], orders[1] = cmd.delta_s, cmd.delta_b
        wanted = man.orders(t, x, memory)
        for i, v in enumerate(wanted):
            if v is not None:
                orders[i] = v
        angles = actuator_step(angles, orders, specs, man.dt, t)
        rpm = prop.step(rpm, t, man.dt, rpm0)
        u = np.array([angles[0], angles[1], angles[2], rpm * per_rpm])
        record(data[k], x, u, rpm)
        data[k, I["delta_s_order"]:I["delta_r_order"] + 1] = orders
        model.rk4_step(x, u, None, man.dt, x_next)
        where = first_non_finite(x_next)
        if where is not None:
            raise SimulationError(f"{man.name}: the state went non-finite after t = {t:.2f} s: {where[1]!r}",
                                  time=t, signal=where[1], state=dict(zip(STATES, map(float, x))))
        x, x_next = x_next, x
        if man.stop is not None and man.stop(t + man.dt, x, memory):
            last = k + 1
            break
    record(data[last], x, [*angles, rpm * per_rpm], rpm)
    events = tuple(Event(tm, kind, detail) for tm, kind, detail in memory["events"])
    metadata = {"scenario": man.name, "boat": boat.name, "boat_file": boat.path,
                "speed_kn": trim_point.speed / 0.514444, "depth": trim_point.depth, "dt": man.dt,
                "duration": man.duration, "seed": None, "sea": "calm",
                "boat_length": float(boat.geometry.section_x[0] - boat.geometry.section_x[-1]),
                "boat_diameter": boat.geometry.diameter,
                "metric_parameters": {"warmup": 0.0, "kind": "manoeuvre"}}
    return RunResult(t=t_arr[:last + 1], data=data[:last + 1], events=events, metadata=metadata)


def unwrapped_heading(result: RunResult) -> np.ndarray:
    """Heading [rad] without the 2 pi jumps (change from the start)."""
    psi = np.unwrap(result["psi"])
    return psi - psi[0]


def crossing_time(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time y crosses ``level`` (linear interpolation), nan if never."""
    s = np.sign(y - level)
    idx = np.flatnonzero(s[1:] * s[:-1] <= 0)
    idx = idx[s[idx] != 0] if len(idx) else idx
    if not len(idx):
        return math.nan
    i = idx[0]
    y0, y1 = y[i], y[i + 1]
    return float(t[i] + (level - y0) / (y1 - y0) * (t[i + 1] - t[i])) if y1 != y0 else float(t[i])


def interpolate_at(t: np.ndarray, y: np.ndarray, when: float) -> float:
    return float(np.interp(when, t, y)) if math.isfinite(when) else math.nan
