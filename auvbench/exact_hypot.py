"""``math.hypot`` with CPython's own floats inside numba-compiled loops (the distances of Eq. 2 and SPEC §3).

numba compiles ``math.hypot`` to the C library's ``hypot``, which differs from CPython's in the last bit of about
0.6% of results: CPython computes it itself (``vector_norm`` in ``Modules/mathmodule.c``: scaling by a power of
two, Dekker's exact squares and sums, one square root and a differential correction). :func:`cpython_hypot` is
that algorithm, as CPython 3.11 writes it for two arguments, in plain float maths that numba compiles unchanged;
``tests/test_exact_hypot.py`` checks it against ``math.hypot`` bit for bit on millions of inputs, subnormal,
huge, zero, infinite and NaN ones included.

The loops of :mod:`auvbench.vector_kernels` call :data:`hypot`: ``math.hypot`` itself when they run as plain
Python, the compiled :func:`cpython_hypot` when numba compiles them for the single env
(:func:`auvbench.accel.vector_kernel_functions` with ``exact=True``), so its compiled step gives exactly the
plain-Python floats; the batched env's compilation keeps the C library's ``hypot``.
"""

from __future__ import annotations

import math

hypot = math.hypot
"""What the kernels call: replaced by the compiled :func:`cpython_hypot` where numba compiles them."""

_VELTKAMP = 134217729.0  # 2**27 + 1: splits a double into two halves whose products are exact
_DBL_MIN = 2.2250738585072014e-308


def split(x: float) -> tuple[float, float]:
    """Dekker's split (5.5-5.6): ``x = hi + lo`` with ``hi`` holding the upper 26 bits."""
    t = x * _VELTKAMP
    hi = t - (t - x)
    return hi, x - hi


def exact_product(x: float, y: float) -> tuple[float, float]:
    """Dekker's mul12 (5.12): ``x * y = hi + lo`` exactly."""
    xh, xl = split(x)
    yh, yl = split(y)
    p = xh * yh
    q = xh * yl + xl * yh
    hi = p + q
    return hi, p - hi + q + xl * yl


def cpython_hypot(x: float, y: float) -> float:
    """``sqrt(x^2 + y^2)`` with the floats of CPython 3.11's ``math.hypot(x, y)``."""
    x = abs(x)
    y = abs(y)
    if math.isinf(x) or math.isinf(y):
        return math.inf
    if x != x or y != y:
        return math.nan
    largest = x if x > y else y
    if largest == 0.0:
        return largest
    _, exponent = math.frexp(largest)
    if exponent < -1023:  # subnormal: ldexp(1, -exponent) would overflow; scale up to normals first
        return _DBL_MIN * cpython_hypot(x / _DBL_MIN, y / _DBL_MIN)
    scale = math.ldexp(1.0, -exponent)
    total = 1.0
    low_squares = 0.0
    low_sums = 0.0
    for value in (x * scale, y * scale):  # lossless scaling
        square, square_low = exact_product(value, value)
        new_total = total + square  # Dekker's fast two-sum: total >= square
        low_sums += (total - new_total) + square
        total = new_total
        low_squares += square_low
    h = math.sqrt(total - 1.0 + (low_squares + low_sums))
    square, square_low = exact_product(-h, h)
    new_total = total + square
    low_sums += (total - new_total) + square
    total = new_total
    low_squares += square_low
    correction = total - 1.0 + (low_squares + low_sums)
    h += correction / (2.0 * h)  # differential correction
    return h / scale


__all__ = ["cpython_hypot", "exact_product", "hypot", "split"]
