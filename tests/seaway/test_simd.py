"""The hand-written IR of seaway.simd: the same numbers, to the last bit, as the numba code it
replaced (the wave loads' stored values rest on it), on any vector width."""

import numba
import numpy as np
import pytest

from subsim_ctrl.seaway.loads import LANES, lane_row_total
from subsim_ctrl.seaway.simd import ALIGN, aligned_zeros, lane_dots, lane_dots_rotating, lane_dots_scaled, pow2, rotate

ROWS = (1, 3, 4)
#: The wave kernels' flags: the wrappers are compiled as the callers in production are.
FASTMATH = {"contract", "nsz"}
_dots = lane_dots(ROWS, LANES)
_dots_rotating = lane_dots_rotating(ROWS, LANES)
_dots_scaled = lane_dots_scaled((0, 2), (5,), LANES)


@numba.njit(fastmath={"contract", "nsz"})
def _reference_dots(table, v, m_pad, out):
    """The numba loop lane_dots replaced: LANES partial sums in memory, then in lane order."""
    lanes = np.zeros(len(ROWS) * LANES)
    for ib in range(0, m_pad, LANES):
        for ln in range(LANES):
            i = ib + ln
            for q in range(len(ROWS)):
                lanes[q * LANES + ln] += table[ROWS[q], i] * v[i]
    for q in range(len(ROWS)):
        out[q] = lane_row_total(lanes, q)


@numba.njit(fastmath={"contract", "nsz"})
def _reference_scaled(table, pr, pi, fac, m_pad, out):
    """The numba loop lane_dots_scaled replaced (the appendage sums): rows 0, 2 on pr fac, row 5
    on pi fac."""
    lanes = np.zeros(3 * LANES)
    for ib in range(0, m_pad, LANES):
        for ln in range(LANES):
            i = ib + ln
            c = pr[i] * fac[i]
            s = pi[i] * fac[i]
            lanes[ln] += table[0, i] * c
            lanes[LANES + ln] += table[2, i] * c
            lanes[2 * LANES + ln] += table[5, i] * s
    for q in range(3):
        out[q] = lane_row_total(lanes, q)


@numba.njit(fastmath=FASTMATH)
def _call_scaled(table, pr, pi, fac, m_pad, out):
    _dots_scaled(table, pr, pi, fac, m_pad, out)


@numba.njit(fastmath=FASTMATH)
def _call_dots(table, v, m_pad, out):
    _dots(table, v, m_pad, out)


@numba.njit(fastmath=FASTMATH)
def _call_rotating(table, pr, pi, sr, si, m_pad, out):
    _dots_rotating(table, pr, pi, sr, si, m_pad, out)


@numba.njit(fastmath=FASTMATH)
def _call_rotate(pr, pi, sr, si, m_pad):
    rotate(pr, pi, sr, si, m_pad)


@numba.njit(fastmath=FASTMATH)
def _call_pow2(n):
    out = np.empty(n.shape[0])
    for i in range(n.shape[0]):
        out[i] = pow2(n[i])
    return out


def _data(m_pad, seed=0):
    rng = np.random.default_rng(seed)
    # magnitudes over many decades, so any change of rounding order shows in the last bits
    table = rng.standard_normal((6, m_pad)) * 10.0 ** rng.uniform(-6, 6, (6, m_pad))
    return table, *(rng.standard_normal(m_pad) for _ in range(4))


@pytest.mark.parametrize("m_pad", [0, 16, 48, 304, 1008])
def test_lane_dots_equal_the_numba_lane_sums_bit_for_bit(m_pad):
    table, v, *_ = _data(m_pad)
    got, want = np.full(3, np.nan), np.full(3, np.nan)
    _call_dots(table, v, m_pad, got)
    _reference_dots(table, v, m_pad, want)
    assert np.array_equal(got, want)
    assert np.allclose(got, table[list(ROWS)] @ v, rtol=1e-9, atol=1e-9 * np.abs(table).max(initial=0.0))


def test_lane_dots_read_only_m_pad_entries_of_a_wider_table():
    table, v, *_ = _data(64)
    got, head = np.empty(3), np.empty(3)
    _call_dots(table, v, 32, got)
    _call_dots(np.ascontiguousarray(table[:, :32]), np.ascontiguousarray(v[:32]), 32, head)
    assert np.array_equal(got, head)


def test_no_argument_makes_them_read_or_write_past_an_array():
    table, v, pr, pi, fac = _data(48, seed=4)
    whole, got = np.empty(3), np.empty(3)
    _call_dots(table, v, 32, whole)
    _call_dots(table, v, 40, got)                   # not whole lanes: the partial block is not read
    assert np.array_equal(got, whole)
    _call_dots(table[:, :32].copy(), v[:32].copy(), 10_000, got)   # m_pad past the arrays: cut to them
    assert np.array_equal(got, whole)
    out = np.full(3, 7.0)
    _call_dots(table[:2].copy(), v, 48, out)        # rows 3 and 4 do not exist: nothing read or written
    assert np.array_equal(out, np.full(3, 7.0))
    short = np.full(2, 7.0)
    _call_dots(table, v, 48, short)                 # out too short for the three rows: nothing written
    assert np.array_equal(short, np.full(2, 7.0))
    pr1, pi1 = pr.copy(), pi.copy()
    _call_rotate(pr1, pi1, pr[:20].copy(), pi, 48)  # sr shorter: the rotation stops at its last whole block
    assert np.array_equal(pr1[16:], pr[16:]) and not np.array_equal(pr1[:16], pr[:16])


def test_read_only_outputs_are_a_typing_error():
    table, v, pr, pi, _ = _data(16)
    out = np.empty(3)
    out.flags.writeable = False
    with pytest.raises(numba.core.errors.TypingError):
        _call_dots(table, v, 16, out)
    pr.flags.writeable = False
    with pytest.raises(numba.core.errors.TypingError):
        _call_rotate(pr, pi, pi, pi, 16)


@pytest.mark.parametrize("m_pad", [0, 16, 304])
def test_rotating_dots_sum_over_pi_then_step_the_phasor_as_rotate_does(m_pad):
    table, pr, pi, sr, si = _data(m_pad, seed=1)
    got, want = np.empty(3), np.empty(3)
    pr1, pi1 = pr.copy(), pi.copy()
    _call_rotating(table, pr1, pi1, sr, si, m_pad, got)
    _reference_dots(table, pi, m_pad, want)                 # the sums read pi before the step
    assert np.array_equal(got, want)
    pr2, pi2 = pr.copy(), pi.copy()
    _call_rotate(pr2, pi2, sr, si, m_pad)
    assert np.array_equal(pr1, pr2) and np.array_equal(pi1, pi2)
    np.testing.assert_allclose(pr1 + 1j * pi1, (pr + 1j * pi) * (sr + 1j * si), rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("m_pad", [0, 32, 304])
def test_scaled_dots_equal_the_numba_appendage_sums_bit_for_bit(m_pad):
    table, pr, pi, fac, _ = _data(m_pad, seed=3)
    got, want = np.full(3, np.nan), np.full(3, np.nan)
    _call_scaled(table, pr, pi, fac, m_pad, got)
    _reference_scaled(table, pr, pi, fac, m_pad, want)
    assert np.array_equal(got, want)
    assert np.allclose(got[:2], table[[0, 2]] @ (pr * fac), rtol=1e-9, atol=1e-9 * np.abs(table).max(initial=0.0))


def test_rotate_rounds_as_the_fused_multiply_adds_it_names():
    """pr' = fma(pr, sr, -(pi si)), pi' = fma(pi, sr, pr si): checked exactly with fractions."""
    from fractions import Fraction as Q

    _, pr, pi, sr, si = _data(16, seed=2)
    got_r, got_i = pr.copy(), pi.copy()
    _call_rotate(got_r, got_i, sr, si, 16)
    for j in range(16):
        a, b, c, d = (Q(float(v[j])) for v in (pr, pi, sr, si))
        assert got_r[j] == float(a * c - Q(float(b * d)))          # one rounding of pi si, one of the fma
        assert got_i[j] == float(b * c + Q(float(a * d)))


def test_wrong_argument_types_are_a_typing_error_not_a_crash():
    table, v, *_ = _data(16)
    with pytest.raises(numba.core.errors.TypingError):
        _call_dots(table, v.astype(np.float32), 16, np.empty(3))


def test_pow2_is_exact_over_the_normal_range():
    n = np.arange(-1022, 1024, dtype=np.int64)
    assert np.array_equal(_call_pow2(n), np.ldexp(1.0, n))


@pytest.mark.parametrize("shape", [(5,), (3, 304), (2, 9, 16)])
def test_aligned_zeros_start_on_a_cache_line(shape):
    a = aligned_zeros(shape)
    assert a.shape == shape and a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable
    assert a.ctypes.data % ALIGN == 0 and not a.any()
