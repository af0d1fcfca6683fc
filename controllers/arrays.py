"""Element-wise helpers that take floats (one boat, fast scalar arithmetic) or arrays (a batch).

The controllers' step functions are written once with these, so the same code steps one boat
in the closed-loop simulator and a stacked batch of boats in a campaign.
"""

from __future__ import annotations

import math

import numba
import numpy as np


#: Types that take the scalar path (a type lookup is far cheaper than isinstance chains).
_SCALAR_TYPES = frozenset({float, int, bool, np.float64, np.float32, np.int64, np.int32, np.bool_})


def clip(x, lo, hi):
    if type(x) in _SCALAR_TYPES and type(lo) in _SCALAR_TYPES and type(hi) in _SCALAR_TYPES:
        return min(max(x, lo), hi)
    return np.clip(x, lo, hi)


def select(condition, a, b):
    """a where condition else b."""
    if type(condition) in _SCALAR_TYPES and type(a) in _SCALAR_TYPES and type(b) in _SCALAR_TYPES:
        return a if condition else b
    return np.where(condition, a, b)


def isnan(x):
    return math.isnan(x) if type(x) in _SCALAR_TYPES else np.isnan(x)


def sin(x):
    return math.sin(x) if type(x) in _SCALAR_TYPES else np.sin(x)


def cos(x):
    return math.cos(x) if type(x) in _SCALAR_TYPES else np.cos(x)


def absolute(x):
    return abs(x) if type(x) in _SCALAR_TYPES else np.abs(x)


def stack(*values) -> np.ndarray:
    """(..., k) array of the values (broadcast)."""
    if all(type(v) in _SCALAR_TYPES for v in values):
        return np.array(values, dtype=float)
    return np.stack(np.broadcast_arrays(*values), axis=-1)


@numba.njit(cache=True)
def _row(A, x, i):
    s = 0.0
    for j in range(x.shape[0]):
        s += A[i, j] * x[j]
    return s


@numba.njit(cache=True)
def _matvec(A, x, out):
    """out[b] = A[b] x[b], or A x[b] when A is 2-D; sums in index order."""
    for b in range(x.shape[0]):
        Ab = A if A.ndim == 2 else A[b]
        for i in range(out.shape[1]):
            out[b, i] = _row(Ab, x[b], i)


@numba.njit(cache=True)
def _matvec_one(A, x):
    out = np.empty(A.shape[0])
    for i in range(A.shape[0]):
        out[i] = _row(A, x, i)
    return out


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x for one boat (A (m, n), x (n,)) or a stacked batch (A (b, m, n) or (m, n), x (b, n)).

    A plain loop in a fixed summation order: BLAS kernels pick their code path by the memory
    alignment of the data, so a case's last bits would otherwise depend on its place in a batch.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim == 1 and A.ndim == 2:
        return _matvec_one(A, x)
    if x.ndim == 1:
        x = np.broadcast_to(x, A.shape[:-2] + x.shape)
    out = np.empty(x.shape[:-1] + (A.shape[-2],))
    _matvec(A, np.ascontiguousarray(x), out)
    return out


def quadratic(y: np.ndarray, S: np.ndarray):
    """y' S y for one boat or a batch (same fixed order as :func:`matvec`)."""
    v = matvec(S, y)
    if y.ndim == 1:
        return float(y[0] * v[0] + sum(float(a * b) for a, b in zip(y[1:], v[1:])))
    out = y[..., 0] * v[..., 0]
    for j in range(1, y.shape[-1]):
        out = out + y[..., j] * v[..., j]
    return out


def read_only(a) -> np.ndarray:
    """A float copy of ``a`` that cannot be written (design matrices stored on frozen records)."""
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a
