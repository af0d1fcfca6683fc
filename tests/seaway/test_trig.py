"""The wave kernels' own sine-cosine and exponential against the library's."""

from __future__ import annotations

import math

import numba
import numpy as np

from subsim_ctrl.seaway.trig import exp, sincos


@numba.njit
def _sincos_all(x, s, c):
    for i in range(x.shape[0]):
        s[i], c[i] = sincos(x[i])


@numba.njit
def _exp_all(x, out):
    for i in range(x.shape[0]):
        out[i] = exp(x[i])


def test_sincos_matches_the_library_over_the_phases_a_seaway_reaches():
    x = np.concatenate([np.linspace(-10.0, 10.0, 20001), np.random.default_rng(0).uniform(-1e5, 1e5, 20000)])
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos_all(x, s, c)
    assert np.abs(s - np.sin(x)).max() < 3e-14          # the README's "within 2e-14 of the library"
    assert np.abs(c - np.cos(x)).max() < 3e-14
    assert np.median(np.abs(s - np.sin(x))) < 1e-15      # typically to rounding


def test_exp_is_relative_accurate_and_safe_at_any_input():
    x = np.linspace(-700.0, 709.0, 200001)
    out = np.empty_like(x)
    _exp_all(x, out)
    assert np.abs(out / np.exp(x) - 1.0).max() < 1e-14
    edge = np.array([-1e300, -800.0, 800.0, 1e300, math.inf, -math.inf, math.nan])
    out = np.empty_like(edge)
    _exp_all(edge, out)                  # a diverging state must not read outside the 2^n table
    assert list(out[:2]) == [0.0, 0.0] and list(out[2:5]) == [math.inf] * 3 and out[5] == 0.0
    assert math.isnan(out[6])
