"""Proportional prioritized replay and ET-SAC-PER (baselines/per.py, SPEC §8)."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from baselines.per import PERSAC, PrioritizedReplayBuffer, importance_weights, weighted_critic_loss

OBS = spaces.Box(-1e6, 1e6, (1,), np.float32)
ACT = spaces.Box(-1.0, 1.0, (1,), np.float32)


def make_buffer(n: int, capacity: int = 64, **kwargs) -> PrioritizedReplayBuffer:
    """A buffer holding n transitions whose observation is their insertion number."""
    buffer = PrioritizedReplayBuffer(capacity, OBS, ACT, device="cpu", **kwargs)
    for i in range(n):
        obs = np.array([[float(i)]], dtype=np.float32)
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.zeros(1), [{}])
    return buffer


def test_new_transitions_get_the_max_priority():
    buffer = make_buffer(3)
    np.testing.assert_allclose(buffer.probabilities(np.arange(3)), [1 / 3, 1 / 3, 1 / 3])
    buffer.update_priorities(np.array([0]), np.array([2.0]))
    obs = np.zeros((1, 1), dtype=np.float32)
    buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.zeros(1), [{}])
    assert buffer.max_priority == 2.0 + 1e-6
    np.testing.assert_allclose(buffer._sum_tree.leaves(np.array([0, 3])), [(2.0 + 1e-6) ** 0.6] * 2)


def test_priorities_are_updated_from_td_errors():
    buffer = make_buffer(4)
    buffer.update_priorities(np.array([1, 2]), np.array([-0.5, 3.0]))
    leaves = buffer._sum_tree.leaves(np.arange(4))
    np.testing.assert_allclose(leaves, [1.0, (0.5 + 1e-6) ** 0.6, (3.0 + 1e-6) ** 0.6, 1.0])
    assert buffer._sum_tree.root == pytest.approx(leaves.sum())
    assert buffer._min_tree.root == pytest.approx((0.5 + 1e-6) ** 0.6)
    assert buffer.max_priority == 3.0 + 1e-6


def test_a_transition_sampled_twice_keeps_its_last_td_error():
    buffer = make_buffer(3)
    buffer.update_priorities(np.array([1, 2, 1]), np.array([5.0, 2.0, 0.5]))
    np.testing.assert_allclose(buffer._sum_tree.leaves(np.array([1, 2])), [(0.5 + 1e-6) ** 0.6, (2.0 + 1e-6) ** 0.6])
    assert buffer.max_priority == 5.0 + 1e-6


def test_update_rejects_non_finite_td_errors():
    buffer = make_buffer(2)
    with pytest.raises(ValueError, match="td_errors must be finite"):
        buffer.update_priorities(np.array([0]), np.array([np.nan]))


def test_sampling_frequencies_follow_p_to_the_alpha():
    np.random.seed(0)
    priorities = np.array([0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0])
    buffer = make_buffer(8)
    buffer.update_priorities(np.arange(8), priorities - 1e-6)
    counts = np.zeros(8)
    for _ in range(200):
        batch = buffer.sample(256)
        np.add.at(counts, batch.observations.numpy().astype(int).ravel(), 1)
    expected = priorities**0.6 / np.sum(priorities**0.6) * counts.sum()
    chi_square = np.sum((counts - expected) ** 2 / expected)
    assert chi_square < 24.32  # chi-square 0.999 quantile, 7 degrees of freedom


def test_alpha_zero_samples_uniformly():
    np.random.seed(1)
    buffer = make_buffer(4, alpha=0.0)
    buffer.update_priorities(np.arange(4), np.array([0.1, 1.0, 10.0, 100.0]))
    counts = np.bincount(buffer.sample(4000).observations.numpy().astype(int).ravel(), minlength=4)
    # binomial(4000, 1/4): standard deviation 27.4, so ±5 sigma is ±137
    assert np.all(np.abs(counts - 1000) < 137)


def test_weights_are_normalised_by_the_largest_weight_in_the_buffer():
    np.random.seed(2)
    buffer = make_buffer(5)
    priorities = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    buffer.update_priorities(np.arange(5), priorities - 1e-6)
    buffer.beta = 0.5
    batch = buffer.sample(64)
    p_alpha = priorities**0.6
    probability = p_alpha / p_alpha.sum()
    raw = (5 * probability) ** -0.5
    expected = raw[batch.indices] / raw.max()
    np.testing.assert_allclose(batch.weights.numpy().ravel(), expected, rtol=1e-6)
    assert batch.weights.max().item() <= 1.0
    np.testing.assert_allclose(importance_weights(probability, probability.min(), 0.5), raw / raw.max())


def test_beta_is_annealed_linearly_from_beta0_to_one():
    buffer = make_buffer(1)
    for progress, beta in [(0.0, 0.4), (0.25, 0.55), (0.5, 0.7), (1.0, 1.0), (1.5, 1.0)]:
        buffer.set_progress(progress)
        assert buffer.beta == pytest.approx(beta)


def test_weighted_critic_loss_and_mean_td_error():
    q1 = th.tensor([[1.0], [2.0]])
    q2 = th.tensor([[3.0], [2.0]])
    target = th.zeros(2, 1)
    weights = th.tensor([[1.0], [0.5]])
    loss, mean_td = weighted_critic_loss([q1, q2], target, weights)
    # 0.5 * (mean(1*1, 0.5*4) + mean(1*9, 0.5*4)) = 0.5 * (1.5 + 5.5)
    assert loss.item() == pytest.approx(3.5)
    np.testing.assert_allclose(mean_td.numpy().ravel(), [2.0, 2.0])


def test_per_sac_updates_the_priorities_it_sampled_and_anneals_beta():
    env = gym.make("Pendulum-v1")
    model = PERSAC(
        "MlpPolicy",
        env,
        learning_starts=0,
        batch_size=32,
        seed=0,
        device="cpu",
        policy_kwargs={"net_arch": [16, 16]},
    )
    model.learn(40)
    buffer = model.replay_buffer
    sampled = {}
    original_sample, original_update = buffer.sample, buffer.update_priorities

    def spy_sample(batch_size, env=None):
        batch = original_sample(batch_size, env)
        sampled["indices"] = batch.indices
        return batch

    def spy_update(indices, td_errors):
        sampled["updated"] = indices
        sampled["td"] = td_errors
        original_update(indices, td_errors)

    buffer.sample, buffer.update_priorities = spy_sample, spy_update
    model.progress_override = 0.5
    model.train(gradient_steps=1, batch_size=32)
    np.testing.assert_array_equal(sampled["updated"], sampled["indices"])
    last_td = dict(zip(sampled["indices"].tolist(), np.abs(sampled["td"]).ravel().tolist(), strict=True))
    leaves = buffer._sum_tree.leaves(np.array(list(last_td)))
    np.testing.assert_allclose(leaves, (np.array(list(last_td.values())) + 1e-6) ** 0.6, rtol=1e-6)
    assert buffer.beta == pytest.approx(0.7)


def test_per_sac_rejects_another_buffer_class():
    from stable_baselines3.common.buffers import ReplayBuffer

    with pytest.raises(ValueError, match="replay_buffer_class"):
        PERSAC("MlpPolicy", "Pendulum-v1", replay_buffer_class=ReplayBuffer)


def test_buffer_rejects_several_envs():
    with pytest.raises(ValueError, match="n_envs must be 1, got 2"):
        PrioritizedReplayBuffer(8, OBS, ACT, n_envs=2)


def test_with_unit_weights_per_sac_makes_the_same_update_as_sb3_sac():
    from stable_baselines3 import SAC
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.type_aliases import ReplayBufferSamples

    from baselines.per import PrioritizedReplayBufferSamples

    rng = np.random.default_rng(0)
    batch = ReplayBufferSamples(
        observations=th.tensor(rng.uniform(-1, 1, (8, 3)), dtype=th.float32),
        actions=th.tensor(rng.uniform(-1, 1, (8, 1)), dtype=th.float32),
        next_observations=th.tensor(rng.uniform(-1, 1, (8, 3)), dtype=th.float32),
        dones=th.zeros(8, 1),
        rewards=th.tensor(rng.uniform(-1, 0, (8, 1)), dtype=th.float32),
    )
    kwargs = {"seed": 0, "device": "cpu", "policy_kwargs": {"net_arch": [8, 8]}, "learning_starts": 0}
    sac, per = SAC("MlpPolicy", "Pendulum-v1", **kwargs), PERSAC("MlpPolicy", "Pendulum-v1", **kwargs)
    for model in (sac, per):
        model.set_logger(configure(None, []))
    obs = np.zeros((1, 3), dtype=np.float32)
    for _ in range(8):
        per.replay_buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.zeros(1), [{}])
    sac.replay_buffer.sample = lambda batch_size, env=None: batch
    per.replay_buffer.sample = lambda batch_size, env=None: PrioritizedReplayBufferSamples(
        *batch[:5], discounts=None, weights=th.ones(8, 1), indices=np.arange(8)
    )
    for model in (sac, per):
        th.manual_seed(1)
        model.train(gradient_steps=3, batch_size=8)
    for (name, a), (_, b) in zip(sac.policy.state_dict().items(), per.policy.state_dict().items(), strict=True):
        th.testing.assert_close(a, b, msg=name)
    assert not np.allclose(per.replay_buffer._sum_tree.leaves(np.arange(8)), 1.0)  # priorities moved
