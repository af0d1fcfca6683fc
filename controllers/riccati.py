"""Steady-state gains from scipy's discrete algebraic Riccati solver (no python-control).

* :func:`dlqr`: the discrete-time LQR gain, as ``control.dlqr`` computes it with scipy.
* :func:`kalman_gain`: the steady-state Kalman gain, the limit of the filter's covariance
  recursion (predict, update) for a time-invariant model.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg


def dlqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Gain K of u[k] = -K x[k] minimising sum x' Q x + u' R u for x[k+1] = A x[k] + B u[k].

    K = (B' S B + R)^-1 B' S A, S the stabilising solution of the DARE
    S = A' S A - A' S B (B' S B + R)^-1 B' S A + Q.

    Parameters
    ----------
    A : (n, n) array_like
    B : (n, m) array_like
    Q : (n, n) array_like
        State weight (units 1 / x^2).
    R : (m, m) array_like
        Input weight (units 1 / u^2).

    Returns
    -------
    (m, n) ndarray
    """
    A, B, Q, R = (np.array(M, ndmin=2, dtype=float) for M in (A, B, Q, R))
    S = scipy.linalg.solve_discrete_are(A, B, Q, R)
    return np.linalg.solve(B.T @ S @ B + R, B.T @ S @ A)


def kalman_gain(F: np.ndarray, H: np.ndarray, Q: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, P_prior): steady-state Kalman gain and prior (predicted) covariance.

    For x[k+1] = F x[k] + w, z[k] = H x[k] + v (cov w = Q, cov v = R) the prior covariance
    the recursion P <- F (P - P H' S^-1 H P) F' + Q converges to solves the DARE with
    (F', H') in place of (A, B); then K = P H' S^-1, S = H P H' + R (the gain filterpy's
    ``KalmanFilter.update`` applies once P has converged).

    Parameters
    ----------
    F : (n, n) array_like
        Transition matrix over one period.
    H : (p, n) array_like
        Measurement matrix.
    Q : (n, n) array_like
        Process-noise covariance over one period.
    R : (p, p) array_like
        Measurement-noise covariance.

    Returns
    -------
    K : (n, p) ndarray
    P_prior : (n, n) ndarray
    """
    F, H, Q, R = (np.array(M, ndmin=2, dtype=float) for M in (F, H, Q, R))
    P = scipy.linalg.solve_discrete_are(F.T, H.T, Q, R)
    S = H @ P @ H.T + R
    return np.linalg.solve(S, H @ P).T, P
