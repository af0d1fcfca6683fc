"""Positions of hull points from the state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from subsim_ctrl.model.outputs import hull_top_depth, point_depth


def state(z=0.0, phi=0.0, theta=0.0):
    x = np.zeros(12)
    x[8], x[9], x[10] = z, phi, theta
    return x


SECTIONS = (np.array([-30.0, 0.0, 30.0]), np.array([1.0, 3.0, 1.5]))    # stern, midship, bow


def test_level_hull_top_is_the_widest_section_and_roll_does_not_move_it():
    assert hull_top_depth(state(10.0), SECTIONS) == pytest.approx(7.0)
    assert hull_top_depth(state(10.0, phi=0.5), SECTIONS) == pytest.approx(7.0)


def test_bow_up_the_bow_is_the_highest_point():
    th = math.radians(30.0)                      # theta > 0: bow up (body x forward, z down)
    expected = 10.0 - 30.0 * math.sin(th) - 1.5 * math.cos(th)
    assert hull_top_depth(state(10.0, theta=th), SECTIONS) == pytest.approx(expected)
    # the same as the depth of the top of the bow section's circle, found by brute force
    angles = np.linspace(0, 2 * math.pi, 3601)
    circle = [point_depth(state(10.0, phi=0.3, theta=th), np.array([30.0, 1.5 * math.sin(a), -1.5 * math.cos(a)]))
              for a in angles]
    assert min(circle) == pytest.approx(expected, abs=1e-5)


def test_batch_shape():
    x = np.stack([state(10.0), state(5.0, theta=-0.2)])
    out = hull_top_depth(x, SECTIONS)
    assert out.shape == (2,) and out[1] < 5.0 - 30.0 * math.sin(0.2)      # bow down: the stern rises
