"""Sensors: gauge lever arm, wave head, noise, quantisation; inertial unit; speed log."""

from __future__ import annotations

import math

import numpy as np
import pytest

from subsim_ctrl.seaway import Seaway
from subsim_ctrl.sensors import DepthGauge, InertialUnit, SpeedLog, wrap_angle


def state(depth=18.0, theta=0.0, phi=0.0, u=3.0):
    x = np.zeros(12)
    x[0], x[8], x[9], x[10] = u, depth, phi, theta
    return x


def test_gauge_lever_arm_through_pitch(generic):
    gauge = DepthGauge(generic, noise_m=0.0, quantisation_m=0.0)
    g = generic.geometry.depth_gauge      # x = 10 m forward, z = 1 m below the reference point
    th = math.radians(5.0)
    reading = gauge.read(0.0, state(theta=th), None, np.random.default_rng(0))
    assert reading == pytest.approx(18.0 - g.x * math.sin(th) + g.z * math.cos(th))
    assert reading < 18.0 + g.z          # bow up: a forward gauge reads shallower


def test_gauge_sees_the_attenuated_wave_head(generic):
    sea = Seaway.regular(1.0, wavelength=120.0, heading_deg=180.0)
    gauge = DepthGauge(generic, noise_m=0.0, quantisation_m=0.0, second_order=False)
    x = state()
    t = np.linspace(0, 2 * math.pi / sea.omega[0], 200, endpoint=False)
    readings = np.array([gauge.read(ti, x, sea, np.random.default_rng(0)) for ti in t])
    still = gauge.still_water_depth(x)
    k = 2 * math.pi / 120.0
    assert (readings - still).max() == pytest.approx(math.exp(-k * (18.0 + 1.0)), rel=1e-3)   # a crest reads deeper


def test_gauge_noise_bias_and_quantisation(generic):
    gauge = DepthGauge(generic, noise_m=0.05, bias_m=0.2, quantisation_m=0.01)
    rng = np.random.default_rng(1)
    x = np.tile(state(), (20000, 1))
    r = gauge.read(0.0, x, None, rng)
    assert r.shape == (20000,)
    assert np.std(r) == pytest.approx(0.05, rel=0.03)
    assert np.mean(r) - gauge.still_water_depth(x[0]) == pytest.approx(0.2, abs=0.002)
    np.testing.assert_allclose(r / 0.01, np.round(r / 0.01), atol=1e-9)
    again = gauge.read(0.0, x, None, np.random.default_rng(1))
    np.testing.assert_array_equal(r, again)       # randomness only from the generator


def test_inertial_unit_wraps_heading_and_adds_noise():
    imu = InertialUnit(angle_noise_rad=0.0, rate_noise_rad_s=0.0)
    x = state()
    x[11] = math.radians(350.0)
    x[4] = 0.01
    r = imu.read(x, np.random.default_rng(0))
    assert math.degrees(r[2]) == pytest.approx(-10.0)
    assert r[4] == 0.01
    noisy = InertialUnit(angle_noise_rad=0.01).read(np.tile(x, (5000, 1)), np.random.default_rng(2))
    assert np.std(noisy[:, 1]) == pytest.approx(0.01, rel=0.05)


def test_speed_log():
    r = SpeedLog(noise_m_s=0.0).read(state(u=4.2), np.random.default_rng(0))
    assert r == pytest.approx(4.2)


def test_wrap_angle():
    np.testing.assert_allclose(wrap_angle(np.radians([190.0, -190.0, 180.0, 0.0])),
                               np.radians([-170.0, 170.0, 180.0, 0.0]))
