"""Realised seaways: Hs recovery, non-repetition, seeds, attenuation, gauge error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from subsim_ctrl.seaway import Seaway

T3H = np.arange(0.0, 3 * 3600.0, 0.5)


@pytest.mark.parametrize("kind", ["bretschneider", "jonswap"])
def test_hs_recovered_over_three_hours(kind):
    sea = Seaway.from_spectrum(3.25, 9.7, kind=kind, gamma=3.3, seed=7)
    eta = sea.elevation(T3H, 100.0, -50.0)
    target = 4 * math.sqrt(0.5 * np.sum(sea.amplitude ** 2))   # the realisation's own m0
    assert 4 * eta.std() == pytest.approx(sea.Hs, rel=0.04)
    assert 4 * eta.std() == pytest.approx(target, rel=0.02)


def test_seed_recorded_and_deterministic():
    a = Seaway.from_sea_state(5, seed=3)
    b = Seaway.from_sea_state(5, seed=3)
    c = Seaway.from_sea_state(5, seed=4)
    assert a.seed == 3 and a.sea_state_number == 5
    np.testing.assert_array_equal(a.phase, b.phase)
    assert not np.array_equal(a.phase, c.phase)
    assert 200 <= a.n_components <= 500


def test_random_frequency_in_each_bin_so_the_record_does_not_repeat():
    sea = Seaway.from_sea_state(5, seed=1)
    dw = np.diff(sea.omega)
    assert dw.std() > 0.1 * dw.mean()                       # not a uniform grid
    nominal = (sea.omega[-1] - sea.omega[0]) / (sea.n_components - 1)
    period = 2 * math.pi / nominal                          # a uniform grid would repeat after this
    t = np.arange(0.0, 600.0, 1.0)
    e0 = sea.elevation(t, 0.0, 0.0)
    e1 = sea.elevation(t + period, 0.0, 0.0)
    assert np.corrcoef(e0, e1)[0, 1] < 0.5


def test_heading_convention():
    head = Seaway.regular(1.0, period=10.0, heading_deg=180.0, boat_heading_deg=90.0)
    assert math.degrees(head.direction[0]) == pytest.approx(270.0)   # boat heads east, waves go west
    # a crest travels in its direction: eta(x + c t) constant
    c = head.omega[0] / head.k[0]
    assert head.elevation(5.0, 0.0, -c * 5.0) == pytest.approx(head.elevation(0.0, 0.0, 0.0))


def test_cos2_spreading_statistics():
    sea = Seaway.from_spectrum(3.0, 9.0, seed=2, n_components=5000, spreading=True)
    mu = sea.direction - (sea.boat_heading + sea.heading)
    assert np.abs(mu).max() <= math.pi / 2
    assert np.mean(np.cos(mu)) == pytest.approx(8 / (3 * math.pi), abs=0.01)   # E[cos mu] under cos^2


def test_attenuation_law():
    sea = Seaway.regular(0.5, wavelength=120.0)
    t = np.linspace(0.0, 2 * math.pi / sea.omega[0], 400, endpoint=False)
    for d in (5.0, 15.0, 30.0):
        head = sea.pressure_head(t, 0.0, 0.0, d)
        assert head.max() == pytest.approx(0.5 * math.exp(-2 * math.pi / 120.0 * d), rel=1e-3)
    # seaway-model notes, section 2 table (derived): SS5 peak wave at 15 m -> 0.526
    assert Seaway.from_sea_state(5).attenuation_at_peak(15.0) == pytest.approx(0.526, abs=0.002)


def test_gauge_wave_error_rms_matches_the_spectral_integral():
    sea = Seaway.from_sea_state(5, seed=11)
    for d in (10.0, 20.0):
        head = sea.pressure_head(T3H, 0.0, 0.0, d)
        assert head.std() == pytest.approx(sea.expected_pressure_head_rms(d), rel=0.03)
    # and the realisation agrees with the notes' table (SS5, Bretschneider at Bales values,
    # seaway-model.md section 2.1, derived): 0.450 m at 10 m, 0.286 m at 20 m
    assert sea.expected_pressure_head_rms(10.0) == pytest.approx(0.450, rel=0.05)
    assert sea.expected_pressure_head_rms(20.0) == pytest.approx(0.286, rel=0.05)


def test_orbital_kinematics_of_a_regular_wave():
    sea = Seaway.regular(1.0, period=8.0, heading_deg=0.0)         # travelling north
    a, w, k = 1.0, sea.omega[0], sea.k[0]
    d = 10.0
    v = sea.velocity(0.0, 0.0, 0.0, d)                             # under a crest (theta = 0)
    assert v[0] == pytest.approx(a * w * math.exp(-k * d))         # forward with the wave
    assert v[2] == pytest.approx(0.0, abs=1e-12)
    acc = sea.acceleration(0.0, 0.0, 0.0, d)
    assert acc[2] == pytest.approx(a * w ** 2 * math.exp(-k * d))  # downward (z down) under a crest


def _max_autocorrelation(eta: np.ndarray, dt: float, lags_s: tuple[float, float]) -> float:
    e = eta - eta.mean()
    n = e.size
    f = np.fft.rfft(e, 2 * n)
    ac = np.fft.irfft(f * np.conj(f))[:n]
    ac /= ac[0]                                           # the usual (biased) sample estimate
    lag = np.arange(n) * dt
    sel = (lag >= lags_s[0]) & (lag <= lags_s[1])
    return float(np.abs(ac[sel]).max())


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_three_hour_record_does_not_quasi_repeat(seed):
    """Issue 14: max autocorrelation at lags of 10-60 min of a 3 h record <= 0.12."""
    sea = Seaway.from_sea_state(5, seed=seed, duration=3 * 3600.0)
    assert sea.n_components > 300
    t = np.arange(0.0, 3 * 3600.0, 1.0)
    assert _max_autocorrelation(sea.elevation(t, 0.0, 0.0), 1.0, (600.0, 3600.0)) <= 0.12


def test_without_duration_the_realisation_is_unchanged():
    a = Seaway.from_sea_state(5, seed=3)
    b = Seaway.from_sea_state(5, seed=3, duration=600.0)
    assert a.n_components == b.n_components == 300
    np.testing.assert_array_equal(a.omega, b.omega)
    np.testing.assert_array_equal(a.phase, b.phase)


@pytest.mark.parametrize("n_components", [5, 16, 37, 300])     # tail only; one lane block; 2 and a tail; 18 and 12
def test_compiled_sums_equal_the_airy_sums_written_in_numpy(n_components):
    """Elevation, pressure head and orbital velocity from the compiled lane sums against the
    module docstring's formulas summed by numpy, over short-crested components, at the surface
    and at depth, at many times and points."""
    sea = Seaway.from_spectrum(3.25, 9.7, n_components=n_components, spreading=True, seed=5)
    rng = np.random.default_rng(2)
    t, x, y = rng.uniform(0, 600, 40), rng.uniform(-300, 300, 40), rng.uniform(-300, 300, 40)
    d = rng.uniform(0, 40, 40)
    theta = (sea.k * (np.outer(x, np.cos(sea.direction)) + np.outer(y, np.sin(sea.direction)))
             - np.outer(t, sea.omega) + sea.phase)
    decay = np.exp(-np.outer(d, sea.k))
    a, aw = sea.amplitude, sea.amplitude * sea.omega
    scale = a.sum()
    np.testing.assert_allclose(sea.elevation(t, x, y), np.cos(theta) @ a, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(sea.pressure_head(t, x, y, d), (decay * np.cos(theta)) @ a, rtol=0,
                               atol=1e-12 * scale)
    one_by_one = [sea.pressure_head(t[j], x[j], y[j], d[j]) for j in (0, 17, 39)]   # the sensor's call
    np.testing.assert_array_equal(one_by_one, sea.pressure_head(t, x, y, d)[[0, 17, 39]])  # same sums, same bits
    down = sea.velocity(t, x, y, d)[:, 2]                         # down positive: minus the upward sin sum
    np.testing.assert_allclose(down, -(decay * np.sin(theta)) @ aw, rtol=0, atol=1e-12 * aw.sum())
    assert np.ptp(down) > 0.1 * aw.sum() / math.sqrt(n_components)    # a real signal, not zeros
    calm = Seaway.calm()                                          # no components at all
    assert not np.any(calm.elevation(t, x, y)) and not np.any(calm.velocity(t, x, y, d))
