"""Observation kwargs belong to their observation: one given to another is refused, not ignored."""

from __future__ import annotations

import re

import gymnasium as gym
import pytest

import auvbench  # noqa: F401 - registers the ids

SONAR_ONLY = "sonar_rays sets the beams of observation='sonar' only, got observation="
NOT_SONAR = "obstacle_slots sets the slots of the et, blind and oracle observations, not of 'sonar'"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"observation": "et", "sonar_rays": 8}, SONAR_ONLY + "'et'"),
        ({"sonar_rays": 32}, SONAR_ONLY + "'et'"),
        ({"observation": "oracle", "sonar_rays": 8}, SONAR_ONLY + "'oracle'"),
        ({"observation": "blind", "sonar_rays": 8}, SONAR_ONLY + "'blind'"),
        ({"observation": "sonar", "obstacle_slots": 3}, NOT_SONAR),
    ],
)
def test_a_kwarg_of_another_observation_is_refused_not_ignored(kwargs, message):
    """``sonar_rays=32`` with the default observation once changed nothing, silently."""
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        gym.make("auvbench/SingleObstacle-v0", **kwargs)
    assert gym.make("auvbench/SingleObstacle-v0", observation="sonar").observation_space.shape == (4 + 16,)
