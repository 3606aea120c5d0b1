"""CPython's hypot transcribed for numba returns math.hypot's floats bit for bit (auvbench.exact_hypot)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvbench import accel
from auvbench.exact_hypot import cpython_hypot

EDGES = [
    (0.0, 0.0), (-0.0, 3.0), (3.0, 4.0), (1e308, 1e308), (5e-324, 5e-324), (1e-310, 3e-310), (2.5e-308, 1e-320),
    (math.inf, math.nan), (math.nan, -math.inf), (math.nan, 1.0), (1.0, math.nan), (1e-300, 1e300), (-7.0, -0.0),
]  # fmt: skip


def _inputs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates of the env's scale (+-300 m), with tiny, huge, zero and subnormal blocks."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-300.0, 300.0, n), rng.uniform(-300.0, 300.0, n)
    block = n // 10
    x[:block] *= 1e-300
    y[block : 2 * block] *= 1e300
    x[2 * block : 3 * block] = 0.0
    x[3 * block : 4 * block] = rng.uniform(-1.0, 1.0, block) * 1e-310
    return x, y


def _same(a: float, b: float) -> bool:
    return (a == b and math.copysign(1.0, a) == math.copysign(1.0, b)) or (a != a and b != b)


def test_the_plain_python_transcription_equals_math_hypot():
    x, y = _inputs(100_000, seed=0)
    pairs = list(zip(x.tolist(), y.tolist())) + EDGES
    assert [p for p in pairs if not _same(cpython_hypot(*p), math.hypot(*p))] == []


def test_the_compiled_transcription_equals_math_hypot_where_libm_does_not():
    if not accel.numba_available():
        pytest.skip("numba not available")
    import numba

    compiled = accel._compiled_hypot("test")
    libm_hypot = numba.njit(lambda a, b: math.hypot(a, b))

    @numba.njit
    def over(function, x, y, out):
        for i in range(x.size):
            out[i] = function(x[i], y[i])

    x, y = _inputs(2_000_000, seed=1)
    expected = np.array([math.hypot(a, b) for a, b in zip(x.tolist(), y.tolist())])
    ours, libm = np.empty_like(x), np.empty_like(x)
    over(compiled, x, y, ours)
    over(libm_hypot, x, y, libm)
    assert np.array_equal(ours, expected)
    assert (libm != expected).sum() > 1000  # the C library's hypot differs: what this module is for
    assert [p for p in EDGES if not _same(compiled(*p), math.hypot(*p))] == []
