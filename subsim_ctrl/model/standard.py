"""The standard-equations model of one loading of one boat.

:func:`build_model` turns a :class:`~subsim_ctrl.boats.records.Boat` into a
:class:`StandardModel`: the dimensional coefficient vector and the total mass
matrix, built and LU-factored once. The model is a frozen parameter record
with a pure :meth:`StandardModel.rhs`; it holds no run-time state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..boats.records import KNOT, Boat
from ..boats.schema import COEFFICIENT_KEYS, L_POWER
from ..layout import INPUTS, N_FORCES, N_INPUTS, N_STATES, STATE_INDEX, STATES
from .mass_matrix import mass_matrix
from .rhs import PARAMETER_NAMES, rk4_step, standard_equations


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.flags.writeable = False
    return a


def dimensional_coefficients(boat: Boat) -> np.ndarray:
    """(rho/2) L^k times each primed coefficient, (n_coef,) in ``COEFFICIENT_KEYS`` order (SI)."""
    half_rho = 0.5 * boat.rho
    return np.array([half_rho * boat.L ** L_POWER[key] * boat.coefficients[key]
                     for key in COEFFICIENT_KEYS])


def parameter_vector(boat: Boat) -> np.ndarray:
    """Mass, hydrostatic and propulsion parameters in the kernel's ``PARAMETER_NAMES`` order."""
    ms = boat.mass
    r2 = 0.5 * boat.rho * boat.L ** 2
    ahead, back = boat.propulsion.ahead, boat.propulsion.backing
    values = {
        "m": ms.m, "W": ms.W, "B": ms.B, "x_G": ms.x_G, "y_G": ms.y_G, "z_G": ms.z_G,
        "x_B": ms.x_B, "y_B": ms.y_B, "z_B": ms.z_B, "I_x": ms.I_x, "I_y": ms.I_y,
        "I_z": ms.I_z, "I_xy": ms.I_xy, "I_yz": ms.I_yz, "I_zx": ms.I_zx,
        "a_ahead": r2 * ahead.a, "b_ahead": r2 * ahead.b, "c_ahead": r2 * ahead.c,
        "a_backing": r2 * back.a, "b_backing": r2 * back.b, "c_backing": r2 * back.c,
    }
    return np.array([values[name] for name in PARAMETER_NAMES])


def _flat(a: np.ndarray, shape: tuple, n: int, width: int) -> np.ndarray:
    """``a`` broadcast to ``shape + (width,)`` as a C-contiguous (n, width) array (no copy if possible)."""
    if a.shape[:-1] != shape:
        a = np.broadcast_to(a, shape + (width,))
    return np.ascontiguousarray(a.reshape(n, width))


def _as_batch(name: str, a, width: int) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 0 or a.shape[-1] != width:
        raise ValueError(f"{name} must have shape (..., {width}), got {a.shape}")
    return a


@dataclass(frozen=True, eq=False)
class StandardModel:
    """Six-degree-of-freedom standard equations for one boat loading.

    Attributes
    ----------
    boat : Boat
    coefficients : (n_coef,) ndarray
        Dimensional coefficients (read-only).
    parameters : (21,) ndarray
        Mass, hydrostatic and propulsion parameters (read-only).
    M : (6, 6) ndarray
        Total mass matrix (read-only).
    """

    boat: Boat
    coefficients: np.ndarray = field(repr=False)
    parameters: np.ndarray = field(repr=False)
    M: np.ndarray = field(repr=False)
    _lu: np.ndarray = field(repr=False)
    _piv: np.ndarray = field(repr=False)

    states = STATES
    inputs = INPUTS

    def rhs(self, t: float, x, u, forcing=None, out: np.ndarray | None = None) -> np.ndarray:
        """Time derivative of the state.

        Parameters
        ----------
        t : float
            Time [s] (the equations are autonomous; kept for the solver interface).
        x : array_like, shape (..., 12)
            State u v w [m/s], p q r [rad/s], x y z [m], phi theta psi [rad].
        u : array_like, shape (..., 4)
            Inputs delta_s delta_b delta_r [rad], u_c [m/s]. Broadcasts against x.
        forcing : array_like, shape (..., 6), optional
            External loads X Y Z [N], K M N [N m] in body axes (waves, ballast, ...).
        out : ndarray, shape (n, 12), optional
            Preallocated C-contiguous float64 buffer with n = prod(batch shape).

        Returns
        -------
        ndarray, shape (..., 12)
            dx/dt. Inputs are never written.
        """
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if x.shape == (N_STATES,) and u.shape == (N_INPUTS,) and (forcing is None or np.shape(forcing) == (N_FORCES,)):
            # One boat: the solvers' and the simulator's case, kept free of broadcasting overhead.
            out = np.empty((1, N_STATES)) if out is None else out
            f = _ZERO_FORCING_1 if forcing is None else np.ascontiguousarray(forcing, dtype=float).reshape(1, N_FORCES)
            standard_equations(np.ascontiguousarray(x).reshape(1, N_STATES),
                               np.ascontiguousarray(u).reshape(1, N_INPUTS), f,
                               self.coefficients, self.parameters, self._lu, self._piv, out)
            return out[0]
        x = _as_batch("x", x, N_STATES)
        u = _as_batch("u", u, N_INPUTS)
        f = _ZERO_FORCING if forcing is None else _as_batch("forcing", forcing, N_FORCES)
        shape = np.broadcast_shapes(x.shape[:-1], u.shape[:-1], f.shape[:-1])
        n = math.prod(shape)
        xb = _flat(x, shape, n, N_STATES)
        ub = _flat(u, shape, n, N_INPUTS)
        fb = _flat(f, shape, n, N_FORCES)
        if out is None:
            out = np.empty((n, N_STATES))
        standard_equations(xb, ub, fb, self.coefficients, self.parameters, self._lu, self._piv, out)
        return out.reshape(shape + (N_STATES,))

    def rk4_step(self, x: np.ndarray, u: np.ndarray, forcing: np.ndarray | None, dt: float,
                 out: np.ndarray, stages: np.ndarray | None = None) -> np.ndarray:
        """One RK4 step of dt [s] with u and forcing held, in one compiled call.

        x (..., 12), u and forcing broadcast against it; ``out`` (..., 12) is written.
        ``stages`` (5, n, 12), n the number of boats, is scratch for the four slopes and the
        intermediate state (made here if not given: a caller stepping many times keeps one).
        """
        x = np.asarray(x, dtype=float)
        shape = x.shape[:-1]
        n = math.prod(shape)
        f = _ZERO_FORCING if forcing is None else np.asarray(forcing, dtype=float)
        xb = _flat(x, shape, n, N_STATES)
        ub = _flat(np.asarray(u, dtype=float), shape, n, N_INPUTS)
        fb = _flat(f, shape, n, N_FORCES)
        o = out.reshape(n, N_STATES)
        if stages is None:
            stages = np.empty((5, n, N_STATES))
        elif stages.shape != (5, n, N_STATES) or stages.dtype != np.float64 or not stages.flags.c_contiguous:
            raise ValueError(f"stages must be a C-contiguous float64 array of shape (5, {n}, {N_STATES}), "
                             f"got {stages.dtype} {stages.shape}")
        rk4_step(xb, ub, fb, float(dt), self.coefficients, self.parameters, self._lu, self._piv, o, stages)
        return out

    def as_nlsys(self, name: str | None = None, forcing=None):
        """A python-control NonlinearIOSystem with named states, inputs and outputs.

        Outputs are the twelve states (same names). The update function is
        :meth:`rhs`, so python-control simulates exactly these equations; ``forcing(t, x)``
        (6,) [N, N m], e.g. ``WaveLoads.total``, adds an external load.
        """
        from ..linear.nlsys import model_nlsys

        return model_nlsys(self, name=name, forcing=forcing)

    def straight_state(self, speed: float, depth: float = 0.0, heading: float = 0.0) -> np.ndarray:
        """(12,) state of straight level running at ``speed`` [m/s], ``depth`` [m], ``heading`` [rad]."""
        x = np.zeros(N_STATES)
        x[STATE_INDEX["u"]] = speed
        x[STATE_INDEX["z"]] = depth
        x[STATE_INDEX["psi"]] = heading
        return x


_ZERO_FORCING = _read_only(np.zeros(N_FORCES))
_ZERO_FORCING_1 = _read_only(np.zeros((1, N_FORCES)))


def build_model(boat: Boat) -> StandardModel:
    """Build the standard-equations model of ``boat`` (mass matrix factored once)."""
    M = mass_matrix(boat)
    lu, piv = scipy.linalg.lu_factor(M)
    return StandardModel(boat=boat, coefficients=_read_only(dimensional_coefficients(boat)),
                         parameters=_read_only(parameter_vector(boat)), M=_read_only(M),
                         _lu=_read_only(lu), _piv=_read_only(piv.astype(np.int64)))


def knots(speed_kn: float) -> float:
    """Knots to m/s."""
    return speed_kn * KNOT
