"""Is the linear model valid? Compare linear and nonlinear step responses.

For plane or rudder steps of growing size, the nonlinear model (RK4 on the
same right-hand side) and the linear model (exact zero-order-hold
discretisation) start at the trim point; the error of the linear prediction,
relative to the size of the response, should be small for small steps and
grow with the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..integrators import simulate_rk4
from ..layout import INPUT_INDEX
from ..model.outputs import OUTPUTS, outputs
from .discrete import zoh


@dataclass(frozen=True)
class ValidityResult:
    """One step size: relative error of the linear prediction per output."""

    input_name: str
    amplitude: float                 # rad (or m/s for u_c)
    relative_error: dict             # output name -> max|y_nl - y_lin| / max|y_lin - y_0|
    peak_response: dict              # output name -> max|y_lin - y_0|

    @property
    def worst(self) -> float:
        return max(self.relative_error.values())


def linear_step_response(lin, input_name: str, amplitude: float, t: np.ndarray) -> np.ndarray:
    """Deviation outputs (n, 16) of the linear model for a step held from t = 0 (ZOH exact)."""
    A, B, C, D = (np.asarray(m) for m in (lin.A, lin.B, lin.C, lin.D))
    Ad, Bd = zoh(A, B, t[1] - t[0])
    n, m = A.shape[0], B.shape[1]
    du = np.zeros(m)
    du[lin.inputs.index(input_name)] = amplitude
    x = np.zeros(n)
    Y = np.empty((len(t), C.shape[0]))
    for k in range(len(t)):
        Y[k] = C @ x + D @ du
        x = Ad @ x + Bd @ du
    return Y


def check_linear_validity(model, lin, input_name: str = "delta_s",
                          amplitudes=(math.radians(0.25), math.radians(1.0), math.radians(4.0)),
                          duration: float = 30.0, dt: float = 0.05,
                          compare=("depth", "pitch", "heading")) -> list[ValidityResult]:
    """Linear against nonlinear step responses from the trim point of ``lin``.

    Parameters
    ----------
    model : StandardModel
    lin : LinearModel (full, as returned by ``linearize``)
    input_name : str
        'delta_s', 'delta_b', 'delta_r' or 'u_c'.
    amplitudes : sequence of float
        Step sizes [rad, or m/s for u_c].
    compare : outputs to compare (those whose linear response is negligible are skipped).

    Returns
    -------
    list of ValidityResult, one per amplitude.
    """
    tp = lin.trim
    t = np.arange(int(round(duration / dt)) + 1) * dt
    gauge = model.boat.geometry.depth_gauge.as_array()
    y0 = outputs(tp.x, gauge)
    ramp = np.zeros(len(OUTPUTS))
    ramp[OUTPUTS.index("heading")] = tp.turn_rate
    ramp[OUTPUTS.index("psi")] = tp.turn_rate
    results = []
    for a in amplitudes:
        u = tp.u.copy()
        u[INPUT_INDEX[input_name]] += a
        traj = simulate_rk4(model, tp.x, duration, dt, u)
        y_nl = outputs(traj.x, gauge) - y0 - np.outer(t, ramp)
        y_lin = linear_step_response(lin, input_name, a, t)
        errors, peaks = {}, {}
        for name in compare:
            j = OUTPUTS.index(name)
            peak = float(np.abs(y_lin[:, j]).max())
            if peak < 1e-9 * max(1.0, abs(a)):
                continue
            peaks[name] = peak
            errors[name] = float(np.abs(y_nl[:, j] - y_lin[:, j]).max() / peak)
        results.append(ValidityResult(input_name=input_name, amplitude=a, relative_error=errors,
                                      peak_response=peaks))
    return results
