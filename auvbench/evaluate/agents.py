"""Evaluating agent files (SB3 zips, ONNX models) end to end: load, roll out, build the result (what the CLI runs).

The leaderboard's re-evaluation and ``python -m auvbench.evaluate`` share this one function, so a
submitted result and its verification are computed the same way.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import gymnasium as gym

from auvbench.evaluate.loading import load_agent
from auvbench.evaluate.result import AgentInfo, per_agent_summary, result_from_summaries
from auvbench.evaluate.rollout import AgentEvaluation, Policy, evaluate_policy, resolve_seeds
from auvbench.scenarios import Scenario, get

MAKE_ARGUMENTS = ("max_episode_steps", "autoreset", "apply_api_compatibility", "disable_env_checker", "render_mode")
"""``gymnasium.make`` arguments that would change the registered task or its checks, not the env's kwargs."""


def task_overrides(env_kwargs: Mapping[str, Any]) -> list[str]:
    """The env kwargs that are not the env's own, one line each (``env_kwargs.<key>: <value>: why``): ``scenario``
    (``gymnasium.make`` lets it replace the registered id's scenario, and the result would carry an id it did not
    run) and :data:`MAKE_ARGUMENTS`. The evaluator refuses the first; the leaderboard's validator lists them all."""
    problems = [
        f"env_kwargs.{key}: {env_kwargs[key]!r}: gymnasium.make's own argument, not an env kwarg "
        "(it changes the registered task or its checks)"
        for key in MAKE_ARGUMENTS
        if key in env_kwargs
    ]
    if "scenario" in env_kwargs:
        problems.insert(
            0,
            f"env_kwargs.scenario: {env_kwargs['scenario']!r}: the scenario is the evaluated id, an env kwarg may "
            "not replace it",
        )
    return problems


def refuse_task_overrides(env_kwargs: Mapping[str, Any]) -> None:
    """One-line ``ValueError`` for the first of :func:`task_overrides`."""
    problems = task_overrides(env_kwargs)
    if problems:
        raise ValueError(problems[0])


def evaluate_agent(
    policy: Policy,
    scenario: Scenario,
    *,
    seeds: Sequence[int],
    env_kwargs: Mapping[str, Any],
    deterministic: bool = True,
    progress: bool = False,
    label: str | None = None,
) -> AgentEvaluation:
    """One loaded agent's episodes on ``seeds``, the way every agent file is scored.

    The evaluator and the leaderboard's re-evaluation both come through here, so that a claim and its check
    take the same code path: random scenarios run batched (the policy maps a batch of observations at once).
    Batched and single-env rollouts agree to float32 rounding, not bit for bit, which is why they must not mix.
    """
    return evaluate_policy(
        policy,
        scenario,
        seeds=seeds,
        env_kwargs=env_kwargs,
        deterministic=deterministic,
        progress=progress,
        label=label,
        batched=True,
    )


def evaluate_agent_files(
    agent_paths: Sequence[str | Path],
    scenario: str | Scenario,
    *,
    seeds: Sequence[int] | None = None,
    n_episodes: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    algo: str | None = None,
    trust: bool = False,
    log_paths: Sequence[str | Path] = (),
    progress: bool = True,
) -> dict[str, Any]:
    """The result document of agent files (one per run) on a scenario.

    Args:
        agent_paths: SB3 agent zips, loaded safely (``loading``) unless ``trust``, and ONNX models (``*.onnx``,
            ``onnx_agent``, always checked); they may be mixed, each must fit the scenario's spaces.
        scenario: a scenario name or gym id.
        seeds, n_episodes: the reset seeds (see ``rollout.resolve_seeds``).
        env_kwargs: keyword arguments of the env; they must be those the agents were trained with
            (:func:`refuse_task_overrides`: not ``scenario`` nor ``gymnasium.make``'s own arguments).
        algo: the agents' algorithm; inferred from each file when None.
        trust: load with SB3's ``load`` (unpickles the zips).
        log_paths: the runs' SB3 Monitor CSVs.
        progress: show a progress bar per agent.
    """
    resolved = scenario if isinstance(scenario, Scenario) else get(scenario)
    kwargs = dict(env_kwargs or {})
    refuse_task_overrides(kwargs)
    chosen = resolve_seeds(resolved, seeds, n_episodes)
    env = gym.make(resolved.gym_id, **kwargs)
    observation_space, action_space = env.observation_space, env.action_space
    env.close()
    agents = [load_agent(path, observation_space, action_space, algo=algo, trust=trust) for path in agent_paths]
    return score_agents(
        ((a.policy, AgentInfo(a.path, a.sha256, a.algo, a.format)) for a in agents),
        resolved,
        seeds=chosen,
        env_kwargs=kwargs,
        log_paths=log_paths,
        progress=progress,
        count=len(agents),
    )


def score_agents(
    agents: Iterable[tuple[Policy, AgentInfo]],
    scenario: Scenario,
    *,
    seeds: Sequence[int],
    env_kwargs: Mapping[str, Any],
    log_paths: Sequence[str | Path] = (),
    deterministic: bool = True,
    progress: bool = False,
    count: int | None = None,
) -> dict[str, Any]:
    """The result document of several runs: each ``(policy, info)`` is evaluated (:func:`evaluate_agent`) and
    summarised in turn, so only one agent's episode records are held at a time and memory does not grow with
    the number of runs (the leaderboard's re-evaluation runs under a memory limit). ``agents`` may be a
    generator that loads each agent when its turn comes; ``count`` labels the progress bars."""
    refuse_task_overrides(env_kwargs)
    summaries, infos, first = [], [], None
    for i, (policy, info) in enumerate(agents):
        label = f"{Path(info.path).name} ({i + 1}/{count})" if count else Path(info.path).name
        evaluation = evaluate_agent(
            policy, scenario, seeds=seeds, env_kwargs=env_kwargs, deterministic=deterministic,
            progress=progress, label=label,
        )  # fmt: skip
        summaries.append(per_agent_summary(evaluation, info))
        infos.append(info)
        first = first or replace(evaluation, records=[])
        del evaluation
    if first is None:
        raise ValueError("score_agents: no agents")
    return result_from_summaries(first, summaries, infos, log_paths)
