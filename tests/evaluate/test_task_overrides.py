"""An env kwarg may not replace the evaluated task: ``scenario`` or ``gymnasium.make``'s own arguments."""

from __future__ import annotations

import pytest

from auvbench.evaluate.__main__ import main
from auvbench.evaluate.agents import MAKE_ARGUMENTS, evaluate_agent_files, refuse_task_overrides

AGENT = "leaderboard/reference/runs/SingleObstacle-v0/et-sac-ere/seed0/agent.zip"


def test_a_scenario_kwarg_is_refused_before_anything_runs(capsys):
    """``gymnasium.make(id, scenario=...)`` swaps the scenario: the result would carry MultiObstacle-v0's id
    for SingleObstacle-v0's episodes."""
    argv = [AGENT, "--scenario", "auvbench/MultiObstacle-v0", "--env-kwarg", 'scenario="SingleObstacle-v0"']
    assert main(argv) == 1
    assert capsys.readouterr().err == (
        "auvbench.evaluate: error: env_kwargs.scenario: 'SingleObstacle-v0': the scenario is the evaluated id, "
        "an env kwarg may not replace it\n"
    )
    with pytest.raises(ValueError, match=r"^env_kwargs\.scenario: "):
        evaluate_agent_files([AGENT], "auvbench/MultiObstacle-v0", env_kwargs={"scenario": "SingleObstacle-v0"})


@pytest.mark.parametrize("key", MAKE_ARGUMENTS)
def test_gymnasium_make_arguments_are_refused(key):
    with pytest.raises(ValueError, match=rf"^env_kwargs\.{key}: 7: gymnasium\.make's own argument"):
        refuse_task_overrides({"obstacle_slots": 3, key: 7})


def test_the_env_s_own_kwargs_pass():
    refuse_task_overrides({"observation": "oracle", "obstacle_slots": 3})
