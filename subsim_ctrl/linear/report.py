"""Printed reports for trim points and linear models (degrees and knots at this edge only)."""

from __future__ import annotations

import math

from ..boats.records import KNOT
from ..layout import INPUTS, STATES
from . import analysis

_ANGLES = {"phi", "theta", "psi", "delta_s", "delta_b", "delta_r"}
_RATES = {"p", "q", "r"}


def _value(name: str, v: float) -> str:
    if name in _ANGLES:
        return f"{math.degrees(v):10.4f} deg"
    if name in _RATES:
        return f"{math.degrees(v):10.5f} deg/s"
    if name in ("u", "u_c"):
        return f"{v:10.4f} m/s  ({v / KNOT:.3f} kn)"
    return f"{v:10.4f} {'m/s' if name in ('v', 'w') else 'm'}"


def _kn(speed: float) -> str:
    return "none" if speed != speed else f"{speed / KNOT:.2f} kn"


def trim_report(point, boat) -> str:
    """The trim table: states and inputs, rpm, turn rate, residual and how the planes share."""
    lines = [f"trim of {boat.name}: {point.spec.description}",
             f"  speed {point.speed / KNOT:.2f} kn, depth {point.depth:.1f} m, "
             f"turn rate {math.degrees(point.turn_rate):+.3f} deg/s", ""]
    free = set(point.spec.free)
    for name in STATES:
        if name in ("x", "y"):
            continue
        tag = "free" if name in free else "fixed"
        lines.append(f"  {name:<8} {_value(name, point.value(name))}   [{tag}]")
    for name in INPUTS:
        tag = "free" if name in free else "fixed"
        lines.append(f"  {name:<8} {_value(name, point.value(name))}   [{tag}]")
    per_rpm = boat.propulsion.u_c_per_rpm
    if per_rpm == per_rpm and per_rpm > 0:
        lines.append(f"  rpm      {point.value('u_c') / per_rpm:10.1f}")
    for name, limit in boat.limits.plane_max().items():
        v = point.value(name)
        if limit > 0 and abs(v) > 0.8 * limit:
            lines.append(f"  note: {name} at {abs(v) / limit:.0%} of its limit")
    lines.append(f"  max |residual| {abs(point.residual).max():.2e} (SI per second)")
    return "\n".join(lines)


def linear_report(lin) -> str:
    """Eigenvalues with time constants and damping, stability indices, critical speeds, structure."""
    boat = lin.boat
    idx = analysis.stability_indices(boat)
    lines = [f"linear model {lin.name}: {len(lin.states)} states, inputs {', '.join(lin.inputs)}",
             "", "modes (full model)"]
    lines += ["  " + m.describe() for m in analysis.modes(lin)]
    for plane, sub in (("vertical", lin.vertical()), ("horizontal", lin.horizontal())):
        lines += ["", f"modes ({plane} plane: {', '.join(sub.states)})"]
        lines += ["  " + m.describe() for m in analysis.modes(sub)]
    vc = analysis.critical_speed(boat, "delta_s")
    bc = analysis.critical_speed(boat, "delta_b")
    lines += ["", "stability indices (primed coefficients)",
              f"  G_v = {idx.G_v:+.4f}   neutral point x_n' = {idx.neutral_point_vertical:+.4f}   "
              f"critical point x_c' = {idx.critical_point_vertical:+.4f}",
              f"  G_h = {idx.G_h:+.4f}   neutral point x_n' = {idx.neutral_point_horizontal:+.4f}   "
              f"critical point x_c' = {idx.critical_point_horizontal:+.4f}",
              "  (G > 0: dynamically stable in that plane without hydrostatics; x' forward of the origin, in L)",
              "", "critical speeds (steady depth-rate reversal)",
              f"  stern planes {_kn(vc)}   bow/sail planes {_kn(bc)}",
              f"  at this speed: steady depth rate per degree of stern plane "
              f"{analysis.steady_depth_rate_gain(lin, 'delta_s') * math.pi / 180:+.4f} m/s"]
    st = analysis.depth_loop_structure(lin)
    lines += ["", "depth loop structure",
              f"  controllable from {', '.join(st.inputs)}: rank {st.controllable_rank}/{st.n_states} "
              f"(smallest scaled singular value {st.controllability_sv_min:.2e})",
              f"  observable from {', '.join(st.sensors)}: rank {st.observable_rank}/{st.n_states} "
              f"(smallest scaled singular value {st.observability_sv_min:.2e})"]
    return "\n".join(lines)
