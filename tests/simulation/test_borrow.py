"""Borrowed arrays (subsim_ctrl.simulation.borrow): the same data without numba's reference counting."""

from __future__ import annotations

import sys

import numba
import numpy as np
import pytest

from subsim_ctrl.simulation.borrow import borrowed


@numba.njit
def _scale_rows(tables, factor, row):
    """Multiply row ``row`` of each array of tables by factor through borrowed views; returns
    the sum of the scaled rows and the float member as passed."""
    a, b, f = borrowed(tables)
    total = 0.0
    for arr in (a, b):
        view = arr[row]
        for j in range(view.shape[0]):
            view[j] *= factor
            total += view[j]
    return total, f


def test_borrowed_arrays_are_the_same_memory_and_other_members_pass_through():
    a = np.arange(12.0).reshape(3, 4)
    b = np.ones((2, 5))
    total, f = _scale_rows((a, b, 2.5), 2.0, 1)
    assert f == 2.5
    assert np.array_equal(a[1], [8.0, 10.0, 12.0, 14.0]) and np.array_equal(b[1], np.full(5, 2.0))
    assert np.array_equal(a[0], [0.0, 1.0, 2.0, 3.0]) and np.array_equal(b[0], np.ones(5))
    assert total == pytest.approx(44.0 + 10.0)


def test_borrowing_leaves_the_owners_reference_counts_alone():
    """numba counts no references to borrowed arrays, and borrowing takes none away: after
    many calls the Python owners' counts are where they were (no leak, no early free)."""
    a = np.zeros((3, 4))
    b = np.zeros((2, 5))
    _scale_rows((a, b, 1.0), 1.0, 0)
    before = sys.getrefcount(a), sys.getrefcount(b)
    for _ in range(1000):
        _scale_rows((a, b, 1.0), 1.0, 0)
    assert (sys.getrefcount(a), sys.getrefcount(b)) == before


@numba.njit
def _borrow(value):
    return borrowed(value)


@pytest.mark.parametrize("value", [np.zeros(3), (np.zeros(3), (np.zeros(2),)), (np.zeros(3), "text")],
                         ids=["an array", "a nested tuple", "a string member"])
def test_only_tuples_of_arrays_and_numbers_can_be_borrowed(value):
    """A nested tuple's arrays or a string would come back without the reference numba expects
    an intrinsic's result to hold: refused at typing."""
    with pytest.raises(numba.core.errors.TypingError):
        _borrow(value)
