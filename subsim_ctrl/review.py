"""Log review: which kind of run a log holds, the metrics that belong to it, side by side.

Every metric is recomputed from the signals a log holds (never a stored copy). A *run-like*
object is anything with ``t`` [s], ``metadata`` and ``run[name] -> (n,)`` in SI units: a
:class:`~subsim_ctrl.simulation.result.RunResult` in memory or a
:class:`~subsim_ctrl.recording.LoggedRun` read back.

Kinds of run (:func:`run_kind`) and what the review shows for each:

* ``periscope``: depth keeping in a seaway: depth error (all and low frequency), pitch, planes,
  rudder, heading error, sail and hull broaches, mast exposure;
* ``change``: a depth or course change: depth and heading error, pitch, planes, rudder, and the
  overshoot and settling time of the change that was ordered;
* ``emergency``: a jam, flooding or blow: maximum depth, excursion, pitch, time to arrest,
  recovery time, the envelope, broaches; for an ascent to the surface, the time to surface and
  the largest rise rate;
* ``horizontal``: turning circle, zig-zag, spiral, pull-out (ITTC definitions as in
  :mod:`subsim_ctrl.manoeuvres.horizontal`): advance, transfer, tactical diameter, ...;
* ``vertical``: vertical zig-zag, meander, limit dive, spiral descent, speed changes;
* ``table``: a study without a time history (load supportability): its table.

The surface metrics (:data:`SURFACE_METRICS`: sail and hull broaches, mast exposure) are shown
only where they apply (:func:`applicable`): when the boat came near the surface, i.e. its
highest point (the mast head, else the sail top, else the hull top) was within
:data:`NEAR_SURFACE_M` of the local wave surface at some time of the metrics' window (after the
warm-up). A run at 100 m has no mast exposure to speak of; a periscope-depth run, or an ascent
to the surface, has. This is a rule of what is printed: the stored metrics (``result.metrics``,
:func:`logged_metrics`, campaign rows) keep every value.
"""

from __future__ import annotations

import math

import numpy as np

from .manoeuvres.runner import crossing_time, interpolate_at, unwrapped_heading
from .simulation.metrics import LABELS, compute_metrics, format_value

KNOT = 1852 / 3600
EXECUTE = 10.0            # s of straight running before a manoeuvre's execute (manoeuvres.horizontal)

KINDS = ("periscope", "change", "emergency", "horizontal", "vertical", "table")
HORIZONTAL = ("turning-circle", "spiral", "pull-out", "zigzag-horizontal")
VERTICAL = ("zigzag-vertical", "meander", "limit-dive", "spiral-descent", "acceleration", "deceleration",
            "speed-change")

#: The run metrics (simulation.metrics) each kind shows, in order; kind-specific extras follow.
_DEPTH = ("depth_error_rms_m", "depth_error_max_m")
_PLANES = ("delta_s_rms_deg", "delta_s_rate_rms_deg_s", "delta_s_at_rate_limit_percent",
           "delta_b_rms_deg", "delta_b_rate_rms_deg_s", "delta_b_at_rate_limit_percent")
_RUDDER = ("delta_r_rms_deg", "delta_r_rate_rms_deg_s", "delta_r_at_rate_limit_percent")
RUN_METRICS = {
    "periscope": _DEPTH + ("depth_error_lf_rms_m", "depth_error_lf_max_m", "pitch_rms_deg", "pitch_max_deg")
    + _PLANES + _RUDDER + ("heading_error_rms_deg", "broach_events", "first_broach_s", "hull_broach_events",
                           "mast_exposure_mean_m", "mast_exposure_max_m", "mast_exposed_percent",
                           "mast_over_exposed_percent"),
    "change": _DEPTH + ("pitch_rms_deg", "pitch_max_deg") + _PLANES + _RUDDER + ("heading_error_rms_deg",),
    "emergency": ("max_depth_m", "depth_excursion_m", "pitch_abs_max_deg", "time_to_arrest_s", "recovery_time_s",
                  "envelope_kept", "delta_s_rms_deg", "delta_b_rms_deg", "broach_events", "hull_broach_events"),
    "horizontal": (),
    "vertical": (),
    "table": (),
}

#: Labels of the kind-specific metrics (the run metrics' labels are simulation.metrics.LABELS).
EXTRA_LABELS = {
    "depth_overshoot_m": ("depth overshoot [m]", "{:.2f}"),
    "depth_settling_time_s": ("depth settling time, within 1 m [s]", "{:.1f}"),
    "heading_overshoot_deg": ("heading overshoot [deg]", "{:.2f}"),
    "heading_settling_time_s": ("heading settling time, within 2 deg [s]", "{:.1f}"),
    "time_to_surface_s": ("time to surface [s]", "{:.1f}"),
    "max_rise_rate_m_s": ("largest rise rate [m/s]", "{:.2f}"),
    "advance_m": ("advance [m]", "{:.1f}"),
    "transfer_m": ("transfer [m]", "{:.1f}"),
    "tactical_diameter_m": ("tactical diameter [m]", "{:.1f}"),
    "tactical_diameter_L": ("tactical diameter [L]", "{:.2f}"),
    "steady_diameter_m": ("steady turning diameter [m]", "{:.1f}"),
    "speed_loss_percent": ("speed loss in the turn [%]", "{:.1f}"),
    "heel_deg": ("heel in the steady turn [deg]", "{:.2f}"),
    "drift_angle_deg": ("drift angle in the steady turn [deg]", "{:.2f}"),
    "steady_yaw_rate_deg_s": ("steady yaw rate [deg/s]", "{:.3f}"),
    "depth_change_max_m": ("largest depth change [m]", "{:.2f}"),
    "first_overshoot_deg": ("first overshoot [deg]", "{:.2f}"),
    "second_overshoot_deg": ("second overshoot [deg]", "{:.2f}"),
    "time_to_check_1_s": ("time to check, first [s]", "{:.1f}"),
    "time_to_check_2_s": ("time to check, second [s]", "{:.1f}"),
    "initial_turning_time_s": ("initial turning time [s]", "{:.1f}"),
    "period_s": ("period [s]", "{:.1f}"),
    "reversals": ("reversals", "{:d}"),
    "initial_yaw_rate_deg_s": ("yaw rate at the execute [deg/s]", "{:.3f}"),
    "residual_yaw_rate_deg_s": ("residual yaw rate [deg/s]", "{:.3f}"),
    "max_yaw_rate_deg_s": ("largest yaw rate [deg/s]", "{:.3f}"),
    "max_bow_down_pitch_deg": ("largest bow-down pitch [deg]", "{:.2f}"),
    "max_bow_up_pitch_deg": ("largest bow-up pitch [deg]", "{:.2f}"),
    "depth_at_reversal_m": ("depth at the reversal [m]", "{:.2f}"),
    "time_to_limit_s": ("time to the pitch limit [s]", "{:.1f}"),
    "time_to_check_s": ("time to check the dive [s]", "{:.1f}"),
    "depth_amplitude_m": ("depth amplitude [m]", "{:.2f}"),
    "pitch_amplitude_deg": ("pitch amplitude [deg]", "{:.2f}"),
    "descent_rate_m_s": ("steady descent rate [m/s]", "{:.3f}"),
    "initial_speed_kn": ("initial speed [kn]", "{:.2f}"),
    "final_speed_kn": ("final speed [kn]", "{:.2f}"),
    "time_to_90_percent_s": ("time to 90 % of the speed change [s]", "{:.1f}"),
    "time_to_stop_s": ("time to stop [s]", "{:.1f}"),
    "head_reach_m": ("head reach [m]", "{:.1f}"),
}


#: The metrics of the boat at the surface, shown only where they apply (:func:`applicable`).
SURFACE_METRICS = ("broach_events", "first_broach_s", "hull_broach_events", "mast_exposure_mean_m",
                   "mast_exposure_max_m", "mast_exposed_percent", "mast_over_exposed_percent")
#: How near [m] the boat's highest point must come to the local wave surface for the surface
#: metrics to apply: 10 m covers a periscope-depth run ordered a few metres too deep (whose
#: "mast exposed 0 %" says something) and leaves out a boat that is not trying to use its mast.
NEAR_SURFACE_M = 10.0


def surface_clearance(run) -> float:
    """Least depth [m] of the boat's highest point below the local wave surface after the warm-up.

    The highest point is the mast head, else the sail top, else the hull top (the first the run's
    signals hold); negative when it broke the surface. nan when the run has none of them.

    Parameters
    ----------
    run : run-like
        ``t`` [s], ``metadata`` and ``run[name] -> (n,)`` (a RunResult or a LoggedRun).
    """
    t = np.asarray(run.t)
    warm = t >= float(run.metadata.get("metric_parameters", {}).get("warmup", 0.0))
    if warm.sum() < 3:                     # as compute_metrics: too short a window is the whole run
        warm = np.ones_like(t, dtype=bool)
    for depth_below_surface in (lambda: -run["mast_exposure"], lambda: run["sail_top_depth"] + run["eta_sail"],
                                lambda: run["hull_top_depth"] + run["eta_hull"]):
        try:
            d = np.asarray(depth_below_surface(), dtype=float)
        except (KeyError, IndexError, ValueError):
            continue
        if len(d) == len(t) and np.all(np.isfinite(d)):
            return float(d[warm].min())
    return math.nan


def applicable(metrics: dict, run) -> dict:
    """The metrics that apply to ``run``: :data:`SURFACE_METRICS` only when its highest point came
    within :data:`NEAR_SURFACE_M` of the local wave surface (:func:`surface_clearance`); the
    others as they are. A new dict, in the same order; ``metrics`` is not changed."""
    clearance = surface_clearance(run)
    if clearance <= NEAR_SURFACE_M:
        return dict(metrics)
    return {k: v for k, v in metrics.items() if k not in SURFACE_METRICS}


def surface_note(metrics: dict, run) -> str | None:
    """One line saying which surface metrics :func:`applicable` left out and why (None if none)."""
    left_out = [k for k in metrics if k in SURFACE_METRICS]
    if not left_out or len(applicable(metrics, run)) == len(metrics):
        return None
    what = "mast exposure and broaches" if any(k.startswith("mast") for k in left_out) else "broaches"
    return (f"({what} not shown: the boat's highest point stayed {surface_clearance(run):.1f} m or more below "
            f"the waves; they are shown within {NEAR_SURFACE_M:g} m)")


def label(name: str) -> str:
    """The printed label of a metric (its name when it has none)."""
    return (LABELS.get(name) or EXTRA_LABELS.get(name) or (name, ""))[0]


def format_metric(name: str, value) -> str:
    if name in EXTRA_LABELS:
        fmt = EXTRA_LABELS[name][1]
        if isinstance(value, float) and math.isnan(value):
            return "-"
        try:
            return fmt.format(value)
        except (ValueError, TypeError):
            return str(value)
    if name in LABELS:
        return format_value(name, value)
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.3f}"
    return str(value)


# --------------------------------------------------------------------------- kinds of run

def run_kind(metadata: dict, run=None) -> str:
    """The kind of run a log (or a result) holds: one of :data:`KINDS`.

    ``metadata`` is the run's metadata; ``run`` (optional, run-like) settles a zig-zag's plane
    when the name does not say it (the surface that moved most).
    """
    if metadata.get("kind") == "table":
        return "table"
    name = str(metadata.get("scenario", ""))
    if name in HORIZONTAL:
        return "horizontal"
    if name in VERTICAL:
        return "vertical"
    if name == "zigzag":
        if run is None:
            return "horizontal"
        return "horizontal" if np.ptp(run["delta_r"]) >= np.ptp(run["delta_s"]) else "vertical"
    kind = metadata.get("metric_parameters", {}).get("kind")
    if kind == "emergency":
        return "emergency"
    if kind == "periscope":
        return "periscope"
    return "change"


def turning_marks(run) -> dict:
    """Where a turning circle's figures are measured (ITTC; manoeuvres.horizontal.turning_circle).

    Returns the execute point, the points at 90 and 180 deg of heading change (north, east [m]),
    the original heading [rad], the turn's sign (+1 starboard), advance, transfer and tactical
    diameter [m]; nan where the boat did not turn that far.
    """
    t = run.t
    psi = unwrapped_heading(run)
    sign = 1.0 if np.nanmax(psi) >= -np.nanmin(psi) else -1.0
    turn = sign * psi
    x0, y0 = float(np.interp(EXECUTE, t, run["x"])), float(np.interp(EXECUTE, t, run["y"]))
    along = run["x"] - x0
    across = (run["y"] - y0) * sign
    t90 = crossing_time(t, turn, math.pi / 2)
    t180 = crossing_time(t, turn, math.pi)

    def at(when):
        return (interpolate_at(t, run["x"], when), interpolate_at(t, run["y"], when))

    return {"execute": (x0, y0), "heading": float(np.interp(EXECUTE, t, run["psi"])), "sign": sign,
            "p90": at(t90), "p180": at(t180), "t90": t90, "t180": t180,
            "advance_m": interpolate_at(t, along, t90), "transfer_m": interpolate_at(t, across, t90),
            "tactical_diameter_m": interpolate_at(t, across, t180), "turn": turn}


def _turning_circle(run, boat_length) -> dict:
    marks = turning_marks(run)
    t, turn = run.t, marks["turn"]
    steady = (turn >= math.radians(360)) if turn.max() >= math.radians(400) else (t >= t[-1] - 60)
    V = np.hypot(run["u"], run["v"])
    Vs = float(np.mean(V[steady]))
    rs = float(np.mean(np.abs(run["r"][steady])))
    m = {k: marks[k] for k in ("advance_m", "transfer_m", "tactical_diameter_m")}
    m["tactical_diameter_L"] = m["tactical_diameter_m"] / boat_length
    m["steady_diameter_m"] = 2 * Vs / rs if rs > 0 else math.inf
    m["speed_loss_percent"] = 100 * (1 - Vs / V[0])
    m["heel_deg"] = float(np.degrees(np.mean(run["phi"][steady])))
    m["drift_angle_deg"] = float(np.degrees(np.mean(np.arctan2(-run["v"][steady], run["u"][steady]))))
    m["steady_yaw_rate_deg_s"] = float(np.degrees(np.mean(run["r"][steady])))
    m["depth_change_max_m"] = float(np.max(np.abs(run["z"] - run["z"][0])))
    return m


def _zigzag(run, events, horizontal: bool) -> dict:
    """Overshoots, times to check and period (manoeuvres.horizontal.zigzag's definitions)."""
    t = run.t
    y = unwrapped_heading(run) if horizontal else -(run["theta"] - run["theta"][0])
    execs = [e for e in events if e[1] == "execute"]
    rev = [e[0] for e in events if e[1] == "reversal"]
    A = abs(float(execs[0][2].split()[0])) if execs else math.nan
    m = {"reversals": len(rev)}
    if rev:
        seg = (t >= rev[0]) & (t < (rev[1] if len(rev) > 1 else t[-1] + 1))
        m["first_overshoot_deg"] = float(np.degrees(y[seg].max()) - A)
        m["time_to_check_1_s"] = float(t[seg][np.argmax(y[seg])] - rev[0])
        m["initial_turning_time_s"] = float(rev[0] - EXECUTE)
    if len(rev) >= 2:
        seg = (t >= rev[1]) & (t < (rev[2] if len(rev) > 2 else t[-1] + 1))
        m["second_overshoot_deg"] = float(np.degrees(-y[seg].min()) - A)
        m["time_to_check_2_s"] = float(t[seg][np.argmin(y[seg])] - rev[1])
    if len(rev) >= 3:
        m["period_s"] = float(rev[2] - rev[0])
    if not horizontal:
        m["depth_change_max_m"] = float(np.max(np.abs(run["z"] - run["z"][0])))
    return m


def _manoeuvre_metrics(run, kind: str, events, boat_length: float) -> dict:
    name = str(run.metadata.get("scenario", ""))
    t = run.t
    after = t >= EXECUTE
    if name == "turning-circle":
        return _turning_circle(run, boat_length)
    if name.startswith("zigzag"):
        return _zigzag(run, events, kind == "horizontal")
    r_deg = np.degrees(run["r"])
    theta = np.degrees(run["theta"])
    m = {}
    if name == "pull-out":
        m["initial_yaw_rate_deg_s"] = float(r_deg[0])
        m["residual_yaw_rate_deg_s"] = float(np.mean(r_deg[t >= t[-1] - 30]))
    elif name == "limit-dive":
        m["max_bow_down_pitch_deg"] = float(-theta.min())
        m["max_depth_m"] = float(run["z"].max())
        rev = [e[0] for e in events if e[1] == "reversal"]
        if rev:
            later = t >= rev[0]
            z_rev = float(np.interp(rev[0], t, run["z"]))
            m["time_to_limit_s"] = rev[0] - EXECUTE
            m["depth_at_reversal_m"] = z_rev
            m["depth_overshoot_m"] = float(run["z"][later].max() - z_rev)
            m["time_to_check_s"] = float(t[later][np.argmax(run["z"][later])] - rev[0])
    elif name == "meander":
        last = t >= t[-1] - 240
        m["depth_amplitude_m"] = float(np.ptp(run["z"][last]) / 2)
        m["pitch_amplitude_deg"] = float(np.ptp(theta[last]) / 2)
    elif name == "spiral-descent":
        steady = t >= t[-1] - 60
        m["descent_rate_m_s"] = float(np.mean(np.gradient(run["z"], t)[steady]))
        m["steady_yaw_rate_deg_s"] = float(np.mean(r_deg[steady]))
        m["heel_deg"] = float(np.degrees(np.mean(run["phi"][steady])))
    elif name in ("acceleration", "deceleration", "speed-change"):
        u = run["u"]
        m["initial_speed_kn"] = float(u[0] / KNOT)
        m["final_speed_kn"] = float(u[-1] / KNOT)
        u_end = u[-1] if name != "deceleration" else 0.0
        t90 = crossing_time(t, u, u[0] + 0.9 * (u_end - u[0]))
        m["time_to_90_percent_s"] = t90 - EXECUTE if math.isfinite(t90) else math.nan
        if name == "deceleration":
            dist = np.concatenate([[0.0], np.cumsum(0.5 * (u[1:] + u[:-1]) * np.diff(t))])
            t_stop = crossing_time(t, u, 0.0)
            m["time_to_stop_s"] = t_stop - EXECUTE if math.isfinite(t_stop) else math.nan
            m["head_reach_m"] = (float(np.interp(t_stop, t, dist) - np.interp(EXECUTE, t, dist))
                                 if math.isfinite(t_stop) else math.nan)
    if kind == "horizontal":
        m["max_yaw_rate_deg_s"] = float(np.abs(r_deg[after]).max()) if after.any() else math.nan
        m.setdefault("depth_change_max_m", float(np.max(np.abs(run["z"] - run["z"][0]))))
    else:
        m.setdefault("max_bow_down_pitch_deg", float(-theta.min()))
        m.setdefault("max_bow_up_pitch_deg", float(theta.max()))
        m.setdefault("depth_change_max_m", float(np.max(np.abs(run["z"] - run["z"][0]))))
    return m


def _change_metrics(run) -> dict:
    """Overshoot and settling time of an ordered depth or heading change."""
    t, m = run.t, {}
    order = run["depth_order"]
    if np.ptp(order) > 0.5:
        i = int(np.flatnonzero(np.abs(np.diff(order)) > 0)[0]) + 1
        start, target = order[i - 1], order[-1]
        sense = np.sign(target - start)
        err = run["z"][i:] - target
        m["depth_overshoot_m"] = float(max(0.0, (sense * err).max()))
        outside = np.flatnonzero(np.abs(err) > 1.0)
        m["depth_settling_time_s"] = (float(t[i:][outside[-1] + 1] - t[i]) if len(outside) and outside[-1] + 1 < len(err)
                                      else (0.0 if not len(outside) else math.nan))
    order = run["heading_order"]
    if np.ptp(np.unwrap(order)) > math.radians(1):
        i = int(np.flatnonzero(np.abs(np.diff(np.unwrap(order))) > 0)[0]) + 1
        start, target = order[i - 1], order[-1]
        sense = np.sign(np.angle(np.exp(1j * (target - start))))
        err = np.degrees(np.angle(np.exp(1j * (run["psi"][i:] - target))))
        m["heading_overshoot_deg"] = float(max(0.0, (sense * err).max()))
        outside = np.flatnonzero(np.abs(err) > 2.0)
        m["heading_settling_time_s"] = (float(t[i:][outside[-1] + 1] - t[i]) if len(outside) and outside[-1] + 1 < len(err)
                                        else (0.0 if not len(outside) else math.nan))
    return m


def _ascent_metrics(run, events) -> dict:
    surfaced = [e[0] for e in events if e[1] == "surfaced"]
    blows = [e[0] for e in events if str(e[1]).startswith("ballast blow")]
    if not surfaced:
        return {}
    zdot = np.gradient(run["z"], run.t)
    return {"time_to_surface_s": surfaced[0] - (blows[0] if blows else 0.0), "max_rise_rate_m_s": float(-zdot.min())}


def _events(run) -> list:
    """Events as (time, kind, detail) lists, from a LoggedRun or a RunResult."""
    return [list(e) if isinstance(e, (list, tuple)) else [e.time, e.kind, e.detail] for e in run.events]


def kind_metrics(run) -> dict:
    """The metrics that belong to the run's kind and apply to it (:func:`applicable`), recomputed
    from its signals, in print order."""
    md = run.metadata
    kind = run_kind(md, run)
    if kind == "table":
        return table_metrics(run)
    events = _events(run)
    base = applicable(compute_metrics(run.t, lambda name: run[name], dict(md.get("metric_parameters", {}))), run)
    m = {k: base[k] for k in RUN_METRICS[kind] if k in base}
    if kind == "change":
        m.update(_change_metrics(run))
    elif kind == "emergency":
        m.update(_ascent_metrics(run, events))
    elif kind in ("horizontal", "vertical"):
        m.update(_manoeuvre_metrics(run, kind, events, float(md.get("boat_length") or 70.0)))
    return m


def table_metrics(run) -> dict:
    """A table study's values, one per cell: ``{column}_at_{index}{unit}`` (e.g. heavy_t_at_6kn)."""
    unit = str(run.metadata.get("index", "")).rsplit("_", 1)[-1]
    return {f"{name}_at_{i:g}{unit}": float(v) for name, col in run.signals.items() for i, v in zip(run.t, col)}


def logged_metrics(run) -> dict:
    """Every run metric computed from the logged signals (never a stored copy)."""
    params = dict(run.metadata.get("metric_parameters", {}))
    return compute_metrics(run.t, lambda name: run.signals[name], params)


# --------------------------------------------------------------------------- tables

def _title(run, taken) -> str:
    md = run.metadata
    title = str(md.get("scenario", "run"))
    if md.get("estimator") and run_kind(md, run) == "periscope":
        title += f"/{md['estimator']}"
    while title in taken:
        title += "'"
    return title


def review_runs(runs) -> dict[str, dict]:
    """Column title -> kind metrics, one column per run."""
    columns: dict[str, dict] = {}
    for run in runs:
        columns[_title(run, columns)] = kind_metrics(run)
    return columns


def review(path, against=None) -> dict[str, dict]:
    """Column title -> metrics for one log, or two side by side (``against``)."""
    from .recording import read_run

    return review_runs([read_run(path)] + ([read_run(against)] if against else []))


def comparison_rows(columns: dict[str, dict]) -> list[tuple[str, list[str], str]]:
    """(label, cells, difference) per metric: the first column's metrics in order, then the others'.

    The difference is last minus first for numbers (blank otherwise)."""
    names: list[str] = []
    for c in columns.values():
        names += [n for n in c if n not in names]
    rows = []
    cols = list(columns.values())
    for n in names:
        cells = [format_metric(n, c[n]) if n in c else "" for c in cols]
        diff = ""
        if len(cols) == 2 and all(n in c for c in cols):
            a, b = cols[0][n], cols[1][n]
            if (isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool)
                    and not isinstance(b, bool) and math.isfinite(a) and math.isfinite(b)):
                d = b - a
                diff = f"{d:+.3g}" + (f" ({100 * d / abs(a):+.0f} %)" if a != 0 and abs(d) > 0 else "")
        rows.append((label(n), cells, diff))
    return rows


def metrics_text(columns: dict[str, dict]) -> str:
    """A plain-text table: a metric per row, a run per column, and B - A when there are two."""
    rows = comparison_rows(columns)
    titles = list(columns) + (["difference"] if len(columns) == 2 else [])
    width = max([len(r[0]) for r in rows] + [6])
    colw = max([12] + [len(c) for c in titles] + [len(c) for r in rows for c in r[1]] + [len(r[2]) for r in rows])
    lines = [" " * (width + 2) + "".join(f"{c:>{colw + 2}}" for c in titles)]
    for lab, cells, diff in rows:
        extra = [diff] if len(columns) == 2 else []
        lines.append(f"{lab:<{width + 2}}" + "".join(f"{c:>{colw + 2}}" for c in cells + extra))
    return "\n".join(lines)


def metrics_markdown(columns: dict[str, dict]) -> str:
    """The same table in markdown (for the log's report and the comparison view)."""
    rows = comparison_rows(columns)
    two = len(columns) == 2
    titles = ["metric"] + list(columns) + (["difference"] if two else [])
    lines = ["| " + " | ".join(titles) + " |", "|" + "---|" + "---:|" * (len(titles) - 1)]
    for lab, cells, diff in rows:
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in [lab] + cells + ([diff] if two else [])) + " |")
    return "\n".join(lines)


def describe(run) -> str:
    md = run.metadata
    kind = run_kind(md, run)
    if kind == "table":
        return f"{run.path}: {md.get('scenario')} ({', '.join(run.signals)} over {len(run.t)} {md.get('index')})"
    where = ", ".join(x for x in (f"{md['speed_kn']:.1f} kn" if isinstance(md.get("speed_kn"), (int, float)) else "",
                                  f"{md['depth']:g} m" if isinstance(md.get("depth"), (int, float)) else "") if x)
    return (f"{run.path}: {md.get('scenario')} ({kind}) on {md.get('boat')}, {where + ', ' if where else ''}"
            f"{md.get('sea')}{'' if 'seed ' in str(md.get('sea')) else ', seed ' + str(md.get('seed'))}, "
            f"{run.t[-1]:.0f} s, {len(run.events)} events")


def review_text(path, against=None) -> str:
    from .recording import read_run

    runs = [read_run(path)] + ([read_run(against)] if against else [])
    return "\n".join(describe(r) for r in runs) + "\n\n" + metrics_text(review_runs(runs))


def open_review(path, against=None) -> str:
    """Open the viewer on a log, or on a comparison log of two (written next to the first as
    ``A-vs-B.rrd``: the same signals of both overlaid, both metric tables); returns what was opened."""
    from pathlib import Path

    from .recording import open_viewer, read_run, write_comparison

    if against is None:
        read_run(path)                       # a clear error before a viewer opens on a bad file
        open_viewer(path)
        return str(path)
    a, b = read_run(path), read_run(against)
    if "table" in (run_kind(a.metadata, a), run_kind(b.metadata, b)):
        from .errors import WorkbenchError

        raise WorkbenchError(f"{path}: table studies have no time history to overlay; compare them without --view")
    columns = review_runs([a, b])
    title_a, title_b = list(columns)
    out = Path(path).with_name(f"{Path(path).stem}-vs-{Path(against).stem}.rrd")
    log = write_comparison(a, b, out, title_a, title_b, metrics_markdown(columns))
    open_viewer(log)
    return str(log)
