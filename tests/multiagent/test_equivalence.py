"""The scripted obstacle agents reproduce the Gymnasium env step for step (SPEC §6)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence

import auvbench  # noqa: F401  (registers the ids)
from auvbench.controllers import AvoidanceController
from auvbench.multiagent import parallel_env, scripted_obstacle_policy
from auvbench.scenarios import names

MOVING_OBSTACLE_SCENARIOS = (
    "DynamicObstacle-v0",
    "RandomDynamic-v0",
    "RandomDynamicHard-v0",
    "RandomDynamic-v3",
    "RandomDynamicHard-v3",
)
SEEDS = (0, 7, 10_001)


def _assert_same_episode(name: str, seed: int, driver: str, **kwargs) -> tuple[int, int]:
    """Run the Gymnasium env and the parallel env side by side; returns the episode length and the number of times
    an obstacle agent turned back at a segment end."""
    single = gym.make(f"auvbench/{name}")
    multi = parallel_env(name, **kwargs)
    policy = scripted_obstacle_policy(multi)
    controller = AvoidanceController()
    rng = np.random.default_rng(seed)
    obs, info = single.reset(seed=seed)
    observations, infos = multi.reset(seed=seed)
    assert np.array_equal(obs, observations["auv_0"])
    assert data_equivalence(info, infos["auv_0"])
    turnarounds = 0
    for step in range(1, 1000):
        action = controller(single) if driver == "controller" else rng.uniform(-1.0, 1.0, 1).astype(np.float32)
        actions = {agent: policy(agent, observations[agent]) for agent in multi.agents if agent != "auv_0"}
        actions["auv_0"] = action
        obs, reward, terminated, truncated, info = single.step(action)
        previous = {agent: observations[agent][2:4] for agent in actions if agent != "auv_0"}
        observations, rewards, terminations, truncations, infos = multi.step(actions)
        turnarounds += sum(float(np.dot(v, observations[agent][2:4])) < 0.0 for agent, v in previous.items())
        where = f"{name} seed {seed} step {step}"
        assert np.array_equal(obs, observations["auv_0"]), where
        assert reward == rewards["auv_0"], where
        assert (terminated, truncated) == (terminations["auv_0"], truncations["auv_0"]), where
        assert data_equivalence(info, infos["auv_0"]), where
        if terminated or truncated:
            assert multi.agents == []
            return step, turnarounds
    raise AssertionError("episode did not end")


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", MOVING_OBSTACLE_SCENARIOS)
@pytest.mark.parametrize("driver", ["controller", "random"])
def test_scripted_obstacle_agents_reproduce_the_gymnasium_env(name, seed, driver):
    _assert_same_episode(name, seed, driver)


def test_equivalence_covers_turnarounds_and_truncation():
    """The controller's DynamicObstacle transit outlasts obstacle 1's turn at (25, -15); seed 10 of
    RandomDynamicHard runs into the time limit."""
    assert _assert_same_episode("DynamicObstacle-v0", 0, "controller")[1] >= 1
    assert _assert_same_episode("RandomDynamicHard-v0", 10, "controller")[0] == 300


@pytest.mark.parametrize("name", names())
def test_obstacles_scripted_inside_the_env_reproduce_the_gymnasium_env(name):
    _assert_same_episode(name, 3, "controller", obstacle_agents=False)
