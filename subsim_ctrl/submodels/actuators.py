"""Plane and rudder actuators: first-order lag, rate and angle limits, jams; and order patterns.

An actuator follows its ordered angle through a first-order lag of time constant tau, never
faster than its rate limit nor beyond its angle limit. A jam sticks the surface at an angle
from a given time: it runs there at the rate limit and then ignores every order.

Order patterns (what the helmsman or a scenario orders, instead of an autopilot): a fixed
ordered angle, hard-over to either side, and fishtailing (alternate +-angle every half period).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

SURFACES: tuple[str, ...] = ("delta_s", "delta_b", "delta_r")


@dataclass(frozen=True)
class ActuatorSpec:
    """One surface: angle limit [rad], rate limit [rad/s], lag time constant [s]."""

    max_angle: float
    max_rate: float
    time_constant: float


@dataclass(frozen=True)
class Jam:
    """Surface ``surface`` sticks at ``angle`` [rad] from ``time`` [s]."""

    surface: str
    angle: float
    time: float


def actuator_specs(boat) -> tuple[ActuatorSpec, ...]:
    """The boat's three actuators, in ``SURFACES`` order."""
    lim = boat.limits
    return tuple(ActuatorSpec(lim.plane_max()[s], lim.plane_rate()[s], lim.actuator_time_constant)
                 for s in SURFACES)


@functools.lru_cache(maxsize=32)
def _constants(specs: tuple, dt: float):
    """(angle limits, rate limits x dt, lag factor 1 - e^(-dt/tau)), each (3,)."""
    max_angle = np.array([s.max_angle for s in specs])
    max_rate = np.array([s.max_rate for s in specs]) * dt
    tau = np.array([s.time_constant for s in specs])
    lag = np.where(tau > 0, 1.0 - np.exp(-dt / np.where(tau > 0, tau, 1.0)), 1.0)
    for a in (max_angle, max_rate, lag):
        a.flags.writeable = False
    return max_angle, max_rate, lag


def actuator_step(angles: np.ndarray, orders: np.ndarray, specs, dt: float, t: float,
                  jams: tuple[Jam, ...] = ()) -> np.ndarray:
    """Advance surface angles (..., 3) [rad] over dt [s] toward ``orders`` (..., 3).

    Exact first-order response over the step, then rate and angle limits; jammed surfaces
    head for their jam angle at the rate limit and stay there. One boat or a batch.
    """
    max_angle, max_rate, lag = _constants(tuple(specs), float(dt))
    order = np.clip(orders, -max_angle, max_angle)
    step = (order - angles) * lag
    limit = max_angle
    if jams:
        jam_angle = np.full(3, np.nan)
        for j in jams:
            if t >= j.time:
                jam_angle[SURFACES.index(j.surface)] = j.angle
        jammed = ~np.isnan(jam_angle)
        step = np.where(jammed, np.nan_to_num(jam_angle) - angles, step)
        limit = np.where(jammed, np.maximum(max_angle, np.abs(np.nan_to_num(jam_angle))), max_angle)
    step = np.clip(step, -max_rate, max_rate)
    return np.clip(angles + step, -limit, limit)


@dataclass(frozen=True)
class OrderPattern:
    """A manual order for one surface from ``start`` [s] (until ``stop``, inf by default).

    kind: 'angle' (hold ``angle``), 'hard_over' (``angle``'s sign times the surface limit) or
    'fishtail' (+-``angle`` alternating every ``period`` / 2 seconds).
    """

    surface: str
    kind: str
    angle: float
    start: float = 0.0
    stop: float = math.inf
    period: float = 20.0

    def order(self, t: float, max_angle: float) -> float | None:
        """The ordered angle at t [rad], or None when the pattern is not active."""
        if not (self.start <= t < self.stop):
            return None
        if self.kind == "angle":
            return self.angle
        if self.kind == "hard_over":
            return math.copysign(max_angle, self.angle)
        if self.kind == "fishtail":
            phase = int((t - self.start) // (self.period / 2))
            return self.angle if phase % 2 == 0 else -self.angle
        raise ValueError(f"order kind must be angle, hard_over or fishtail, got {self.kind!r}")
