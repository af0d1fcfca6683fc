"""The metric's written-out zero-phase Butterworth low-pass against scipy.signal's own."""

import numpy as np
import pytest
import scipy.signal

from subsim_ctrl.simulation.lowpass import butterworth2, filtfilt2, lowpass


@pytest.mark.parametrize("cutoff, fs", [(0.02, 5.0), (0.02, 10.0), (0.5, 2.0), (1.0, 20.0)])
def test_butterworth_matches_scipy(cutoff, fs):
    b, a = butterworth2(cutoff, fs)
    b_ref, a_ref = scipy.signal.butter(2, cutoff, fs=fs)
    np.testing.assert_allclose(b, b_ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(a, a_ref, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("n", [16, 17, 300, 3001])
def test_filtfilt_matches_scipy(n):
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.normal(size=n)) + 3.0 * np.sin(np.arange(n) * 0.3)
    b, a = butterworth2(0.02, 5.0)
    ref = scipy.signal.filtfilt(*scipy.signal.butter(2, 0.02, fs=5.0), x)
    np.testing.assert_allclose(filtfilt2(b, a, x), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_lowpass_removes_wave_band_and_keeps_slow_error():
    dt = 0.2
    t = np.arange(0, 600, dt)
    slow = 0.5 * np.sin(2 * np.pi * t / 200.0)
    wave = 1.0 * np.sin(2 * np.pi * t / 8.0)
    out = lowpass(slow + wave, dt, 0.02)
    keep = slice(500, -500)
    assert np.abs(out[keep] - slow[keep]).max() < 0.02


def test_short_series_unchanged_and_bad_cutoff_named():
    x = np.arange(10.0)
    np.testing.assert_array_equal(lowpass(x, 0.2, 0.02), x)
    with pytest.raises(ValueError, match="cutoff 3.0 Hz"):
        butterworth2(3.0, 5.0)
