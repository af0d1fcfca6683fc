"""Sea states and spectra: the tables, moments and period conventions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from subsim_ctrl.errors import ScenarioError
from subsim_ctrl.seaway import spectra
from subsim_ctrl.seaway.seastates import sea_state

W = np.linspace(0.05, 12.0, 60000)


def test_bales_table_rows():
    """Bales (1983) open-ocean table, North Atlantic: mean Hs and most probable Tp."""
    expected = {2: (0.3, 7.5), 3: (0.88, 7.5), 4: (1.88, 8.8), 5: (3.25, 9.7), 6: (5.0, 12.4),
                7: (7.5, 15.0), 8: (11.5, 16.4)}
    for n, (Hs, Tp) in expected.items():
        row = sea_state(n)
        assert (row.Hs, row.Tp) == (Hs, Tp)
    assert sea_state(6, "north_pacific").Tp == 13.8
    with pytest.raises(ScenarioError, match="sea state must be 1 to 8"):
        sea_state(11)


@pytest.mark.parametrize("kind", ["bretschneider", "ittc", "jonswap", "pierson_moskowitz"])
def test_m0_gives_the_significant_height(kind):
    S = spectra.spectrum(kind, W, 3.25, 9.7, gamma=3.3)
    tol = 0.03 if kind == "jonswap" else 0.005       # DNV's JONSWAP normalisation is approximate
    assert spectra.significant_height(W, S) == pytest.approx(3.25, rel=tol)


def test_bretschneider_peak_and_period_ratios():
    S = spectra.bretschneider(W, 3.25, 9.7)
    assert 2 * math.pi / W[np.argmax(S)] == pytest.approx(9.7, rel=1e-3)
    # PM / Bretschneider shape: Tz = 0.710 Tp, T1 = 0.772 Tp (Fossen 2021 eq. 10.61)
    assert spectra.zero_crossing_period(W, S) / 9.7 == pytest.approx(0.710, abs=0.004)
    assert spectra.mean_period(W, S) / 9.7 == pytest.approx(0.772, abs=0.003)


@pytest.mark.parametrize("period, check", [("modal", "peak"), ("zero_crossing", "tz"), ("mean", "t1")])
def test_ittc_period_conventions(period, check):
    S = spectra.ittc(W, 3.0, 8.0, period)
    if check == "peak":
        value = 2 * math.pi / W[np.argmax(S)]
    elif check == "tz":
        value = spectra.zero_crossing_period(W, S)
    else:
        value = spectra.mean_period(W, S)
    assert value == pytest.approx(8.0, rel=0.01)


def test_pierson_moskowitz_fully_developed_height():
    V = 15.0
    S = spectra.pierson_moskowitz(W, V)
    assert spectra.significant_height(W, S) == pytest.approx(0.21 * V ** 2 / 9.81, rel=0.01)


def test_jonswap_is_peakier_than_bretschneider():
    b = spectra.bretschneider(W, 3.0, 9.0)
    j = spectra.jonswap(W, 3.0, 9.0, 3.3)
    assert j.max() > 1.5 * b.max()
    assert spectra.jonswap_gamma_dnv(3.0, 5.0) == 5.0
    assert spectra.jonswap_gamma_dnv(1.0, 6.0) == 1.0


def test_unknown_spectrum_is_named():
    with pytest.raises(ScenarioError, match="spectrum kind must be one of"):
        spectra.spectrum("nope", W, 1.0, 8.0)
