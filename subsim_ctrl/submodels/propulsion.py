"""Propeller rpm orders with delays, driving the command speed u_c.

An order (e.g. full ahead to back emergency) reaches the shaft after the communication and
human-reaction delays; the prime mover then responds as a first-order lag with its own time
constant, never faster than ``max_rate`` rpm/s. u_c = rpm x u_c_per_rpm (the boat file).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RpmOrder:
    """Order ``rpm`` at ``time`` [s]."""

    time: float
    rpm: float


@dataclass(frozen=True)
class Propulsion:
    """Delays [s], machinery time constant [s], rate limit [rpm/s] and the orders."""

    orders: tuple[RpmOrder, ...] = ()
    communication_delay: float = 2.0
    reaction_delay: float = 3.0
    machinery_time_constant: float = 8.0
    max_rate: float = 10.0

    @property
    def delay(self) -> float:
        return self.communication_delay + self.reaction_delay

    def ordered_rpm(self, t: float, initial_rpm: float) -> float:
        """The order in force at the shaft at time t (after the delays)."""
        rpm = initial_rpm
        for order in sorted(self.orders, key=lambda o: o.time):
            if t >= order.time + self.delay:
                rpm = order.rpm
        return rpm

    def step(self, rpm: float, t: float, dt: float, initial_rpm: float) -> float:
        """Shaft rpm after dt [s] from ``rpm`` at time t."""
        target = self.ordered_rpm(t, initial_rpm)
        step = (target - rpm) * (1.0 - math.exp(-dt / self.machinery_time_constant))
        step = max(-self.max_rate * dt, min(self.max_rate * dt, step))
        return rpm + step
