"""Trajectories on a random scenario's first held-out test seeds (``test_seed_trajectories.png``).

A random scenario's result stores no trajectories (it holds 100 episodes per run), so the trajectory figure
of the fixed scenarios (paper Figures 4, 8, 14) cannot be drawn from it. This figure rolls the runs'
policies out again on the first few test seeds, one panel per seed: the layout the seed draws, with each
obstacle's collision, unsafe and detection circles, and every run's path coloured as in the other figures.
Rollouts are deterministic, so the figure is a function of the agents and the seeds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym

from auvbench.evaluate.plots import _figure, _run_color, _save, episode_outcome
from auvbench.evaluate.rollout import Policy, run_episode
from auvbench.render import draw_layout
from auvbench.scenarios import TEST_SEEDS, Scenario, get

DEFAULT_PANELS = 3
"""Test seeds drawn by default: 10000, 10001, 10002."""


def plot_test_seed_trajectories(
    policies: Sequence[tuple[str, Policy]],
    scenario: str | Scenario,
    path: str | Path,
    *,
    seeds: Sequence[int] | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    title: str | None = None,
) -> Path:
    """Draw each ``(label, policy)`` run's path on ``seeds`` (default the first 3 test seeds) into ``path``."""
    resolved = scenario if isinstance(scenario, Scenario) else get(scenario)
    if not resolved.randomised:
        raise ValueError(f"scenario {resolved.gym_id} is fixed: its trajectories are in the result (trajectories.png)")
    if not policies:
        raise ValueError("policies must not be empty")
    chosen = list(seeds) if seeds is not None else list(TEST_SEEDS[:DEFAULT_PANELS])
    figure = _figure(figsize=(5.2 * len(chosen), 4.6))
    env = gym.make(resolved.gym_id, **dict(env_kwargs or {}))
    try:
        for column, seed in enumerate(chosen):
            ax = figure.add_subplot(1, len(chosen), column + 1)
            records = [(label, run_episode(env, policy, seed)) for label, policy in policies]
            layout = env.unwrapped.layout
            draw_layout(ax, layout, [tuple(p) for p in records[0][1].obstacle_positions[0]])  # dots moving tracks
            ax.plot(*layout.start[:2], marker="o", color="black", markersize=4)
            for i, (label, record) in enumerate(records):
                outcome = episode_outcome(record.success, record.collision, record.out_of_bounds)
                ax.plot(*record.positions.T, linewidth=1.4, color=_run_color(i), label=f"{label} ({outcome})")
            ax.set_title(f"test seed {seed}", fontsize=10)
            ax.legend(loc="upper left", fontsize=7)
    finally:
        env.close()
    figure.suptitle(title or f"{resolved.gym_id}: trajectories on the first held-out test seeds")
    return _save(figure, Path(path))
