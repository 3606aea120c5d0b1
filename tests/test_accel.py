"""The optional numba kernels give exactly the pure-Python floats (SPEC §2)."""

from __future__ import annotations

import numpy as np
import pytest

from auvbench import accel
from auvbench.dynamics import MODEL_NAMES, VehicleState, get_model


def _random_states(count: int, seed: int) -> list[tuple[VehicleState, float, tuple[float, float]]]:
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(count):
        state = VehicleState(
            *rng.uniform(-50, 50, 2), rng.uniform(-np.pi, np.pi), rng.uniform(0.5, 1.8), *rng.uniform(-0.4, 0.4, 3)
        )
        cases.append((state, float(rng.uniform(-0.5, 0.5)), tuple(rng.uniform(-0.3, 0.3, 2))))
    return cases


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_compiled_kernel_returns_the_same_floats(name):
    model = get_model(name)
    fast = accel.accelerate(model)
    if fast is model:
        pytest.skip("numba not available")
    assert fast.name == model.name and fast.params == model.params
    for state, command, current in _random_states(200, seed=1):
        assert fast.step(state, command, current) == model.step(state, command, current)


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_batch_stepper_matches_the_scalar_kernel(name):
    model = get_model(name)
    cases = _random_states(64, seed=2)
    states = np.array([c[0] for c in cases])
    states[:3, 3] = 2.5  # beyond the vectorised kernel's speed range: stepped by the scalar kernel
    cases = [(VehicleState(*s), c, cu) for s, (_, c, cu) in zip(states, cases)]
    commands = np.array([c[1] for c in cases])
    currents = np.array([c[2] for c in cases])
    stepped = accel.batch_stepper(model)(states, commands, currents, 0.5, 5)
    expected = np.array([model.step(*c) for c in cases])
    np.testing.assert_allclose(stepped, expected, rtol=0, atol=1e-12)
    if accel.numba_available():
        np.testing.assert_array_equal(stepped[:3], expected[:3])  # the compiled scalar kernel: the same floats
    with pytest.raises(ValueError, match="NaN"):
        accel.batch_stepper(model)(states, np.full(64, np.nan), currents, 0.5, 5)


def test_switch_off_by_environment_variable(monkeypatch):
    monkeypatch.setenv(accel.ENV_SWITCH, "0")
    assert not accel.numba_available()


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_bound_kernel_returns_the_same_floats(name):
    model = get_model(name)
    kernel = accel.bound_kernel(accel.accelerate(model), 0.5, 5)
    for state, command, current in _random_states(100, seed=3):
        assert VehicleState._make(kernel(*state, command, *current)) == model.step(state, command, current, 0.5, 5)


def test_a_missing_numba_gives_one_warning_and_the_plain_python_loops(monkeypatch):
    import sys
    import warnings

    from auvbench import vector_kernels

    monkeypatch.delenv(accel.ENV_SWITCH, raising=False)
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba raises ImportError
    accel._warn_numba_missing.cache_clear()
    accel.vector_kernel_functions.cache_clear()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            assert not accel.numba_available()
            assert not accel.numba_available()
            kernels = accel.vector_kernel_functions()
        messages = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
        assert len(messages) == 1 and messages[0].startswith("numba cannot be imported: auvbench runs its pure-Python")
        assert set(accel.KERNELS) == {"post_step", "move_obstacles", "put_barrier_layouts", "sensor_noise"}
        assert kernels == {name: getattr(vector_kernels, name) for name in accel.KERNELS}
    finally:
        accel._warn_numba_missing.cache_clear()
        accel.vector_kernel_functions.cache_clear()


def test_switching_numba_off_gives_no_warning(monkeypatch):
    import warnings

    monkeypatch.setenv(accel.ENV_SWITCH, "0")
    accel._warn_numba_missing.cache_clear()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not accel.numba_available()
