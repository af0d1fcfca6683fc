"""Discretisation of linear models at a sample period (numpy and scipy.linalg only).

* :func:`zoh`: zero-order hold, the inputs held over each period (the exact sampled model).
* :func:`van_loan`: the same transition matrix with the covariance of the process noise
  integrated over one period (Van Loan 1978), for Kalman filter design.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg


def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of x' = A x + B u with u held over each period ``dt`` [s].

    The exponential of the block matrix [[A, B], [0, 0]] dt is [[A_d, B_d], [0, I]]
    (as ``scipy.signal.cont2discrete(..., method='zoh')``, which python-control's
    ``c2d`` calls).

    Parameters
    ----------
    A : (n, n) array_like
    B : (n, m) array_like
    dt : float
        Sample period [s].
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    E = scipy.linalg.expm(dt * big)
    return E[:n, :n], E[:n, n:]


def van_loan(A: np.ndarray, G: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, Q_d): transition matrix and process-noise covariance over one period ``dt`` [s].

    For x' = A x + G w with w unit-intensity white noise, Q_d = int_0^dt e^(A s) G G' e^(A' s) ds.
    With M = [[-A, G G'], [0, A']] dt, e^M = [[., F^-1 Q_d], [0, F']]; so F is the transpose
    of the lower-right block and Q_d = F times the upper-right one (C. F. Van Loan, "Computing
    integrals involving the matrix exponential", IEEE Trans. Automatic Control 23(3), 1978;
    the same steps as filterpy's ``van_loan_discretization``).

    Parameters
    ----------
    A : (n, n) array_like
    G : (n, k) array_like
        Noise input matrix, the noise intensities folded in (units of x' per sqrt(Hz)).
    dt : float
        Sample period [s].
    """
    A = np.asarray(A, dtype=float)
    G = np.asarray(G, dtype=float)
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A.dot(dt)
    M[:n, n:] = G.dot(G.T).dot(dt)
    M[n:, n:] = A.T.dot(dt)
    E = scipy.linalg.expm(M)
    F = E[n:, n:].T
    return F, F.dot(E[:n, n:])
