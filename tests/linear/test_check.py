"""Linear design against the nonlinear engine: small steps agree, large ones part (linear.check)."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

import subsim_ctrl as sc
from controllers import course, depth, kalman_depth
from subsim_ctrl.linear import check
from subsim_ctrl.linear.linearize import linear_matrices
from subsim_ctrl.simulation.simulator import Controllers

#: Largest difference of the linear and nonlinear responses, as a share of the step, that counts as
#: agreement for a small step (the unmodelled sampling, actuator lag, estimator and sensor noise).
AGREE = 0.05


@pytest.fixture(scope="module")
def at_8_kn(generic_model):
    tp = sc.trim(generic_model, 8, 100.0)
    lin = linear_matrices(generic_model, tp)
    vert, horiz = lin.vertical(), lin.horizontal()
    return lin, Controllers(depth=depth.design_lqr(vert), course=course.design_pid(horiz),
                            estimator=kalman_depth.design(vert, sea_state=5, steady_state=True), trim=tp)


def test_the_linear_loop_is_the_designed_loop(at_8_kn):
    lin, controllers = at_8_kn
    ap = controllers.depth
    loop = check.linear_loop(lin.vertical().ss, ap.lti(), "depth")
    np.testing.assert_allclose(np.sort_complex(loop.poles()), np.sort_complex(ap.closed_loop_poles()), rtol=1e-9)
    # a steady order is reached with the integral: unit DC gain from the reference to depth
    assert ct.dcgain(loop)[0, 0] == pytest.approx(1.0, rel=1e-9)


def test_a_1_m_step_at_8_kn_agrees_and_a_large_one_parts(generic_model, at_8_kn):
    lin, controllers = at_8_kn
    small = check.compare_step(generic_model, controllers, lin, "depth", 1.0)
    assert small.status == "ok"
    assert small.relative_difference < AGREE                     # 1.5 % measured
    assert small.rms_difference < 0.02 * 1.0
    assert small.peak("nonlinear") == pytest.approx(small.peak("linear"), rel=0.02)
    assert small.overshoot_percent("linear") == pytest.approx(5.0, abs=1.0)
    assert small.settling_time("nonlinear") == pytest.approx(small.settling_time("linear"), rel=0.3)
    large = check.compare_step(generic_model, controllers, lin, "depth", 32.0)
    assert large.relative_difference > check.THRESHOLD          # 30 %: the sail planes at their limit
    limit = generic_model.boat.limits.plane_max()["delta_b"]
    assert np.nanmax(np.abs(large.nonlinear_orders[:, 1] + controllers.trim.value("delta_b"))) == \
        pytest.approx(limit, rel=1e-6)
    assert np.abs(large.linear_orders[:, 1]).max() > limit       # the linear loop asks for more


def test_the_range_is_where_the_two_part(generic_model, at_8_kn):
    lin, controllers = at_8_kn
    result = check.linear_range(generic_model, controllers, lin, "depth")
    assert 8.0 < result.range < result.apart < 32.0              # 15 m and 16 m measured
    assert [s.size for s in result.steps] == sorted(s.size for s in result.steps)
    text = result.report()
    assert "linear range: depth steps up to" in text and "largest difference" in text and "RMS difference" in text


def test_a_course_change_of_a_few_degrees_agrees(generic_model, at_8_kn):
    lin, controllers = at_8_kn
    s = check.compare_step(generic_model, controllers, lin, "course", math.radians(4.0))
    assert s.status == "ok" and s.relative_difference < 2 * AGREE     # 5.7 %: the rudder's rate limit
    assert s.overshoot_percent("nonlinear") == pytest.approx(s.overshoot_percent("linear"), abs=2.0)


def test_design_check_prints_both_ranges_and_plots(tmp_path, capsys):
    from subsim_ctrl.cli import main

    assert main(["design", "--speed-kn", "8", "--depth", "100", "--check", "--plots", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.count("linear against nonlinear") == 2
    assert "linear range: depth steps up to" in out and "course changes" in out
    assert (tmp_path / "check-depth.png").stat().st_size > 20_000
    assert (tmp_path / "check-course.png").stat().st_size > 20_000
    assert main(["design", "--speed-kn", "8", "--check", "--plots", str(tmp_path)]) == 2     # no --force
