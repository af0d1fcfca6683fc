"""A small nonlinear least-squares solver (numpy only), for trim.

:func:`least_squares` minimises 0.5 ||f(x)||^2 by Levenberg-Marquardt in the trust-region form
of Moré (1978), as MINPACK's ``lmder`` (scipy's ``least_squares(method='lm')``): a
forward-difference Jacobian, variables scaled by its column norms, and the damping chosen so
that the scaled step fills the trust region. Each Jacobian is factored once by SVD, so the
damping search costs no further factorisations and a rank-deficient or under-determined
problem (fewer equations than unknowns) takes the minimum-norm Gauss-Newton step (in the
scaled variables).

Moré, J. J. (1978). The Levenberg-Marquardt algorithm: implementation and theory.
Numerical Analysis, Lecture Notes in Mathematics 630, 105-116.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

EPS = np.finfo(float).eps
TINY = np.finfo(float).tiny


@dataclass(frozen=True)
class LeastSquaresResult:
    """Where the solver stopped.

    Attributes
    ----------
    x : (n,) ndarray
        The last accepted point.
    fun : (m,) ndarray
        f(x) there.
    nfev : int
        Evaluations of f at trial points (the Jacobian's n per iteration not counted).
    """

    x: np.ndarray
    fun: np.ndarray
    nfev: int


def forward_jacobian(fun: Callable[[np.ndarray], np.ndarray], x: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(m, n) forward-difference Jacobian of ``fun`` at ``x`` (n,), given f = fun(x) (m,).

    Steps of sqrt(eps) max(|x_j|, 1), away from zero.
    """
    J = np.empty((f.size, x.size))
    for j in range(x.size):
        xh = x.copy()
        xh[j] += np.sqrt(EPS) * max(abs(x[j]), 1.0) * (1.0 if x[j] >= 0 else -1.0)
        J[:, j] = (fun(xh) - f) / (xh[j] - x[j])
    return J


def least_squares(fun: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, xtol: float = 1e-15,
                  ftol: float = 1e-15, gtol: float = 1e-15, max_nfev: int = 2000) -> LeastSquaresResult:
    """Minimise 0.5 ||fun(x)||^2 from ``x0`` by Levenberg-Marquardt.

    Parameters
    ----------
    fun : callable
        (n,) ndarray -> (m,) ndarray; any m >= 1.
    x0 : (n,) array_like
        Start.
    xtol : float
        Stop when the trust region is below xtol times the scaled norm of x.
    ftol : float
        Stop when the actual and predicted relative reductions of ||f||^2 are both below it.
    gtol : float
        Stop when the cosine between f and every column of the Jacobian is below it.
    max_nfev : int
        Budget of evaluations at trial points.

    Returns
    -------
    LeastSquaresResult
        The last accepted point; the caller judges the residual.
    """
    x = np.array(x0, dtype=float)
    f = np.asarray(fun(x), dtype=float)
    nfev = 1
    if x.size == 0:                                    # nothing to solve for: f is what it is
        return LeastSquaresResult(x, f, nfev)
    fnorm = _norm(f)
    scale, radius, damping, first = None, 0.0, 0.0, True
    while np.isfinite(fnorm) and fnorm > 0:
        J = forward_jacobian(fun, x, f)
        if not np.all(np.isfinite(J)):
            break
        columns = np.linalg.norm(J, axis=0)
        if scale is None:
            scale = np.where(columns > 0, columns, 1.0)
            radius = 100.0 * _norm(scale * x) or 100.0
        with np.errstate(divide="ignore", invalid="ignore"):
            cosines = np.where(columns > 0, np.abs(J.T @ f) / (fnorm * columns), 0.0)
        if cosines.max() <= max(gtol, EPS):
            break
        scale = np.maximum(scale, columns)
        U, s, Vt = np.linalg.svd(J / scale, full_matrices=False)
        c = U.T @ f
        keep = s > EPS * max(J.shape) * s[0] if s[0] > 0 else np.zeros(s.size, bool)
        while True:
            damping, q = _damped_step(s[keep], c[keep], Vt[keep], radius, damping)
            step = q / scale
            step_norm = _norm(q)
            if first:
                radius = min(radius, step_norm)
            f_new = np.asarray(fun(x + step), dtype=float)
            nfev += 1
            fnorm_new = _norm(f_new)
            actual = 1 - (fnorm_new / fnorm) ** 2 if 0.1 * fnorm_new < fnorm else -1.0
            model_part = (_norm(J @ step) / fnorm) ** 2
            damping_part = damping * (step_norm / fnorm) ** 2
            predicted = model_part + 2 * damping_part
            slope = -(model_part + damping_part)
            ratio = actual / predicted if predicted else 0.0
            if ratio <= 0.25:
                shrink = 0.5 if actual >= 0 else 0.5 * slope / (slope + 0.5 * actual)
                if 0.1 * fnorm_new >= fnorm or shrink < 0.1:
                    shrink = 0.1
                radius = shrink * min(radius, step_norm / 0.1)
                damping /= shrink
            elif damping == 0 or ratio >= 0.75:
                radius = step_norm / 0.5
                damping *= 0.5
            if ratio >= 1e-4:
                x, f, fnorm, first = x + step, f_new, fnorm_new, False
            x_norm = _norm(scale * x)
            if (abs(actual) <= max(ftol, EPS) and predicted <= max(ftol, EPS) and ratio <= 2
                    or radius <= max(xtol, EPS) * x_norm or nfev >= max_nfev):
                return LeastSquaresResult(x, f, nfev)
            if ratio >= 1e-4:
                break
    return LeastSquaresResult(x, f, nfev)


def _damped_step(s: np.ndarray, c: np.ndarray, Vt: np.ndarray, radius: float,
                 damping: float) -> tuple[float, np.ndarray]:
    """(lambda, q): the Levenberg-Marquardt step q = -V diag(s / (s^2 + lambda)) c in scaled
    variables, with lambda >= 0 chosen (from ``damping``, Moré's iteration) so that ||q|| is
    within 10 % of ``radius``, or lambda = 0 if the Gauss-Newton step is inside it.

    s : (k,) nonzero singular values; c : (k,) U' f; Vt : (k, n) right singular vectors.
    """
    def norms(lam):
        w = s * c / (s ** 2 + lam)
        return _norm(w), np.sum((s * c) ** 2 / (s ** 2 + lam) ** 3)

    q_norm, curvature = norms(0.0)
    excess = q_norm - radius
    if excess <= 0.1 * radius:
        return 0.0, -Vt.T @ (c / s)
    full_rank = s.size == Vt.shape[1]
    lower = excess / radius * q_norm ** 2 / curvature if full_rank else 0.0
    gradient = _norm(s * c)
    upper = gradient / radius if gradient else TINY / min(radius, 0.1)
    lam = min(max(damping, lower), upper) or gradient / q_norm
    for iteration in range(1, 11):
        if lam == 0:
            lam = max(TINY, 0.001 * upper)
        previous = excess
        q_norm, curvature = norms(lam)
        excess = q_norm - radius
        if abs(excess) <= 0.1 * radius or (lower == 0 and excess <= previous < 0) or iteration == 10:
            break
        correction = excess / radius * q_norm ** 2 / curvature
        if excess > 0:
            lower = max(lower, lam)
        else:
            upper = min(upper, lam)
        lam = max(lower, lam + correction)
    return lam, -Vt.T @ (s * c / (s ** 2 + lam))


def _norm(v: np.ndarray) -> float:
    """Euclidean norm of (k,) ``v``; inf if it overflows or is not finite. Unscaled (MINPACK's
    enorm scales against under- and overflow): fine for residuals between 1e-150 and 1e150."""
    with np.errstate(over="ignore", invalid="ignore"):
        norm = float(np.sqrt(v @ v))
    return norm if np.isfinite(norm) else np.inf
