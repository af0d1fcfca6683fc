"""Sensors: pressure depth gauge, inertial unit and speed log.

Each sensor is a frozen parameter record with a pure ``read`` that takes the
true state and a ``numpy.random.Generator``; the simulator decides when to
sample (at ``rate_hz``). No sensor keeps state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .boats.records import Boat
from .layout import STATE_INDEX
from .model.outputs import point_depth, point_position

IMU_SIGNALS: tuple[str, ...] = ("phi", "theta", "psi", "p", "q", "r")
_IMU_INDEX = [STATE_INDEX[n] for n in IMU_SIGNALS]


def _quantise(value: np.ndarray, step: float) -> np.ndarray:
    return np.round(value / step) * step if step > 0 else value


@dataclass(frozen=True, eq=False)
class DepthGauge:
    """Pressure depth gauge at its position on the hull.

    Reads the depth of its own position (so the lever arm through pitch and roll is
    included), plus the attenuated first-order wave pressure head at that point, plus
    optionally the mean second-order pressure head (which reads shallower), a constant
    bias, white noise and quantisation.

    Parameters
    ----------
    boat : Boat
        Gives the gauge position ([geometry] depth_gauge, body axes) [m].
    noise_m : float
        Standard deviation of the white noise [m].
    bias_m : float
        Constant bias [m] (e.g. a density or calibration error).
    quantisation_m : float
        Resolution [m] (0 for none).
    rate_hz : float
        Sample rate [Hz].
    second_order : bool
        Include the mean second-order head.
    """

    boat: Boat
    noise_m: float = 0.05
    bias_m: float = 0.0
    quantisation_m: float = 0.01
    rate_hz: float = 10.0
    second_order: bool = True

    @property
    def position(self) -> np.ndarray:
        """(3,) body position of the gauge [m]."""
        return self.boat.geometry.depth_gauge.as_array()

    def still_water_depth(self, x) -> np.ndarray:
        """Depth of the gauge's position [m] for states x (..., 12), no waves."""
        return point_depth(np.asarray(x, dtype=float), self.position)

    def wave_head(self, t: float, x, seaway) -> np.ndarray:
        """The wave pressure head the gauge sees [m] (first order, plus the mean second order)."""
        pos = point_position(np.asarray(x, dtype=float), self.position)
        head = seaway.pressure_head(t, pos[..., 0], pos[..., 1], pos[..., 2])
        if self.second_order:
            head = head + seaway.mean_second_order_head(pos[..., 2])
        return head

    def read(self, t: float, x, seaway, rng: np.random.Generator) -> np.ndarray:
        """One reading [m] per boat of x (..., 12)."""
        x = np.asarray(x, dtype=float)
        if x.shape == (12,):
            return self._read_one(t, x, seaway, rng)
        depth = self.still_water_depth(x)
        if seaway is not None and seaway.n_components:
            depth = depth + self.wave_head(t, x, seaway)
        depth = depth + self.bias_m
        if self.noise_m > 0:
            depth = depth + rng.normal(0.0, self.noise_m, np.shape(depth))
        return _quantise(depth, self.quantisation_m)


    def _read_one(self, t: float, x: np.ndarray, seaway, rng) -> float:
        """The one-boat case with scalar arithmetic (the simulator's inner loop)."""
        px, py, pz = self.position
        sph, cph = math.sin(x[9]), math.cos(x[9])
        sth, cth = math.sin(x[10]), math.cos(x[10])
        sps, cps = math.sin(x[11]), math.cos(x[11])
        north = x[6] + px * cps * cth + py * (cps * sth * sph - sps * cph) + pz * (cps * sth * cph + sps * sph)
        east = x[7] + px * sps * cth + py * (sps * sth * sph + cps * cph) + pz * (sps * sth * cph - cps * sph)
        depth = x[8] - px * sth + py * cth * sph + pz * cth * cph
        reading = depth + self.bias_m
        if seaway is not None and seaway.n_components:
            reading += seaway.point_head(t, north, east, depth, self.second_order)
        if self.noise_m > 0:
            reading += self.noise_m * rng.standard_normal()
        q = self.quantisation_m
        return round(reading / q) * q if q > 0 else reading


@dataclass(frozen=True)
class InertialUnit:
    """Attitude and rates with white noise: phi theta psi [rad], p q r [rad/s].

    Heading is wrapped to (-pi, pi].
    """

    angle_noise_rad: float = math.radians(0.02)
    rate_noise_rad_s: float = math.radians(0.01)
    rate_hz: float = 10.0

    @property
    def _scale(self) -> np.ndarray:
        return np.array([self.angle_noise_rad] * 3 + [self.rate_noise_rad_s] * 3)

    def read(self, x, rng: np.random.Generator) -> np.ndarray:
        """(..., 6) readings in ``IMU_SIGNALS`` order."""
        x = np.asarray(x, dtype=float)
        true = x[..., _IMU_INDEX]
        out = true + rng.standard_normal(true.shape) * self._scale
        out[..., 2] = wrap_angle(out[..., 2])
        return out


@dataclass(frozen=True)
class SpeedLog:
    """Speed through the water u [m/s] with white noise."""

    noise_m_s: float = 0.02
    rate_hz: float = 1.0

    def read(self, x, rng: np.random.Generator) -> np.ndarray:
        u = np.asarray(x, dtype=float)[..., STATE_INDEX["u"]]
        return u + self.noise_m_s * rng.standard_normal(np.shape(u))


def wrap_angle(a) -> np.ndarray:
    """Wrap angles [rad] to (-pi, pi]."""
    return -((-np.asarray(a) + math.pi) % (2 * math.pi) - math.pi)
