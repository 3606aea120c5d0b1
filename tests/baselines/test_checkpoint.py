"""Checkpoints of every method load back and training continues (baselines/checkpoint.py)."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from baselines.algorithms import ALGORITHMS, get_algorithm
from baselines.checkpoint import latest_checkpoint, load_checkpoint, save_checkpoint
from baselines.config import load_hyperparameters, split_hyperparameters

CONFIGS = Path(__file__).parent / "configs"


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_a_checkpoint_of_every_method_loads_and_training_continues(tmp_path, algo):
    cls = get_algorithm(algo)
    policy, _, kwargs = split_hyperparameters(load_hyperparameters(algo, "Pendulum-v1", CONFIGS))
    model = cls(policy, gym.make("Pendulum-v1"), seed=0, device="cpu", **kwargs)
    model.learn(400)
    observation = np.zeros(3, dtype=np.float32)
    saved = save_checkpoint(model, tmp_path / "checkpoints", episodes_done=2)

    checkpoint = latest_checkpoint(tmp_path / "checkpoints")
    assert checkpoint == saved
    loaded = load_checkpoint(cls, checkpoint, gym.make("Pendulum-v1"))

    assert type(loaded) is cls
    assert loaded.num_timesteps == model.num_timesteps == checkpoint.num_timesteps
    np.testing.assert_array_equal(
        loaded.predict(observation, deterministic=True)[0], model.predict(observation, deterministic=True)[0]
    )
    if isinstance(model, OffPolicyAlgorithm):
        assert type(loaded.replay_buffer) is type(model.replay_buffer)
        assert loaded.replay_buffer.size() == model.replay_buffer.size()
    loaded.learn(400, reset_num_timesteps=False)
    assert loaded.num_timesteps >= 800
