"""Upper bounds on env kwargs (SPEC §9): each refusal names the argument, the limit and the value."""

from __future__ import annotations

import gymnasium as gym
import pytest

import auvbench  # noqa: F401  (registers the scenarios)
from auvbench.scenarios import names


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"obstacle_slots": 10**9}, "obstacle_slots must be at most 16, got 1000000000"),
        ({"sonar_rays": 100_000, "observation": "sonar"}, "sonar_rays must be at most 360, got 100000"),
        ({"action_delay": 10**6}, "action_delay must be at most 20 steps, got 1000000"),
        ({"current": (1e9, 0)}, "current speed must be at most 3 m/s, got 1000000000.0"),
        ({"current": (0.5, float("nan"))}, "current direction must be finite, got nan"),
        ({"sensor_noise": (50, 0.01)}, "sensor_noise range std must be at most 5 m, got 50"),
        ({"sensor_noise": (0.1, 9)}, "sensor_noise bearing std must be at most 0.785398 rad, got 9"),
        ({"sensor_range": 1e6}, "sensor_range must be at most 100 m, got 1000000.0"),
        ({"obstacle_slots": "many"}, "obstacle_slots must be a number, got 'many'"),
    ],
)
@pytest.mark.parametrize("scenario", names())
def test_env_kwargs_above_their_limit_are_refused(scenario, kwargs, message):
    with pytest.raises(ValueError) as caught:
        gym.make(f"auvbench/{scenario}", **kwargs)
    assert str(caught.value) == message


def test_the_limits_themselves_are_accepted():
    env = gym.make(
        "auvbench/RandomStatic-v0", obstacle_slots=16, action_delay=20, current=(3.0, 1.0), sensor_noise=(5, 0.78)
    )
    env.reset(seed=10_000)
    env.close()
    gym.make("auvbench/SingleObstacle-v0", observation="sonar", sonar_rays=360).reset(seed=0)
