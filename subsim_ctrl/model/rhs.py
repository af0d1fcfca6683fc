"""The right-hand side of the Gertler & Hagen (1967) standard equations.

One implementation, compiled with numba and looped over the batch axis inside
the compiled code. It is pure: it reads x, u, forcing and the parameter arrays
and writes only ``out``. Trim, linearisation, every integrator and the
python-control ``nlsys`` call this same kernel through
:meth:`subsim_ctrl.model.standard.StandardModel.rhs`.

Why numba: a NumPy expression per term costs about a microsecond per call
whatever the batch size, and the six equations have some 150 terms, so plain
NumPy cannot reach tens of microseconds for one boat. Compiled, one kernel
serves one boat and 10,000 boats alike.

Terms follow standard-equations.md line by line. Deviations, each stated where
it is implemented:

* resistance and thrust use a u|u| (not a u^2) and c u_c|u_c| so that astern
  motion and a reversed propeller both give forces of the right sign; for
  u >= 0 this is the report's form;
* the (eta - 1) terms carrying a factor of u are written with (u_c - u) and are
  exact at any speed; the others (X_vveta, X_wweta, Y_vabsveta, Z_wabsweta,
  M_wabsweta, N_vabsveta) use eta - 1 = (u_c - u) / u with |u| floored at
  ``U_ETA_MIN`` and the result clipped to +-``ETA_MINUS_ONE_MAX``, so they stay
  finite when hovering.
"""

from __future__ import annotations

import enum
import math

import numba
import numpy as np

from ..boats.schema import COEFFICIENT_KEYS

#: Dimensional coefficient indices, in ``COEFFICIENT_KEYS`` order (numba compile-time constants).
C = enum.IntEnum("C", {k: i for i, k in enumerate(COEFFICIENT_KEYS)})

#: Indices of the mass, hydrostatic and propulsion parameter vector.
PARAMETER_NAMES = ("m", "W", "B", "x_G", "y_G", "z_G", "x_B", "y_B", "z_B",
                   "I_x", "I_y", "I_z", "I_xy", "I_yz", "I_zx",
                   "a_ahead", "b_ahead", "c_ahead", "a_backing", "b_backing", "c_backing")
P = enum.IntEnum("P", {k: i for i, k in enumerate(PARAMETER_NAMES)})

#: Floor on |u| [m/s] where eta = u_c / u enters without a factor of u.
U_ETA_MIN = 0.5
#: Bound on |eta - 1| for those terms.
ETA_MINUS_ONE_MAX = 3.0


@numba.njit(cache=True)
def _lu_solve6(lu, piv, b):
    """Solve (P L U) y = b in place for the first 6 entries of b, LAPACK getrf factors (scipy
    lu_factor)."""
    for i in range(6):
        j = piv[i]
        if j != i:
            tmp = b[i]
            b[i] = b[j]
            b[j] = tmp
    for i in range(6):
        s = b[i]
        for j in range(i):
            s -= lu[i, j] * b[j]
        b[i] = s
    for i in range(5, -1, -1):
        s = b[i]
        for j in range(i + 1, 6):
            s -= lu[i, j] * b[j]
        b[i] = s / lu[i, i]


@numba.njit(cache=True)
def standard_equations(x, u, f, k, par, lu, piv, out):
    """Evaluate dx/dt for a batch of boats.

    Parameters
    ----------
    x : (n, 12) float64
        States u v w [m/s], p q r [rad/s], x y z [m], phi theta psi [rad].
    u : (n, 4) float64
        Inputs delta_s delta_b delta_r [rad], u_c [m/s].
    f : (n, 6) float64
        External forcing X Y Z [N], K M N [N m], body axes about the reference point.
    k : (n_coef,) float64
        Dimensional coefficients: (rho/2) L^k times the primed value, ``C`` order.
    par : (21,) float64
        Mass, hydrostatic and propulsion parameters, ``P`` order; propulsion
        constants already multiplied by (rho/2) L^2.
    lu, piv : (6, 6) float64, (6,) int
        LU factors of the total mass matrix.
    out : (n, 12) float64
        Written with dx/dt (same units per second); it must not share memory with x, u or f.
    """
    m = par[P.m]
    W = par[P.W]
    B = par[P.B]
    xG = par[P.x_G]
    yG = par[P.y_G]
    zG = par[P.z_G]
    xB = par[P.x_B]
    yB = par[P.y_B]
    zB = par[P.z_B]
    Ix = par[P.I_x]
    Iy = par[P.I_y]
    Iz = par[P.I_z]
    Ixy = par[P.I_xy]
    Iyz = par[P.I_yz]
    Izx = par[P.I_zx]
    for i in range(x.shape[0]):
        uu = x[i, 0]
        v = x[i, 1]
        w = x[i, 2]
        p = x[i, 3]
        q = x[i, 4]
        r = x[i, 5]
        phi = x[i, 9]
        th = x[i, 10]
        psi = x[i, 11]
        ds = u[i, 0]
        db = u[i, 1]
        dr = u[i, 2]
        uc = u[i, 3]

        V = math.sqrt(v * v + w * w)
        ucu = uc - uu                       # u (eta - 1), exact at any speed
        u_safe = math.copysign(max(abs(uu), U_ETA_MIN), uu)
        em1 = min(max(ucu / u_safe, -ETA_MINUS_ONE_MAX), ETA_MINUS_ONE_MAX)   # eta - 1, bounded
        u2 = uu * uu
        sth = math.sin(th)
        cth = math.cos(th)
        sph = math.sin(phi)
        cph = math.cos(phi)
        WB = W - B

        # Resistance and thrust: (rho/2) L^2 [a u|u| + b u u_c + c u_c|u_c|] (backing set if u_c < 0)
        if uc >= 0.0:
            prop = par[P.a_ahead] * uu * abs(uu) + par[P.b_ahead] * uu * uc + par[P.c_ahead] * uc * abs(uc)
        else:
            prop = (par[P.a_backing] * uu * abs(uu) + par[P.b_backing] * uu * uc
                    + par[P.c_backing] * uc * abs(uc))

        # ---- X -------------------------------------------------------------------------
        X = (k[C.X_qq] * q * q + k[C.X_rr] * r * r + k[C.X_rp] * r * p
             + k[C.X_vr] * v * r + k[C.X_wq] * w * q
             + k[C.X_vv] * v * v + k[C.X_ww] * w * w
             + (k[C.X_drdr] * dr * dr + k[C.X_dsds] * ds * ds + k[C.X_dbdb] * db * db) * u2
             - WB * sth + prop
             + (k[C.X_vveta] * v * v + k[C.X_wweta] * w * w) * em1
             + (k[C.X_drdreta] * dr * dr + k[C.X_dsdseta] * ds * ds) * uu * ucu)
        X -= m * (-v * r + w * q - xG * (q * q + r * r) + yG * p * q + zG * p * r)

        # ---- Y -------------------------------------------------------------------------
        Y = (k[C.Y_pabsp] * p * abs(p) + k[C.Y_pq] * p * q + k[C.Y_qr] * q * r
             + k[C.Y_vq] * v * q + k[C.Y_wp] * w * p + k[C.Y_wr] * w * r
             + k[C.Y_r] * uu * r + k[C.Y_p] * uu * p + k[C.Y_absr_dr] * uu * abs(r) * dr
             + k[C.Y_absv_r] * V * r
             + k[C.Y_star] * u2 + k[C.Y_v] * uu * v + k[C.Y_vabsv] * v * V
             + k[C.Y_vw] * v * w + k[C.Y_dr] * u2 * dr
             + WB * cth * sph
             + k[C.Y_reta] * r * ucu
             + k[C.Y_veta] * v * ucu + k[C.Y_vabsveta] * v * V * em1 + k[C.Y_dreta] * uu * dr * ucu)
        Y -= m * (-w * p + uu * r - yG * (r * r + p * p) + zG * q * r + xG * q * p)

        # ---- Z -------------------------------------------------------------------------
        Z = (k[C.Z_pp] * p * p + k[C.Z_rr] * r * r + k[C.Z_rp] * r * p
             + k[C.Z_vr] * v * r + k[C.Z_vp] * v * p
             + k[C.Z_q] * uu * q + k[C.Z_absq_ds] * uu * abs(q) * ds + k[C.Z_absw_q] * V * q
             + k[C.Z_star] * u2 + k[C.Z_w] * uu * w + k[C.Z_wabsw] * w * V
             + k[C.Z_absw] * uu * abs(w) + k[C.Z_ww] * abs(w * V)
             + k[C.Z_vv] * v * v
             + k[C.Z_ds] * u2 * ds + k[C.Z_db] * u2 * db
             + WB * cth * cph
             + k[C.Z_qeta] * q * ucu
             + k[C.Z_weta] * w * ucu + k[C.Z_wabsweta] * w * V * em1 + k[C.Z_dseta] * uu * ds * ucu)
        Z -= m * (-uu * q + v * p - zG * (p * p + q * q) + xG * r * p + yG * r * q)

        # ---- K -------------------------------------------------------------------------
        K = (k[C.K_qr] * q * r + k[C.K_pq] * p * q + k[C.K_pabsp] * p * abs(p)
             + k[C.K_p] * uu * p + k[C.K_r] * uu * r + k[C.K_vq] * v * q + k[C.K_wp] * w * p
             + k[C.K_wr] * w * r
             + k[C.K_star] * u2 + k[C.K_v] * uu * v + k[C.K_vabsv] * v * V
             + k[C.K_vw] * v * w + k[C.K_dr] * u2 * dr
             + (yG * W - yB * B) * cth * cph - (zG * W - zB * B) * cth * sph
             + k[C.K_stareta] * uu * ucu)
        K -= ((Iz - Iy) * q * r - p * q * Izx + (r * r - q * q) * Iyz + p * r * Ixy
              + m * (yG * (-uu * q + v * p) - zG * (-w * p + uu * r)))

        # ---- M -------------------------------------------------------------------------
        Mm = (k[C.M_pp] * p * p + k[C.M_rr] * r * r + k[C.M_rp] * r * p + k[C.M_qabsq] * q * abs(q)
              + k[C.M_vr] * v * r + k[C.M_vp] * v * p
              + k[C.M_q] * uu * q + k[C.M_absq_ds] * uu * abs(q) * ds + k[C.M_absw_q] * V * q
              + k[C.M_star] * u2 + k[C.M_w] * uu * w + k[C.M_wabsw] * w * V
              + k[C.M_absw] * uu * abs(w) + k[C.M_ww] * abs(w * V)
              + k[C.M_vv] * v * v
              + k[C.M_ds] * u2 * ds + k[C.M_db] * u2 * db
              - (xG * W - xB * B) * cth * cph - (zG * W - zB * B) * sth
              + k[C.M_qeta] * q * ucu
              + k[C.M_weta] * w * ucu + k[C.M_wabsweta] * w * V * em1 + k[C.M_dseta] * uu * ds * ucu)
        Mm -= ((Ix - Iz) * r * p - q * r * Ixy + (p * p - r * r) * Izx + q * p * Iyz
               + m * (zG * (-v * r + w * q) - xG * (-uu * q + v * p)))

        # ---- N -------------------------------------------------------------------------
        N = (k[C.N_pq] * p * q + k[C.N_qr] * q * r + k[C.N_rabsr] * r * abs(r)
             + k[C.N_wr] * w * r + k[C.N_wp] * w * p + k[C.N_vq] * v * q
             + k[C.N_p] * uu * p + k[C.N_r] * uu * r + k[C.N_absr_dr] * uu * abs(r) * dr
             + k[C.N_absv_r] * V * r
             + k[C.N_star] * u2 + k[C.N_v] * uu * v + k[C.N_vabsv] * v * V
             + k[C.N_vw] * v * w + k[C.N_dr] * u2 * dr
             + (xG * W - xB * B) * cth * sph + (yG * W - yB * B) * sth
             + k[C.N_reta] * r * ucu
             + k[C.N_veta] * v * ucu + k[C.N_vabsveta] * v * V * em1 + k[C.N_dreta] * uu * dr * ucu)
        N -= ((Iy - Ix) * p * q - r * p * Iyz + (q * q - p * p) * Ixy + r * q * Izx
              + m * (xG * (-w * p + uu * r) - yG * (-v * r + w * q)))

        row = out[i]                        # the loads, then (solved in place) the accelerations
        row[0] = X + f[i, 0]
        row[1] = Y + f[i, 1]
        row[2] = Z + f[i, 2]
        row[3] = K + f[i, 3]
        row[4] = Mm + f[i, 4]
        row[5] = N + f[i, 5]
        _lu_solve6(lu, piv, row)

        euler_kinematics(uu, v, w, p, q, r, sph, cph, sth, cth, psi, row)


@numba.njit(inline="always")
def euler_kinematics(uu, v, w, p, q, r, sph, cph, sth, cth, psi, row):
    """Kinematics (Euler angles, order psi-theta-phi): writes row[6:12] with the earth velocity
    (north, east, down) [m/s] and the Euler-angle rates [rad/s]."""
    sps = math.sin(psi)
    cps = math.cos(psi)
    row[6] = (uu * cps * cth + v * (cps * sth * sph - sps * cph)
              + w * (cps * sth * cph + sps * sph))
    row[7] = (uu * sps * cth + v * (sps * sth * sph + cps * cph)
              + w * (sps * sth * cph - cps * sph))
    row[8] = -uu * sth + v * cth * sph + w * cth * cph
    row[9] = p + (q * sph + r * cph) * sth / cth
    row[10] = q * cph - r * sph
    row[11] = (q * sph + r * cph) / cth


@numba.njit(cache=True)
def midpoint_pose(x, x_prev, dt, out):
    """The state half a step on: x (n, 12) with the velocities extrapolated from the previous
    step's state x_prev (n, 12), v + (v - v_prev) / 2, and position and attitude advanced by
    dt/2 [s] along their kinematic rates; writes out (n, 12). Pass x_prev = x when there is no
    previous step (velocities held).

    Where a simulator holds a load over an RK4 step, sampling it at the step's midpoint time
    *and* this state makes the sampling error second order in dt: the boat moves U dt/2 through
    the wave field, and the loads depend on the surge speed as well as the pose (held at the
    start-of-step velocities the hold is first order)."""
    for i in range(x.shape[0]):
        for j in range(6):
            out[i, j] = x[i, j] + 0.5 * (x[i, j] - x_prev[i, j])
        euler_kinematics(x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], math.sin(x[i, 9]),
                         math.cos(x[i, 9]), math.sin(x[i, 10]), math.cos(x[i, 10]), x[i, 11], out[i])
        for j in range(6, 12):
            out[i, j] = x[i, j] + 0.5 * dt * out[i, j]


@numba.njit(cache=True)
def rk4_step(x, u, f, dt, k, par, lu, piv, out, stages):
    """One classic RK4 step of ``standard_equations`` for a batch, inputs and forcing held.

    x (n, 12), u (n, 4), f (n, 6); writes out (n, 12). The same kernel as the right-hand
    side, fused so that one call does the four stages. ``stages`` (5, n, 12) is scratch for
    the four slopes and the intermediate state (the engine keeps one per case, so a step
    allocates nothing); it must not share memory with the other arrays.
    """
    n = x.shape[0]
    k1 = stages[0]
    k2 = stages[1]
    k3 = stages[2]
    k4 = stages[3]
    tmp = stages[4]
    standard_equations(x, u, f, k, par, lu, piv, k1)
    for i in range(n):
        for j in range(12):
            tmp[i, j] = x[i, j] + 0.5 * dt * k1[i, j]
    standard_equations(tmp, u, f, k, par, lu, piv, k2)
    for i in range(n):
        for j in range(12):
            tmp[i, j] = x[i, j] + 0.5 * dt * k2[i, j]
    standard_equations(tmp, u, f, k, par, lu, piv, k3)
    for i in range(n):
        for j in range(12):
            tmp[i, j] = x[i, j] + dt * k3[i, j]
    standard_equations(tmp, u, f, k, par, lu, piv, k4)
    for i in range(n):
        for j in range(12):
            out[i, j] = x[i, j] + dt / 6.0 * (k1[i, j] + 2.0 * (k2[i, j] + k3[i, j]) + k4[i, j])
