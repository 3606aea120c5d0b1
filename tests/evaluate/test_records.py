"""Episode records from env infos (a fake env with known answers, then every registered scenario)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest

from auvbench import metrics
from auvbench.evaluate.records import RecordBuilder
from auvbench.evaluate.rollout import run_episode
from auvbench.scenarios import names


class LineEnv(gym.Env):
    """Moves 1 m along +x per step past one obstacle of radius 0.5 at (3, 1); reaches the target at x = 5."""

    observation_space = gym.spaces.Box(-10, 10, (1,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (1,), np.float32)

    def __init__(self) -> None:
        self.layout = SimpleNamespace(obstacles=(SimpleNamespace(radius=0.5),))
        self.x = 0.0

    def _info(self) -> dict:
        distance = math.hypot(self.x - 3.0, 1.0)
        return {
            "position": (self.x, 0.0),
            "obstacle_positions": [(3.0, 1.0)],
            "obstacle_distances": [distance],
            "detected": [distance <= 2.0],
            "in_unsafe_zone": [distance <= 1.2],
            "is_success": self.x >= 5.0,
            "collision": False,
            "out_of_bounds": False,
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = 0.0
        return np.array([self.x], np.float32), self._info()

    def step(self, action):
        self.x += 1.0
        info = self._info()
        return np.array([self.x], np.float32), -1.0 + 10.0 * info["is_success"], info["is_success"], False, info


def test_record_of_the_fake_env_has_known_metrics() -> None:
    seen = []
    record = run_episode(LineEnv(), lambda obs: seen.append(float(obs[0])) or np.zeros(1), seed=3)
    assert seen == [0.0, 1.0, 2.0, 3.0, 4.0]  # the policy saw each observation once
    got = metrics.episode_metrics(record)
    # distances at x = 0..5: sqrt(10), sqrt(5), sqrt(2), 1, sqrt(2), sqrt(5)
    assert got["min_distance"] == [1.0]
    assert got["min_clearance"] == [0.5]
    assert got["path_length"] == 5.0
    assert got["episode_length"] == 5
    assert got["episode_return"] == 5.0  # 4 x (-1) + 9
    assert got["trigger_rate"] == pytest.approx(3 / 5)  # x = 2, 3, 4 within 2 m
    assert got["unsafe_steps"] == 1  # only x = 3
    assert got["success"] and not got["collision"]
    assert record.seed == 3


def test_builder_names_missing_info_keys() -> None:
    with pytest.raises(KeyError, match=r"info of step 0 lacks \['detected', 'in_unsafe_zone'"):
        RecordBuilder([1.0], {"position": (0, 0), "obstacle_positions": [], "obstacle_distances": []}, None)


def zigzag(t: int) -> np.ndarray:
    return np.array([math.sin(t / 7.0)], np.float32)


@pytest.mark.parametrize("name", names())
def test_records_agree_with_the_env_final_info(name) -> None:
    """The record's min distance and clearance equal those the env reports on the last step."""
    env = gym.make(f"auvbench/{name}")
    for seed in (10_000, 10_001):
        _, info = env.reset(seed=seed)
        builder = RecordBuilder([o.radius for o in env.unwrapped.layout.obstacles], info, seed)
        done, t = False, 0
        while not done:
            _, reward, terminated, truncated, info = env.step(zigzag(t))
            builder.add(reward, info)
            done, t = terminated or truncated, t + 1
        record = builder.finish()
        np.testing.assert_allclose(metrics.min_distance(record), info["min_distance"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(metrics.min_clearance(record), info["min_clearance"], rtol=0, atol=1e-12)
        assert metrics.episode_length(record) == t
        assert record.success == info["is_success"] and record.collision == info["collision"]


@pytest.mark.parametrize("name", ["SingleObstacle-v0", "MultiObstacle-v0", "DynamicObstacle-v0"])
def test_straight_line_collides_in_paper_scenarios(name) -> None:
    record = run_episode(gym.make(f"auvbench/{name}"), lambda obs: np.zeros(1, np.float32), seed=0)
    assert record.collision and not record.success
    closest = min(metrics.min_distance(record))
    assert closest <= 2.0  # inside the 2 m collision circle of a 1.5 m obstacle
