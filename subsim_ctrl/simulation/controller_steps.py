"""Compiled steps of the standard controller structures, for the engine's fast path.

The engine knows a few controller structures, each a linear filter with saturations and
anti-windup: a steady-state Kalman depth estimator, a notch (or no) filter, an LQR depth
autopilot with integral action and bias feedforward, a successive-loop (PID) depth autopilot,
a heading PID with a turn-rate-limited reference, and a general linear state-space controller
for depth and for course (a python-control design, ``controllers.from_lti``). The design side
(``controllers``) fills their parameters: a design's ``kernel(n)`` returns a
:class:`ControllerKernel` with the structure's code, its parameters flattened into one row per
case, and the initial run-time state. The engine then steps case b at every controller tick inside compiled code.

The arithmetic is that of the designs' own ``step`` methods written out for one case; those
stay the reference, for users and for any controller without a kernel (the engine ticks those
in Python).

Step signatures (``b`` the case; ``par`` (n, P) and ``state`` (n, S) float64):

* estimator: ``(par, b, state, gauge, theta, q, speed, delta_s, delta_b, out)``, out (6,) =
  depth [m], depth rate [m/s], theta [rad], q [rad/s], speed [m/s], heave bias [m/s^2] (nan
  when not estimated);
* depth autopilot: ``(par, b, state, meas (6,), depth_order, out)``, out (2,) = delta_s, delta_b;
* course autopilot: ``(par, b, state, psi, r, speed, heading_order, out)``, out (1,) = delta_r.

The general linear controllers (``LTI_DEPTH``, ``LTI_COURSE``) carry their matrices in the
parameter row: a head of scalars, then the LTI block ``n`` (the controller's order, as a float),
A (n x n), B (n x m), C (k x n), D (k x m) and the back-calculation gain L (n x k), each
row-major; m measurements and k surfaces are 4 and 2 for depth, 2 and 1 for course. Per tick,
with the measurement vector m and the controller state x:

    u = C x + D m                        (surface deviations from trim, before limits)
    u_lim = the surface angle and rate limits applied to trim + u, minus trim
    x <- A x + B m + L (u_lim - u)       (back-calculation: no change while nothing saturates)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

#: Structure codes.
NONE = 0
KALMAN_STEADY, NOTCH = 1, 2                 # estimators
LQR_DEPTH, SUCCESSIVE_DEPTH, LTI_DEPTH = 1, 2, 3       # depth autopilots
HEADING_PID, LTI_COURSE = 1, 2                        # course autopilots


@dataclass(frozen=True, eq=False)
class ControllerKernel:
    """A structure code, its parameters (n, P) and the initial run-time state (n, S)."""

    kind: int
    params: np.ndarray
    state: np.ndarray


def per_case(design, value, n: int) -> np.ndarray:
    """``value`` as (n, size) float rows: a stacked design's field has one entry per case
    already (its leading axis); a single design's, and any scalar, is repeated."""
    a = np.asarray(value, dtype=float)
    if a.ndim > 0 and getattr(design, "stacked", False):
        if a.shape[0] != n:
            raise ValueError(f"stacked design has {a.shape[0]} cases, the batch {n}")
        return a.reshape(n, -1)
    return np.broadcast_to(a.reshape(1, -1), (n, a.size))


def flat(design, n: int, *values) -> np.ndarray:
    """The parameter rows (n, P) of a kernel: each value per case (:func:`per_case`), side by side."""
    return np.ascontiguousarray(np.concatenate([per_case(design, v, n) for v in values], axis=1))


@numba.njit(cache=True)
def _clip(x, lo, hi):
    return min(max(x, lo), hi)


@numba.njit(cache=True)
def _limit(order, previous, max_angle, max_rate, dt):
    """Within max_rate * dt of the previous order, then within +-max_angle."""
    step = max_rate * dt
    return _clip(_clip(order, previous - step, previous + step), -max_angle, max_angle)


@numba.njit(cache=True)
def _wrap(a):
    return -((-a + math.pi) % (2 * math.pi) - math.pi)


# --- estimators ----------------------------------------------------------------------------------
#: Parameter layout of the steady-state Kalman filter: F (9x9), B (9x2), H (3x9), K (9x3),
#: S^-1 (3x3) row-major, then trims delta_s, delta_b, gauge, theta, depth.
_F, _B, _H, _K, _SI, _TRIM = 0, 81, 99, 126, 153, 162
KALMAN_PARAMS = 167


@numba.njit(cache=True)
def kalman_steady_step(par, b, state, gauge, theta, q, speed, delta_s, delta_b, out):
    """Steady-state Kalman filter (9 states); state (n, 10) = x, NIS of the last update."""
    p = par[b]
    x = state[b]
    u0 = delta_s - p[_TRIM]
    u1 = delta_b - p[_TRIM + 1]
    prior = np.empty(9)
    for i in range(9):
        s = 0.0
        for j in range(9):
            s += p[_F + 9 * i + j] * x[j]
        prior[i] = s + (p[_B + 2 * i] * u0 + p[_B + 2 * i + 1] * u1)
    z = (gauge - p[_TRIM + 2], theta - p[_TRIM + 3], q)
    y = np.empty(3)
    for i in range(3):
        s = 0.0
        for j in range(9):
            s += p[_H + 9 * i + j] * prior[j]
        y[i] = z[i] - s
    for i in range(9):
        s = 0.0
        for j in range(3):
            s += p[_K + 3 * i + j] * y[j]
        x[i] = prior[i] + s
    nis = 0.0
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += p[_SI + 3 * i + j] * y[j]
        nis += y[i] * s
    x[9] = nis
    th = p[_TRIM + 3] + x[3]
    out[0] = p[_TRIM + 4] + x[2]
    out[1] = x[0] * math.cos(th) - speed * math.sin(th)
    out[2] = th
    out[3] = x[1]
    out[4] = speed
    out[5] = x[4]


@numba.njit(cache=True)
def _notch(p, mem, value):
    """One biquad step on a channel's memories mem (4,) = x1, x2, y1, y2 (nan: start at rest)."""
    if p[0] == 0.0:
        return value
    if math.isnan(mem[0]):
        mem[0] = mem[1] = mem[2] = mem[3] = value
    y = p[1] * value + p[2] * mem[0] + p[3] * mem[1] - p[4] * mem[2] - p[5] * mem[3]
    mem[1] = mem[0]
    mem[0] = value
    mem[3] = mem[2]
    mem[2] = y
    return y


#: Parameters of the notch filter: enabled, b0, b1, b2, a1, a2, gauge x, gauge z, dt, rate time constant.
NOTCH_PARAMS = 10


@numba.njit(cache=True)
def notch_step(par, b, state, gauge, theta, q, speed, delta_s, delta_b, out):
    """Notch (or no) filter on gauge, pitch and q; depth rate by a filtered derivative.
    state (n, 14) = three channels' memories (4 each), last depth, rate."""
    p = par[b]
    s = state[b]
    g = _notch(p, s[0:4], gauge)
    th = _notch(p, s[4:8], theta)
    qq = _notch(p, s[8:12], q)
    depth = g + p[6] * math.sin(th) - p[7] * math.cos(th)
    if math.isnan(s[12]):
        rate = 0.0
    else:
        a = p[8] / (p[9] + p[8])
        rate = s[13] + a * ((depth - s[12]) / p[8] - s[13])
    s[12] = depth
    s[13] = rate
    out[0] = depth
    out[1] = rate
    out[2] = th
    out[3] = qq
    out[4] = speed
    out[5] = math.nan


@numba.njit(cache=True)
def estimator_step(kind, par, b, state, gauge, theta, q, speed, delta_s, delta_b, out):
    """The estimator structure ``kind`` (NONE: nothing estimated, out nan)."""
    if kind == KALMAN_STEADY:
        kalman_steady_step(par, b, state, gauge, theta, q, speed, delta_s, delta_b, out)
    elif kind == NOTCH:
        notch_step(par, b, state, gauge, theta, q, speed, delta_s, delta_b, out)
    else:
        for i in range(6):
            out[i] = math.nan


# --- depth autopilots -----------------------------------------------------------------------------
#: Shared depth-autopilot parameters, first in both layouts.
DEPTH_COMMON = ("trim_delta_s", "trim_delta_b", "trim_theta", "dt", "stern_max", "stern_rate", "bow_max",
                "bow_rate", "integral_limit", "reference_time_constant")
_NC = len(DEPTH_COMMON)


@numba.njit(cache=True)
def _first_order(order, prev, dt, tau):
    """The depth order through the first-order reference filter of time constant tau [s]
    (none for tau <= 0); starts at the first order (prev nan)."""
    a = _clip(dt / (tau + 1e-300), 0.0, 1.0) if tau > 0 else 1.0
    return order if math.isnan(prev) else prev + a * (order - prev)


@numba.njit(cache=True)
def _depth_reference(p, s, order):
    """The depth order through the common parameters' reference filter (s[3]: the last one)."""
    return _first_order(order, s[3], p[3], p[9])


@numba.njit(cache=True)
def _depth_finish(p, s, ds, db, error, ref, out):
    """Limits, then the integral with anti-windup (frozen while a plane is at its limit).
    s = integral, last delta_s, last delta_b, filtered order."""
    dt = p[3]
    ds_l = _limit(ds, s[1], p[4], p[5], dt)
    db_l = _limit(db, s[2], p[6], p[7], dt)
    saturated = abs(ds_l) >= p[4] - 1e-12 or (p[6] > 0 and abs(db_l) >= p[6] - 1e-12)
    if not saturated:
        s[0] = _clip(s[0] + error * dt, -p[8], p[8])
    s[1] = ds_l
    s[2] = db_l
    s[3] = ref
    out[0] = ds_l
    out[1] = db_l


@numba.njit(cache=True)
def lqr_depth_step(par, b, state, meas, order, out):
    """LQR depth autopilot: common, then K (2x5) row-major and K_b (2)."""
    p = par[b]
    s = state[b]
    ref = _depth_reference(p, s, order)
    error = meas[0] - ref
    w = meas[1] + meas[4] * math.sin(meas[2])         # from z' = w cos(theta) - u sin(theta)
    x = (w, meas[3], error, meas[2] - p[2], s[0])
    bias = meas[5] if math.isfinite(meas[5]) else 0.0
    u = np.empty(2)
    for i in range(2):
        acc = 0.0
        for j in range(5):
            acc += p[_NC + 5 * i + j] * x[j]
        u[i] = -acc - p[_NC + 10 + i] * bias
    _depth_finish(p, s, p[0] + u[0], p[1] + u[1], error, ref, out)


@numba.njit(cache=True)
def successive_depth_step(par, b, state, meas, order, out):
    """Successive-loop depth autopilot: common, then K_z, K_i, K_theta, K_q, K_bz, K_bw, theta_max."""
    p = par[b]
    s = state[b]
    ref = _depth_reference(p, s, order)
    error = meas[0] - ref
    g = _NC
    theta_order = p[2] + _clip(p[g] * error + p[g + 1] * s[0], -p[g + 6], p[g + 6])
    ds = p[0] + p[g + 2] * (meas[2] - theta_order) + p[g + 3] * meas[3]
    w = meas[1] + meas[4] * math.sin(meas[2])
    db = p[1] + p[g + 4] * error + p[g + 5] * w
    _depth_finish(p, s, ds, db, error, ref, out)


# --- general linear controllers (from_lti) -----------------------------------------------------
@numba.njit(cache=True)
def _lti_offsets(p, o, nm, k):
    """(n, A, B, C, D, L): the order and where each matrix of the LTI block at offset o starts."""
    n = int(p[o])
    a = o + 1
    b = a + n * n
    c = b + n * nm
    d = c + k * n
    return n, a, b, c, d, d + k * nm


@numba.njit(cache=True)
def _lti_command(p, o, x, m, u):
    """u (k,) = C x + D m for the LTI block at offset o of p (module docstring)."""
    n, _, _, c, d, _ = _lti_offsets(p, o, m.shape[0], u.shape[0])
    nm = m.shape[0]
    for i in range(u.shape[0]):
        acc = 0.0
        for j in range(n):
            acc += p[c + n * i + j] * x[j]
        for j in range(nm):
            acc += p[d + nm * i + j] * m[j]
        u[i] = acc


@numba.njit(cache=True)
def _lti_advance(p, o, x, m, windup):
    """x <- A x + B m + L windup, in place (windup (k,) = limited - unlimited command)."""
    nm, k = m.shape[0], windup.shape[0]
    n, a, b, _, _, el = _lti_offsets(p, o, nm, k)
    new = np.empty(n)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += p[a + n * i + j] * x[j]
        for j in range(nm):
            acc += p[b + nm * i + j] * m[j]
        for j in range(k):
            acc += p[el + k * i + j] * windup[j]
        new[i] = acc
    for i in range(n):
        x[i] = new[i]


#: Head of the LTI depth autopilot's parameters (then the LTI block), and of its run-time state
#: (then the controller state x).
LTI_DEPTH_HEAD = ("trim_delta_s", "trim_delta_b", "trim_theta", "dt", "stern_max", "stern_rate", "bow_max",
                  "bow_rate", "reference_time_constant")
LTI_DEPTH_STATE = ("delta_s", "delta_b", "reference")
_LTI_DEPTH_O, _LTI_DEPTH_S = len(LTI_DEPTH_HEAD), len(LTI_DEPTH_STATE)


@numba.njit(cache=True)
def lti_depth_step(par, b, state, meas, order, out):
    """A linear depth autopilot (``LTI_DEPTH_HEAD``, then the LTI block) on the measurements
    m = (w, q, depth - filtered order, theta - trim theta); state (n, 3 + order)."""
    p = par[b]
    s = state[b]
    dt = p[3]
    ref = _first_order(order, s[2], dt, p[8])
    m = np.empty(4)
    m[0] = meas[1] + meas[4] * math.sin(meas[2])         # w, from z' = w cos(theta) - u sin(theta)
    m[1] = meas[3]
    m[2] = meas[0] - ref
    m[3] = meas[2] - p[2]
    u = np.empty(2)
    o = _LTI_DEPTH_O
    x = s[_LTI_DEPTH_S:]
    _lti_command(p, o, x, m, u)
    ds = _limit(p[0] + u[0], s[0], p[4], p[5], dt)
    db = _limit(p[1] + u[1], s[1], p[6], p[7], dt)
    windup = np.empty(2)
    windup[0] = (ds - p[0]) - u[0]
    windup[1] = (db - p[1]) - u[1]
    _lti_advance(p, o, x, m, windup)
    s[0] = ds
    s[1] = db
    s[2] = ref
    out[0] = ds
    out[1] = db


@numba.njit(cache=True)
def depth_step(kind, par, b, state, meas, order, out):
    """The depth-autopilot structure ``kind`` (NONE: out untouched)."""
    if kind == LQR_DEPTH:
        lqr_depth_step(par, b, state, meas, order, out)
    elif kind == SUCCESSIVE_DEPTH:
        successive_depth_step(par, b, state, meas, order, out)
    elif kind == LTI_DEPTH:
        lti_depth_step(par, b, state, meas, order, out)


# --- course autopilot -----------------------------------------------------------------------------
#: Parameters of the heading PID: k_p, k_d, k_i, trim delta_r, dt, rudder max, rudder rate,
#: integral limit, reference turn rate, rudder feedforward per reference yaw rate.
COURSE_PARAMS = 10


@numba.njit(cache=True)
def _heading_reference(order, prev, turn_rate, dt):
    """(reference heading, its rate): the reference turns toward the order at ``turn_rate``
    [rad/s] (at once for turn_rate <= 0); starts at the first order (prev nan)."""
    if math.isnan(prev) or turn_rate <= 0:
        return order, 0.0
    step = _clip(_wrap(order - prev), -turn_rate * dt, turn_rate * dt)
    return _wrap(prev + step), step / dt


@numba.njit(cache=True)
def heading_pid_step(par, b, state, psi, r, speed, order, out):
    """Heading PID with a turn-rate-limited reference; state (n, 3) = integral, last delta_r,
    reference heading."""
    p = par[b]
    s = state[b]
    dt = p[4]
    ref, ref_rate = _heading_reference(order, s[2], p[8], dt)
    e = _wrap(psi - ref)
    cmd = p[3] + p[9] * ref_rate - (p[0] * e + p[1] * (r - ref_rate) + p[2] * s[0])
    limited = _limit(cmd, s[1], p[5], p[6], dt)
    if abs(limited) < p[5] - 1e-12:
        s[0] = _clip(s[0] + e * dt, -p[7], p[7])
    s[1] = limited
    s[2] = ref
    out[0] = limited


#: Head of the LTI course autopilot's parameters (then the LTI block), and of its run-time state
#: (then the controller state x).
LTI_COURSE_HEAD = ("trim_delta_r", "dt", "rudder_max", "rudder_rate", "turn_rate", "rate_feedforward")
LTI_COURSE_STATE = ("delta_r", "reference")
_LTI_COURSE_O, _LTI_COURSE_S = len(LTI_COURSE_HEAD), len(LTI_COURSE_STATE)


@numba.njit(cache=True)
def lti_course_step(par, b, state, psi, r, speed, order, out):
    """A linear course autopilot (``LTI_COURSE_HEAD``, then the LTI block) on the measurements
    m = (r - reference rate, wrap(psi - reference)), plus the rudder feedforward of the
    reference's turn rate; state (n, 2 + order)."""
    p = par[b]
    s = state[b]
    dt = p[1]
    ref, ref_rate = _heading_reference(order, s[1], p[4], dt)
    m = np.empty(2)
    m[0] = r - ref_rate
    m[1] = _wrap(psi - ref)
    u = np.empty(1)
    o = _LTI_COURSE_O
    x = s[_LTI_COURSE_S:]
    _lti_command(p, o, x, m, u)
    u[0] += p[5] * ref_rate
    limited = _limit(p[0] + u[0], s[0], p[2], p[3], dt)
    windup = np.empty(1)
    windup[0] = (limited - p[0]) - u[0]
    _lti_advance(p, o, x, m, windup)
    s[0] = limited
    s[1] = ref
    out[0] = limited


@numba.njit(cache=True)
def course_step(kind, par, b, state, psi, r, speed, order, out):
    """The course-autopilot structure ``kind`` (NONE: out untouched)."""
    if kind == HEADING_PID:
        heading_pid_step(par, b, state, psi, r, speed, order, out)
    elif kind == LTI_COURSE:
        lti_course_step(par, b, state, psi, r, speed, order, out)
