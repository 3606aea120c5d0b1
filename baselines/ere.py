"""ET-SAC-ERE: SAC with Emphasizing Recent Experience sampling (Wang & Ross 2019; SPEC §8).

After an episode of K steps SAC runs K updates (SB3's ``train_freq=(1, "episode")`` with
``gradient_steps=-1``); update k = 1, …, K samples uniformly from the c_k most recent transitions,

    c_k = max(N · η^(k·1000/K), c_min),

N the number of transitions stored, c_min = 5000, and η annealed linearly from η0 = 0.996 to 1 over
training. k = 1 is the widest window, k = K the narrowest. c_k never exceeds N: until the buffer holds
c_min transitions every update samples all of them.

The policy is SB3's stock ``SACPolicy``, so a trained agent loads with ``stable_baselines3.SAC``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples, TrainFreq, TrainFrequencyUnit
from stable_baselines3.common.vec_env import VecNormalize

from baselines.schedules import linear, training_progress


def ere_window(n_stored: int, k: int, n_updates: int, eta: float, c_min: int) -> int:
    """c_k = min(N, max(N η^(k·1000/K), c_min)), rounded down to whole transitions (Wang & Ross 2019)."""
    if n_updates < 1 or not 1 <= k <= n_updates:
        raise ValueError(f"ere_window: need 1 <= k <= K, got k={k}, K={n_updates}")
    c_k = max(int(n_stored * eta ** (k * 1000 / n_updates)), c_min)
    return min(c_k, n_stored)


class EREReplayBuffer(ReplayBuffer):
    """A replay buffer whose k-th ``sample`` of an update round draws from the c_k most recent transitions.

    ``begin_round(K)`` starts a round of K updates; ``sample`` is then called K times (once per SAC
    gradient step). Outside a round ``sample`` is SB3's uniform sampling over the whole buffer (c = N).

    :param eta0: η at the start of training.
    :param eta1: η at the end of training (1 = uniform sampling).
    :param c_min: the smallest window, in transitions.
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
        eta0: float = 0.996,
        eta1: float = 1.0,
        c_min: int = 5000,
    ) -> None:
        if n_envs != 1:
            raise ValueError(f"EREReplayBuffer: n_envs must be 1, got {n_envs}")
        if optimize_memory_usage:
            raise ValueError("EREReplayBuffer: optimize_memory_usage must be False, got True")
        if not 0 < eta0 <= 1 or not 0 < eta1 <= 1:
            raise ValueError(f"EREReplayBuffer: eta0, eta1 must be in (0, 1], got {eta0}, {eta1}")
        if c_min < 1:
            raise ValueError(f"EREReplayBuffer: c_min must be >= 1, got {c_min}")
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
        )
        self.eta0 = eta0
        self.eta1 = eta1
        self.eta = eta0
        self.c_min = c_min
        self.round_length = 0
        self.round_step = 0
        self.last_window = 0

    def set_progress(self, progress: float) -> None:
        """η = η0 + (η1 - η0) · progress, progress in [0, 1] the fraction of training done."""
        self.eta = linear(self.eta0, self.eta1, progress)

    def begin_round(self, n_updates: int) -> None:
        """Start a round of K = ``n_updates`` updates (K = the length of the episode that just ended)."""
        if n_updates < 1:
            raise ValueError(f"EREReplayBuffer.begin_round: n_updates must be >= 1, got {n_updates}")
        self.round_length = n_updates
        self.round_step = 0

    def end_round(self) -> None:
        """Leave the round: later samples are uniform over the whole buffer again."""
        self.round_length = 0
        self.round_step = 0

    def recent_indices(self, window: int, batch_size: int) -> np.ndarray:
        """``batch_size`` indices drawn uniformly from the ``window`` most recently written slots."""
        offsets = np.random.randint(1, window + 1, size=batch_size)
        return (self.pos - offsets) % self.buffer_size

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        """The next update's batch: from the c_k most recent transitions inside a round, else uniform."""
        n_stored = self.size()
        if n_stored == 0:
            raise ValueError("EREReplayBuffer.sample: the buffer is empty")
        if self.round_length == 0:
            self.last_window = n_stored
        else:
            if self.round_step >= self.round_length:
                raise RuntimeError(f"EREReplayBuffer.sample: round of {self.round_length} updates already used up")
            self.round_step += 1
            self.last_window = ere_window(n_stored, self.round_step, self.round_length, self.eta, self.c_min)
        return self._get_samples(self.recent_indices(self.last_window, batch_size), env=env)


class ERESAC(SAC):
    """SAC that runs K updates after each episode of K steps, the k-th from ERE's window c_k.

    ``train_freq`` must be one episode and ``gradient_steps`` -1 (the defaults here);
    ``replay_buffer_class`` is always ``EREReplayBuffer`` (η0, η1, c_min through ``replay_buffer_kwargs``).
    η follows ``baselines.schedules.training_progress``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        given = kwargs.get("replay_buffer_class")
        if given is not None and not issubclass(given, EREReplayBuffer):
            raise ValueError(f"ERESAC: replay_buffer_class must be EREReplayBuffer, got {given}")
        kwargs["replay_buffer_class"] = EREReplayBuffer
        kwargs.setdefault("train_freq", (1, "episode"))
        kwargs.setdefault("gradient_steps", -1)
        train_freq = kwargs["train_freq"]
        if train_freq not in ((1, "episode"), [1, "episode"]):
            raise ValueError(f"ERESAC: train_freq must be (1, 'episode'), got {train_freq!r}")
        if kwargs["gradient_steps"] != -1:
            raise ValueError(f"ERESAC: gradient_steps must be -1, got {kwargs['gradient_steps']!r}")
        self.progress_override: float | None = None
        super().__init__(*args, **kwargs)
        # SB3's load() builds the model with _init_setup_model=False, which leaves train_freq a tuple until
        # set_parameters; the tuple was validated above, so only a converted TrainFreq is checked here.
        if isinstance(self.train_freq, TrainFreq):
            assert self.train_freq.unit == TrainFrequencyUnit.EPISODE

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """Announce a round of ``gradient_steps`` updates to the sampler, then run SB3's SAC updates."""
        buffer = self.replay_buffer
        assert isinstance(buffer, EREReplayBuffer)
        buffer.set_progress(training_progress(self))
        buffer.begin_round(gradient_steps)
        super().train(gradient_steps, batch_size)
        buffer.end_round()
        self.logger.record("train/ere_eta", buffer.eta)
