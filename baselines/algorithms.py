"""The four methods of SPEC §8 by name: the class that trains each one and the stock SB3 class that loads it.

ET-* means "trained on the event-triggered env" (the default ``et`` observation and reward), so each
method is a plain algorithm class; the env's kwargs select ablations.
"""

from __future__ import annotations

from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm

from baselines.ere import ERESAC
from baselines.per import PERSAC

ALGORITHMS: dict[str, type[BaseAlgorithm]] = {
    "et-ppo": PPO,
    "et-sac": SAC,
    "et-sac-per": PERSAC,
    "et-sac-ere": ERESAC,
}
"""Training class of each method."""

STOCK_CLASSES: dict[str, type[BaseAlgorithm]] = {
    "et-ppo": PPO,
    "et-sac": SAC,
    "et-sac-per": SAC,
    "et-sac-ere": SAC,
}
"""Stock SB3 class that loads each method's final ``agent.zip`` (the policies are SB3's own)."""

EVALUATOR_ALGOS: dict[str, str] = {
    "et-ppo": "ppo",
    "et-sac": "sac",
    "et-sac-per": "sac-per",
    "et-sac-ere": "sac-ere",
}
"""The name ``python -m auvbench.evaluate --algo`` uses for each method."""


def get_algorithm(name: str) -> type[BaseAlgorithm]:
    """The training class of method ``name`` (one of ``ALGORITHMS``)."""
    try:
        return ALGORITHMS[name]
    except KeyError:
        raise ValueError(f"algo must be one of {sorted(ALGORITHMS)}, got {name!r}") from None
