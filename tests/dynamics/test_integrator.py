"""RK4 stepping shared by the models: accuracy, rudder lag, heading wrap, scalar vs batch, numba."""

import math
import types

import numpy as np
import pytest

from auvbench.dynamics import MODEL_NAMES, VehicleState, get_model, wrap_angle
from auvbench.dynamics import nomoto as nomoto_module
from auvbench.dynamics import remus100 as remus100_module
from auvbench.dynamics import state as state_module
from auvbench.dynamics.behaviour import bang_bang, rk4_error, run
from auvbench.dynamics.state import wrap_angle_array

MODELS = [get_model(name) for name in MODEL_NAMES]
IDS = list(MODEL_NAMES)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_five_substeps_stay_within_1_mm_of_a_fine_reference(model):
    assert rk4_error(model, duration=60.0, reference_substeps=100) < 1e-3


def test_rk4_error_shrinks_at_fourth_order():
    model = MODELS[0]
    commands = bang_bang(20)
    reference = run(model, model.initial_state(), commands, substeps=200)[-1]
    errors = []
    for substeps in (2, 4):
        final = run(model, model.initial_state(), commands, substeps=substeps)[-1]
        errors.append(math.hypot(final.x - reference.x, final.y - reference.y))
    assert 10.0 < errors[0] / errors[1] < 24.0  # 16 for a 4th-order method


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_rudder_first_order_lag(model):
    command = 0.5 * model.delta_max
    after_lag = model.step(model.initial_state(), command, (0.0, 0.0), dt=0.1, substeps=1)
    assert after_lag.delta / command == pytest.approx(1.0 - math.exp(-1.0), abs=1e-12)  # 63.2 %
    after_step = model.step(model.initial_state(), command)
    assert after_step.delta / command == pytest.approx(1.0 - math.exp(-5.0), abs=1e-12)
    # The lag is solved exactly, so the substep count does not change it.
    assert model.step(model.initial_state(), command, (0.0, 0.0), 0.5, 50).delta == pytest.approx(
        after_step.delta, abs=1e-15
    )


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_saturated_command_moves_the_rudder_like_a_full_command(model):
    full = model.step(model.initial_state(), model.delta_max)
    beyond = model.step(model.initial_state(), 5.0 * model.delta_max)
    assert beyond == full


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_heading_is_wrapped_after_each_step(model):
    states = run(model, model.initial_state(psi=3.1), [model.delta_max] * 200)
    assert all(-math.pi <= s.psi < math.pi for s in states)
    assert min(s.psi for s in states) < -3.0  # it did cross the +-pi seam


@pytest.mark.parametrize(
    ("angle", "expected"),
    [
        (0.0, 0.0),
        (math.pi, -math.pi),
        (-math.pi, -math.pi),
        (3 * math.pi / 2, -math.pi / 2),
        (-7.0, -7.0 + 2 * math.pi),
    ],
)
def test_wrap_angle(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-12)
    assert wrap_angle_array(np.array([angle]))[0] == wrap_angle(angle)


def test_wrap_angle_never_returns_pi():
    just_below = math.nextafter(-math.pi, -math.inf)
    for angle in (just_below, just_below - 2 * math.pi, math.pi, 3 * math.pi):
        assert -math.pi <= wrap_angle(angle) < math.pi
        assert -math.pi <= wrap_angle_array(np.array([angle]))[0] < math.pi


def _random_batch(n, seed):
    rng = np.random.default_rng(seed)
    states = np.stack(
        [
            rng.uniform(-50, 50, n),
            rng.uniform(-50, 50, n),
            rng.uniform(-math.pi, math.pi, n),
            rng.uniform(0.0, 2.0, n),
            rng.uniform(-0.4, 0.4, n),
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(-0.35, 0.35, n),
        ],
        axis=1,
    )
    states[:3, 4:6] = 0.0  # the r = 0 and v = r = 0 corners of the cross-flow integrals
    states[3, 4] = 0.0
    commands = rng.uniform(-0.6, 0.6, n)  # some beyond delta_max
    currents = rng.uniform(-0.4, 0.4, (n, 2))
    return states, commands, currents


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_batch_equals_scalar(model):
    states, commands, currents = _random_batch(64, seed=7)
    scalar = states.copy()
    batch = states.copy()
    for _ in range(20):
        batch = model.step_batch(batch, commands, currents)
        scalar = np.array(
            [
                model.step(VehicleState(*s), float(c), tuple(cur))
                for s, c, cur in zip(scalar, commands, currents, strict=True)
            ]
        )
        np.testing.assert_array_equal(batch, scalar)  # the same kernel row by row: the same floats


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_batch_takes_one_current_for_all(model):
    states, commands, _ = _random_batch(8, seed=2)
    one = model.step_batch(states, commands, (0.1, -0.2))
    per_vehicle = model.step_batch(states, commands, np.tile([0.1, -0.2], (8, 1)))
    np.testing.assert_array_equal(one, per_vehicle)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_batch_leaves_its_input_alone_and_checks_it(model):
    states, commands, currents = _random_batch(4, seed=5)
    before = states.copy()
    model.step_batch(states, commands, currents)
    np.testing.assert_array_equal(states, before)
    with pytest.raises(ValueError, match=r"\(N, 7\)"):
        model.step_batch(states[:, :6], commands, currents)
    with pytest.raises(ValueError, match="NaN"):
        model.step_batch(states, np.full(4, np.nan), currents)


def _jit(module, names):
    """numba.njit copies of a module's hot-path functions, calling each other and wrap_angle."""
    numba = pytest.importorskip("numba")
    state_globals = dict(vars(state_module))
    jitted = {"wrap_angle": numba.njit(types.FunctionType(wrap_angle.__code__, state_globals, "wrap_angle"))}
    module_globals = dict(vars(module), **jitted)
    for name in names:
        function = types.FunctionType(getattr(module, name).__code__, module_globals, name)
        module_globals[name] = jitted[name] = numba.njit(function)
    return jitted["step_kernel"]


@pytest.mark.parametrize(
    ("module", "names"),
    [(remus100_module, ["crossflow_integrals", "derivatives", "step_kernel"]), (nomoto_module, ["step_kernel"])],
    ids=IDS,
)
def test_hot_path_compiles_with_numba(module, names):
    kernel = _jit(module, names)
    params = module.DEFAULT_PARAMS
    coefficients = tuple(module.DEFAULT_COEFFICIENTS)
    state = (1.0, -2.0, 0.3, 1.4, -0.1, 0.05, 0.1)
    for command in (0.25, -1.0):
        args = (*state, command, 0.2, -0.1, 0.5, 5, params.delta_max, params.t_delta, coefficients)
        assert kernel(*args) == pytest.approx(module.step_kernel(*args), abs=1e-12)
