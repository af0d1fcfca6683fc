"""The trim's least-squares solver: it converges on the trims the workbench does (to the points
scipy's least_squares found before it replaced it), and an under-determined problem takes the
minimum-norm answer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import subsim_ctrl as sc
from subsim_ctrl.linear.solve import least_squares
from subsim_ctrl.linear.trim import level_flight, solve_trim

KN = 1852 / 3600

#: generic's trims as scipy.optimize.least_squares (method 'lm') found them.
LEVEL_6KN_16M = {"u_c": 3.0866701208353353, "delta_s": 0.00048053062305461626,
                 "delta_b": -0.0008331580778010557}
TURN_8KN_MINUS_1_5_DEG_S = {"u_c": 5.847869998080114, "v": 0.6054194908177125, "w": 0.02873605043942018,
                            "r": -0.02615049816141073, "phi": -0.04742909703103336,
                            "delta_s": -0.008244754995927703, "delta_b": 0.011126222209989892,
                            "delta_r": 0.32805898987665555}


def test_converges_on_level_flight(generic_model):
    tp = sc.trim(generic_model, 6, 16.0)                       # periscope-depth's trim
    assert np.abs(tp.residual).max() < 1e-15
    for name, value in LEVEL_6KN_16M.items():
        assert tp.value(name) == pytest.approx(value, rel=1e-9), name
    for name in ("v", "w", "phi", "delta_r"):
        assert tp.value(name) == pytest.approx(0.0, abs=1e-15), name


def test_converges_on_steady_turn(generic_model):
    tp = sc.trim(generic_model, 8, 100.0, turn_rate_deg_s=-1.5)
    assert np.abs(tp.residual).max() < 1e-15
    for name, value in TURN_8KN_MINUS_1_5_DEG_S.items():
        assert tp.value(name) == pytest.approx(value, rel=1e-9), name


def test_under_determined_trim_converges_near_its_start(generic_model):
    # level flight with pitch freed as well: 8 unknowns, 7 equations, a line of trims
    spec = level_flight(generic_model, 8 * KN, 50.0)
    spec = dataclasses.replace(spec, free=spec.free + ("theta",),
                               fixed={n: v for n, v in spec.fixed.items() if n != "theta"})
    tp = solve_trim(generic_model, spec)
    assert np.abs(tp.residual).max() < 1e-15
    assert abs(tp.value("theta")) < 1e-4


def test_minimum_norm_and_nonlinear_problems():
    line = least_squares(lambda x: np.array([x[0] + x[1] - 2.0]), np.zeros(2))
    np.testing.assert_allclose(line.x, [1.0, 1.0], rtol=1e-14)
    rosenbrock = least_squares(lambda x: np.array([10 * (x[1] - x[0] ** 2), 1 - x[0]]), np.array([-1.2, 1.0]))
    np.testing.assert_allclose(rosenbrock.x, [1.0, 1.0], rtol=1e-14)
    no_root = least_squares(lambda x: np.array([x[0] ** 2 + 1.0]), np.array([1.0]))
    assert abs(no_root.x[0]) < 1e-6 and no_root.nfev < 100      # stops at the least-squares minimum
