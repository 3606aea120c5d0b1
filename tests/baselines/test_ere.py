"""Emphasizing Recent Experience sampling and ET-SAC-ERE (baselines/ere.py, SPEC §8)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from baselines.ere import ERESAC, EREReplayBuffer, ere_window

OBS = spaces.Box(-1e6, 1e6, (1,), np.float32)
ACT = spaces.Box(-1.0, 1.0, (1,), np.float32)


def fill(buffer: EREReplayBuffer, n: int) -> None:
    """Add n transitions whose observation is their insertion number."""
    for i in range(n):
        obs = np.array([[float(i)]], dtype=np.float32)
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.zeros(1), [{}])


def test_window_over_k_matches_hand_computed_values():
    # N = 100000, K = 300, eta = 0.996: 1e5 * 0.996^(1000/300) = 98672.9, 1e5 * 0.996^500 = 13479.4,
    # 1e5 * 0.996^1000 = 1816.9 < c_min
    assert ere_window(100_000, 1, 300, 0.996, 5000) == 98672
    assert ere_window(100_000, 150, 300, 0.996, 5000) == 13479
    assert ere_window(100_000, 300, 300, 0.996, 5000) == 5000


def test_window_shrinks_from_the_first_to_the_last_update_and_never_exceeds_n():
    windows = [ere_window(50_000, k, 200, 0.996, 5000) for k in range(1, 201)]
    assert windows == sorted(windows, reverse=True)
    assert windows[0] < 50_000
    assert all(ere_window(3000, k, 200, 0.996, 5000) == 3000 for k in (1, 100, 200))
    assert all(ere_window(50_000, k, 200, 1.0, 5000) == 50_000 for k in (1, 100, 200))


def test_window_rejects_k_outside_the_round():
    with pytest.raises(ValueError, match="k=0, K=10"):
        ere_window(100, 0, 10, 0.996, 5)


def test_eta_is_annealed_linearly_from_eta0_to_one():
    buffer = EREReplayBuffer(10, OBS, ACT, device="cpu")
    for progress, eta in [(0.0, 0.996), (0.5, 0.998), (1.0, 1.0), (2.0, 1.0)]:
        buffer.set_progress(progress)
        assert buffer.eta == pytest.approx(eta)


@pytest.mark.parametrize(("capacity", "n_added"), [(30_000, 20_000), (12_000, 20_000)])
def test_the_sampler_draws_from_the_k_th_most_recent_window(capacity, n_added):
    np.random.seed(0)
    buffer = EREReplayBuffer(capacity, OBS, ACT, device="cpu", c_min=2000)
    fill(buffer, n_added)
    n_stored = min(capacity, n_added)
    buffer.begin_round(10)
    for k in range(1, 11):
        c_k = ere_window(n_stored, k, 10, 0.996, 2000)
        inserted = buffer.sample(4096).observations.numpy().ravel()
        assert buffer.last_window == c_k
        assert n_added - c_k <= inserted.min() < n_added - 0.99 * c_k  # the draws cover the whole window
        assert n_added - 1 - 0.01 * c_k < inserted.max() <= n_added - 1
    with pytest.raises(RuntimeError, match="round of 10 updates already used up"):
        buffer.sample(1)
    buffer.end_round()
    buffer.sample(1)
    assert buffer.last_window == n_stored


def test_ere_sac_runs_one_round_of_k_updates_per_episode_of_k_steps():
    env = gym.make("Pendulum-v1")  # 200 steps per episode
    model = ERESAC(
        "MlpPolicy",
        env,
        learning_starts=0,
        batch_size=32,
        seed=0,
        device="cpu",
        policy_kwargs={"net_arch": [16, 16]},
        replay_buffer_kwargs={"c_min": 50},
    )
    buffer = model.replay_buffer
    windows = []
    original_sample = buffer.sample

    def spy_sample(batch_size, env=None):
        batch = original_sample(batch_size, env)
        windows.append((buffer.round_step, buffer.round_length, buffer.last_window))
        return batch

    buffer.sample = spy_sample
    model.learn(400)
    assert len(windows) == 400
    assert [w[1] for w in windows] == [200] * 400
    assert [w[0] for w in windows] == list(range(1, 201)) * 2
    eta_first = 0.996 + 0.004 * 200 / 400  # the first round starts after 200 of 400 steps
    assert windows[0][2] == ere_window(200, 1, 200, eta_first, 50)
    assert windows[199][2] == 50
    assert windows[200][2] == ere_window(400, 1, 200, 1.0, 50) == 400


def test_ere_sac_requires_episode_rounds():
    with pytest.raises(ValueError, match="train_freq must be"):
        ERESAC("MlpPolicy", "Pendulum-v1", train_freq=1)
    with pytest.raises(ValueError, match="gradient_steps must be -1"):
        ERESAC("MlpPolicy", "Pendulum-v1", gradient_steps=1)
