"""Diving-plane stall: lift levels off above the stall angle while drag keeps rising.

The standard equations carry plane lift as Z_ds u^2 delta_s (and M_ds, Z_db, M_db, Y_dr, N_dr)
and plane drag as X_dsds u^2 delta_s^2. Beyond the stall angle the lift terms are held at
their value at the stall angle; the drag terms are left to rise with the deflection. The
correction is returned as body-axis forcing, so the equations themselves are unchanged.
"""

from __future__ import annotations

import numpy as np


def stall_forcing(boat, u: float, angles: np.ndarray) -> np.ndarray:
    """Loads (6,) that remove the lift beyond the stall angle for (delta_s, delta_b, delta_r) [rad]."""
    stall = boat.limits.stall_angle
    f = np.zeros(6)
    if max(abs(a) for a in angles) <= stall:
        return f
    c = boat.coefficients
    r2 = 0.5 * boat.rho * boat.L ** 2 * u * u
    r3 = r2 * boat.L
    ds, db, dr = angles
    excess = [d - min(max(d, -stall), stall) for d in (ds, db, dr)]
    f[2] = -r2 * (c["Z_ds"] * excess[0] + c["Z_db"] * excess[1])
    f[4] = -r3 * (c["M_ds"] * excess[0] + c["M_db"] * excess[1])
    f[1] = -r2 * c["Y_dr"] * excess[2]
    f[3] = -r3 * c["K_dr"] * excess[2]
    f[5] = -r3 * c["N_dr"] * excess[2]
    return f
