"""The episode budget, progress and checkpoint cadence of baselines/callbacks.py (SPEC §8 protocol)."""

from types import SimpleNamespace

import numpy as np
import pytest

from baselines.callbacks import TrainingProtocol


def step(protocol: TrainingProtocol, model: SimpleNamespace, done: bool) -> bool:
    model.num_timesteps += 1
    protocol.update_locals({"dones": np.array([done])})
    return protocol.on_step()


def make(episodes, timesteps, episodes_done=0, every=2):
    model = SimpleNamespace(num_timesteps=0, get_env=lambda: None, logger=None)
    protocol = TrainingProtocol(episodes, timesteps, checkpoint_every=every, episodes_done=episodes_done)
    protocol.init_callback(model)
    return protocol, model


def test_training_stops_at_the_episode_budget_and_progress_counts_episodes():
    protocol, model = make(episodes=4, timesteps=1000)
    assert step(protocol, model, False) and model.progress_override == pytest.approx(0.001)
    assert step(protocol, model, True) and model.progress_override == pytest.approx(0.25)
    assert step(protocol, model, True) and model.progress_override == pytest.approx(0.5)
    assert step(protocol, model, True)
    assert not step(protocol, model, True)  # episode 4 of 4
    assert protocol.episodes_done == 4 and model.progress_override == 1.0


def test_progress_is_the_larger_of_the_episode_and_timestep_fractions():
    protocol, model = make(episodes=100, timesteps=10)
    for _ in range(5):
        step(protocol, model, False)
    assert model.progress_override == pytest.approx(0.5)


def test_a_resumed_count_continues_and_checkpoints_fall_due_every_n_episodes():
    protocol, model = make(episodes=10, timesteps=1000, episodes_done=3, every=2)
    step(protocol, model, True)  # episode 4
    assert protocol._checkpoint_due
    protocol.on_rollout_start()
    assert not protocol._checkpoint_due
    step(protocol, model, True)  # episode 5
    assert not protocol._checkpoint_due
    assert model.progress_override == pytest.approx(0.5)


def test_no_episode_budget_means_timesteps_only():
    protocol, model = make(episodes=None, timesteps=4)
    assert all(step(protocol, model, True) for _ in range(4))
    assert model.progress_override == 1.0
