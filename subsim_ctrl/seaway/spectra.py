"""Wave spectra (one-sided, omega in rad/s, S in m^2 s) and their moments.

Period conventions: Tp is the modal (peak) period, 2 pi / omega_p; T1 the mean
period 2 pi m0 / m1; Tz the zero-crossing period 2 pi sqrt(m0 / m2). For the
Pierson-Moskowitz / Bretschneider shape Tz = 0.710 Tp and T1 = 0.772 Tp
(Fossen 2021, eq. 10.61, as in the MSS toolbox). Forms follow Fossen's MSS
``waveSpectrum.m`` and the DNV JONSWAP normalisation.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ScenarioError

G = 9.81
KINDS = ("pierson_moskowitz", "bretschneider", "ittc", "jonswap")


def pierson_moskowitz(omega, wind_speed: float, g: float = G) -> np.ndarray:
    """Pierson-Moskowitz, wind form: S = 8.1e-3 g^2 w^-5 exp(-0.74 (g / (V w))^4).

    ``wind_speed`` [m/s] at 19.5 m; fully developed Hs = 0.21 V^2 / g.
    """
    w = np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        S = 8.1e-3 * g ** 2 * w ** -5 * np.exp(-0.74 * (g / (wind_speed * w)) ** 4)
    return np.where(w > 0, S, 0.0)


def bretschneider(omega, Hs: float, Tp: float) -> np.ndarray:
    """Bretschneider / modified PM / ISSC: S = (5/16) Hs^2 wp^4 w^-5 exp(-1.25 (wp/w)^4)."""
    w = np.asarray(omega, dtype=float)
    wp = 2 * math.pi / Tp
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        S = 5.0 / 16.0 * Hs ** 2 * wp ** 4 * w ** -5 * np.exp(-1.25 * (wp / w) ** 4)
    return np.where(w > 0, S, 0.0)


#: ITTC two-parameter constants (A = a Hs^2 / T^4, B = b / T^4) by period convention.
ITTC_CONSTANTS = {"modal": (487.0, 1949.0), "mean": (173.0, 691.0), "zero_crossing": (123.0, 495.0)}


def ittc(omega, Hs: float, T: float, period: str = "modal") -> np.ndarray:
    """ITTC two-parameter spectrum A w^-5 exp(-B w^-4), T the modal, mean or zero-crossing period."""
    if period not in ITTC_CONSTANTS:
        raise ScenarioError(f"ITTC period must be one of {', '.join(ITTC_CONSTANTS)}, got {period!r}")
    a, b = ITTC_CONSTANTS[period]
    w = np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        S = a * Hs ** 2 / T ** 4 * w ** -5 * np.exp(-b / T ** 4 * w ** -4)
    return np.where(w > 0, S, 0.0)


def jonswap_gamma_dnv(Hs: float, Tp: float) -> float:
    """DNV rule for gamma when not given: 5 for Tp/sqrt(Hs) <= 3.6, 1 above 5, exp(5.75 - 1.15 k) between."""
    k = Tp / math.sqrt(Hs)
    if k <= 3.6:
        return 5.0
    if k > 5.0:
        return 1.0
    return math.exp(5.75 - 1.15 * k)


def jonswap(omega, Hs: float, Tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP: (1 - 0.287 ln gamma) S_Bretschneider gamma^exp(-(w - wp)^2 / (2 s^2 wp^2)).

    sigma = 0.07 below the peak and 0.09 above; the DNV normalisation keeps Hs.
    """
    w = np.asarray(omega, dtype=float)
    wp = 2 * math.pi / Tp
    sigma = np.where(w <= wp, 0.07, 0.09)
    peak = gamma ** np.exp(-((w - wp) ** 2) / (2 * sigma ** 2 * wp ** 2))
    return (1 - 0.287 * math.log(gamma)) * bretschneider(w, Hs, Tp) * peak


def spectrum(kind: str, omega, Hs: float, Tp: float, gamma: float | None = None,
             period: str = "modal") -> np.ndarray:
    """Dispatch by name for the sea-state constructors (Hs [m], Tp [s])."""
    if kind == "bretschneider":
        return bretschneider(omega, Hs, Tp)
    if kind == "pierson_moskowitz":
        # Fully developed: the wind speed that gives this Hs (Hs = 0.21 V^2 / g).
        return pierson_moskowitz(omega, math.sqrt(Hs * G / 0.21))
    if kind == "ittc":
        return ittc(omega, Hs, Tp, period)
    if kind == "jonswap":
        return jonswap(omega, Hs, Tp, jonswap_gamma_dnv(Hs, Tp) if gamma is None else gamma)
    raise ScenarioError(f"spectrum kind must be one of {', '.join(KINDS)}, got {kind!r}")


def moment(omega, S, n: int) -> float:
    """Spectral moment m_n = integral of w^n S(w) dw (trapezoid on the given grid)."""
    w = np.asarray(omega, dtype=float)
    return float(np.trapezoid(w ** n * np.asarray(S), w))


def significant_height(omega, S) -> float:
    """Hs = 4 sqrt(m0) [m]."""
    return 4.0 * math.sqrt(moment(omega, S, 0))


def zero_crossing_period(omega, S) -> float:
    """Tz = 2 pi sqrt(m0 / m2) [s]."""
    return 2 * math.pi * math.sqrt(moment(omega, S, 0) / moment(omega, S, 2))


def mean_period(omega, S) -> float:
    """T1 = 2 pi m0 / m1 [s]."""
    return 2 * math.pi * moment(omega, S, 0) / moment(omega, S, 1)
