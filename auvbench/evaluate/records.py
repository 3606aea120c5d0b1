"""Episode records from the env's ``info`` dicts (SPEC §7; info keys: docs/architecture.md, SPEC §4).

:class:`RecordBuilder` collects one episode: the ``reset`` info, then each step's reward and info. It
reads only ``info`` and the layout's obstacle radii, so a batched rollout can keep one builder per
sub-environment and produce the same records.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from auvbench.metrics import EpisodeRecord

REQUIRED_INFO_KEYS = (
    "position",
    "obstacle_positions",
    "obstacle_distances",
    "detected",
    "in_unsafe_zone",
    "is_success",
    "collision",
    "out_of_bounds",
)


def _check_info(info: Mapping[str, Any], step: int) -> None:
    missing = [key for key in REQUIRED_INFO_KEYS if key not in info]
    if missing:
        raise KeyError(f"info of step {step} lacks {missing}; is this an auvbench env?")


class RecordBuilder:
    """Accumulates one episode's infos into an :class:`~auvbench.metrics.EpisodeRecord`.

    Args:
        obstacle_radii: the radius of each obstacle of the episode's layout, m.
        reset_info: the info returned by ``reset``.
        seed: the reset seed, stored in the record.
    """

    def __init__(self, obstacle_radii: list[float], reset_info: Mapping[str, Any], seed: int | None) -> None:
        _check_info(reset_info, 0)
        self.radii = np.asarray(obstacle_radii, float)
        self.seed = seed
        self.positions = [tuple(reset_info["position"])]
        self.obstacle_positions = [list(reset_info["obstacle_positions"])]
        self.distances = [list(reset_info["obstacle_distances"])]
        self.detected: list[list[bool]] = []
        self.unsafe: list[list[bool]] = []
        self.rewards: list[float] = []
        self.last_info: Mapping[str, Any] = reset_info

    def add(self, reward: float, info: Mapping[str, Any]) -> None:
        """Record one step's reward and info."""
        _check_info(info, len(self.rewards) + 1)
        self.positions.append(tuple(info["position"]))
        self.obstacle_positions.append(list(info["obstacle_positions"]))
        self.distances.append(list(info["obstacle_distances"]))
        self.detected.append(list(info["detected"]))
        self.unsafe.append(list(info["in_unsafe_zone"]))
        self.rewards.append(float(reward))
        self.last_info = info

    def finish(self) -> EpisodeRecord:
        """The finished episode's record; its end flags come from the last step's info."""
        n = len(self.radii)
        info = self.last_info
        return EpisodeRecord(
            positions=np.asarray(self.positions, float),
            obstacle_positions=np.asarray(self.obstacle_positions, float).reshape(-1, n, 2),
            obstacle_radii=self.radii,
            obstacle_distances=np.asarray(self.distances, float).reshape(-1, n),
            detected=np.asarray(self.detected, bool).reshape(-1, n),
            in_unsafe_zone=np.asarray(self.unsafe, bool).reshape(-1, n),
            rewards=np.asarray(self.rewards, float),
            success=bool(info["is_success"]),
            collision=bool(info["collision"]),
            out_of_bounds=bool(info["out_of_bounds"]),
            seed=self.seed,
        )
