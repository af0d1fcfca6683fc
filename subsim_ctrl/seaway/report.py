"""The ``subsim seaway`` report: a sea state's effect on a boat at a depth and speed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from ..boats.records import KNOT
from .loads import WaveLoads


@dataclass(frozen=True)
class SeawaySummary:
    """Figures of one realisation for one boat at a depth and speed (SI)."""

    Hs_target: float
    Tp_target: float
    Hs_recovered: float
    Tp_recovered: float
    attenuation_at_peak: float
    gauge_error_rms_expected: float
    gauge_error_rms_realised: float
    force_rms: np.ndarray          # (6,) X Y Z [N], K M N [N m], first order
    suction_mean: float            # N, upward positive (time mean of the second-order Z)
    suction_moment_mean: float     # N m
    suction_closed_form: float     # N, upward positive
    duration: float


def _peak_frequency(f: np.ndarray, P: np.ndarray) -> float:
    """Peak of a periodogram, refined by a parabola through the three highest bins."""
    i = int(np.argmax(P[1:-1])) + 1
    a, b, c = P[i - 1], P[i], P[i + 1]
    denom = a - 2 * b + c
    shift = 0.5 * (a - c) / denom if denom != 0 else 0.0
    return float(f[i] + shift * (f[1] - f[0]))


def summarise(seaway, boat, depth: float, speed: float, duration: float = 10800.0,
              load_duration: float = 1800.0, dt: float = 0.5) -> SeawaySummary:
    """Realised and expected figures: Hs and Tp recovered at a fixed point over ``duration`` [s];
    loads on the boat running straight at ``speed`` [m/s] on its heading for ``load_duration``."""
    t = np.arange(0.0, duration, dt)
    eta = seaway.elevation(t, 0.0, 0.0)
    Hs = 4.0 * float(np.std(eta))
    f, P = scipy.signal.welch(eta, fs=1 / dt, nperseg=2048)
    f_peak = _peak_frequency(f, P)
    head = seaway.pressure_head(t, 0.0, 0.0, depth)
    first, second = WaveLoads(seaway, boat).along_track(np.arange(0.0, load_duration, dt), speed, depth)
    return SeawaySummary(
        Hs_target=seaway.Hs, Tp_target=seaway.Tp, Hs_recovered=Hs, Tp_recovered=1.0 / f_peak,
        attenuation_at_peak=seaway.attenuation_at_peak(depth),
        gauge_error_rms_expected=seaway.expected_pressure_head_rms(depth),
        gauge_error_rms_realised=float(np.std(head)),
        force_rms=np.sqrt(np.mean((first - first.mean(axis=0)) ** 2, axis=0)),
        suction_mean=-float(second[:, 2].mean()), suction_moment_mean=float(second[:, 4].mean()),
        suction_closed_form=seaway.mean_suction(boat.displacement_m3, depth, boat.rho),
        duration=duration)


def seaway_report(seaway, boat, depth: float, speed: float, **kwargs) -> str:
    s = summarise(seaway, boat, depth, speed, **kwargs)
    W = boat.mass.W
    tf = 1000 * boat.g
    lines = [f"seaway: {seaway.describe()}",
             f"boat {boat.name} at {depth:g} m, {speed / KNOT:g} kn", "",
             f"  Hs target / recovered ({s.duration / 3600:.0f} h at a point)  {s.Hs_target:6.2f} / {s.Hs_recovered:6.2f} m",
             f"  Tp target / recovered (spectral peak)     {s.Tp_target:6.2f} / {s.Tp_recovered:6.2f} s",
             f"  attenuation e^(-k_p d) at the peak        {s.attenuation_at_peak:8.3f}",
             f"  gauge wave error RMS expected / realised  {s.gauge_error_rms_expected:6.3f} / {s.gauge_error_rms_realised:6.3f} m",
             "  first-order wave loads RMS (moving with the boat):",
             f"    X {s.force_rms[0] / 1e3:9.1f} kN   Y {s.force_rms[1] / 1e3:9.1f} kN   Z {s.force_rms[2] / 1e3:9.1f} kN"
             f"  ({s.force_rms[2] / W:.2%} of W)",
             f"    K {s.force_rms[3] / 1e6:9.3f} MN m M {s.force_rms[4] / 1e6:9.3f} MN m N {s.force_rms[5] / 1e6:9.3f} MN m",
             f"  mean suction (time domain / closed form)  {s.suction_mean / tf:6.2f} / {s.suction_closed_form / tf:6.2f} t"
             f"  ({s.suction_mean / W:.3%} of W), pitch moment {s.suction_moment_mean / 1e6:+.3f} MN m"]
    return "\n".join(lines)
