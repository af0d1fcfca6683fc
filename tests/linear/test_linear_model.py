"""LinearModel is a control.StateSpace: python-control functions take it; reprs stay short.

LinearMatrices, the numpy-only record the runs design from, holds the same numbers and names.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

import subsim_ctrl as sc
from controllers import course, depth, kalman_depth

KN = 1852 / 3600


@pytest.fixture(scope="module")
def lin8(generic_model):
    return sc.linearize(generic_model, sc.trim(generic_model, 8, 100.0))


@pytest.mark.parametrize("plane", ["vertical", "horizontal"])
def test_subsystems_are_state_space_with_named_signals_and_trim(lin8, plane):
    sub = getattr(lin8, plane)()
    assert isinstance(sub, ct.StateSpace)
    assert sub.states == tuple(sub.state_labels) and sub.inputs == tuple(sub.input_labels)
    assert sub.nstates == len(sub.states)
    assert sub.trim is lin8.trim and sub.boat is lin8.boat
    assert sub.speed == pytest.approx(8 * KN)
    assert sub.ss is sub                          # older code reads lin.ss.A
    # the matrices are the full model's entries, picked by name
    S = lin8.states
    for i, a in enumerate(sub.states):
        for j, b in enumerate(sub.states):
            assert sub.A[i, j] == lin8.A[S.index(a), S.index(b)]


def test_ss2tf_matches_the_state_space_frequency_response(lin8):
    vert = lin8.vertical()
    tf = ct.ss2tf(vert)
    assert tf.input_labels == list(vert.inputs) and tf.output_labels == list(vert.outputs)
    s = 1j * 0.05
    G_ss = np.asarray(vert(s))
    G_tf = np.asarray(tf(s))
    np.testing.assert_allclose(G_tf, G_ss, rtol=1e-6, atol=1e-12)
    # by signal name, as python-control indexes any StateSpace
    depth_per_stern = ct.ss2tf(vert["depth", "delta_s"])
    assert complex(depth_per_stern(s)) == pytest.approx(
        G_ss[vert.outputs.index("depth"), vert.inputs.index("delta_s")])


def test_feedback_and_bode_accept_the_subsystems(lin8):
    horiz = lin8.horizontal()
    L = horiz["heading", "delta_r"]
    closed = ct.feedback(L, -2.0)                  # heading -> rudder: u = r - (-2) y
    assert isinstance(closed, ct.StateSpace) and closed.A.shape == horiz.A.shape
    C = horiz.C[[horiz.outputs.index("heading")]]
    np.testing.assert_allclose(np.sort_complex(closed.poles()),
                               np.sort_complex(np.linalg.eigvals(horiz.A + 2.0 * horiz.B @ C)), rtol=1e-9)
    resp = ct.frequency_response(lin8.vertical(), np.logspace(-3, 0, 20))
    assert np.asarray(resp.magnitude).shape == (7, 2, 20)
    cplt = ct.bode_plot(L, np.logspace(-3, 0, 50))
    assert cplt.lines.size > 0


def test_copy_keeps_the_class_and_shares_the_records(lin8):
    vert = lin8.vertical()
    dup = vert.copy()
    assert type(dup) is type(vert) and dup.trim is vert.trim and dup.boat is vert.boat
    dup.A[0, 0] += 1.0
    assert vert.A[0, 0] != dup.A[0, 0]


def test_print_and_repr_are_short_and_name_boat_speed_depth_and_signals(lin8):
    name = lin8.boat.name
    for obj in (lin8, lin8.vertical(), lin8.horizontal()):
        text, rep = str(obj), repr(obj)
        assert len(text) < 1200 and len(rep) < 1200, (len(text), len(rep))
        for t in (text, rep):
            assert name in t and "8.0 kn" in t and "100.0 m" in t
            assert all(s in t for s in obj.states) and all(i in t for i in obj.inputs)
    assert "A 4x4, B 4x2" in str(lin8.vertical())
    assert "provenance" not in repr(lin8).lower()


def test_trim_point_and_schedule_reprs_are_one_line(generic_model):
    tp = sc.trim(generic_model, 8, 100.0)
    rep = repr(tp)
    assert "\n" not in rep and len(rep) < 400
    assert generic_model.boat.name in rep and "8.0 kn" in rep and "100.0 m" in rep and "delta_s" in rep
    turn = sc.trim(generic_model, 8, 100.0, turn_rate_deg_s=0.5)
    assert "turning +0.50 deg/s" in repr(turn)
    sched = sc.linearize_over(generic_model, [6, 8], depth=18.0)
    assert repr(sched) == f"<Schedule {generic_model.boat.name}: 2 linear models at 6, 8 kn, 18 m>"


@pytest.fixture(scope="module")
def matrices8(generic_model, lin8):
    return sc.linear_matrices(generic_model, lin8.trim)


def test_linear_matrices_are_the_state_space_numbers_and_names(matrices8, lin8):
    for a, b in ((matrices8, lin8), (matrices8.vertical(), lin8.vertical()),
                 (matrices8.horizontal(roll=False), lin8.horizontal(roll=False))):
        assert not isinstance(a, ct.StateSpace)
        assert (a.states, a.inputs, a.outputs, a.name) == (b.states, b.inputs, b.outputs, b.name)
        for key in "ABCD":
            np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
            assert not getattr(a, key).flags.writeable
        assert a.trim is b.trim and a.boat is b.boat and a.speed == b.speed
        assert a.conditions() == b.conditions() and "8.0 kn" in repr(a) and "LinearMatrices" in str(a)
        full = a.ss                                   # the python-control form, on demand
        assert type(full) is sc.LinearModel and full.trim is a.trim
        assert repr(full) == repr(b)
        np.testing.assert_array_equal(full.A, a.A)
        full.A[0, 0] += 1.0                           # a copy: the record stays as it was
        assert a.A[0, 0] == b.A[0, 0]


def test_linear_matrices_check_shapes_and_names(matrices8):
    v = matrices8.vertical()
    with pytest.raises(ValueError, match=r"B must have shape \(4, 2\)"):
        sc.LinearMatrices(v.A, v.B[:, :1], v.C, v.D, v.states, v.inputs, v.outputs)
    with pytest.raises(KeyError, match="not in this linear model: zz"):
        v.subsystem(("w", "zz"), ("delta_s",), ("depth",))


def test_designs_from_either_form_are_identical(matrices8, lin8):
    """The run path designs from LinearMatrices, users from LinearModel: same gains, bit for bit."""
    for make, plane in ((depth.design_lqr, "vertical"), (depth.design_pid, "vertical"),
                        (course.design_lqr, "horizontal"), (course.design_pid, "horizontal")):
        a, b = make(getattr(matrices8, plane)()), make(getattr(lin8, plane)())
        np.testing.assert_array_equal(a.linear_gain(), b.linear_gain())
    ka = kalman_depth.design(matrices8.vertical(), sea_state=4, steady_state=True)
    kb = kalman_depth.design(lin8.vertical(), sea_state=4, steady_state=True)
    for key in ("F", "B", "H", "Q", "R", "_K"):
        np.testing.assert_array_equal(getattr(ka, key), getattr(kb, key))


def test_structure_matrices_are_python_controls(lin8):
    from subsim_ctrl.linear.analysis import controllability_matrix, observability_matrix

    vert = lin8.vertical()
    np.testing.assert_array_equal(controllability_matrix(vert.A, vert.B), ct.ctrb(vert.A, vert.B))
    np.testing.assert_array_equal(observability_matrix(vert.A, vert.C), ct.obsv(vert.A, vert.C))
