"""Run metrics, computed from the recorded time histories (in memory or read back from a log).

Definitions (times t >= ``warmup`` unless stated):

* depth error e = z - z_order: RMS and max |e|; low-frequency error: e through a zero-phase
  second-order Butterworth low-pass at ``lf_cutoff_hz`` (0.02 Hz, i.e. periods over 50 s:
  below the encounter band of sea states 3-6);
* pitch: RMS and max |theta| [deg];
* planes and rudder: RMS angle [deg], RMS rate [deg/s] (central differences) and the share of
  time at the rate limit (|rate| >= 95 % of it);
* broach: sail top above the local wave surface (onsets counted); hull top likewise;
* mast exposure e_m = -(mast-head depth) - eta at the mast: mean and max [m], share of time
  with e_m > 0 (scope usable) and with e_m > ``over_exposure_m`` (over-exposed);
* emergencies (from the first jam or ballast event): maximum depth, maximum excursion below
  the depth at the event, maximum |pitch|, time to arrest (event to the deepest point), recovery
  time (event until the depth is back within 5 m of the event depth, nan if never), and whether
  the safe-depth and pitch envelope was kept.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .lowpass import lowpass

RATE_LIMIT_SHARE = 0.95


def _onsets(flag: np.ndarray) -> np.ndarray:
    """Indices where a boolean series turns true."""
    f = flag.astype(int)
    return np.flatnonzero(np.diff(np.concatenate([[0], f])) == 1)


@numba.njit(cache=True)
def _rms_max(x, i0):
    """(RMS, max |x|) of x[i0:]."""
    s = 0.0
    peak = 0.0
    for i in range(i0, x.shape[0]):
        s += x[i] * x[i]
        peak = max(peak, abs(x[i]))
    return math.sqrt(s / (x.shape[0] - i0)), peak


@numba.njit(cache=True)
def _surface_stats(a, dt, i0, limit, share):
    """(RMS of a, RMS of its rate, fraction of samples with |rate| >= share limit) over a[i0:]
    (n >= 3); the rate by central differences, one-sided at the ends (as ``np.gradient``)."""
    n = a.shape[0]
    s = 0.0
    s_rate = 0.0
    at = 0
    for i in range(i0, n):
        if i == 0:
            rate = (a[1] - a[0]) / dt
        elif i == n - 1:
            rate = (a[n - 1] - a[n - 2]) / dt
        else:
            rate = (a[i + 1] - a[i - 1]) / (2.0 * dt)
        s += a[i] * a[i]
        s_rate += rate * rate
        if limit > 0.0 and abs(rate) >= share * limit:
            at += 1
    m = n - i0
    return math.sqrt(s / m), math.sqrt(s_rate / m), at / m


@numba.njit(cache=True)
def _wrapped_rms(psi, order, i0):
    """RMS of psi - order wrapped to (-pi, pi], over [i0:] [rad]."""
    s = 0.0
    for i in range(i0, psi.shape[0]):
        d = psi[i] - order[i]
        e = math.atan2(math.sin(d), math.cos(d))
        s += e * e
    return math.sqrt(s / (psi.shape[0] - i0))


@numba.njit(cache=True)
def _exposure_stats(e, i0, over):
    """(mean, max, fraction > 0, fraction > over) of e[i0:]."""
    s = 0.0
    peak = -math.inf
    above = 0
    above_over = 0
    for i in range(i0, e.shape[0]):
        s += e[i]
        peak = max(peak, e[i])
        above += e[i] > 0.0
        above_over += e[i] > over
    m = e.shape[0] - i0
    return s / m, peak, above / m, above_over / m


def compute_metrics(t: np.ndarray, get, params: dict) -> dict:
    """Metrics from the signals ``get(name) -> (n,)`` at times ``t`` [s] (ascending).

    ``params``: warmup, kind, rate limits (delta_s_rate ... [rad/s]), lf_cutoff_hz,
    over_exposure_m, event_time (emergencies), safe_depth, max_pitch [rad].
    """
    m: dict = {}
    if len(t) < 3:
        return m
    dt = float(t[1] - t[0])
    i0 = int(np.searchsorted(t, params.get("warmup", 0.0), side="left"))   # the first t >= warmup
    if len(t) - i0 < 3:
        i0 = 0

    def series(name):
        return np.ascontiguousarray(get(name), dtype=float)

    z = series("z")
    err = z - series("depth_order")
    lf = lowpass(err, dt, params.get("lf_cutoff_hz", 0.02))
    m["depth_error_rms_m"], m["depth_error_max_m"] = _rms_max(err, i0)
    m["depth_error_lf_rms_m"], m["depth_error_lf_max_m"] = _rms_max(lf, i0)
    theta = np.degrees(series("theta"))
    m["pitch_rms_deg"], m["pitch_max_deg"] = _rms_max(theta, i0)
    for name in ("delta_s", "delta_b", "delta_r"):
        rms, rate_rms, at = _surface_stats(series(name), dt, i0, params.get(f"{name}_rate", 0.0), RATE_LIMIT_SHARE)
        m[f"{name}_rms_deg"] = math.degrees(rms)
        m[f"{name}_rate_rms_deg_s"] = math.degrees(rate_rms)
        m[f"{name}_at_rate_limit_percent"] = 100.0 * at
    m["heading_error_rms_deg"] = math.degrees(_wrapped_rms(series("psi"), series("heading_order"), i0))
    sail = series("sail_top_depth") + series("eta_sail")       # < 0: sail top above the local surface
    if np.all(np.isfinite(sail)):
        broach = _onsets(sail < 0)
        m["broach_events"] = int(len(broach))
        m["first_broach_s"] = float(t[broach[0]]) if len(broach) else math.nan
    hull = series("hull_top_depth")
    if np.all(np.isfinite(hull)):
        m["hull_broach_events"] = int(len(_onsets((hull + series("eta_hull")) < 0)))
    exposure = series("mast_exposure")
    if np.all(np.isfinite(exposure)):
        mean, peak, exposed, over = _exposure_stats(exposure, i0, params.get("over_exposure_m", 2.0))
        m["mast_exposure_mean_m"] = mean
        m["mast_exposure_max_m"] = peak
        m["mast_exposed_percent"] = 100.0 * exposed
        m["mast_over_exposed_percent"] = 100.0 * over
    event = params.get("event_time")
    if params.get("kind") == "emergency" and event is not None and math.isfinite(event):
        after = t >= event
        if after.any():
            i_event = int(np.argmax(after))
            z0 = z[i_event]
            za = z[after]
            ideep = int(np.argmax(za))
            m["max_depth_m"] = float(za.max())
            m["depth_excursion_m"] = float(za.max() - z0)
            m["pitch_abs_max_deg"] = float(np.abs(theta[after]).max())
            m["time_to_arrest_s"] = float(t[after][ideep] - event)
            back = np.flatnonzero(za[ideep:] <= z0 + 5.0)
            m["recovery_time_s"] = float(t[after][ideep + back[0]] - event) if len(back) else math.nan
            safe = params.get("safe_depth") or math.inf
            kept = za.max() <= safe and np.abs(theta[after]).max() <= math.degrees(params.get("max_pitch", math.pi))
            m["envelope_kept"] = bool(kept)
    return m


def metric_parameters(scenario, boat) -> dict:
    """What the metrics need beyond the signals (stored with the log for the review)."""
    lim = boat.limits
    event_times = [j["time"] for j in scenario.jams] + [b["time"] for b in scenario.ballast]
    return {"warmup": scenario.warmup, "kind": scenario.kind, "lf_cutoff_hz": 0.02,
            "over_exposure_m": 2.0, "delta_s_rate": lim.delta_s_rate, "delta_b_rate": lim.delta_b_rate,
            "delta_r_rate": lim.delta_r_rate,
            "event_time": min(event_times) if event_times else None,
            "safe_depth": scenario.safe_depth if math.isfinite(scenario.safe_depth) else None,
            "max_pitch": scenario.max_pitch}


#: Metric name -> (label, format) for printed tables.
LABELS = {
    "depth_error_rms_m": ("depth error RMS [m]", "{:.3f}"),
    "depth_error_max_m": ("depth error max [m]", "{:.3f}"),
    "depth_error_lf_rms_m": ("depth error RMS, low frequency [m]", "{:.3f}"),
    "depth_error_lf_max_m": ("depth error max, low frequency [m]", "{:.3f}"),
    "pitch_rms_deg": ("pitch RMS [deg]", "{:.3f}"),
    "pitch_max_deg": ("pitch max [deg]", "{:.3f}"),
    "delta_s_rms_deg": ("stern planes RMS [deg]", "{:.3f}"),
    "delta_s_rate_rms_deg_s": ("stern planes rate RMS [deg/s]", "{:.3f}"),
    "delta_s_at_rate_limit_percent": ("stern planes at rate limit [%]", "{:.1f}"),
    "delta_b_rms_deg": ("sail planes RMS [deg]", "{:.3f}"),
    "delta_b_rate_rms_deg_s": ("sail planes rate RMS [deg/s]", "{:.3f}"),
    "delta_b_at_rate_limit_percent": ("sail planes at rate limit [%]", "{:.1f}"),
    "delta_r_rms_deg": ("rudder RMS [deg]", "{:.3f}"),
    "delta_r_rate_rms_deg_s": ("rudder rate RMS [deg/s]", "{:.3f}"),
    "delta_r_at_rate_limit_percent": ("rudder at rate limit [%]", "{:.1f}"),
    "heading_error_rms_deg": ("heading error RMS [deg]", "{:.3f}"),
    "broach_events": ("sail broach events", "{:d}"),
    "first_broach_s": ("first broach [s]", "{:.1f}"),
    "hull_broach_events": ("hull broach events", "{:d}"),
    "mast_exposure_mean_m": ("mast exposure mean [m]", "{:.3f}"),
    "mast_exposure_max_m": ("mast exposure max [m]", "{:.3f}"),
    "mast_exposed_percent": ("mast exposed [% of time]", "{:.1f}"),
    "mast_over_exposed_percent": ("mast over-exposed [% of time]", "{:.1f}"),
    "max_depth_m": ("maximum depth [m]", "{:.2f}"),
    "depth_excursion_m": ("depth excursion [m]", "{:.2f}"),
    "pitch_abs_max_deg": ("maximum |pitch| [deg]", "{:.2f}"),
    "time_to_arrest_s": ("time to arrest [s]", "{:.1f}"),
    "recovery_time_s": ("recovery time [s]", "{:.1f}"),
    "envelope_kept": ("safe envelope kept", "{}"),
}


def format_value(name: str, value) -> str:
    fmt = LABELS.get(name, (name, "{}"))[1]
    if isinstance(value, float) and math.isnan(value):
        return "-"
    try:
        return fmt.format(value)
    except (ValueError, TypeError):
        return str(value)


def metrics_table(columns: dict[str, dict]) -> str:
    """Side-by-side table: column title -> metrics dict."""
    names = [n for n in LABELS if any(n in c for c in columns.values())]
    width = max(len(LABELS[n][0]) for n in names) if names else 10
    titles = list(columns)
    colw = max([12] + [len(c) for c in titles])
    lines = [" " * (width + 2) + "".join(f"{c:>{colw + 2}}" for c in titles)]
    for n in names:
        cells = "".join(f"{format_value(n, c[n]) if n in c else '':>{colw + 2}}" for c in columns.values())
        lines.append(f"{LABELS[n][0]:<{width + 2}}{cells}")
    return "\n".join(lines)
