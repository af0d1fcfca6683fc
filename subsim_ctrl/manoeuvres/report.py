"""Printed tables for the manoeuvre studies."""

from __future__ import annotations

import math

#: Unit suffixes of metric names, longest first: name_deg_s -> "name [deg/s]".
_UNITS = (("_deg_s", "deg/s"), ("_m_s", "m/s"), ("_percent", "%"), ("_deg", "deg"), ("_kn", "kn"), ("_m", "m"),
          ("_s", "s"), ("_L", "L"), ("_t", "t"))
#: Metrics that count something (printed as integers).
_COUNTS = ("reversals", "events", "cycles")


def label(name: str) -> str:
    """A person's label with its unit for a metric name: 'tactical_diameter_L' -> 'tactical diameter [L]'."""
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return f"{name[:-len(suffix)].replace('_', ' ')} [{unit}]"
    return name.replace("_", " ")


def study_table(study) -> str:
    if study.name == "sternplane-jam-recovery":
        table = study.data["table"]
        from ..simulation.metrics import LABELS

        cols = ("max_depth_m", "depth_excursion_m", "pitch_abs_max_deg", "time_to_arrest_s", "envelope_kept")
        heads = [LABELS[c][0] if c in LABELS else label(c) for c in cols]
        w = max(map(len, heads)) + 2
        lines = [f"{'recovery measures':<28}" + "".join(f"{h:>{w}}" for h in heads)]
        for combo, m in table.items():
            lines.append(f"{combo:<28}" + "".join(f"{_fmt(m.get(c, math.nan)):>{w}}" for c in cols))
        return "\n".join(lines)
    if study.name == "load-supportability":
        d = study.data
        lines = [f"load supportability ({d['plane_share']}, pitch within limits)",
                 f"{'speed [kn]':>12}{'heavy [t]':>12}{'light [t]':>12}"]
        lines += [f"{s:12.1f}{h:12.1f}{lt:12.1f}" for s, h, lt in zip(d["speeds_kn"], d["heavy_t"], d["light_t"])]
        return "\n".join(lines)
    labels = {k: label(k) for k in study.metrics}
    width = max(map(len, labels.values())) if labels else 10
    return "\n".join(f"  {labels[k]:<{width}}  {_fmt(v, count=any(c in k for c in _COUNTS))}"
                     for k, v in study.metrics.items())


def _fmt(v, count: bool = False) -> str:
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return str(v)
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(f):
        return "-"
    return f"{round(f):d}" if count and f == round(f) else f"{f:.3f}"


def markdown(study) -> str:
    return f"# {study.name}\n\n```\n{study_table(study)}\n```\n"
