"""Integrators over the batch axis: fixed-step RK4 and a solve_ivp reference path.

Both call the same pure right-hand side (:meth:`StandardModel.rhs`). The RK4
stepper works on preallocated buffers; the trajectory array is allocated once
for the whole run. A state that goes non-finite stops the run with a
:class:`~subsim_ctrl.errors.SimulationError` that names the time, the batch
member and the first non-finite signal, and carries the trajectory so far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.integrate

from .errors import SimulationError
from .layout import INPUTS, N_FORCES, N_INPUTS, N_STATES, STATES
from .model.rhs import midpoint_pose

#: u(t, x) -> (..., 4) inputs, or a constant array (..., 4).
InputSource = Callable[[float, np.ndarray], np.ndarray] | np.ndarray
#: f(t, x) -> (..., 6) external loads, or None.
ForcingSource = Callable[[float, np.ndarray], np.ndarray] | None


@dataclass(frozen=True)
class Trajectory:
    """A simulated run: time, states and inputs, labelled.

    Attributes
    ----------
    t : (n,) ndarray [s]
    x : (n, ..., 12) ndarray, states in ``STATES`` order (SI)
    u : (n, ..., 4) ndarray, inputs applied over [t_k, t_k+1) (the last row repeats)
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    states: tuple[str, ...] = STATES
    inputs: tuple[str, ...] = INPUTS

    def state(self, name: str) -> np.ndarray:
        """Time history of one state by name, shape (n, ...)."""
        return self.x[..., self.states.index(name)]

    def input(self, name: str) -> np.ndarray:
        """Time history of one input by name, shape (n, ...)."""
        return self.u[..., self.inputs.index(name)]


def _input_function(inputs: InputSource) -> Callable[[float, np.ndarray], np.ndarray]:
    if callable(inputs):
        return inputs
    arr = np.asarray(inputs, dtype=float)
    if arr.shape[-1] != N_INPUTS:
        raise ValueError(f"inputs must have shape (..., {N_INPUTS}), got {arr.shape}")
    return lambda t, x: arr


def first_non_finite(x: np.ndarray, names=STATES) -> tuple[int, str] | None:
    """(batch index, signal name) of the first non-finite entry of x (..., k), or None."""
    bad = ~np.isfinite(x)
    if not bad.any():
        return None
    flat = bad.reshape(-1, bad.shape[-1])
    i = int(np.argmax(flat.any(axis=1)))
    j = int(np.argmax(flat[i]))
    return i, names[j]


def _raise_non_finite(t: float, x_prev: np.ndarray, where: tuple[int, str], partial) -> None:
    i, name = where
    last = x_prev.reshape(-1, N_STATES)[i]
    state = {s: float(v) for s, v in zip(STATES, last)}
    raise SimulationError(
        f"simulation went non-finite after t = {t:.3f} s: state {name!r} of batch member {i} "
        f"(last finite state: " + ", ".join(f"{k}={v:.4g}" for k, v in state.items()) + ")",
        time=t, signal=name, batch_index=i, state=state, partial=partial)


class RK4:
    """Classic fourth-order Runge-Kutta steps of a model over a batch.

    The four stages run in one compiled call of the model's ``rk4_step`` (the same kernel as
    its right-hand side), with scratch for the stages kept here: a step allocates nothing but
    its result (none when ``out`` is given).

    Parameters
    ----------
    model : StandardModel
    batch_shape : tuple
        Shape of the batch axes (``()`` for one boat).
    """

    def __init__(self, model, batch_shape: tuple = ()):
        self.model = model
        self.batch_shape = tuple(batch_shape)
        self._stages = np.empty((5, math.prod(self.batch_shape), N_STATES))

    def step(self, t: float, x: np.ndarray, u: np.ndarray, dt: float,
             forcing: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """Advance x (..., 12) by dt [s] with inputs u (..., 4) and forcing (..., 6) held.

        Returns the new state (written into ``out`` if given). ``x`` is not modified.
        """
        out = np.empty(self.batch_shape + (N_STATES,)) if out is None else out
        return self.model.rk4_step(x, u, forcing, dt, out, self._stages)


def simulate_rk4(model, x0, t_end: float, dt: float, inputs: InputSource,
                 forcing: ForcingSource = None) -> Trajectory:
    """Integrate with fixed-step RK4; inputs and forcing held over each step.

    Parameters
    ----------
    model : StandardModel
    x0 : array_like (..., 12)
        Initial state; its leading axes are the batch.
    t_end, dt : float
        Duration and step [s].
    inputs : array (..., 4) or callable u(t, x) -> (..., 4)
        Evaluated at the start of each step (zero-order hold).
    forcing : callable f(t, x) -> (..., 6), optional
        Held over each step, sampled at its midpoint: t + dt/2 and the pose predicted there
        (:func:`~subsim_ctrl.model.rhs.midpoint_pose`), which keeps the hold second order.

    Returns
    -------
    Trajectory
        With n = round(t_end / dt) + 1 samples.

    Raises
    ------
    SimulationError
        If the state goes non-finite; ``partial`` holds the trajectory so far.
    """
    x0 = np.asarray(x0, dtype=float)
    if x0.shape[-1] != N_STATES:
        raise ValueError(f"x0 must have shape (..., {N_STATES}), got {x0.shape}")
    if not (dt > 0 and t_end >= 0):
        raise ValueError(f"need dt > 0 and t_end >= 0, got dt={dt}, t_end={t_end}")
    u_of = _input_function(inputs)
    n = int(round(t_end / dt))
    batch = x0.shape[:-1]
    t = np.arange(n + 1) * dt
    X = np.empty((n + 1,) + batch + (N_STATES,))
    U = np.empty((n + 1,) + batch + (N_INPUTS,))
    X[0] = x0
    stepper = RK4(model, batch)
    x_mid = np.empty((math.prod(batch), N_STATES))
    for k in range(n):
        U[k] = u_of(t[k], X[k])
        f = None
        if forcing is not None:               # sampled at the step's midpoint: time and pose
            prev = X[k - 1] if k > 0 else X[k]
            midpoint_pose(X[k].reshape(-1, N_STATES), np.ascontiguousarray(prev).reshape(-1, N_STATES), dt, x_mid)
            f = np.broadcast_to(forcing(t[k] + 0.5 * dt, x_mid.reshape(batch + (N_STATES,))),
                                batch + (N_FORCES,))
        stepper.step(t[k], X[k], U[k], dt, f, out=X[k + 1])
        where = first_non_finite(X[k + 1])
        if where is not None:
            _raise_non_finite(t[k], X[k], where, Trajectory(t[:k + 1], X[:k + 1], U[:k + 1]))
    U[n] = U[n - 1] if n > 0 else u_of(t[0], X[0])
    return Trajectory(t, X, U)


def simulate_reference(model, x0, t_eval, inputs: InputSource, forcing: ForcingSource = None,
                       rtol: float = 1e-9, atol: float = 1e-9, method: str = "DOP853") -> Trajectory:
    """Reference-accuracy integration of one boat with scipy's solve_ivp (adaptive steps).

    Inputs are evaluated continuously as u(t, x) (no hold), so compare with RK4 on
    inputs that are constant between the RK4 sample times.

    Parameters
    ----------
    x0 : (12,) initial state.
    t_eval : (n,) output times [s], starting at the initial time.
    """
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (N_STATES,):
        raise ValueError(f"simulate_reference integrates one boat: x0 must be ({N_STATES},), got {x0.shape}")
    t_eval = np.asarray(t_eval, dtype=float)
    u_of = _input_function(inputs)

    def fun(t, x):
        f = None if forcing is None else forcing(t, x)
        return model.rhs(t, x, u_of(t, x), f)

    sol = scipy.integrate.solve_ivp(fun, (t_eval[0], t_eval[-1]), x0, method=method,
                                    t_eval=t_eval, rtol=rtol, atol=atol)
    X = sol.y.T
    U = np.array([u_of(tk, xk) for tk, xk in zip(sol.t, X)]).reshape(len(sol.t), N_INPUTS)
    if not sol.success:
        where = first_non_finite(X) or (0, "")
        raise SimulationError(f"solve_ivp failed at t = {sol.t[-1]:.3f} s: {sol.message}",
                              time=float(sol.t[-1]), signal=where[1],
                              partial=Trajectory(sol.t, X, U))
    return Trajectory(sol.t, X, U)
