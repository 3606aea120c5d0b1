"""Evaluations and Monitor logs with known outcomes, for the result, plot and CLI tests."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

from auvbench.controllers import AvoidanceController
from auvbench.evaluate.rollout import AgentEvaluation, evaluate_policy, resolve_seeds, run_episode
from auvbench.scenarios import get


def controller_evaluation(scenario: str, n_episodes: int | None = None) -> AgentEvaluation:
    """The privileged avoidance controller (it reads the world, so it runs its own env)."""
    resolved = get(scenario)
    seeds = resolve_seeds(resolved, None, n_episodes)
    env = gym.make(resolved.gym_id)
    records = []
    for seed in seeds:
        controller = AvoidanceController()
        records.append(run_episode(env, lambda obs, c=controller: c(env.unwrapped), seed))
    layout = None if resolved.randomised else env.unwrapped.layout.to_dict()
    return AgentEvaluation(resolved, seeds, records, True, {}, layout)


def constant_evaluation(scenario: str, rudder: float, n_episodes: int | None = None) -> AgentEvaluation:
    return evaluate_policy(lambda obs: np.array([rudder], np.float32), scenario, n_episodes=n_episodes, progress=False)


def write_monitor(path: Path, successes: list[int], lengths: list[int]) -> Path:
    """An SB3 Monitor CSV whose reward per step is +0.1 on success and -0.4 otherwise."""
    rows = [f"{(0.1 if s else -0.4) * n},{n},{i * 0.5},{bool(s)}" for i, (s, n) in enumerate(zip(successes, lengths))]
    path.write_text(
        '#{"t_start": 0.0, "env_id": "auvbench/MultiObstacle-v0"}\nr,l,t,is_success\n' + "\n".join(rows) + "\n"
    )
    return path


def three_logs(folder: Path) -> list[Path]:
    """Runs converging at step 0, at step 35, and never: median steps to convergence 35."""
    return [
        write_monitor(folder / "run0.csv", [1] * 25, [10] * 25),
        write_monitor(folder / "run1.csv", [0] * 5 + [1] * 20, [7] * 5 + [10] * 20),
        write_monitor(folder / "run2.csv", [0] * 30, [12] * 30),
    ]
