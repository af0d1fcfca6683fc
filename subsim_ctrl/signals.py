"""The signals the plant side and the design side exchange: small immutable records (SI).

They are the contract between the simulator (which reads sensors and applies orders) and
the controllers and estimators (which the ``controllers`` package designs).

A depth autopilot reads a :class:`DepthMeasurement` (usually the estimator's
low-frequency estimate) and a :class:`DepthReference`, and returns a
:class:`PlaneCommand`. A course autopilot reads a :class:`CourseMeasurement`
and a :class:`CourseReference` and returns a rudder angle.
"""

from __future__ import annotations

from typing import NamedTuple


class DepthMeasurement(NamedTuple):
    """depth [m, down], depth_rate [m/s, down], theta [rad], q [rad/s], speed [m/s], and the
    estimated heave-acceleration bias [m/s^2] (suction, trim error; 0 when not estimated)."""

    depth: float
    depth_rate: float
    theta: float
    q: float
    speed: float
    heave_bias: float = 0.0


class DepthReference(NamedTuple):
    """Ordered depth [m]."""

    depth: float


class PlaneCommand(NamedTuple):
    """Ordered plane angles [rad]: stern planes and bow/sail planes."""

    delta_s: float
    delta_b: float


class CourseMeasurement(NamedTuple):
    """Heading psi [rad], yaw rate r [rad/s], sway v [m/s] (estimated or 0), speed [m/s]."""

    psi: float
    r: float
    v: float
    speed: float


class CourseReference(NamedTuple):
    """Ordered heading [rad]."""

    psi: float


class DepthSensors(NamedTuple):
    """Raw readings for the depth estimator: gauge [m], theta [rad], q [rad/s], speed [m/s]."""

    gauge: float
    theta: float
    q: float
    speed: float
