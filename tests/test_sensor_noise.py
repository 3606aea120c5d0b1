"""The batched env's sensor noise (``vector_kernels.sensor_noise``): each sub-env's own generator, drawn in the single
env's order (per item its range, then its bearing, each only where its std is positive), compiled or not."""

from __future__ import annotations

import numpy as np
import pytest

from auvbench import accel, vector_kernels

ROWS = np.array([4, 0, 2, 5])  # the sub-envs drawn, in the order the batch lists them
ITEMS = np.array([3, 5, 4, 0])
RANGE_STD = np.array([0.5, 0.0, 0.3, 0.0, 0.2, 0.1])  # sub-env 3 is not drawn; 1 has no noise at all
BEARING_STD = np.array([0.05, 0.0, 0.0, 0.0, 0.04, 0.02])


def _generators() -> list[np.random.Generator]:
    return [np.random.default_rng(100 + i) for i in range(len(RANGE_STD))]


def _expected() -> tuple[np.ndarray, list[dict]]:
    """One scalar ``standard_normal()`` per noisy quantity, as ``observations.measured_obstacles`` draws them."""
    generators = _generators()
    out = np.full((len(RANGE_STD), ITEMS.max(), 2), np.nan)  # the rows of sub-envs not drawn are left alone
    for r, i in enumerate(ROWS):
        out[i] = 0.0
        for j in range(ITEMS[r]):
            if RANGE_STD[i] > 0.0:
                out[i, j, 0] = RANGE_STD[i] * float(generators[i].standard_normal())
            if BEARING_STD[i] > 0.0:
                out[i, j, 1] = BEARING_STD[i] * float(generators[i].standard_normal())
    return out, [g.bit_generator.state for g in generators]


def _drawn(kernel, wrap) -> tuple[np.ndarray, list[dict]]:
    generators = _generators()
    out = np.full((len(RANGE_STD), ITEMS.max(), 2), np.nan)
    kernel(ROWS, ITEMS, RANGE_STD, BEARING_STD, wrap(generators), out)
    return out, [g.bit_generator.state for g in generators]


def test_plain_python_draws_the_single_env_s_normals_in_its_order():
    expected, states = _expected()
    out, after = _drawn(vector_kernels.sensor_noise, list)
    np.testing.assert_array_equal(out, expected)  # NaN where not drawn, in both
    assert after == states  # each generator left where the scalar draws leave it; sub-env 3 untouched
    assert (expected[4, :3] != 0.0).all() and (expected[4, 3:] == 0.0).all()  # 3 items, range and bearing
    assert (expected[2, :4, 0] != 0.0).all() and (expected[2, :, 1] == 0.0).all()  # no bearing std
    assert (expected[5] == 0.0).all() and np.isnan(expected[[1, 3]]).all()  # no items; not drawn


def test_the_compiled_loop_draws_the_same_values_from_the_same_generators():
    if not accel.numba_available():
        pytest.skip("numba not available")
    expected, states = _expected()
    out, after = _drawn(accel.vector_kernel_functions()["sensor_noise"], accel.generator_list)
    np.testing.assert_array_equal(out, expected)  # NaN where not drawn, in both
    assert after == states


def test_without_numba_the_generators_are_passed_as_they_are(monkeypatch):
    monkeypatch.setenv(accel.ENV_SWITCH, "0")
    generators = _generators()
    assert accel.generator_list(generators) is generators


def test_the_threaded_loop_draws_the_same_values():
    """Compiled for ``num_threads`` > 1 each sub-env still draws from its own generator alone."""
    if not accel.numba_available() or accel.thread_limit() < 2:
        pytest.skip("needs numba and 2 threads")
    expected, states = _expected()
    with accel.kernel_threads(2):
        out, after = _drawn(accel.vector_kernel_functions(parallel=True)["sensor_noise"], accel.generator_list)
    np.testing.assert_array_equal(out, expected)  # NaN where not drawn, in both
    assert after == states
