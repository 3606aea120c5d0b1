"""ET-SAC-PER and ET-SAC-ERE under RL Baselines3 Zoo's ``--algo sac`` (rl-zoo3 builds stock SAC).

rl-zoo3 trains only its own algorithm classes, so ``python -m rl_zoo3.train --algo sac --conf-file
baselines/configs/et-sac-ere.yml`` builds :class:`stable_baselines3.SAC`. Two config keys that only rl-zoo3 reads
make that model the method (``baselines.config`` checks them against :data:`ZOO_SETTINGS` and leaves them out
of what ``python -m baselines.train`` records, whose classes set both themselves):

- ``replay_buffer_class``: the method's buffer, so ``replay_buffer_kwargs`` (η0, η1, c_min; α, β0, β1, ε) reach
  it. rl-zoo3 ``eval()``-s a string here in its ``exp_manager`` module, where ``importlib`` is imported, so the
  value is the expression ``importlib.import_module('baselines.ere').EREReplayBuffer`` (a bare import path would
  be an undefined name there); ``baselines.config`` never evaluates it;
- ``callback`` (rl-zoo3 imports it by path): :class:`PERTraining` or :class:`ERETraining`. PER's weighted
  critic loss and priority updates and ERE's update rounds are the ``train`` of :class:`~baselines.per.PERSAC`
  and :class:`~baselines.ere.ERESAC`, which SB3 calls on the model and no callback hook can replace. Before the
  first step the callback therefore checks the stock SAC it is given (buffer class, ERE's train frequency) and
  re-classes it as the method's class: a subclass of SAC that adds no state, so the model trains exactly as the
  one ``baselines.train`` builds (``tests/baselines/test_zoo.py`` compares the weights after training) and saves
  a zip that stock ``SAC.load`` reads.

Training progress (PER's β, ERE's η) is then SB3's timestep progress over rl-zoo3's ``n_timesteps``, as in any
run without an episode budget.
"""

from __future__ import annotations

from typing import ClassVar

from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit

from baselines.ere import ERESAC, EREReplayBuffer
from baselines.per import PERSAC, PrioritizedReplayBuffer

ZOO_SETTINGS: dict[str, dict[str, str]] = {
    "et-sac-per": {
        "replay_buffer_class": "importlib.import_module('baselines.per').PrioritizedReplayBuffer",
        "callback": "baselines.zoo.PERTraining",
    },
    "et-sac-ere": {
        "replay_buffer_class": "importlib.import_module('baselines.ere').EREReplayBuffer",
        "callback": "baselines.zoo.ERETraining",
    },
}
"""The rl-zoo3-only keys of each method's config, exactly as ``baselines/configs/<algo>.yml`` must write them."""


class MethodTraining(BaseCallback):
    """Make the stock SAC that rl-zoo3 built train as ``algorithm`` (a SAC subclass without extra state)."""

    algorithm: ClassVar[type[SAC]]
    buffer: ClassVar[type[ReplayBuffer]]
    method: ClassVar[str]

    def _init_callback(self) -> None:
        model = self.model
        if isinstance(model, self.algorithm):
            return  # built as the method already (baselines.train)
        if type(model) is not SAC:
            raise TypeError(f"{type(self).__name__}: {self.method} trains stock SAC (rl-zoo3 --algo sac), got {model}")
        if not isinstance(model.replay_buffer, self.buffer):
            setting = ZOO_SETTINGS[self.method]["replay_buffer_class"]
            raise ValueError(
                f"{type(self).__name__}: the replay buffer is {type(model.replay_buffer).__name__}, "
                f"{self.method} needs {self.buffer.__name__} (config key replay_buffer_class: {setting!r})"
            )
        self.check(model)
        model.__class__ = self.algorithm
        model.progress_override = None  # type: ignore[attr-defined]  # what the subclass's __init__ sets

    def check(self, model: SAC) -> None:
        """Refuse settings the method's own constructor refuses."""

    def _on_step(self) -> bool:
        return True


class PERTraining(MethodTraining):
    """rl-zoo3 callback of ET-SAC-PER: SAC with :class:`~baselines.per.PrioritizedReplayBuffer` trains as PERSAC."""

    algorithm = PERSAC
    buffer = PrioritizedReplayBuffer
    method = "et-sac-per"


class ERETraining(MethodTraining):
    """rl-zoo3 callback of ET-SAC-ERE: SAC with :class:`~baselines.ere.EREReplayBuffer` trains as ERESAC."""

    algorithm = ERESAC
    buffer = EREReplayBuffer
    method = "et-sac-ere"

    def check(self, model: SAC) -> None:
        """ERE's rounds need one episode per rollout and as many updates as its steps (as ERESAC asserts)."""
        if model.train_freq != TrainFreq(1, TrainFrequencyUnit.EPISODE):
            raise ValueError(f"ERETraining: train_freq must be [1, episode], got {model.train_freq}")
        if model.gradient_steps != -1:
            raise ValueError(f"ERETraining: gradient_steps must be -1, got {model.gradient_steps}")
