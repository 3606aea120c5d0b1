"""The nomoto model: its fit to remus100, steady turning, current, and the same interface."""

import math

import numpy as np
import pytest

from auvbench.dynamics import NomotoParams, get_model
from auvbench.dynamics import nomoto as nomoto_module
from auvbench.dynamics.behaviour import drift, run, steady_speed, steady_turn
from auvbench.dynamics.fit_nomoto import fit, main

NOMOTO = get_model("nomoto")
REMUS = get_model("remus100")


def test_fitted_constants_are_what_the_fit_script_computes():
    gain, time_constant, _ = fit()
    assert gain == pytest.approx(nomoto_module.FITTED_K, rel=1e-4)
    assert time_constant == pytest.approx(nomoto_module.FITTED_T, rel=1e-3)
    assert NOMOTO.params.gain == nomoto_module.FITTED_K


def test_fit_script_prints_the_fitted_values(capsys):
    main([])
    out = capsys.readouterr().out
    assert out.startswith(f"fitted on 15, 20 deg rudder steps: K = {nomoto_module.FITTED_K:.5f} 1/s")


# remus100 turns at 0.276 rad/s per rad of rudder at 15 deg but 0.248 at 20 deg (it slows down and
# its cross-flow drag grows), so one K cannot be closer than about +-5.2 % at both: 6 % is that limit
# plus margin. Smaller rudder angles are further off (see docs/dynamics.md).
@pytest.mark.parametrize("rudder_deg", [15.0, 20.0])
def test_steady_turn_rate_matches_remus100(rudder_deg):
    r_nomoto = steady_turn(NOMOTO, rudder_deg)[0]
    r_remus = steady_turn(REMUS, rudder_deg)[0]
    assert r_nomoto == pytest.approx(r_remus, rel=0.06)


def test_steady_turn_rate_is_gain_times_rudder():
    r, speed, _ = steady_turn(NOMOTO, 10.0)
    assert r == pytest.approx(NOMOTO.params.gain * math.radians(10.0), rel=1e-9)
    assert speed == pytest.approx(1.5, abs=1e-12)


def test_constant_speed():
    assert steady_speed(NOMOTO) == pytest.approx(1.5, abs=1e-12)


def test_positive_rudder_turns_to_starboard():
    states = run(NOMOTO, NOMOTO.initial_state(), [0.2] * 6)
    assert all(s.r > 0 for s in states)
    assert states[-1].psi > 0 and states[-1].y > 0


@pytest.mark.parametrize("current_xy", [(0.0, 0.3), (-0.3, 0.1)])
def test_current_is_added_to_the_kinematics(current_xy):
    assert drift(NOMOTO, current_xy, duration=60.0) == pytest.approx(
        (60.0 * current_xy[0], 60.0 * current_xy[1]), abs=1e-9
    )


def test_state_velocity_is_over_ground_in_the_body_frame():
    current = (0.2, -0.1)
    state = run(NOMOTO, NOMOTO.initial_state(), [0.3] * 7, current)[-1]
    over_ground = (1.5 * math.cos(state.psi) + current[0], 1.5 * math.sin(state.psi) + current[1])
    body = (
        over_ground[0] * math.cos(state.psi) + over_ground[1] * math.sin(state.psi),
        -over_ground[0] * math.sin(state.psi) + over_ground[1] * math.cos(state.psi),
    )
    assert (state.u, state.v) == pytest.approx(body, abs=1e-12)


def test_no_blow_up_over_10000_random_rudder_steps():
    rng = np.random.default_rng(1)
    state = NOMOTO.initial_state()
    for command in rng.uniform(-1.0, 1.0, 10_000) * NOMOTO.delta_max:
        state = NOMOTO.step(state, float(command), (0.1, 0.2))
    assert all(math.isfinite(value) for value in state)
    assert abs(state.r) <= NOMOTO.params.gain * NOMOTO.delta_max * 1.01


def test_nan_rudder_command_raises():
    with pytest.raises(ValueError, match="NaN"):
        NOMOTO.step(NOMOTO.initial_state(), math.nan)


def test_bad_parameters_name_the_field():
    with pytest.raises(ValueError, match=r"time_constant.*-2"):
        NomotoParams(time_constant=-2.0)
