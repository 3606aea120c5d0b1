"""The paper's training protocol as an SB3 callback: count episodes, stop at the budget, checkpoint.

SPEC §8: 500 episodes per run, at most 300 steps each (the env's TimeLimit). SB3 budgets runs in
timesteps, so this callback counts finished episodes (continuing a resumed run's count), stops
training when the episode budget is reached, and publishes the fraction of the budget used as
``model.progress_override`` for the schedules of PER's β and ERE's η (``baselines.schedules``).

Checkpoints are written at the start of the rollout that follows an episode end: by then SB3 has
stored the episode's last transition and run the updates that follow it (ERE's round), so a resumed
run continues from a consistent state. The run's final episode is cut where SB3 lets a callback stop
training: in ``on_step``, before SB3 stores that last transition and runs its updates.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from baselines.checkpoint import save_checkpoint


class TrainingProtocol(BaseCallback):
    """Episode budget, progress and periodic checkpoints of one run.

    :param episodes: stop after this many finished episodes (None: no episode budget).
    :param timesteps: the run's timestep cap (SB3 stops there by itself); used for the progress.
    :param checkpoints: folder of the checkpoints (None: no checkpoints).
    :param checkpoint_every: write a checkpoint after every this many episodes.
    :param episodes_done: episodes finished before this call to ``learn`` (resumed runs).
    :param on_episode: called with the episode count after each finished episode (progress display).
    """

    def __init__(
        self,
        episodes: int | None,
        timesteps: int,
        checkpoints: Path | None = None,
        checkpoint_every: int = 50,
        episodes_done: int = 0,
        on_episode: Callable[[int], None] | None = None,
    ) -> None:
        super().__init__()
        if episodes is not None and episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {episodes}")
        if timesteps < 1:
            raise ValueError(f"timesteps must be >= 1, got {timesteps}")
        if checkpoint_every < 1:
            raise ValueError(f"checkpoint_every must be >= 1, got {checkpoint_every}")
        self.episodes = episodes
        self.timesteps = timesteps
        self.checkpoints = checkpoints
        self.checkpoint_every = checkpoint_every
        self.episodes_done = episodes_done
        self.on_episode = on_episode
        self._checkpoint_due = False

    def progress(self) -> float:
        """Fraction of the budget used: the larger of the episode and the timestep fractions."""
        by_steps = self.num_timesteps / self.timesteps
        by_episodes = self.episodes_done / self.episodes if self.episodes is not None else 0.0
        return min(max(by_steps, by_episodes), 1.0)

    def _on_training_start(self) -> None:
        self.model.progress_override = self.progress()  # type: ignore[attr-defined]

    def _on_rollout_start(self) -> None:
        if self._checkpoint_due and self.checkpoints is not None:
            save_checkpoint(self.model, self.checkpoints, self.episodes_done)
        self._checkpoint_due = False

    def _on_step(self) -> bool:
        finished = int(np.sum(self.locals["dones"]))
        if finished:
            self.episodes_done += finished
            if self.episodes_done % self.checkpoint_every < finished:
                self._checkpoint_due = True
            if self.on_episode is not None:
                self.on_episode(self.episodes_done)
        self.model.progress_override = self.progress()  # type: ignore[attr-defined]
        return self.episodes is None or self.episodes_done < self.episodes
