"""Sine and cosine of a joint angle together, in a form the compiler vectorises.

The kinematics kernels need cos(q_i) and sin(q_i) of every joint; through the C library that
is two calls per joint, which cost more than the rest of the FK and Jacobian arithmetic
(about 20 ns per angle beyond |q| ~ 2.4 rad). :func:`sincos` computes both with one argument
reduction and no call, branch-free, so that a loop over the joints runs several angles per
vector instruction:

* reduction (Cody-Waite, in three parts): k = nearest integer to q 2/pi, y = q - k pi/2 with
  pi/2 split as ``PIO2_1 + PIO2_2 + PIO2_3`` (33 significant bits each, so k PIO2_j is exact for
  |k| < 2^20), |y| <= pi/4 up to rounding;
* sin y and cos y by the minimax polynomials of degree 13 and 14 on [-pi/4, pi/4] of the
  freely distributed fdlibm library (Sun Microsystems, 1993; also those of musl's and
  FreeBSD's sin and cos), cos with its compensated last step;
* the quadrant k mod 4 swaps and negates (sin, cos).

Valid for |q| <= ``TRIG_MAX`` (1e6 rad, within the exact-product bound 2^20 pi/2); the callers
use the C library beyond it. Within 1 ulp of the C library's results, except next to the
zeros of sin and cos, where the absolute error stays below 1e-20 (the reduction drops a tail
of about 1e-31 k); tests/unit/test_trig.py checks both. The kinematics therefore differ from a
libm-based implementation (Pinocchio) by about 1e-16, far inside every tolerance of the tests.
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["sincos", "sincos_any", "TRIG_MAX"]

TRIG_MAX = 1.0e6

_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_TOINT = 6755399441055744.0  # 1.5 2^52: x + _TOINT - _TOINT rounds x to an integer (|x| < 2^51)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


# Compiled once and inlined by LLVM into each caller (the same vectorised loop in fk_jac_tip);
# numba's own IR inlining (inline="always") would type and lower it again at every call site,
# about 0.5 s of each FK kernel's first compile.
@nb.njit(cache=True)
def sincos(x: float) -> tuple[float, float]:
    """(sin x, cos x) for finite |x| <= TRIG_MAX, branch-free (see the module docstring)."""
    k = (x * _INVPIO2 + _TOINT) - _TOINT
    r = x - k * _PIO2_1
    w = k * _PIO2_2
    t = r
    r = t - w
    w = k * _PIO2_3 - ((t - r) - w)
    y = r - w
    z = y * y
    sin_y = y + z * y * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    sin_y = y if y == 0.0 else sin_y  # sin(-0) = -0
    hz = 0.5 * z
    one_hz = 1.0 - hz
    tail = z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    cos_y = one_hz + (((1.0 - one_hz) - hz) + tail)
    quadrant = k - 4.0 * math.floor(0.25 * k)  # 0, 1, 2 or 3 (as a float: no conversion to vectorise)
    odd = quadrant == 1.0 or quadrant == 3.0
    s = cos_y if odd else sin_y
    c = sin_y if odd else cos_y
    return (-s if quadrant >= 2.0 else s), (-c if quadrant == 1.0 or quadrant == 2.0 else c)


@nb.njit(cache=True)
def sincos_any(x: float) -> tuple[float, float]:
    """:func:`sincos` within its range, the C library's sin and cos beyond it."""
    if abs(x) <= TRIG_MAX:
        return sincos(x)
    return math.sin(x), math.cos(x)
