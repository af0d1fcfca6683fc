"""The 6x6 total mass matrix of the standard equations.

Every acceleration (u', v', w', p', q', r') of Gertler & Hagen (1967) appears
linearly, on the left (rigid body with CG offsets and products of inertia) and
on the right (the "dot" added-mass coefficients). Moving them all to the left
gives M nu' = f with

    M = M_RB - M_A

built once per loading and factored once (see :mod:`subsim_ctrl.model.standard`).
Rows are the X Y Z K M N equations, columns u' v' w' p' q' r'.
"""

from __future__ import annotations

import numpy as np

from ..boats.records import Boat


def rigid_body_mass_matrix(boat: Boat) -> np.ndarray:
    """M_RB (6, 6) [kg, kg m, kg m^2] about the reference point, G&H left-hand sides."""
    ms = boat.mass
    m, xg, yg, zg = ms.m, ms.x_G, ms.y_G, ms.z_G
    return np.array([
        [m, 0.0, 0.0, 0.0, m * zg, -m * yg],
        [0.0, m, 0.0, -m * zg, 0.0, m * xg],
        [0.0, 0.0, m, m * yg, -m * xg, 0.0],
        [0.0, -m * zg, m * yg, ms.I_x, -ms.I_xy, -ms.I_zx],
        [m * zg, 0.0, -m * xg, -ms.I_xy, ms.I_y, -ms.I_yz],
        [-m * yg, m * xg, 0.0, -ms.I_zx, -ms.I_yz, ms.I_z],
    ])


def added_mass_matrix(boat: Boat) -> np.ndarray:
    """The dimensional "dot" coefficients as a (6, 6) matrix (usually negative entries).

    Entry [i, j] is the coefficient of acceleration j on the right of equation i,
    e.g. [2, 2] = (rho/2) L^3 Z'_wdot, [2, 4] = (rho/2) L^4 Z'_qdot.
    """
    c = boat.coefficients
    h = 0.5 * boat.rho
    L3, L4, L5 = h * boat.L ** 3, h * boat.L ** 4, h * boat.L ** 5
    A = np.zeros((6, 6))
    A[0, 0] = L3 * c["X_udot"]
    A[1, 1] = L3 * c["Y_vdot"]
    A[1, 3] = L4 * c["Y_pdot"]
    A[1, 5] = L4 * c["Y_rdot"]
    A[2, 2] = L3 * c["Z_wdot"]
    A[2, 4] = L4 * c["Z_qdot"]
    A[3, 1] = L4 * c["K_vdot"]
    A[3, 3] = L5 * c["K_pdot"]
    A[3, 5] = L5 * c["K_rdot"]
    A[4, 2] = L4 * c["M_wdot"]
    A[4, 4] = L5 * c["M_qdot"]
    A[5, 1] = L4 * c["N_vdot"]
    A[5, 3] = L5 * c["N_pdot"]
    A[5, 5] = L5 * c["N_rdot"]
    return A


def mass_matrix(boat: Boat) -> np.ndarray:
    """Total mass matrix M = M_RB - M_A, (6, 6)."""
    return rigid_body_mass_matrix(boat) - added_mass_matrix(boat)
