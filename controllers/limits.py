"""Actuator awareness for controllers: ordered angles limited in angle and rate.

The controller limits its own orders so that what it asks for is achievable,
and uses the limited order for anti-windup; the plant's actuator model (lag,
jams) is a separate sub-model on the plant side. Works on floats and on arrays
(a batch of boats, limits per boat).
"""

from __future__ import annotations

from dataclasses import dataclass

from .arrays import clip


@dataclass(frozen=True)
class SurfaceLimits:
    """Angle and rate limit of one control surface [rad, rad/s]."""

    max_angle: float
    max_rate: float

    def apply(self, order: float, previous: float, dt: float) -> float:
        """Clip ``order`` to +-max_angle and to max_rate * dt from ``previous``."""
        step = self.max_rate * dt
        limited = clip(order, previous - step, previous + step)
        return clip(limited, -self.max_angle, self.max_angle)


def surface_limits(boat, name: str) -> SurfaceLimits:
    """The boat file's limits for 'delta_s', 'delta_b' or 'delta_r'."""
    return SurfaceLimits(boat.limits.plane_max()[name], boat.limits.plane_rate()[name])
