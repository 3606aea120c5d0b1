"""The evaluation result JSON (SPEC §7 metrics, the input of the leaderboard, SPEC §9).

Schema (``schema_version`` 1; JSON Schema in ``result.schema.json`` next to this file). Distances in m,
steps are control steps; every float is rounded to ``FLOAT_DECIMALS`` decimals.

* ``schema_version``: int, 1.
* ``scenario``: ``id`` (gym id, e.g. ``"auvbench/MultiObstacle-v0"``), ``name``, ``version`` (int),
  ``randomised`` (bool), ``layout`` (the ``ScenarioSpec.to_dict()`` the episodes ran in, env kwargs
  applied; null for random scenarios, whose layout changes with the seed).
* ``auvbench``: ``version``, ``commit`` (git commit of the auvbench source tree, null if not a checkout).
* ``evaluation``: ``seeds`` (reset seed of each episode), ``episodes_per_agent``, ``deterministic``,
  ``env_kwargs`` (the ``gymnasium.make`` keyword arguments), ``protocol`` (the name of the scenario's
  canonical protocol, :mod:`auvbench.scenarios.protocol`, when the seeds and actions are that protocol's,
  else ``"not a leaderboard protocol"``; results written before this field existed lack it).
* ``agents``: one per run: ``path``, ``sha256`` (of the file, null for an in-memory policy), ``algo`` (null for an
  ONNX model that does not name one), ``format`` (``sb3-zip`` or ``onnx``; null for an in-memory policy; results
  written before this field existed lack it).
* ``logs``: one per Monitor CSV: ``path``, ``sha256``, ``episodes``, ``total_steps``,
  ``steps_to_convergence`` (int or null).
* ``per_agent``: aligned with ``agents``: ``path``, ``algo``, ``final_success`` (success rate over the
  episodes), ``mean_return``, ``mean_reward_per_step``, ``collision_rate``, ``out_of_bounds_rate``,
  ``min_distance`` (per obstacle, mean over episodes; null for random scenarios),
  ``mean_min_clearance`` (closest obstacle surface, mean over episodes; null without obstacles),
  ``mean_unsafe_steps``, ``mean_path_length``, ``mean_episode_length``, ``mean_trigger_rate``, and
  ``episodes``: per episode ``seed`` and the per-episode metrics of SPEC §7 (``success``,
  ``collision``, ``out_of_bounds``, ``min_distance``, ``min_clearance``, ``unsafe_steps``,
  ``path_length``, ``episode_length``, ``episode_return``, ``reward_per_step``, ``trigger_rate``),
  plus ``trajectory`` for fixed scenarios (null for random ones): ``positions`` [[x, y]] (row 0 after
  reset), ``obstacle_positions`` [[[x, y]]] and ``obstacle_distances`` [[d]] per time row.
* ``metrics`` (over runs, SPEC §7): ``n_runs``, ``success_count`` (runs whose final policy succeeded on
  every evaluation episode), ``mean_min_distance`` (per obstacle, null for random scenarios),
  ``mean_min_clearance``, ``median_steps_to_convergence`` (null without logs or if the median run
  never converged), ``iqm_final_success`` and ``iqm_return`` (``value``, ``ci95`` [low, high],
  stratified bootstrap), ``learning_curve`` (``episodes``, ``mean``, ``ci95_low``, ``ci95_high``,
  reward per step; the band is null for one run; the whole curve null without logs).
"""

from __future__ import annotations

import json
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auvbench import __version__, metrics
from auvbench.evaluate.loading import sha256_file
from auvbench.evaluate.rollout import AgentEvaluation
from auvbench.files import write_atomic
from auvbench.metrics import EpisodeRecord
from auvbench.scenarios.protocol import protocol_label

SCHEMA_VERSION = 1
FLOAT_DECIMALS = 6
"""Decimals kept in the JSON: below the physics' resolution, and stable across platforms."""
SCHEMA_PATH = Path(__file__).with_name("result.schema.json")


@dataclass(frozen=True)
class AgentInfo:
    """Where an evaluated policy came from: ``path`` (or a label), the file's ``sha256``, ``algo``, ``format``."""

    path: str
    sha256: str | None = None
    algo: str | None = None
    format: str | None = None


def git_commit() -> str | None:
    """The git commit of the auvbench source tree, or None when it is not a git checkout."""
    package = Path(__file__).resolve().parents[1]
    try:
        top = subprocess.run(
            ["git", "rev-parse", "--show-toplevel", "HEAD"],
            cwd=package,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.splitlines()
    except (OSError, subprocess.SubprocessError):
        return None
    if len(top) != 2 or Path(top[0]).resolve() != package.parent:
        return None
    return top[1]


def _episode(record: EpisodeRecord, with_trajectory: bool) -> dict[str, Any]:
    entry: dict[str, Any] = {"seed": record.seed, **metrics.episode_metrics(record)}
    entry["trajectory"] = (
        {
            "positions": record.positions.tolist(),
            "obstacle_positions": record.obstacle_positions.tolist(),
            "obstacle_distances": record.obstacle_distances.tolist(),
        }
        if with_trajectory
        else None
    )
    return entry


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values))


def per_agent_summary(evaluation: AgentEvaluation, agent: AgentInfo) -> dict[str, Any]:
    """The ``per_agent`` entry of one evaluated policy."""
    records = evaluation.records
    fixed = not evaluation.scenario.randomised
    episodes = [_episode(r, with_trajectory=fixed) for r in records]
    return {
        "path": agent.path,
        "algo": agent.algo,
        "final_success": metrics.final_success(records),
        "mean_return": _mean([e["episode_return"] for e in episodes]),
        "mean_reward_per_step": _mean([e["reward_per_step"] for e in episodes]),
        "collision_rate": _mean([e["collision"] for e in episodes]),
        "out_of_bounds_rate": _mean([e["out_of_bounds"] for e in episodes]),
        "min_distance": metrics.mean_min_distance([e["min_distance"] for e in episodes]) if fixed else None,
        "mean_min_clearance": metrics.mean_min_clearance([e["min_clearance"] for e in episodes]),
        "mean_unsafe_steps": _mean([e["unsafe_steps"] for e in episodes]),
        "mean_path_length": _mean([e["path_length"] for e in episodes]),
        "mean_episode_length": _mean([e["episode_length"] for e in episodes]),
        "mean_trigger_rate": _mean([e["trigger_rate"] for e in episodes]),
        "episodes": episodes,
    }


def _interval(scores: Sequence[float]) -> dict[str, Any]:
    value, (low, high) = metrics.iqm_with_ci(np.asarray(scores, float))
    return {"value": value, "ci95": [low, high]}


def _logs(paths: Sequence[str | Path]) -> tuple[list[dict[str, Any]], list[metrics.MonitorLog]]:
    entries, logs = [], []
    for path in paths:
        log = metrics.read_monitor_csv(path)
        logs.append(log)
        entries.append(
            {
                "path": str(path),
                "sha256": sha256_file(path),
                "episodes": len(log.lengths),
                "total_steps": int(np.sum(log.lengths)),
                "steps_to_convergence": metrics.steps_to_convergence(log),
            }
        )
    return entries, logs


def _learning_curve(logs: Sequence[metrics.MonitorLog]) -> dict[str, Any] | None:
    if not logs:
        return None
    curve = metrics.mean_learning_curve([log.reward_per_step for log in logs])
    return {
        "episodes": curve.episodes.tolist(),
        "mean": curve.mean.tolist(),
        "ci95_low": None if curve.ci95_low is None else curve.ci95_low.tolist(),
        "ci95_high": None if curve.ci95_high is None else curve.ci95_high.tolist(),
    }


def build_result(
    evaluations: Sequence[AgentEvaluation],
    agents: Sequence[AgentInfo],
    log_paths: Sequence[str | Path] = (),
) -> dict[str, Any]:
    """The result document of several runs (agents) of one method on one scenario.

    Args:
        evaluations: one per agent, all on the same scenario, seeds and env kwargs.
        agents: where each agent came from, aligned with ``evaluations``.
        log_paths: the runs' SB3 Monitor CSVs (for steps to convergence and the learning curve).
    """
    if not evaluations:
        raise ValueError("build_result: no evaluations")
    if len(agents) != len(evaluations):
        raise ValueError(f"build_result: {len(agents)} agents for {len(evaluations)} evaluations")
    first = evaluations[0]
    for i, evaluation in enumerate(evaluations[1:], start=1):
        for name in ("scenario", "seeds", "deterministic", "env_kwargs", "layout"):
            if getattr(evaluation, name) != getattr(first, name):
                raise ValueError(f"build_result: evaluation {i} differs from evaluation 0 in {name}")
    per_agent = [per_agent_summary(e, a) for e, a in zip(evaluations, agents, strict=True)]
    return result_from_summaries(first, per_agent, agents, log_paths)


def result_from_summaries(
    first: AgentEvaluation,
    per_agent: Sequence[dict[str, Any]],
    agents: Sequence[AgentInfo],
    log_paths: Sequence[str | Path] = (),
) -> dict[str, Any]:
    """:func:`build_result` from each agent's :func:`per_agent_summary`, taken as each agent was evaluated, so
    that only one agent's episode records are held at a time (the leaderboard's bounded re-evaluation);
    ``first`` gives the scenario, seeds and env kwargs every evaluation shares (its records are not read)."""
    scenario = first.scenario
    log_entries, logs = _logs(log_paths)
    final = [p["final_success"] for p in per_agent]
    return {
        "schema_version": SCHEMA_VERSION,
        "scenario": {
            "id": scenario.gym_id,
            "name": scenario.name,
            "version": scenario.version,
            "randomised": scenario.randomised,
            "layout": first.layout,
        },
        "auvbench": {"version": __version__, "commit": git_commit()},
        "evaluation": {
            "seeds": list(first.seeds),
            "episodes_per_agent": len(first.seeds),
            "deterministic": first.deterministic,
            "env_kwargs": dict(first.env_kwargs),
            "protocol": protocol_label(scenario, first.seeds, first.deterministic),
        },
        "agents": [{"path": a.path, "sha256": a.sha256, "algo": a.algo, "format": a.format} for a in agents],
        "logs": log_entries,
        "per_agent": per_agent,
        "metrics": {
            "n_runs": len(per_agent),
            "success_count": metrics.success_count(final),
            "mean_min_distance": None
            if scenario.randomised
            else metrics.mean_min_distance([p["min_distance"] for p in per_agent]),
            "mean_min_clearance": metrics.mean_min_clearance(
                [e["min_clearance"] for p in per_agent for e in p["episodes"]]
            ),
            "median_steps_to_convergence": metrics.median_steps_to_convergence(
                [e["steps_to_convergence"] for e in log_entries]
            )
            if log_entries
            else None,
            "iqm_final_success": _interval(final),
            "iqm_return": _interval([p["mean_return"] for p in per_agent]),
            "learning_curve": _learning_curve(logs),
        },
    }


def _rounded(value: Any) -> Any:
    """``value`` with every float rounded to ``FLOAT_DECIMALS``; NaN or inf raise ValueError."""
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float | np.floating):
        if not np.isfinite(value):
            raise ValueError(f"result holds a non-finite number: {value!r}")
        return round(float(value), FLOAT_DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0
    if isinstance(value, np.integer | np.bool_):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v) for v in value]
    raise TypeError(f"result holds a {type(value).__name__}, which JSON cannot store: {value!r}")


def dumps_result(result: dict[str, Any]) -> str:
    """The result as JSON text: sorted keys, rounded floats, two-space indent, final newline."""
    return json.dumps(_rounded(result), sort_keys=True, indent=2, allow_nan=False) + "\n"


def write_result(result: dict[str, Any], path: str | Path) -> None:
    """Write the result JSON atomically (a temp file in the same folder, then ``os.replace``)."""
    write_atomic(path, dumps_result(result))


def load_schema() -> dict[str, Any]:
    """The JSON Schema of the result document."""
    return json.loads(SCHEMA_PATH.read_text())
