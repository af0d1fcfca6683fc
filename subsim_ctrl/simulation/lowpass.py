"""The zero-phase low-pass filter of the depth-error metric, written out.

A second-order Butterworth low-pass (bilinear transform with pre-warping, as
``scipy.signal.butter(2, fc, fs=fs)`` designs it), run forward and backward over the series
with odd extension at both ends and steady-state initial conditions (as
``scipy.signal.filtfilt(b, a, x)`` does with its defaults: ``padtype='odd'``,
``padlen = 3 * max(len(a), len(b)) = 9``). Written here rather than taken from scipy.signal
because that module costs about half a second to import and a run needs nothing else from
it; and compiled, because a campaign filters every case. Tested against scipy's own to 1e-12.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Samples of odd extension at each end (scipy.signal.filtfilt's default for a biquad).
PADLEN = 9


def butterworth2(cutoff_hz: float, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """Numerator b (3,) and denominator a (3,) of the digital second-order Butterworth low-pass
    with cutoff ``cutoff_hz`` [Hz] at sampling rate ``fs`` [Hz] (0 < cutoff < fs / 2)."""
    if not (0.0 < cutoff_hz < 0.5 * fs):
        raise ValueError(f"low-pass cutoff {cutoff_hz} Hz must lie between 0 and half the sampling rate {fs} Hz")
    K = math.tan(math.pi * cutoff_hz / fs)            # pre-warped analogue cutoff, over 2 fs
    D = 1.0 + math.sqrt(2.0) * K + K * K
    b = np.array([K * K, 2.0 * K * K, K * K]) / D
    a = np.array([1.0, 2.0 * (K * K - 1.0) / D, (1.0 - math.sqrt(2.0) * K + K * K) / D])
    return b, a


@numba.njit(cache=True)
def _biquad(b, a, x, z0, z1, y):
    """Direct form II transposed over x (n,) from the state (z0, z1), into y (n,)."""
    for i in range(x.shape[0]):
        xi = x[i]
        yi = b[0] * xi + z0
        z0 = b[1] * xi - a[1] * yi + z1
        z1 = b[2] * xi - a[2] * yi
        y[i] = yi


@numba.njit(cache=True)
def filtfilt2(b, a, x):
    """Zero-phase biquad filtering of x (n,), n > PADLEN, as ``scipy.signal.filtfilt(b, a, x)``."""
    n = x.shape[0]
    m = n + 2 * PADLEN
    ext = np.empty(m)
    for i in range(PADLEN):
        ext[i] = 2.0 * x[0] - x[PADLEN - i]
        ext[PADLEN + n + i] = 2.0 * x[n - 1] - x[n - 2 - i]
    ext[PADLEN:PADLEN + n] = x
    # the steady state of a unit step (scipy.signal.lfilter_zi) for a biquad
    c0 = b[1] - a[1] * b[0]
    c1 = b[2] - a[2] * b[0]
    zi0 = (c0 + c1) / (1.0 + a[1] + a[2])
    zi1 = c1 - a[2] * zi0
    fwd = np.empty(m)
    _biquad(b, a, ext, zi0 * ext[0], zi1 * ext[0], fwd)
    rev = fwd[::-1].copy()
    back = np.empty(m)
    _biquad(b, a, rev, zi0 * rev[0], zi1 * rev[0], back)
    return back[::-1][PADLEN:PADLEN + n].copy()


def lowpass(x: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """x (n,) sampled every dt [s] through the zero-phase Butterworth low-pass at ``cutoff_hz``
    [Hz]; series of fewer than 16 samples come back unchanged (a copy)."""
    if len(x) < 16:
        return np.array(x, dtype=float)
    b, a = butterworth2(float(cutoff_hz), round(1.0 / dt, 9))
    return filtfilt2(b, a, np.ascontiguousarray(x, dtype=float))
