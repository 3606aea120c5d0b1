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
plain-Python floats; the batched env's compilation calls :func:`glibc_hypot`.

:func:`glibc_hypot` is the C library's ``hypot`` as GNU libc 2.35 and later compute it on x86-64 (``__hypot`` in
``sysdeps/ieee754/dbl-64/e_hypot.c``, generic build without FMA: one square root corrected by Borges' error term,
with scaling for huge and tiny inputs), written out so that numba inlines it: its common case (both inputs
finite, neither huge nor tiny) takes no branch, about 4 ns a call in a compiled loop against about 14 ns for the
call into the C library. It gives the floats the batched env's kernel got from that library on the machines
where every committed result was computed, now on any platform; ``tests/test_exact_hypot.py`` checks it against
the C library bit for bit where that is GNU libc 2.35 or later on x86-64.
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


_GLIBC_SCALE = 2.0**-600  # e_hypot.c's SCALE, LARGE_VAL, TINY_VAL and EPS
_GLIBC_LARGE = 2.0**511
_GLIBC_TINY = 2.0**-459
_GLIBC_EPS = 2.0**-54


def glibc_kernel(ax: float, ay: float) -> float:
    """e_hypot.c's ``kernel`` for ``ax >= ay >= 0`` whose squares neither overflow nor underflow: ``h =
    sqrt(ax^2 + ay^2)`` less Borges' correction ``(t1 + t2) / 2h``, whose two forms (for ``h <= 2 ay`` and
    otherwise) are both computed and one selected, so that the compiled code takes no branch (the same floats)."""
    h = math.sqrt(ax * ax + ay * ay)
    delta_y = h - ay
    near_correction = ax * (2.0 * delta_y - ax) + (delta_y - 2.0 * (ax - ay)) * delta_y
    delta_x = h - ax
    far_correction = 2.0 * delta_x * (ax - 2.0 * ay) + ((4.0 * delta_x - ay) * ay + delta_x * delta_x)
    return h - (near_correction if h <= 2.0 * ay else far_correction) / (2.0 * h)


def glibc_hypot(x: float, y: float) -> float:
    """``sqrt(x^2 + y^2)`` with the floats of GNU libc's ``hypot(x, y)`` (2.35 and later, x86-64)."""
    abs_x = abs(x)
    abs_y = abs(y)
    larger = abs_x if abs_x >= abs_y else abs_y  # a NaN input fails one of the three tests below
    smaller = abs_y if abs_x >= abs_y else abs_x
    if larger <= _GLIBC_LARGE and smaller >= _GLIBC_TINY and smaller > larger * _GLIBC_EPS:
        return glibc_kernel(larger, smaller)
    return _glibc_hypot_edges(x, y)


def _glibc_hypot_edges(x: float, y: float) -> float:
    """``__hypot`` outside its common case: infinite or NaN inputs, huge or tiny ones (scaled by 2^-600 or
    2^600 around the kernel), and a smaller input below 2^-54 of the larger (their sum)."""
    if math.isinf(x) or math.isinf(y):
        return math.inf
    if x != x or y != y:
        return x + y
    x = abs(x)
    y = abs(y)
    ax = y if x < y else x
    ay = x if x < y else y
    if ax > _GLIBC_LARGE:
        if ay <= ax * _GLIBC_EPS:
            return ax + ay
        return glibc_kernel(ax * _GLIBC_SCALE, ay * _GLIBC_SCALE) / _GLIBC_SCALE
    if ay < _GLIBC_TINY:
        if ax >= ay / _GLIBC_EPS:
            return ax + ay
        return glibc_kernel(ax / _GLIBC_SCALE, ay / _GLIBC_SCALE) * _GLIBC_SCALE
    return ax + ay  # ay <= ax * EPS


__all__ = ["cpython_hypot", "exact_product", "glibc_hypot", "glibc_kernel", "hypot", "split"]
