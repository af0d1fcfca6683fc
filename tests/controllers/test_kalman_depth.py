"""Kalman depth estimator: consistency (NIS), wave rejection, explicit state; the alternatives."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats

from controllers import kalman_depth as kd
from subsim_ctrl.signals import DepthSensors, PlaneCommand


@pytest.fixture(scope="module")
def kf(lin_pd):
    return kd.design(lin_pd.vertical(), sea_state=5, speed_kn=6, dt=0.1)


def test_design_centres_the_wave_model_on_the_encounter_frequency(kf):
    # SS5 peak 9.7 s, 6 kn head seas: w_e = 0.780 rad/s (seaway-model notes, encounter table)
    assert kf.omega0 == pytest.approx(0.780, abs=0.002)
    assert kf.wave_sigma_depth == pytest.approx(0.31, abs=0.02)


def test_innovations_consistent_nis_inside_chi_square_bounds(kf):
    """Truth: the filter's own linear model with the wave model, seeded; NIS mean within 95 % bounds."""
    rng = np.random.default_rng(42)
    n_steps, burn = 3000, 200
    Lq = np.linalg.cholesky(kf.Q + 1e-18 * np.eye(len(kd.STATES)))
    Lr = np.linalg.cholesky(kf.R)
    x = rng.multivariate_normal(np.zeros(len(kd.STATES)), kf.P0)
    state = kf.initial_state()
    nis = []
    for k in range(n_steps):
        u = np.array([0.02 * math.sin(0.01 * k), -0.01])
        x = kf.F @ x + kf.B @ u + Lq @ rng.normal(size=len(kd.STATES))
        z = kf.H @ x + Lr @ rng.normal(size=3)
        meas = DepthSensors(z[0] + kf.trim_gauge, z[1] + kf.trim_theta, z[2], 3.0866)
        cmd = PlaneCommand(u[0] + kf.trim_delta_s, u[1] + kf.trim_delta_b)
        state, _ = kf.step(state, meas, cmd)
        if k >= burn:
            nis.append(state.nis)
    N = len(nis)
    lo, hi = scipy.stats.chi2.ppf([0.025, 0.975], 3 * N) / N
    assert lo < np.mean(nis) < hi


def test_wave_rejection_and_low_frequency_pass(kf):
    at_w0, low = kf.depth_response([kf.omega0, 1e-4])
    assert 20 * math.log10(at_w0) < -15.0
    assert low == pytest.approx(1.0, abs=0.02)


def test_step_never_mutates_and_repeats(kf):
    rng = np.random.default_rng(1)
    readings = [DepthSensors(19 + rng.normal(0, 0.3), rng.normal(0, 0.01), rng.normal(0, 0.002), 3.0)
                for _ in range(100)]

    def run():
        s = kf.initial_state()
        out = []
        for m in readings:
            x0, P0 = s.x.copy(), s.P.copy()
            s2, est = kf.step(s, m, PlaneCommand(kf.trim_delta_s, kf.trim_delta_b))
            np.testing.assert_array_equal(s.x, x0)
            np.testing.assert_array_equal(s.P, P0)
            s = s2
            out.append(est)
        return out, s

    a, sa = run()
    b, sb = run()
    assert a == b
    np.testing.assert_array_equal(sa.P, sb.P)


def test_report_says_what_it_estimates(kf):
    text = kf.report()
    for fragment in ("heave bias", "wave model", "steady-state gains", "dB at w0"):
        assert fragment in text


def test_notch_and_no_filter(lin_pd):
    notch = kd.design_notch(lin_pd.vertical(), sea_state=5, speed_kn=6)
    assert notch.depth_response([notch.omega0])[0] < 0.2
    assert notch.depth_response([0.01])[0] == pytest.approx(1.0, abs=0.01)
    s = notch.initial_state()
    t = np.arange(0, 200, notch.dt)
    wave = 0.5 * np.sin(notch.omega0 * t)
    out = []
    for w in wave:
        s, est = notch.step(s, DepthSensors(19.0 + w, 0.0, 0.0, 3.0), PlaneCommand(0, 0))
        out.append(est.depth)
    assert np.std(out[-500:]) < 0.15 * np.std(wave)        # zeta = 0.1: -20 dB at the centre
    raw = kd.no_filter(lin_pd.vertical())
    _, est = raw.step(raw.initial_state(), DepthSensors(19.3, 0.0, 0.0, 3.0), PlaneCommand(0, 0))
    assert est.depth == pytest.approx(19.3 - lin_pd.boat.geometry.depth_gauge.z)
