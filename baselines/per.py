"""ET-SAC-PER: SAC with proportional prioritized experience replay (Schaul et al. 2016; SPEC §8).

- P(i) = p_i^α / Σ_j p_j^α with p_i = |δ_i| + ε, α = 0.6, ε = 1e-6.
- New transitions get the largest priority seen so far, so each is replayed at least once early on.
- Importance-sampling weights w_i = (N P(i))^-β, divided by the largest weight in the buffer
  (Schaul et al., Algorithm 1), so that w <= 1; β grows linearly from β0 = 0.4 to 1 over training.
- For SAC, δ is the mean of the two critics' TD errors, and only the critic loss is weighted
  (the actor and entropy losses stay uniform averages).

The policy is SB3's stock ``SACPolicy``, so a trained agent loads with ``stable_baselines3.SAC``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.common.vec_env import VecNormalize

from baselines.schedules import linear, training_progress
from baselines.segment_tree import MinTree, SumTree


class PrioritizedReplayBufferSamples(NamedTuple):
    """SB3's ``ReplayBufferSamples`` plus the IS weights (shape (batch, 1)) and the buffer indices."""

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    discounts: th.Tensor | None
    weights: th.Tensor
    indices: np.ndarray


def importance_weights(probabilities: np.ndarray, min_probability: float, beta: float) -> np.ndarray:
    """w_i = (N P(i))^-β / max_j w_j with max_j w_j = (N min_j P(j))^-β (Schaul et al. 2016, Alg. 1).

    N cancels in the ratio, which leaves (P(i) / min_j P(j))^-β.
    """
    return (probabilities / min_probability) ** -beta


def weighted_critic_loss(
    current_q_values: Sequence[th.Tensor], target_q_values: th.Tensor, weights: th.Tensor
) -> tuple[th.Tensor, th.Tensor]:
    """PER's critic loss Σ_j mean_i(w_i (Q_j(s_i, a_i) - y_i)^2) / 2 and δ_i = mean_j (Q_j(s_i, a_i) - y_i).

    With every w_i = 1 the loss is SB3's SAC critic loss. δ is detached: it only feeds the priorities.
    """
    td_errors = [current_q - target_q_values for current_q in current_q_values]
    loss = 0.5 * sum((weights * td**2).mean() for td in td_errors)
    assert isinstance(loss, th.Tensor)
    mean_td = th.stack(td_errors, dim=0).mean(dim=0).detach()
    return loss, mean_td


class PrioritizedReplayBuffer(ReplayBuffer):
    """Proportional prioritized replay on a sum tree (sampling) and a min tree (weight normalisation).

    :param alpha: priority exponent α (0 = uniform replay).
    :param beta0: IS exponent at the start of training; it grows linearly to ``beta1`` (see ``set_progress``).
    :param beta1: IS exponent at the end of training.
    :param eps: ε added to |δ| so that no transition gets probability zero.
    Only one env (``n_envs=1``) and ``optimize_memory_usage=False`` are supported.
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        alpha: float = 0.6,
        beta0: float = 0.4,
        beta1: float = 1.0,
        eps: float = 1e-6,
    ) -> None:
        if n_envs != 1:
            raise ValueError(f"PrioritizedReplayBuffer: n_envs must be 1, got {n_envs}")
        if optimize_memory_usage:
            raise ValueError("PrioritizedReplayBuffer: optimize_memory_usage must be False, got True")
        if alpha < 0:
            raise ValueError(f"PrioritizedReplayBuffer: alpha must be >= 0, got {alpha}")
        if not 0 <= beta0 <= 1 or not 0 <= beta1 <= 1:
            raise ValueError(f"PrioritizedReplayBuffer: beta0, beta1 must be in [0, 1], got {beta0}, {beta1}")
        if eps <= 0:
            raise ValueError(f"PrioritizedReplayBuffer: eps must be > 0, got {eps}")
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
        )
        self.alpha = alpha
        self.beta0 = beta0
        self.beta1 = beta1
        self.beta = beta0
        self.eps = eps
        self.max_priority = 1.0
        self._sum_tree = SumTree(self.buffer_size)
        self._min_tree = MinTree(self.buffer_size)

    def set_progress(self, progress: float) -> None:
        """β = β0 + (β1 - β0) · progress, progress in [0, 1] the fraction of training done."""
        self.beta = linear(self.beta0, self.beta1, progress)

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Store a transition with the largest priority seen so far."""
        index = self.pos
        super().add(obs, next_obs, action, reward, done, infos)
        self._set_priorities(np.array([index]), np.array([self.max_priority]))

    def probabilities(self, indices: np.ndarray) -> np.ndarray:
        """P(i) = p_i^α / Σ_j p_j^α for the given buffer indices."""
        return self._sum_tree.leaves(indices) / self._sum_tree.root

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> PrioritizedReplayBufferSamples:  # type: ignore[override]
        """Draw ``batch_size`` indices with probability P(i), stratified over equal slices of Σ p^α.

        Stratification (Schaul et al. 2016, Appendix B.2.1) leaves every draw's marginal at P(i) summed
        over the batch and lowers the variance of the batch composition.
        """
        size = self.size()
        if size == 0:
            raise ValueError("PrioritizedReplayBuffer.sample: the buffer is empty")
        total = self._sum_tree.root
        prefix = (np.arange(batch_size) + np.random.uniform(size=batch_size)) * (total / batch_size)
        indices = np.minimum(self._sum_tree.find_prefixsum(prefix), size - 1)
        min_probability = self._min_tree.root / total
        weights = importance_weights(self.probabilities(indices), min_probability, self.beta)
        samples = self._get_samples(indices, env=env)
        return PrioritizedReplayBufferSamples(
            *samples[:5],
            discounts=samples.discounts,
            weights=self.to_torch(weights.astype(np.float32).reshape(-1, 1)),
            indices=indices,
        )

    def update_priorities(self, indices: np.ndarray, td_errors: np.ndarray) -> None:
        """p_i = |δ_i| + ε for the sampled ``indices`` (a repeated index keeps its last δ)."""
        priorities = np.abs(np.asarray(td_errors, dtype=np.float64).reshape(-1)) + self.eps
        if not np.all(np.isfinite(priorities)):
            raise ValueError(f"PrioritizedReplayBuffer: td_errors must be finite, got {td_errors}")
        self.max_priority = max(self.max_priority, float(priorities.max()))
        # SAC's target uses a sampled next action, so a transition drawn twice in one batch gets two
        # different δ: keep the last one, as a loop over the batch would.
        reversed_indices = np.asarray(indices)[::-1]
        unique_indices, last = np.unique(reversed_indices, return_index=True)
        self._set_priorities(unique_indices, priorities[::-1][last])

    def _set_priorities(self, indices: np.ndarray, priorities: np.ndarray) -> None:
        scaled = priorities**self.alpha
        levels = self._sum_tree.ancestor_levels(indices) if indices.size > 1 else None
        self._sum_tree.update(indices, scaled, levels)
        self._min_tree.update(indices, scaled, levels)


class PERSAC(SAC):
    """SAC whose critic loss is weighted by PER's IS weights and whose TD errors update the priorities.

    ``replay_buffer_class`` is always ``PrioritizedReplayBuffer``; pass α, β0, β1 and ε through
    ``replay_buffer_kwargs``. β follows ``baselines.schedules.training_progress``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        given = kwargs.get("replay_buffer_class")
        if given is not None and not issubclass(given, PrioritizedReplayBuffer):
            raise ValueError(f"PERSAC: replay_buffer_class must be PrioritizedReplayBuffer, got {given}")
        kwargs["replay_buffer_class"] = PrioritizedReplayBuffer
        self.progress_override: float | None = None
        super().__init__(*args, **kwargs)

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """SB3 2.9's ``SAC.train`` with the critic loss Σ_j mean(w (Q_j - y)^2) / 2 and priority updates."""
        buffer = self.replay_buffer
        assert isinstance(buffer, PrioritizedReplayBuffer)
        buffer.set_progress(training_progress(self))
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers += [self.ent_coef_optimizer]
        self._update_learning_rate(optimizers)

        ent_coef_losses, ent_coefs = [], []
        actor_losses, critic_losses = [], []

        for gradient_step in range(gradient_steps):
            replay_data = buffer.sample(batch_size, env=self._vec_normalize_env)
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma

            if self.use_sde:
                self.actor.reset_noise()

            actions_pi, log_prob = self.actor.action_log_prob(replay_data.observations)
            log_prob = log_prob.reshape(-1, 1)

            ent_coef_loss = None
            if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
                ent_coef = th.exp(self.log_ent_coef.detach())
                assert isinstance(self.target_entropy, float)
                ent_coef_loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
                ent_coef_losses.append(ent_coef_loss.item())
            else:
                ent_coef = self.ent_coef_tensor
            ent_coefs.append(ent_coef.item())

            if ent_coef_loss is not None and self.ent_coef_optimizer is not None:
                self.ent_coef_optimizer.zero_grad()
                ent_coef_loss.backward()
                self.ent_coef_optimizer.step()

            with th.no_grad():
                next_actions, next_log_prob = self.actor.action_log_prob(replay_data.next_observations)
                next_q_values = th.cat(self.critic_target(replay_data.next_observations, next_actions), dim=1)
                next_q_values, _ = th.min(next_q_values, dim=1, keepdim=True)
                next_q_values = next_q_values - ent_coef * next_log_prob.reshape(-1, 1)
                target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values

            current_q_values = self.critic(replay_data.observations, replay_data.actions)
            critic_loss, mean_td = weighted_critic_loss(current_q_values, target_q_values, replay_data.weights)
            critic_losses.append(critic_loss.item())

            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            buffer.update_priorities(replay_data.indices, mean_td.cpu().numpy())

            q_values_pi = th.cat(self.critic(replay_data.observations, actions_pi), dim=1)
            min_qf_pi, _ = th.min(q_values_pi, dim=1, keepdim=True)
            actor_loss = (ent_coef * log_prob - min_qf_pi).mean()
            actor_losses.append(actor_loss.item())

            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()

            if gradient_step % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)

        self._n_updates += gradient_steps

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/ent_coef", np.mean(ent_coefs))
        self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        self.logger.record("train/per_beta", buffer.beta)
        if len(ent_coef_losses) > 0:
            self.logger.record("train/ent_coef_loss", np.mean(ent_coef_losses))
