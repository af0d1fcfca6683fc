"""The batched simulator: cases that end early end as the single-run simulator ends them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.for_batch import design_batch
from controllers.for_scenario import design_for
from subsim_ctrl.simulation.batch import simulate_batch
from subsim_ctrl.simulation.simulator import simulate


def test_a_surfaced_case_ends_with_its_reason_and_the_batch_goes_on(pd_model, pd_scenario):
    base = pd_scenario.replace(duration=40.0, dt=0.2, controller_rate_hz=5.0, sea_state=4)
    shallow = base.replace(depth=4.5)     # the hull top 0.85 m under the mean surface: the sea pulls it up
    rows = simulate_batch(pd_model, [base, shallow], design_batch(pd_model, [base, shallow]))
    assert rows[0]["status"] == "ok" and rows[0]["reason"] == ""
    assert rows[1]["status"] == "surfaced"
    t_end = float(rows[1]["reason"].split("t = ")[1].split(" s")[0])
    assert 5.0 < t_end < 40.0
    assert math.isfinite(rows[1]["depth_error_rms_m"])   # metrics of the run up to its end
    single = simulate(pd_model, shallow, design_for(pd_model, shallow))
    assert single.events[-1].kind == "surfaced"
    assert single.events[-1].time == pytest.approx(t_end, abs=1e-9)
    assert rows[1]["depth_error_rms_m"] == pytest.approx(single.metrics["depth_error_rms_m"], rel=1e-9)
    assert np.isfinite(rows[0]["depth_error_rms_m"]) and rows[0]["depth_error_rms_m"] < 1.0
