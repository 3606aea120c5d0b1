"""The fused single-env step equals the reference step (World, reward, observation, info modules) bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from auvbench.scenarios import get, names

IDS = [get(name).gym_id for name in names()]


def _reference_env(env_id: str, **kwargs) -> gym.Env:
    """An env whose every layout runs the reference step."""
    env = gym.make(env_id, **kwargs)
    env.unwrapped._fast_constants = lambda: None
    env.unwrapped._fast = None
    return env


def assert_same_info(a: dict, b: dict, context: str) -> None:
    """Equal infos: the same keys in the same order, arrays of the same dtype and shape with the same bytes."""
    assert list(a) == list(b), context
    for key, value in a.items():
        if isinstance(value, np.ndarray):
            other = b[key]
            assert isinstance(other, np.ndarray) and value.dtype == other.dtype, f"{context}: {key}"
            assert value.shape == other.shape and value.tobytes() == other.tobytes(), f"{context}: {key}"
        else:
            assert value == b[key], f"{context}: {key}"


def _assert_same_episodes(env_id: str, n_steps: int = 400, **kwargs) -> None:
    fast, reference = gym.make(env_id, **kwargs), _reference_env(env_id, **kwargs)
    actions = np.random.default_rng(3).uniform(-1.2, 1.2, (n_steps, 1)).astype(np.float32)
    for env in (fast, reference):
        env.reset(seed=11)
    used_fast = False
    for t, action in enumerate(actions):
        used_fast |= fast.unwrapped._fast is not None
        assert reference.unwrapped._fast is None
        out_fast, out_reference = fast.step(action), reference.step(action)
        context = f"{env_id} {kwargs} step {t}"
        assert out_fast[0].tobytes() == out_reference[0].tobytes(), context
        assert out_fast[1:4] == out_reference[1:4], context
        assert_same_info(out_fast[4], out_reference[4], context)
        assert fast.unwrapped.world.events == reference.unwrapped.world.events, context
        assert fast.unwrapped.world.min_distances == reference.unwrapped.world.min_distances, context
        if out_fast[2] or out_fast[3]:
            for env in (fast, reference):
                env.reset()
    assert used_fast


@pytest.mark.parametrize("env_id", IDS)
def test_fused_step_equals_reference_on_every_id(env_id):
    _assert_same_episodes(env_id)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"obstacle_slots": 3, "reward": "plain"},
        {"reward_coefficients": {"unsafe_penalty_mode": "per_step", "k_t": 0.7}},
        {"reward_coefficients": {"k_p": 0.8}},
        {"dynamics": "nomoto", "current": (0.2, -1.0)},
        {"action_delay": 2, "rudder_failure": {"step": 20, "kind": "stuck"}},
        {"rudder_failure": {"step": 10, "kind": "weakened", "factor": 0.3}, "sensor_range": 12.0},
        {"sensor_noise": (0.4, 0.06), "obstacle_slots": 2},
    ],
)
def test_fused_step_equals_reference_with_kwargs(kwargs):
    _assert_same_episodes("auvbench/DynamicObstacle-v0", **kwargs)
    _assert_same_episodes("auvbench/RandomDynamic-v0", **kwargs)
