"""The Kalman design hands out a configured filterpy KalmanFilter; speed mismatches warn."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from controllers import kalman_depth as kd
from subsim_ctrl.errors import WorkbenchWarning
from subsim_ctrl.signals import DepthSensors, PlaneCommand

KN = 1852 / 3600


@pytest.fixture(scope="module")
def design(lin_pd):
    return kd.design(lin_pd.vertical(), sea_state=5, dt=0.1)     # covariance propagated every step


def test_filterpy_filter_is_configured_and_fresh(design):
    f = design.filterpy()
    assert isinstance(f, KalmanFilter)
    assert (f.dim_x, f.dim_z, f.dim_u) == (len(kd.STATES), len(kd.MEASUREMENTS), 2)
    for name in ("F", "B", "H", "Q", "R"):
        np.testing.assert_array_equal(getattr(f, name), getattr(design, name))
    np.testing.assert_array_equal(f.P, design.P0)
    np.testing.assert_array_equal(f.x, np.zeros((len(kd.STATES), 1)))
    f.F[0, 0] += 1.0                                   # a user's edit stays in their copy
    assert design.F[0, 0] != f.F[0, 0]
    assert design.filterpy() is not f


def test_filterpy_predict_update_matches_the_design_step(design):
    """Same readings and orders through step() and through filterpy's predict/update."""
    assert not design.steady_state
    rng = np.random.default_rng(7)
    f = design.filterpy()
    state = design.initial_state()
    for k in range(200):
        sensors = DepthSensors(design.trim_gauge + 0.3 * math.sin(0.78 * 0.1 * k) + rng.normal(0, 0.05),
                               design.trim_theta + rng.normal(0, 2e-3), rng.normal(0, 1e-3), design.speed)
        command = PlaneCommand(design.trim_delta_s + 0.01 * math.sin(0.01 * k), design.trim_delta_b - 0.005)
        state, estimate = design.step(state, sensors, command)
        f.predict(u=design.input_column(command))
        f.update(design.measurement_column(sensors))
        np.testing.assert_allclose(f.x[:, 0], state.x, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(f.P, state.P, rtol=1e-10, atol=1e-15)
    assert estimate.depth == pytest.approx(design.trim_depth + f.x[kd.STATES.index("z"), 0], abs=1e-10)
    assert np.trace(state.P) < np.trace(design.P0)     # the covariance did propagate


@pytest.mark.parametrize("sea_state, dt", [(5, 0.1), (3, 0.1), (6, 0.5)])
def test_steady_state_gain_is_the_limit_of_the_filterpy_recursion(lin_pd, sea_state, dt):
    """The DARE gain the steady-state filter steps with is where filterpy's own predict/update
    recursion converges (5,000 steps; measured agreement 1.0e-10 of the largest gain at SS5,
    the gain's pitch column being the sensitive one, and 2e-13 on the prior covariance)."""
    steady = kd.design(lin_pd.vertical(), sea_state=sea_state, dt=dt, steady_state=True)
    f = steady.filterpy()
    for _ in range(5000):
        f.predict()
        f.update(np.zeros((len(kd.MEASUREMENTS), 1)))
    K = steady.steady_state_gain()
    assert K.shape == (len(kd.STATES), len(kd.MEASUREMENTS))
    assert np.abs(K - f.K).max() < 3e-10 * np.abs(K).max()
    np.testing.assert_allclose(np.linalg.inv(steady._SI), f.S, rtol=0, atol=1e-13 * np.abs(f.S).max())
    _, P_prior = kd.kalman_gain(steady.F, steady.H, steady.Q, steady.R)
    assert np.abs(P_prior - f.P_prior).max() < 1e-12 * np.abs(P_prior).max()
    # the covariance-propagating design reports the same gain
    assert np.array_equal(kd.design(lin_pd.vertical(), sea_state=sea_state, dt=dt).steady_state_gain(), K)


def test_design_at_another_speed_warns_naming_both_speeds(lin_pd):
    trim_kn = lin_pd.trim.speed / KN
    other = round(trim_kn) + 2
    with pytest.warns(WorkbenchWarning) as record:
        kd.design(lin_pd.vertical(), sea_state=5, speed_kn=other, dt=0.1)
    message = str(record[0].message)
    assert "\n" not in message
    assert f"{other:g} kn" in message and f"{trim_kn:.1f} kn" in message
    assert record[0].filename == __file__                # points at the caller's line
    with pytest.warns(WorkbenchWarning, match=f"{other:g} kn"):
        kd.design_notch(lin_pd.vertical(), sea_state=5, speed_kn=other)
    assert issubclass(WorkbenchWarning, UserWarning)


def test_design_at_the_model_speed_is_silent(lin_pd):
    with warnings.catch_warnings():
        warnings.simplefilter("error", WorkbenchWarning)
        kd.design(lin_pd.vertical(), sea_state=5, speed_kn=lin_pd.trim.speed / KN, dt=0.1)
        kd.design_notch(lin_pd.vertical(), sea_state=5)
