"""python-control controllers on the workbench: from_lti, the built-ins' lti(), names, anti-windup."""

from __future__ import annotations

import dataclasses
import functools
import math

import control as ct
import numpy as np
import pytest

import subsim_ctrl as sc
from controllers import course, depth, kalman_depth
from controllers.for_scenario import design_for
from controllers.lti import LTIDepthAutopilot, LTIError, from_lti
from subsim_ctrl.linear.linearize import linear_matrices
from subsim_ctrl.sensors import DepthGauge, InertialUnit, SpeedLog
from subsim_ctrl.signals import CourseMeasurement, CourseReference, DepthMeasurement, DepthReference, DepthSensors
from subsim_ctrl.signals import PlaneCommand
from subsim_ctrl.simulation import engine
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import simulate

KN = 1852 / 3600


def _sorted(poles):
    return np.array(sorted(np.asarray(poles, dtype=complex), key=lambda p: (round(p.real, 9), p.imag)))


# --- .lti() of the built-ins ----------------------------------------------------------------------
@pytest.mark.parametrize("method", ["lqr", "pid"])
@pytest.mark.parametrize("where", ["lin_pd", "lin_deep"])
def test_depth_lti_closed_loop_poles_equal_the_reports(method, where, request):
    vert = request.getfixturevalue(where).vertical()
    ap = {"lqr": depth.design_lqr, "pid": depth.design_pid}[method](vert)
    K = ap.lti()
    assert K.input_labels == list(vert.outputs) and K.output_labels == ["delta_s", "delta_b"]
    loop = ct.feedback(vert, K, sign=1)
    np.testing.assert_allclose(_sorted(loop.poles()), _sorted(ap.closed_loop_poles()), rtol=1e-9, atol=1e-12)
    assert f"{ap.closed_loop_poles().real.max():+.4f}" in ap.report()      # the report's poles
    assert K.isctime() and ap.lti(discrete=True).dt == ap.dt


@pytest.mark.parametrize("method", ["lqr", "pid"])
def test_course_lti_closed_loop_poles_equal_the_reports(method, lin_pd):
    horiz = lin_pd.horizontal()
    ap = {"lqr": course.design_lqr, "pid": course.design_pid}[method](horiz)
    K = ap.lti()
    assert K.input_labels == list(horiz.outputs) and K.output_labels == ["delta_r"]
    np.testing.assert_allclose(_sorted(ct.feedback(horiz, K, sign=1).poles()), _sorted(ap.closed_loop_poles()),
                               rtol=1e-9, atol=1e-12)


def test_scheduled_lti_is_the_nearest_design(generic_model):
    sched = depth.design_scheduled(sc.linearize_over(generic_model, [6, 10], depth=100.0))
    K = sched.lti(9.5 * KN)
    near = sched.autopilots[1]
    np.testing.assert_allclose(K.D, near.lti().D)


def test_kalman_lti_steps_like_the_filter(lin_pd):
    kf = kalman_depth.design(lin_pd.vertical(), sea_state=5, steady_state=True)
    K = kf.lti()
    assert K.dt == kf.dt and K.input_labels == ["depth_gauge", "theta", "q", "delta_s", "delta_b"]
    assert K.output_labels[:4] == ["w_hat", "q_hat", "z_hat", "theta_hat"]
    rng = np.random.default_rng(2)
    U = rng.normal(0, 1, (5, 300)) * np.array([[0.3], [0.01], [0.002], [0.02], [0.02]])
    y = np.asarray(ct.forced_response(K, np.arange(300) * kf.dt, U).outputs)
    state, x = kf.initial_state(), []
    for k in range(300):
        state, _ = kf.step(state, DepthSensors(kf.trim_gauge + U[0, k], kf.trim_theta + U[1, k], U[2, k], kf.speed),
                           PlaneCommand(kf.trim_delta_s + U[3, k], kf.trim_delta_b + U[4, k]))
        x.append(state.x)
    np.testing.assert_allclose(np.array(x).T, y, atol=1e-12)
    assert np.abs(K.poles()).max() < 1.0


@pytest.mark.parametrize("which", ["notch", "none"])
def test_notch_and_no_filter_lti_step_like_the_filters(which, lin_pd):
    vert = lin_pd.vertical()
    nf = kalman_depth.design_notch(vert, sea_state=5) if which == "notch" else kalman_depth.no_filter(vert)
    K = nf.lti()
    assert K.output_labels == ["depth_hat", "depth_rate_hat", "theta_hat", "q_hat"]
    rng = np.random.default_rng(4)
    U = rng.normal(0, 1, (3, 300)) * np.array([[0.3], [1e-4], [0.002]])
    U[:, 0] = 0.0                            # the filters start at rest on their first reading
    y = np.asarray(ct.forced_response(K, np.arange(300) * nf.dt, U).outputs)
    state, out = nf.initial_state(), []
    for k in range(300):
        state, m = nf.step(state, DepthSensors(16.0 + U[0, k], U[1, k], U[2, k], 3.0), PlaneCommand(0.0, 0.0))
        out.append([m.depth, m.depth_rate, m.theta, m.q])
    out = np.array(out).T
    out[0] -= out[0, 0]
    np.testing.assert_allclose(out, y, atol=1e-6)        # the lever arm linearised: theta ~ 1e-4 rad


# --- from_lti ---------------------------------------------------------------------------------------
def _quiet_sensors(monkeypatch):
    """No sensor noise: the LQR's pitch-rate gain turns the default noise into plane orders that touch
    the rate limits every few seconds, where the two anti-windups (freezing, back-calculation) differ."""
    monkeypatch.setattr(engine, "DepthGauge", functools.partial(DepthGauge, noise_m=0.0, quantisation_m=0.0))
    monkeypatch.setattr(engine, "InertialUnit", functools.partial(InertialUnit, angle_noise_rad=0.0,
                                                                  rate_noise_rad_s=0.0))
    monkeypatch.setattr(engine, "SpeedLog", functools.partial(SpeedLog, noise_m_s=0.0))


def test_from_lti_on_the_discretised_lqr_gives_the_built_in_commands_step_for_step(monkeypatch):
    _quiet_sensors(monkeypatch)
    s = load_scenario("periscope-depth").replace(sea_state=0, speed=8 * KN, depth=50.0, duration=300.0,
                                                 depth_orders=((10.0, 51.0),))
    model = sc.build_model(sc.load_boat(s.boat))
    built = design_for(model, s)
    lin = linear_matrices(model, built.trim)
    mine = dataclasses.replace(built, depth=from_lti(built.depth.lti(), lin, dt=built.depth.dt, method="zoh"),
                               course=from_lti(built.course.lti(), lin, dt=built.course.dt,
                                               rate_feedforward=float(built.course.rate_feedforward)))
    assert mine.depth.method == "zoh" and mine.depth.order == 1
    a, b = simulate(model, s, built), simulate(model, s, mine)
    limits = model.boat.limits
    for name in ("delta_s", "delta_b"):                  # nothing saturated: the comparison is exact
        orders = a[f"{name}_order"]
        assert np.abs(orders).max() < limits.plane_max()[name] - 1e-3
        assert np.abs(np.diff(orders)).max() / s.dt < limits.plane_rate()[name] - 1e-3
        np.testing.assert_allclose(b[f"{name}_order"], orders, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.data, a.data, rtol=1e-12, atol=1e-12)
    assert a["z"][-1] == pytest.approx(51.0, abs=0.05)


def _regulation(n, seed):
    """Readings about the trim, small enough that no order reaches a surface's angle or rate limit."""
    rng = np.random.default_rng(seed)
    return [(rng.normal(0, 0.005), rng.normal(0, 2.5e-4), rng.normal(0, 1e-4), rng.normal(0, 1e-5)) for _ in range(n)]


def test_from_lti_steps_like_the_built_ins_in_python(lin_deep):
    """The Python steps (the reference the compiled ones are checked against) on the same readings."""
    vert, horiz = lin_deep.vertical(), lin_deep.horizontal()
    for ap in (depth.design_lqr(vert), depth.design_pid(vert)):
        mine = from_lti(ap.lti(), lin_deep)
        sa, sb = ap.initial_state(), mine.initial_state()
        for dz, rate, th, q in _regulation(2000, 1):
            m = DepthMeasurement(150.0 + dz, rate, ap.trim_theta + th, q, lin_deep.trim.speed)
            before = sa
            sa, ca = ap.step(sa, m, DepthReference(150.0))
            sb, cb = mine.step(sb, m, DepthReference(150.0))
            assert abs(ca.delta_s - before.delta_s) < 0.9 * ap.stern.max_rate * ap.dt       # unsaturated
            assert abs(ca.delta_b - before.delta_b) < 0.9 * ap.bow.max_rate * ap.dt
            assert abs(cb.delta_s - ca.delta_s) < 1e-12 and abs(cb.delta_b - ca.delta_b) < 1e-12
    cp = course.design_lqr(horiz)
    mine = from_lti(cp.lti(), horiz, rate_feedforward=float(cp.rate_feedforward))
    sa, sb = cp.initial_state(), mine.initial_state()
    for k, (dpsi, _, _, r) in enumerate(_regulation(2000, 2)):
        m = CourseMeasurement(dpsi * 0.01, r, 0.0, lin_deep.trim.speed)
        order = CourseReference(0.0 if k < 10 else math.radians(0.002))      # the feedforward's kick unlimited
        before = sa
        sa, ca = cp.step(sa, m, order)
        sb, cb = mine.step(sb, m, order)
        assert abs(ca - before.delta_r) < 0.9 * cp.rudder.max_rate * cp.dt
        assert abs(cb - ca) < 1e-12


def test_a_hand_made_lead_lag_transfer_function_runs(lin_pd):
    """A TransferFunction from the depth error to the stern planes, sampled by Tustin, as any design."""
    lead = -ct.tf([40.0, 1.0], [8.0, 1.0]) * 0.05
    K = ct.tf(lead.num, lead.den, inputs=["depth_error"], outputs=["delta_s"])
    ap = from_lti(K, lin_pd, method="tustin")
    assert isinstance(ap, LTIDepthAutopilot) and ap.order == 1 and ap.method == "tustin"
    np.testing.assert_allclose(ap.A, ct.c2d(ct.ss(K), 0.1, "tustin").A)
    assert not np.any(ap.C[1]) and not np.any(ap.D[1])          # the sail planes stay at trim
    assert "tustin" in ap.report() and "depth_error -> depth_error [m]" in ap.report()


def test_a_mimo_transfer_function_is_realised_without_slycot(lin_pd):
    K = ct.tf([[[-0.05, -0.002], [-2.0]], [[0.03], [1.0, 0.0]]], [[[1.0, 0.01], [1.0, 0.5]], [[1.0], [1.0, 2.0]]],
              inputs=["depth", "theta"], outputs=["delta_s", "delta_b"])
    ap = from_lti(K, lin_pd)
    G = ap.lti()
    vo = list(lin_pd.vertical().outputs)
    for w in (0.01, 0.3):
        expected = np.asarray(K(1j * w))
        got = np.asarray(G(1j * w))[:, [vo.index("z"), vo.index("theta")]]
        np.testing.assert_allclose(got, expected, rtol=1e-10)


def test_a_static_gain_and_the_linear_model_names_map_onto_the_workbench(lin_pd):
    vert = lin_pd.vertical()
    K = ct.ss([], [], [], [[0.02, 1.0], [-0.1, 0.0]], inputs=["depth_gauge", "q"], outputs=["delta_s", "delta_b"])
    ap = from_lti(K, lin_pd)
    lever = np.asarray(vert.C)[list(vert.outputs).index("depth_gauge"), list(vert.states).index("theta")]
    # m = (heave_rate, pitch_rate, depth_error, pitch): depth_gauge = depth_error + lever * pitch
    np.testing.assert_allclose(ap.D, [[0.0, 1.0, 0.02, 0.02 * lever], [0.0, 0.0, -0.1, -0.1 * lever]])
    state = ap.initial_state()
    state, cmd = ap.step(state, DepthMeasurement(18.5, 0.0, ap.trim_theta, 0.0, lin_pd.trim.speed),
                         DepthReference(18.0))
    assert cmd.delta_s == pytest.approx(ap.trim_delta_s + 0.02 * 0.5)
    assert ap.order == 0 and "none needed" in ap.report()


def test_a_discrete_controller_runs_at_its_own_period_only(lin_pd):
    K = ct.ss([[0.9]], [[0.1]], [[-0.5]], [[-0.05]], 0.1, inputs=["depth_error"], outputs=["delta_s"])
    ap = from_lti(K, lin_pd, dt=0.1)
    np.testing.assert_allclose(ap.A, [[0.9]])
    assert ap.lti().dt == 0.1 and "discrete" in ap.report()
    with pytest.raises(LTIError, match=r"discrete at dt = 0.1 s and the controller runs at dt = 0.2 s"):
        from_lti(K, lin_pd, dt=0.2)


def test_its_lti_closes_the_designed_loop(lin_pd):
    vert = lin_pd.vertical()
    ap = from_lti(depth.design_lqr(vert).lti(), lin_pd)
    np.testing.assert_allclose(_sorted(ct.feedback(vert, ap.lti(), sign=1).poles()), _sorted(ap.closed_loop_poles()),
                               rtol=1e-9)
    np.testing.assert_allclose(_sorted(ap.closed_loop_poles()), _sorted(depth.design_lqr(vert).closed_loop_poles()),
                               rtol=1e-9)


# --- names -----------------------------------------------------------------------------------------
def _k(inputs, outputs):
    return ct.ss([[-0.1]], [[1.0] * len(inputs)], [[0.1]] * len(outputs), np.zeros((len(outputs), len(inputs))),
                 inputs=inputs, outputs=outputs)


def test_an_unknown_input_name_is_an_error_listing_the_known_ones(lin_pd):
    with pytest.raises(LTIError) as err:
        from_lti(_k(["depth_eror", "pitch"], ["delta_s"]), lin_pd)
    e = err.value
    assert e.names == ("depth_eror",)
    assert "depth_eror" in str(e) and "depth autopilot" in str(e)
    for name in ("depth_error", "pitch", "pitch_rate", "heave_rate", "w", "q", "z", "theta", "depth_gauge"):
        assert name in e.known and name in str(e)
    with pytest.raises(LTIError, match=r"yaw_rate.*heading_error"):
        from_lti(_k(["yaw_rate", "pitch"], ["delta_r"]), lin_pd)      # a depth signal in a course autopilot


def test_unnamed_signals_and_unknown_outputs_are_errors(lin_pd):
    with pytest.raises(LTIError, match=r"u\[0\].*update_names"):
        from_lti(_k(["u[0]"], ["delta_s"]), lin_pd)
    with pytest.raises(LTIError, match=r"delta_x are not workbench surfaces; known: delta_s, delta_b, delta_r"):
        from_lti(_k(["depth_error"], ["delta_x"]), lin_pd)
    with pytest.raises(LTIError, match="split it into a depth autopilot"):
        from_lti(_k(["depth_error"], ["delta_s", "delta_r"]), lin_pd)


def test_an_unmeasured_state_is_accepted_only_with_zero_gain(lin_pd):
    ok = course.design_pid(lin_pd.horizontal()).lti()            # v, p, phi with zero gain
    assert from_lti(ok, lin_pd).order == 1
    with pytest.raises(LTIError, match=r"v need states the workbench does not measure"):
        from_lti(_k(["heading_error", "v"], ["delta_r"]), lin_pd)


# --- anti-windup -----------------------------------------------------------------------------------
def _saturated_pi(lin, anti_windup_time_s):
    """A depth-error PI on the stern planes, held 30 m too deep (the planes at their limit), then
    1 m too shallow: the ticks it stays at the limit after the error reverses, and its state."""
    K = ct.tf([-0.2, -0.004], [1.0, 0.0], inputs=["depth_error"], outputs=["delta_s"])
    ap = from_lti(K, lin, reference_time_constant=0.0, anti_windup_time_s=anti_windup_time_s)
    state = ap.initial_state()
    speed = lin.trim.speed
    xs = []
    for _ in range(3000):                    # 300 s, 30 m too deep
        state, cmd = ap.step(state, DepthMeasurement(48.0, 0.0, ap.trim_theta, 0.0, speed), DepthReference(18.0))
        xs.append(float(state.x[0]))
    assert cmd.delta_s == pytest.approx(-ap.stern.max_angle)
    stuck = 0
    for _ in range(6000):
        state, cmd = ap.step(state, DepthMeasurement(17.0, 0.0, ap.trim_theta, 0.0, speed), DepthReference(18.0))
        if cmd.delta_s > -ap.stern.max_angle + 1e-9:
            break
        stuck += 1
    return np.array(xs), stuck


def test_anti_windup_holds_a_saturated_integrator(lin_pd):
    held, stuck = _saturated_pi(lin_pd, 10.0)
    free, stuck_free = _saturated_pi(lin_pd, None)
    assert abs(held[-1] - held[1500]) < 1e-5 * abs(held[-1])     # the integrator stays where the limit is
    assert free[-1] == pytest.approx(2 * free[1500], rel=0.01)    # without: it winds up, linearly
    assert stuck <= 50                                           # off the limit within 5 s of the reversal
    assert stuck_free > 10 * max(stuck, 1)                       # without: unwinding takes minutes


def test_the_back_calculation_reflects_slow_modes_to_the_tracking_time(lin_pd):
    K = ct.tf([-0.2, -0.004], [1.0, 0.0], inputs=["depth_error"], outputs=["delta_s"])
    for T in (5.0, 20.0):
        ap = from_lti(K, lin_pd, anti_windup_time_s=T)
        (pole,) = ap.anti_windup_poles()
        assert -ap.dt / math.log(abs(pole)) == pytest.approx(T, rel=1e-6)
    with pytest.raises(LTIError, match="anti_windup_time_s must be positive"):
        from_lti(K, lin_pd, anti_windup_time_s=0.0)


def test_a_controller_needs_its_own_plane_of_the_linear_model(lin_pd):
    with pytest.raises(LTIError, match=r"depth autopilot and lin .* has no w, q, z, theta: pass the full linear model"):
        from_lti(_k(["depth_error"], ["delta_s"]), lin_pd.horizontal())
    assert from_lti(_k(["depth_error"], ["delta_s"]), lin_pd.vertical()).order == 1
