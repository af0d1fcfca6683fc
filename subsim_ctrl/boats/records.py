"""Frozen records for a boat: coefficients, mass properties, geometry, limits.

These are parameters, never run-time state. Angles are radians and speeds m/s
inside; the boat file's ``_deg`` and ``_kn`` keys are converted on loading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

KNOT = 1852.0 / 3600.0  #: m/s per knot


@dataclass(frozen=True)
class MassProperties:
    """Mass properties about the body reference point (SI: kg, N, m, kg m^2).

    ``W`` includes the water in free-flooding spaces; ``B`` is the buoyancy.
    (x_G, y_G, z_G) and (x_B, y_B, z_B) are the centres of gravity and buoyancy
    relative to the reference point, body axes (x forward, y starboard, z down).
    """

    m: float
    W: float
    B: float
    x_G: float
    y_G: float
    z_G: float
    x_B: float
    y_B: float
    z_B: float
    I_x: float
    I_y: float
    I_z: float
    I_xy: float
    I_yz: float
    I_zx: float


@dataclass(frozen=True)
class PropulsionSet:
    """Resistance-and-thrust constants (a, b, c) of X = (rho/2) L^2 (a u|u| + b u u_c + c u_c|u_c|)."""

    a: float
    b: float
    c: float


@dataclass(frozen=True)
class Propulsion:
    """Propulsion: the ahead and backing constant sets and the rpm to u_c map.

    ``u_c_per_rpm`` [m/s per rpm] maps shaft speed to command speed u_c.
    """

    ahead: PropulsionSet
    backing: PropulsionSet
    u_c_per_rpm: float
    rpm_max: float
    rpm_min: float


@dataclass(frozen=True)
class Appendage:
    """A control surface or the sail: position, area, span and lift-curve slope.

    x, z [m] body position of the centre of pressure; area [m^2] (the pair, for
    planes); span [m]; lift_slope [1/rad].
    """

    x: float
    z: float
    area: float
    span: float
    lift_slope: float


@dataclass(frozen=True)
class Point:
    """A point fixed in the body, relative to the reference point [m]."""

    x: float
    y: float
    z: float

    def as_array(self) -> np.ndarray:
        """(3,) array [m]."""
        return np.array([self.x, self.y, self.z])


@dataclass(frozen=True)
class BallastTank:
    """A main ballast tank: position, capacity and blow/vent characteristics.

    capacity_m3 [m^3]; blow_rate_m3_s, vent_rate_m3_s [m^3/s] at the reference
    condition (full bank pressure against the surface); air_bank_pressure_bar [bar] and
    air_bank_volume_m3 [m^3] of the air bank serving the tank; time_constant_s [s] valve lag.
    """

    name: str
    x: float
    z: float
    capacity_m3: float
    blow_rate_m3_s: float
    vent_rate_m3_s: float
    air_bank_pressure_bar: float
    air_bank_volume_m3: float
    time_constant_s: float


@dataclass(frozen=True)
class Geometry:
    """What the sub-models need of the hull.

    section_x [m] (n,) stations, forward positive, from the reference point;
    section_radius [m] (n,) equivalent radius of each station.
    """

    section_x: tuple[float, ...]
    section_radius: tuple[float, ...]
    diameter: float
    stern_planes: Appendage | None = None
    bow_planes: Appendage | None = None
    rudder: Appendage | None = None
    sail: Appendage | None = None
    depth_gauge: Point = Point(0.0, 0.0, 0.0)
    sail_top: Point | None = None
    mast_head: Point | None = None
    hull_top: Point | None = None
    ballast_tanks: tuple[BallastTank, ...] = ()

    @property
    def sections(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, radius), each (n,) read-only arrays [m]."""
        x = np.array(self.section_x)
        r = np.array(self.section_radius)
        x.flags.writeable = False
        r.flags.writeable = False
        return x, r

    @property
    def section_area(self) -> np.ndarray:
        """Sectional areas pi r^2 [m^2], (n,)."""
        return math.pi * np.asarray(self.section_radius) ** 2


@dataclass(frozen=True)
class Limits:
    """Actuator and operating limits (SI: rad, rad/s, s, m/s)."""

    delta_s_max: float
    delta_b_max: float
    delta_r_max: float
    delta_s_rate: float
    delta_b_rate: float
    delta_r_rate: float
    actuator_time_constant: float
    stall_angle: float
    speed_min: float
    speed_max: float

    def plane_max(self) -> dict[str, float]:
        """Maximum angle per control input name [rad]."""
        return {"delta_s": self.delta_s_max, "delta_b": self.delta_b_max,
                "delta_r": self.delta_r_max}

    def plane_rate(self) -> dict[str, float]:
        """Maximum rate per control input name [rad/s]."""
        return {"delta_s": self.delta_s_rate, "delta_b": self.delta_b_rate,
                "delta_r": self.delta_r_rate}


@dataclass(frozen=True)
class Provenance:
    """Where the numbers came from. ``values`` maps a coefficient key to its source note."""

    source: str
    normalisation: str
    sign_convention: str
    table: str = ""
    measured: str = ""
    estimated: str = ""
    notes: str = ""
    absent_means_zero: bool = False
    values: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True)
class Boat:
    """A boat: the table of primed coefficients plus mass, geometry and limits.

    Parameters
    ----------
    name : str
    path : str
        The file it was loaded from.
    L : float
        Reference length [m] of the nondimensionalisation.
    rho : float
        Water density [kg/m^3].
    g : float
        Gravity [m/s^2].
    coefficients : Mapping[str, float]
        Primed (nondimensional) coefficients by key (see ``schema``).
    """

    name: str
    path: str
    L: float
    rho: float
    g: float
    mass: MassProperties
    coefficients: Mapping[str, float]
    propulsion: Propulsion
    geometry: Geometry
    limits: Limits
    provenance: Provenance

    @property
    def m_prime(self) -> float:
        """m' = m / ((rho/2) L^3)."""
        return self.mass.m / (0.5 * self.rho * self.L ** 3)

    @property
    def displacement_m3(self) -> float:
        """Displaced volume B / (rho g) [m^3]."""
        return self.mass.B / (self.rho * self.g)

    @property
    def BG(self) -> float:
        """Metacentric height z_G - z_B [m] (positive: CG below CB)."""
        return self.mass.z_G - self.mass.z_B

    def coefficient(self, key: str) -> float:
        """A primed coefficient by key (KeyError naming the key)."""
        try:
            return self.coefficients[key]
        except KeyError:
            raise KeyError(f"{self.name}: no coefficient {key!r}") from None
