"""Held-out learning curves: the current deterministic policy scored on held-out test layouts during training.

Every ``every`` env steps the callback :class:`HeldOutCurve` rolls the policy's deterministic action out on the
first ``n_seeds`` held-out test seeds of a random scenario (10000, 10001, ...) in the batched env
(:func:`auvbench.evaluate.evaluate_policy` with ``batched=True``) and appends a row to the run's
``heldout.csv``: env steps, finished episodes, then the share of those test episodes that reached the target,
collided, left the arena, and saw at least one obstacle inside its detection circle (Eq. 5's E_d = 1 at some
step). Scoring never changes what the agent learns: it reads the policy, uses its own envs, and draws no
random numbers from the training's generators (a test checks that a run with the curve trains to the same
weights as one without).

Training never sees a held-out seed (the training envs reset with seeds 0-9,999; Monitor's ``layout_seed``
records it); the curve only measures generalisation as it happens, which steps to convergence measured on the
training episodes cannot (SPEC §7). :func:`steps_to_threshold` reads the first evaluation at or above a
success threshold.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from auvbench.files import write_atomic

COLUMNS = ("timesteps", "episodes", "success", "collision", "out_of_bounds", "detected")
"""Columns of ``heldout.csv``: env steps and finished training episodes when scored, then shares of the test
episodes."""
DEFAULT_EVERY = 10_000
"""Env steps between two evaluations by default."""
DEFAULT_SEEDS = 100
"""Held-out test seeds per evaluation by default (the first ones: 10000-10099)."""
THRESHOLDS = (0.5, 0.8)
"""Held-out success thresholds whose first crossing the reports give (steps to threshold)."""


def score_policy(
    predict: Any, scenario: str, n_seeds: int, env_kwargs: Mapping[str, Any] | None = None
) -> dict[str, float]:
    """Shares of the first ``n_seeds`` held-out test episodes that succeed, collide, leave, detect.

    ``predict`` maps a batch of observations ``(n, obs_dim)`` to a batch of actions (deterministic).
    """
    from auvbench.evaluate import evaluate_policy  # lazy: the evaluator is an extra of the library
    from auvbench.scenarios import TEST_SEEDS

    evaluation = evaluate_policy(
        predict,
        scenario,
        seeds=list(TEST_SEEDS[:n_seeds]),
        env_kwargs=dict(env_kwargs or {}),
        progress=False,
        batched=True,
    )
    records = evaluation.records
    return {
        "success": float(np.mean([r.success for r in records])),
        "collision": float(np.mean([r.collision for r in records])),
        "out_of_bounds": float(np.mean([r.out_of_bounds for r in records])),
        "detected": float(np.mean([bool(np.any(r.detected)) for r in records])),
    }


def read_curve(path: Path) -> list[dict[str, float]]:
    """The rows of a ``heldout.csv``, as floats (timesteps and episodes as ints); [] if there is none."""
    if not path.is_file():
        return []
    with path.open(encoding="utf-8", newline="") as stream:
        rows = list(csv.DictReader(stream))
    return [
        {name: (int(float(row[name])) if name in ("timesteps", "episodes") else float(row[name])) for name in COLUMNS}
        for row in rows
    ]


def write_curve(path: Path, rows: Sequence[Mapping[str, float]]) -> None:
    """Write ``rows`` as ``heldout.csv`` (atomically: a reader never sees half a file)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({name: (f"{row[name]:.6g}" if isinstance(row[name], float) else row[name]) for name in COLUMNS})
    write_atomic(path, buffer.getvalue())


def truncate_curve(path: Path, timesteps: int) -> None:
    """Keep the rows scored at or before ``timesteps`` (a resumed run continues from its checkpoint)."""
    rows = read_curve(path)
    if rows:
        write_curve(path, [row for row in rows if row["timesteps"] <= timesteps])


def steps_to_threshold(rows: Sequence[Mapping[str, float]], threshold: float) -> int | None:
    """Env steps of the first evaluation with held-out success >= ``threshold``; None if none reached it."""
    for row in rows:
        if row["success"] >= threshold:
            return int(row["timesteps"])
    return None


class HeldOutCurve(BaseCallback):
    """Score the deterministic policy on held-out seeds every ``every`` env steps; append to ``path``.

    :param path: the run's ``heldout.csv`` (rows already there are kept; resuming truncates it first).
    :param scenario: gym id of the random scenario.
    :param env_kwargs: the training env's keyword arguments (a blind twin is scored blind).
    :param every: env steps between evaluations; the first is at ``every`` steps, the last at the end of training.
    :param n_seeds: held-out test seeds per evaluation.
    :param episodes_done: training episodes finished before this call to ``learn`` (resumed runs).
    """

    def __init__(
        self,
        path: Path,
        scenario: str,
        env_kwargs: Mapping[str, Any] | None = None,
        every: int = DEFAULT_EVERY,
        n_seeds: int = DEFAULT_SEEDS,
        episodes_done: int = 0,
    ) -> None:
        super().__init__()
        if every < 1:
            raise ValueError(f"held-out curve: every must be >= 1 env step, got {every}")
        if n_seeds < 1:
            raise ValueError(f"held-out curve: n_seeds must be >= 1, got {n_seeds}")
        self.path = path
        self.scenario = scenario
        self.env_kwargs = dict(env_kwargs or {})
        self.every = every
        self.n_seeds = n_seeds
        self.rows = read_curve(path)
        self.episodes = episodes_done

    def _predict(self, observations: np.ndarray) -> np.ndarray:
        actions, _ = self.model.predict(observations, deterministic=True)
        return actions

    def _score(self) -> None:
        scores = score_policy(self._predict, self.scenario, self.n_seeds, self.env_kwargs)
        self.rows.append({"timesteps": int(self.num_timesteps), "episodes": self.episodes, **scores})
        write_curve(self.path, self.rows)

    def _on_step(self) -> bool:
        self.episodes += int(np.sum(self.locals["dones"]))
        if self.num_timesteps % self.every < self.training_env.num_envs:
            last = self.rows[-1]["timesteps"] if self.rows else 0
            if self.num_timesteps > last:
                self._score()
        return True

    def _on_training_end(self) -> None:
        last = self.rows[-1]["timesteps"] if self.rows else 0
        if self.num_timesteps > last:
            self._score()
