"""A vectorisable sine-cosine for the wave kernels.

The library's scalar sin and cos were most of the cost of the wave loads and the gauge's
pressure head (four per wave component per boat per step). Written out in plain arithmetic
(quadrant reduction, then polynomials), the per-component set-up loops vectorise. No
reassociation is allowed, so results do not depend on how the compiler vectorised them.
"""

from __future__ import annotations

import math

import numba

from .simd import pow2

_FASTMATH = {"contract", "nsz"}
_TWO_OVER_PI = 2.0 / math.pi
_PI2_HI = 1.5707963267341256       # pi/2 split for the Cody-Waite reduction (hi + lo)
_PI2_LO = 6.077100506506192e-11
# Taylor coefficients of sin and cos on |r| <= pi/4: truncation error below 1e-12
_S = (-1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800)
_C = (-0.5, 1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600, -1.0 / 87178291200)


@numba.njit(inline="always", fastmath=_FASTMATH)
def sincos(x):
    """(sin x, cos x) to about 1e-12 for |x| up to ~1e5 rad, in plain arithmetic.

    Written out (quadrant reduction, then polynomials) so that loops over wave components
    vectorise: the library's scalar sin and cos were most of the wave-load cost.
    """
    q = math.floor(x * _TWO_OVER_PI + 0.5)
    r = (x - q * _PI2_HI) - q * _PI2_LO
    r2 = r * r
    sn = r * (1.0 + r2 * (_S[0] + r2 * (_S[1] + r2 * (_S[2] + r2 * (_S[3] + r2 * (_S[4] + r2 * _S[5]))))))
    cs = 1.0 + r2 * (_C[0] + r2 * (_C[1] + r2 * (_C[2] + r2 * (_C[3] + r2 * (_C[4] + r2 * (_C[5] + r2 * _C[6]))))))
    quadrant = q - 4.0 * math.floor(q * 0.25)          # 0, 1, 2, 3
    swap = (quadrant == 1.0) | (quadrant == 3.0)
    s_out = cs if swap else sn
    c_out = sn if swap else cs
    s_sign = -1.0 if (quadrant == 2.0) | (quadrant == 3.0) else 1.0
    c_sign = -1.0 if (quadrant == 1.0) | (quadrant == 2.0) else 1.0
    return s_sign * s_out, c_sign * c_out


_LOG2E = 1.4426950408889634
_LN2_HI = 0.6931471803691238        # ln 2 split for the reduction (hi + lo)
_LN2_LO = 1.9082149292705877e-10
_E12, _E11, _E10, _E9, _E8, _E7, _E6, _E5, _E4, _E3, _E2 = (1.0 / math.factorial(i) for i in range(12, 1, -1))


@numba.njit(inline="always", fastmath=_FASTMATH)
def exp(x):
    """e^x to about 1e-15 relative for -700 <= x <= 709, 0 below, inf above, NaN for NaN.

    e^x = 2^n e^r with |r| <= ln2 / 2: Taylor series to r^12, and 2^n from its exponent bits
    (``simd.pow2``). n is formed from x clamped to that range (-1010 <= n <= 1023), so 2^n is
    always a normal double (a diverging state must reach the simulator's finiteness check).
    """
    if x < -700.0:
        return 0.0
    if x > 709.0:
        return math.inf
    if x != x:
        return x
    n = math.floor(x * _LOG2E + 0.5)
    r = (x - n * _LN2_HI) - n * _LN2_LO
    p = _E12
    p = p * r + _E11
    p = p * r + _E10
    p = p * r + _E9
    p = p * r + _E8
    p = p * r + _E7
    p = p * r + _E6
    p = p * r + _E5
    p = p * r + _E4
    p = p * r + _E3
    p = p * r + _E2
    p = p * r + 1.0
    p = p * r + 1.0
    return p * pow2(int(n))
