"""Measured outputs of the rigid-body model as pure functions of the state.

Output order: the twelve states (same names), then
    depth [m]        depth of the reference point (= z)
    pitch [rad]      theta
    heading [rad]    psi
    depth_gauge [m]  depth of the pressure gauge's position on the hull in still water:
                     z - x_g sin(theta) + y_g cos(theta) sin(phi) + z_g cos(theta) cos(phi)
"""

from __future__ import annotations

import numpy as np

from ..layout import STATE_INDEX, STATES

MEASUREMENTS: tuple[str, ...] = ("depth", "pitch", "heading", "depth_gauge")
OUTPUTS: tuple[str, ...] = STATES + MEASUREMENTS
OUTPUT_UNITS: dict[str, str] = {"depth": "m", "pitch": "rad", "heading": "rad", "depth_gauge": "m"}


def point_position(x: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Earth position (..., 3) [m] (north, east, down) of a body-fixed point (3,) for states x (..., 12)."""
    x = np.asarray(x, dtype=float)
    phi, th, psi = (x[..., STATE_INDEX[n]] for n in ("phi", "theta", "psi"))
    px, py, pz = point
    sph, cph, sth, cth, sps, cps = np.sin(phi), np.cos(phi), np.sin(th), np.cos(th), np.sin(psi), np.cos(psi)
    north = x[..., STATE_INDEX["x"]] + px * cps * cth + py * (cps * sth * sph - sps * cph) \
        + pz * (cps * sth * cph + sps * sph)
    east = x[..., STATE_INDEX["y"]] + px * sps * cth + py * (sps * sth * sph + cps * cph) \
        + pz * (sps * sth * cph - cps * sph)
    return np.stack([north, east, point_depth(x, point)], axis=-1)


def hull_top_depth(x: np.ndarray, sections: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Depth [m] of the highest point of the hull, (...,) for states x (..., 12).

    ``sections`` = (x_i, r_i) [m]: circular sections on the body x axis. The top of section i
    is at z - x_i sin(theta) - r_i cos(theta) whatever the roll (a circle's vertical extent
    depends only on how its plane is tilted). Negative: the hull is through the mean surface
    somewhere along its length (the bow when pitched up), where the submerged-body model and
    its wave loads no longer hold.
    """
    xs, rs = (np.asarray(a, dtype=float) for a in sections)
    x = np.asarray(x, dtype=float)
    z = x[..., STATE_INDEX["z"], None]
    th = x[..., STATE_INDEX["theta"], None]
    return np.min(z - xs * np.sin(th) - rs * np.cos(th), axis=-1)


def point_depth(x: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Earth depth [m] of a body-fixed point (3,) [m] for states x (..., 12): shape (...,)."""
    z = x[..., STATE_INDEX["z"]]
    phi = x[..., STATE_INDEX["phi"]]
    th = x[..., STATE_INDEX["theta"]]
    px, py, pz = point
    return z - px * np.sin(th) + py * np.cos(th) * np.sin(phi) + pz * np.cos(th) * np.cos(phi)


def outputs(x: np.ndarray, gauge_position: np.ndarray) -> np.ndarray:
    """All outputs (..., 16) in ``OUTPUTS`` order for states x (..., 12)."""
    x = np.asarray(x, dtype=float)
    extra = np.stack([x[..., STATE_INDEX["z"]], x[..., STATE_INDEX["theta"]],
                      x[..., STATE_INDEX["psi"]], point_depth(x, gauge_position)], axis=-1)
    return np.concatenate([x, extra], axis=-1)
