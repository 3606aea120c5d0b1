"""Rolling a policy out on a scenario: :func:`evaluate_policy` (SPEC §5 and §7).

Any callable ``obs -> action`` can be scored, so agents from any library are evaluated the same way.
The rollout of one episode is :func:`run_episode`; with ``batched=True`` a policy that maps a batch of
observations to a batch of actions runs every episode of a random scenario at once in the native vector env
(:func:`auvbench.vector_env.rollout_batch`, whose records equal the single env's to 1e-9).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym

from auvbench.evaluate.records import RecordBuilder
from auvbench.metrics import EpisodeRecord
from auvbench.scenarios import TEST_SEEDS, Scenario, get
from auvbench.scenarios.protocol import V0_RANDOM_EPISODES, protocol_for

DEFAULT_RANDOM_EPISODES = V0_RANDOM_EPISODES
"""Episodes per agent of a random scenario's version 0 by default (its canonical protocol,
:mod:`auvbench.scenarios.protocol`; later versions use all 1,000 test seeds)."""

Policy = Callable[[Any], Any]


@dataclass(frozen=True)
class AgentEvaluation:
    """One policy's evaluation episodes on one scenario.

    Attributes:
        scenario: the registered scenario.
        seeds: the ``reset`` seed of each episode, in order.
        records: one record per episode.
        deterministic: whether the policy acted deterministically (as the caller declared it).
        env_kwargs: the keyword arguments given to ``gymnasium.make``.
        layout: ``ScenarioSpec.to_dict()`` of the layout the episodes ran in (env kwargs applied) for a
            fixed scenario; None for random scenarios.
    """

    scenario: Scenario
    seeds: list[int]
    records: list[EpisodeRecord]
    deterministic: bool
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    layout: dict[str, Any] | None = None


def resolve_seeds(scenario: Scenario, seeds: Sequence[int] | None, n_episodes: int | None) -> list[int]:
    """The reset seeds of an evaluation: explicit ``seeds``, else the first ``n_episodes`` test seeds, else
    the scenario's canonical protocol (:func:`auvbench.scenarios.protocol.protocol_for`: one episode on a
    fixed scenario, the held-out test seeds on a random one).
    """
    if n_episodes is not None and (isinstance(n_episodes, bool) or n_episodes < 1):
        raise ValueError(f"n_episodes must be an int >= 1, got {n_episodes!r}")
    if seeds is not None:
        chosen = [int(s) for s in seeds]
        if not chosen:
            raise ValueError("seeds must not be empty")
        if n_episodes is not None and n_episodes != len(chosen):
            raise ValueError(f"n_episodes={n_episodes} but {len(chosen)} seeds were given")
        return chosen
    if n_episodes is None:
        return list(protocol_for(scenario).seeds)
    count = n_episodes
    if count > len(TEST_SEEDS):
        raise ValueError(f"n_episodes must be <= {len(TEST_SEEDS)} (the test seeds), got {count}")
    return list(TEST_SEEDS[:count])


def run_episode(env: gym.Env, policy: Policy, seed: int) -> EpisodeRecord:
    """Roll ``policy`` out for one episode from ``env.reset(seed=seed)``."""
    observation, info = env.reset(seed=seed)
    builder = RecordBuilder([o.radius for o in env.unwrapped.layout.obstacles], info, seed)
    done = False
    while not done:
        observation, reward, terminated, truncated, info = env.step(policy(observation))
        builder.add(float(reward), info)
        done = terminated or truncated
    return builder.finish()


def evaluate_policy(
    policy_fn: Policy,
    scenario: str | Scenario,
    *,
    seeds: Sequence[int] | None = None,
    n_episodes: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    deterministic: bool = True,
    progress: bool = True,
    label: str | None = None,
    batched: bool = False,
) -> AgentEvaluation:
    """Evaluate any ``obs -> action`` callable on a registered scenario.

    Args:
        policy_fn: maps one observation to one action.
        scenario: a scenario name or gym id (``"auvbench/MultiObstacle-v0"``) or a Scenario.
        seeds: reset seeds, one episode each; default see :func:`resolve_seeds`.
        n_episodes: number of test seeds to use when ``seeds`` is None.
        env_kwargs: keyword arguments of the env (observation, reward, dynamics, ...).
        deterministic: whether ``policy_fn`` acts deterministically; recorded in the result.
        progress: show a tqdm progress bar on stderr.
        label: the progress bar's description.
        batched: ``policy_fn`` also maps a batch ``(n, obs_dim)`` to actions ``(n, 1)``; the episodes of a random
            scenario then run together in the batched env. Fixed scenarios always use the single env.

    Example:
        >>> import numpy as np
        >>> from auvbench.evaluate import evaluate_policy
        >>> straight = evaluate_policy(lambda obs: np.zeros(1), "SingleObstacle", progress=False)
        >>> straight.records[0].collision
        True
    """
    resolved = scenario if isinstance(scenario, Scenario) else get(scenario)
    chosen = resolve_seeds(resolved, seeds, n_episodes)
    kwargs = dict(env_kwargs or {})
    if batched and resolved.randomised:
        from auvbench.vector_env import rollout_batch  # lazy: numba is only needed here

        bar = _progress_bar(progress, len(chosen), label or resolved.gym_id)
        records = rollout_batch(policy_fn, resolved.gym_id, chosen, kwargs)
        if bar is not None:
            bar.update(len(chosen))
            bar.close()
        return AgentEvaluation(resolved, chosen, records, bool(deterministic), kwargs, None)
    env = gym.make(resolved.gym_id, **kwargs)
    episodes: Iterable[int] = chosen
    if progress:
        from tqdm import tqdm  # lazy: the progress bar is optional

        episodes = tqdm(chosen, desc=label or resolved.gym_id, unit="episode")
    try:
        records = [run_episode(env, policy_fn, seed) for seed in episodes]
        layout = None if resolved.randomised else env.unwrapped.layout.to_dict()
    finally:
        env.close()
    return AgentEvaluation(resolved, chosen, records, bool(deterministic), kwargs, layout)


def _progress_bar(progress: bool, total: int, label: str) -> Any:
    if not progress:
        return None
    from tqdm import tqdm  # lazy: the progress bar is optional

    return tqdm(total=total, desc=label, unit="episode")
