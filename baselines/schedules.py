"""Training progress and the linear schedules that PER's β and ERE's η follow (SPEC §8)."""

from __future__ import annotations

from stable_baselines3.common.base_class import BaseAlgorithm


def linear(start: float, end: float, progress: float) -> float:
    """``start`` at progress 0, ``end`` at progress 1, linear in between; progress is clipped to [0, 1]."""
    progress = min(max(progress, 0.0), 1.0)
    return start + (end - start) * progress


def training_progress(model: BaseAlgorithm) -> float:
    """Fraction of the training budget used, in [0, 1].

    SB3 measures progress in timesteps (``1 - _current_progress_remaining``). The paper's budget is
    500 episodes, whose length in steps is unknown in advance, so the training loop may set
    ``model.progress_override`` (see ``baselines.callbacks.EpisodeBudget``) and that value wins.
    """
    override = getattr(model, "progress_override", None)
    if override is not None:
        return min(max(float(override), 0.0), 1.0)
    return min(max(1.0 - model._current_progress_remaining, 0.0), 1.0)
