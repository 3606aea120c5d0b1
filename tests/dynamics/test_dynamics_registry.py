"""Models chosen by name, the common interface, and the docs table."""

import math
from pathlib import Path

import pytest

from auvbench.dynamics import MODEL_NAMES, NomotoParams, Remus100Params, VehicleState, get_model
from auvbench.dynamics.behaviour import behaviour_table

DOC = Path(__file__).resolve().parents[2] / "docs" / "dynamics.md"


def test_model_names():
    assert MODEL_NAMES == ("remus100", "nomoto")


def test_unknown_model_names_the_value_and_the_valid_names():
    with pytest.raises(ValueError, match=r"'remus'.*valid names: remus100, nomoto"):
        get_model("remus")


def test_params_of_the_wrong_model_are_refused():
    with pytest.raises(ValueError, match="NomotoParams"):
        get_model("nomoto", Remus100Params())


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_common_interface(name):
    model = get_model(name)
    assert model.name == name
    assert model.cruise_speed == 1.5
    assert model.delta_max == pytest.approx(math.radians(20.0))
    state = model.initial_state(1.0, 2.0, 0.5)
    assert state == VehicleState(1.0, 2.0, 0.5, 1.5, 0.0, 0.0, 0.0)
    assert all(type(value) is float for value in state)
    after = model.step(state, 0.1)
    assert isinstance(after, VehicleState)
    assert all(type(value) is float for value in after)


def test_initial_state_moving_with_the_water():
    state = get_model("remus100").initial_state(psi=math.pi / 2, current_xy=(0.0, 0.3))
    assert (state.u, state.v) == pytest.approx((1.8, 0.0))


def test_custom_params():
    model = get_model("nomoto", NomotoParams(gain=0.5))
    assert model.params.gain == 0.5


def test_docs_table_is_the_measured_behaviour():
    assert behaviour_table() in DOC.read_text(encoding="utf-8"), "regenerate: python -m auvbench.dynamics.behaviour"
