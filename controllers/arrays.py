"""Element-wise helpers that take floats (one boat, fast scalar arithmetic) or arrays (a batch).

The controllers' step functions are written once with these, so the same code steps one boat
in the closed-loop simulator and a stacked batch of boats in a campaign.
"""

from __future__ import annotations

import math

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


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x for one boat (A (m, n), x (n,)) or a stacked batch (A (b, m, n) or (m, n), x (b, n))."""
    if x.ndim == 1 and A.ndim == 2:
        return A @ x
    return (A @ x[..., None])[..., 0]


def quadratic(y: np.ndarray, S: np.ndarray):
    """y' S y for one boat or a batch."""
    if y.ndim == 1 and S.ndim == 2:
        return float(y @ S @ y)
    return (y[..., None, :] @ S @ y[..., :, None])[..., 0, 0]
