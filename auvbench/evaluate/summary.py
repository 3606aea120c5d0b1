"""The evaluator's terminal summary: one table row per scenario (what ``python -m auvbench.evaluate`` prints).

Without ``--scenario`` the CLI scores the agents on every current scenario whose spaces fit them
(:func:`fitting_scenarios`: the newest version of each registered name, the agents' observation and action shapes
equal to the env's under the given env kwargs), each in the batched evaluator, and prints :func:`format_table` of
:func:`summary_row` per scenario. Numbers in a row are means over the agents.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from auvbench.evaluate.loading import is_onnx_path, read_agent_zip, space_shape
from auvbench.scenarios import Scenario, get, names


@dataclass(frozen=True)
class SummaryRow:
    """One scenario's line of the summary, means over the agents.

    Attributes:
        scenario: the gym id.
        success: mean over agents of the share of successful episodes.
        mean_min_clearance: mean over agents and episodes of the closest approach to an obstacle surface, m
            (None when the scenario has no obstacle).
        detection_rate: share of episodes with at least one detection (E_d on any step), mean over agents.
        episodes: episodes per agent.
        agents: number of agents.
    """

    scenario: str
    success: float
    mean_min_clearance: float | None
    detection_rate: float
    episodes: int
    agents: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "success": self.success,
            "mean_min_clearance": self.mean_min_clearance,
            "detection_rate": self.detection_rate,
            "episodes": self.episodes,
            "agents": self.agents,
        }


def current_scenarios() -> list[Scenario]:
    """The newest version of every registered scenario name, in registry order."""
    seen: dict[str, Scenario] = {}
    for versioned_name in names():
        base = versioned_name.rpartition("-v")[0]
        seen.setdefault(base, get(base))
    return list(seen.values())


def agent_shapes(path: str | Path) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The observation and action shapes an SB3 zip records (read without unpickling and bounded as the loader
    bounds them, :func:`auvbench.evaluate.loading.space_shape`), or an ONNX model's graph declares (its input
    ``[batch, obs_dim]`` and output ``[batch, act_dim]``, checked, not run)."""
    if is_onnx_path(path):
        from auvbench.evaluate.onnx_agent import onnx_shapes  # lazy: onnx is an extra

        return onnx_shapes(path)
    data, _ = read_agent_zip(path)
    return space_shape(data, "observation_space", path), space_shape(data, "action_space", path)


def env_spaces(scenario: Scenario, env_kwargs: Mapping[str, Any]) -> tuple[gym.Space, gym.Space]:
    """The observation and action spaces of ``scenario`` under ``env_kwargs``."""
    env = gym.make(scenario.gym_id, **dict(env_kwargs))
    try:
        return env.observation_space, env.action_space
    finally:
        env.close()


def fitting_scenarios(agent_paths: Sequence[str | Path], env_kwargs: Mapping[str, Any] | None = None) -> list[Scenario]:
    """The current scenarios whose spaces (under ``env_kwargs``) fit every agent; an error if none does.

    The paper scenarios observe one obstacle slot (6 numbers), the v1 random ones four (12), v2 and v3 ten (24), so
    an agent trained on one family is scored on that family.
    """
    kwargs = dict(env_kwargs or {})
    shapes = {agent_shapes(path) for path in agent_paths}
    if len(shapes) > 1:
        raise ValueError(f"the agents have different observation/action shapes {sorted(shapes)}; evaluate them apart")
    (observation_shape, action_shape) = shapes.pop()
    fitting = []
    for scenario in current_scenarios():
        observation_space, action_space = env_spaces(scenario, kwargs)
        if observation_space.shape == observation_shape and action_space.shape == action_shape:
            fitting.append(scenario)
    if not fitting:
        raise ValueError(
            f"no current scenario has the agents' observation shape {observation_shape} and action shape "
            f"{action_shape}; give --scenario (and --env-kwarg obstacle_slots=N if they were trained with it)"
        )
    return fitting


def detection_rate(per_agent: Mapping[str, Any]) -> float:
    """Share of one agent's episodes in which an obstacle was detected (E_d) on at least one step.

    An episode's ``trigger_rate`` is the share of its steps with a detection, so it is > 0 exactly when
    something was detected (its smallest non-zero value, 1 / episode length, survives the JSON's rounding).
    """
    return float(np.mean([episode["trigger_rate"] > 0 for episode in per_agent["episodes"]]))


def summary_row(result: Mapping[str, Any]) -> SummaryRow:
    """The summary line of one scenario's result document (``auvbench.evaluate.result``)."""
    per_agent = result["per_agent"]
    clearances = [p["mean_min_clearance"] for p in per_agent if p["mean_min_clearance"] is not None]
    return SummaryRow(
        scenario=result["scenario"]["id"],
        success=float(np.mean([p["final_success"] for p in per_agent])),
        mean_min_clearance=float(np.mean(clearances)) if clearances else None,
        detection_rate=float(np.mean([detection_rate(p) for p in per_agent])),
        episodes=int(result["evaluation"]["episodes_per_agent"]),
        agents=len(per_agent),
    )


HEADER = ("scenario", "success", "mean min clearance (m)", "detection rate", "episodes")


def format_table(rows: Sequence[SummaryRow]) -> str:
    """The rows as a fixed-width text table (the last line names the agent count)."""
    cells = [HEADER] + [
        (
            row.scenario,
            f"{row.success:.2f}",
            "-" if row.mean_min_clearance is None else f"{row.mean_min_clearance:.2f}",
            f"{row.detection_rate:.2f}",
            str(row.episodes),
        )
        for row in rows
    ]
    widths = [max(len(line[i]) for line in cells) for i in range(len(HEADER))]
    lines = []
    for n, line in enumerate(cells):
        first = line[0].ljust(widths[0])
        rest = [cell.rjust(width) for cell, width in zip(line[1:], widths[1:])]
        lines.append("  ".join([first, *rest]).rstrip())
        if n == 0:
            lines.append("  ".join("-" * width for width in widths))
    agents = rows[0].agents if rows else 0
    plural = "" if agents == 1 else "s"
    lines.append(f"{agents} agent{plural}; success and detection rate are shares of episodes, means over agents")
    return "\n".join(lines) + "\n"


def summary_document(rows: Sequence[SummaryRow], results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The JSON of a several-scenario evaluation: the summary rows and each scenario's result document."""
    return {"summary": [row.to_dict() for row in rows], "results": {r["scenario"]["id"]: r for r in results}}
