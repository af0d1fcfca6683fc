"""Run logs in rerun's .rrd format: writing (with a default layout) and reading back.

This is the only module that imports rerun. A log holds, on the ``sim_time`` timeline:

* ``/signals``: every recorded signal in SI units, one scalar series each (the review reads
  these, so metrics are recomputed from the logged data, never copied);
* ``/plots/...``: the same signals in the units a person reads (m, deg, kn, kN), grouped for
  the default views: depth (true, gauge, estimate, order), pitch, planes, rudder and heading,
  speed and rpm, wave and suction forces, mast exposure;
* ``/world``: the boat moving (a hull ellipsoid and the sail, earth axes north-east-down), its
  track, and a patch of the sea surface around it every few seconds;
* ``/events``: jams, recovery measures, ballast orders, broaches;
* ``/report``: the metrics and the run's parameters as a text document;
* ``/run/parameters``: the metadata as JSON (what the review needs besides the signals).

Data go in through the columnar ``send_columns`` path.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from .errors import WorkbenchError
from .simulation.metrics import LABELS, format_value
from .simulation.result import SIGNALS, RunResult

APPLICATION = "subsim_ctrl"
TIMELINE = "sim_time"
SEA_FRAME_PERIOD = 10.0     # s between sea-surface frames
SEA_PATCH_HALF = 90.0       # m
SEA_GRID = 13


class RecordingError(WorkbenchError):
    """The log cannot be written or read (names the path)."""


def check_writable(path: str | Path) -> Path:
    """Make sure ``path`` can be written before a run starts; returns it resolved.

    Raises
    ------
    RecordingError
        Naming the path and the reason.
    """
    path = Path(path)
    if path.suffix != ".rrd":
        raise RecordingError(f"{path}: a run log must end in .rrd")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RecordingError(f"{path}: cannot create the folder {path.parent}: {exc.strerror}") from None
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise RecordingError(f"{path}: cannot write the run log here: {exc.strerror}") from None
    if not existed:
        os.remove(path)
    if not os.access(path.parent, os.W_OK):
        raise RecordingError(f"{path}: the folder {path.parent} is not writable")
    return path.resolve()


def _quaternions(phi, theta, psi) -> np.ndarray:
    """(n, 4) xyzw quaternions of the psi-theta-phi Euler sequence."""
    cr, sr = np.cos(phi / 2), np.sin(phi / 2)
    cp, sp = np.cos(theta / 2), np.sin(theta / 2)
    cy, sy = np.cos(psi / 2), np.sin(psi / 2)
    w = cr * cp * cy + sr * sp * sy
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    return np.stack([x, y, z, w], axis=-1)


def _plot_series(result: RunResult) -> dict[str, np.ndarray]:
    """Entity path -> values in display units."""
    deg = np.degrees
    kn = 3600 / 1852
    r = result
    return {
        "plots/depth/true": r["z"], "plots/depth/gauge": r["gauge"],
        "plots/depth/estimate": r["depth_estimate"], "plots/depth/order": r["depth_order"],
        "plots/pitch/true": deg(r["theta"]), "plots/pitch/estimate": deg(r["theta_estimate"]),
        "plots/planes/delta_s": deg(r["delta_s"]), "plots/planes/delta_b": deg(r["delta_b"]),
        "plots/planes/delta_s_order": deg(r["delta_s_order"]), "plots/planes/delta_b_order": deg(r["delta_b_order"]),
        "plots/rudder/delta_r": deg(r["delta_r"]), "plots/rudder/delta_r_order": deg(r["delta_r_order"]),
        "plots/heading/true": deg(r["psi"]), "plots/heading/order": deg(r["heading_order"]),
        "plots/speed/u_kn": r["u"] * kn, "plots/speed/u_c_kn": r["u_c"] * kn, "plots/rpm/rpm": r["rpm"],
        "plots/forces/wave_Z_kN": r["wave_Z"] / 1e3, "plots/forces/suction_Z_kN": r["suction_Z"] / 1e3,
        "plots/exposure/mast_m": r["mast_exposure"], "plots/exposure/sail_top_depth_m": r["sail_top_depth"],
    }


def report_markdown(result: RunResult) -> str:
    md = result.metadata
    lines = [f"# {md.get('scenario', 'run')}", "", md.get("description", ""), "",
             "| metric | value |", "|---|---|"]
    lines += [f"| {LABELS[k][0]} | {format_value(k, v)} |" for k, v in result.metrics.items() if k in LABELS]
    lines += ["", "## parameters", "", "| parameter | value |", "|---|---|"]
    for key in ("boat", "seed", "duration", "dt", "controller_rate_hz", "speed_kn", "depth", "sea",
                "depth_autopilot", "course_autopilot", "estimator", "recovery", "stop_reason"):
        lines.append(f"| {key} | {md.get(key)} |")
    lines += ["", "## events", ""] + [f"* {e.time:.1f} s: {e.kind} ({e.detail})" for e in result.events]
    return "\n".join(lines)


def blueprint() -> rrb.Blueprint:
    """The default layout: 3-D scene, the time series a designer watches, report and events."""
    series = [("/plots/depth", "depth [m] (down)"), ("/plots/pitch", "pitch [deg]"),
              ("/plots/planes", "planes [deg]"), ("/plots/rudder", "rudder [deg]"),
              ("/plots/speed", "speed [kn]"), ("/plots/forces", "wave and suction Z [kN]")]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="/world", name="boat and sea"),
                         rrb.TimeSeriesView(origin="/plots/exposure", name="mast exposure / sail-top depth [m]"),
                         row_shares=[3, 1]),
            rrb.Vertical(*(rrb.TimeSeriesView(origin=o, name=n, plot_legend=rrb.PlotLegend(visible=True))
                           for o, n in series)),
            rrb.Vertical(rrb.TextDocumentView(origin="/report", name="metrics"),
                         rrb.TextLogView(origin="/events", name="events")),
            column_shares=[3, 3, 2],
        ),
        collapse_panels=True,
    )


def manoeuvre_blueprint(plane: str) -> rrb.Blueprint:
    """A manoeuvre's own default views: the track and heading/rudder (horizontal), or depth,
    pitch and planes (vertical)."""
    if plane == "horizontal":
        series = [("/plots/heading", "heading [deg]"), ("/plots/rudder", "rudder [deg]"),
                  ("/plots/speed", "speed [kn]"), ("/plots/depth", "depth [m]")]
    else:
        series = [("/plots/depth", "depth [m] (down)"), ("/plots/pitch", "pitch [deg]"),
                  ("/plots/planes", "planes [deg]"), ("/plots/speed", "speed [kn]")]
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Spatial3DView(origin="/world", name="track"),
                       rrb.Vertical(*(rrb.TimeSeriesView(origin=o, name=n) for o, n in series)),
                       rrb.TextDocumentView(origin="/report", name="metrics"), column_shares=[3, 3, 2]),
        collapse_panels=True)


def write_table(path: str | Path, name: str, index_name: str, index: np.ndarray, columns: dict,
                report: str) -> Path:
    """A study without a time history (e.g. load supportability): series over a sequence index."""
    path = check_writable(path)
    rec = rr.RecordingStream(APPLICATION, recording_id=name)
    rec.save(str(path), default_blueprint=rrb.Blueprint(rrb.Horizontal(
        rrb.TimeSeriesView(origin="/table", name=name), rrb.TextDocumentView(origin="/report"))))
    idx = [rr.TimeColumn(index_name, sequence=np.asarray(index, dtype=np.int64))]
    for key, values in columns.items():
        rec.log(f"table/{key}", rr.SeriesLines(names=key), static=True)
        rec.send_columns(f"table/{key}", indexes=idx, columns=rr.Scalars.columns(scalars=np.asarray(values, float)))
    rec.log("report", rr.TextDocument(report, media_type=rr.MediaType.MARKDOWN), static=True)
    rec.flush()
    rec.disconnect()
    return path


def write_run(result: RunResult, path: str | Path, seaway=None, layout: rrb.Blueprint | None = None,
              report: str | None = None) -> Path:
    """Write ``result`` to ``path`` (.rrd) with the default (or given) blueprint and report; returns the path."""
    path = check_writable(path)
    run_id = f"{result.metadata.get('scenario', 'run')}-seed{result.metadata.get('seed')}"
    rec = rr.RecordingStream(APPLICATION, recording_id=run_id)
    rec.save(str(path), default_blueprint=layout or blueprint())
    t = result.t
    times = [rr.TimeColumn(TIMELINE, duration=np.round(t * 1e9).astype(np.int64).astype("timedelta64[ns]"))]
    rec.log("signals", rr.SeriesLines(names=list(result.signals)), static=True)
    rec.send_columns("signals", indexes=times, columns=rr.Scalars.columns(scalars=result.data))
    for entity, values in _plot_series(result).items():
        rec.log(entity, rr.SeriesLines(names=entity.rsplit("/", 1)[-1]), static=True)
        rec.send_columns(entity, indexes=times, columns=rr.Scalars.columns(scalars=values))
    # the boat in earth axes (north, east, down)
    md = result.metadata
    L, D = md.get("boat_length", 70.0), md.get("boat_diameter", 8.0)
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
    rec.log("world/boat/hull", rr.Ellipsoids3D(half_sizes=[[L / 2, D / 2, D / 2]], colors=[[60, 60, 70]],
                                               fill_mode="solid"), static=True)
    rec.log("world/boat/sail", rr.Boxes3D(centers=[[0.23 * L, 0.0, -0.7 * D]], half_sizes=[[0.04 * L, 0.03 * D, 0.2 * D]],
                                          colors=[[40, 40, 50]], fill_mode="solid"), static=True)
    pos = np.column_stack([result["x"], result["y"], result["z"]])
    quat = _quaternions(result["phi"], result["theta"], result["psi"])
    rec.send_columns("world/boat", indexes=times,
                     columns=rr.Transform3D.columns(translation=pos, quaternion=quat))
    stride = max(1, int(round(1.0 / (t[1] - t[0])))) if len(t) > 1 else 1
    rec.log("world/track", rr.LineStrips3D([pos[::stride]], radii=0.3, colors=[[255, 160, 0]]), static=True)
    if seaway is not None and seaway.n_components:
        _log_sea(rec, result, seaway, pos)
    for e in result.events:
        rec.set_time(TIMELINE, duration=e.time)
        level = rr.TextLogLevel.WARN if e.kind in ("broach", "jam", "surfaced") else rr.TextLogLevel.INFO
        rec.log("events", rr.TextLog(f"{e.kind}: {e.detail}", level=level))
    rec.reset_time()
    rec.log("report", rr.TextDocument(report or report_markdown(result), media_type=rr.MediaType.MARKDOWN),
            static=True)
    meta = {"metadata": result.metadata, "signals": list(result.signals),
            "events": [[e.time, e.kind, e.detail] for e in result.events]}
    rec.log("run/parameters", rr.TextDocument(json.dumps(meta, default=_json_default)), static=True)
    rec.flush()
    rec.disconnect()
    return path


def _json_default(o):
    if isinstance(o, float) and not math.isfinite(o):
        return str(o)
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


def _log_sea(rec, result, seaway, pos) -> None:
    g = np.linspace(-SEA_PATCH_HALF, SEA_PATCH_HALF, SEA_GRID)
    gx, gy = np.meshgrid(g, g, indexing="ij")
    tri = []
    for i in range(SEA_GRID - 1):
        for j in range(SEA_GRID - 1):
            a = i * SEA_GRID + j
            tri += [[a, a + 1, a + SEA_GRID], [a + 1, a + SEA_GRID + 1, a + SEA_GRID]]
    tri = np.array(tri, dtype=np.uint32)
    t = result.t
    step = max(1, int(round(SEA_FRAME_PERIOD / (t[1] - t[0])))) if len(t) > 1 else 1
    for k in range(0, len(t), step):
        xs = pos[k, 0] + gx.ravel()
        ys = pos[k, 1] + gy.ravel()
        eta = seaway.elevation(t[k], xs, ys)
        rec.set_time(TIMELINE, duration=float(t[k]))
        rec.log("world/sea", rr.Mesh3D(vertex_positions=np.stack([xs, ys, -eta], axis=-1),
                                       triangle_indices=tri, albedo_factor=[40, 120, 200, 140]))


@dataclass(frozen=True)
class LoggedRun:
    """A run read back from a log: time [s], SI signals by name, metadata and events."""

    path: str
    t: np.ndarray
    signals: dict
    metadata: dict
    events: list
    entities: tuple[str, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]


def read_run(path: str | Path) -> LoggedRun:
    """Read a run log written by :func:`write_run`.

    Raises
    ------
    RecordingError
        If the file is missing or is not a subsim run log.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such run log")
    try:
        store = rr.chunk.RrdReader(str(path)).stream().collect()
    except Exception as exc:  # rerun raises its own error types for damaged files
        raise RecordingError(f"{path}: cannot read the run log: {exc}") from None
    entities = set()
    ts, rows, params = [], [], None
    for ch in store.stream():
        entities.add(ch.entity_path)
        rb = ch.to_record_batch()
        if ch.entity_path == "/signals" and TIMELINE in rb.schema.names:
            ts.append(rb.column(TIMELINE).cast(pa.int64()).to_numpy() / 1e9)
            col = rb.column("Scalars:scalars")
            rows.append(np.asarray(col.to_pylist(), dtype=float))
        elif ch.entity_path == "/run/parameters":
            name = next(n for n in rb.schema.names if n.endswith(":text"))
            params = json.loads(rb.column(name).to_pylist()[0][0])
    if params is None or not ts:
        raise RecordingError(f"{path}: not a subsim run log (no /signals or /run/parameters)")
    t = np.concatenate(ts)
    data = np.concatenate(rows)
    order = np.argsort(t, kind="stable")
    t, data = t[order], data[order]
    names = params["signals"]
    return LoggedRun(path=str(path), t=t, signals={n: data[:, i] for i, n in enumerate(names)},
                     metadata=params["metadata"], events=params["events"], entities=tuple(sorted(entities)))


__all__ = ["LoggedRun", "RecordingError", "SIGNALS", "blueprint", "check_writable", "manoeuvre_blueprint",
           "read_run", "write_run", "write_table"]
