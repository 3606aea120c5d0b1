"""The benchmark's metrics (SPEC §7), as pure functions.

The function names are the leaderboard's keys. Three levels:

* per episode, from an :class:`EpisodeRecord`: ``success``, ``collision``, ``out_of_bounds``,
  ``min_distance``, ``min_clearance``, ``unsafe_steps``, ``path_length``, ``episode_length``,
  ``reward_per_step``, ``trigger_rate`` (and ``episode_return``, which IQM of return needs);
* per training run, from its evaluation episodes and its SB3 ``Monitor`` CSV: ``final_success``,
  ``steps_to_convergence``, the learning curve of reward per step;
* per method and scenario, over runs: ``success_count``, ``mean_min_distance``,
  ``mean_min_clearance``, ``median_steps_to_convergence``, ``mean_learning_curve`` (mean with a
  95% band) and ``iqm_with_ci`` (interquartile mean with a stratified-bootstrap 95% CI).

IQM and its bootstrap follow rliable (Agarwal et al. 2021, ``rliable/metrics.py`` and
``library.py``) but are written in numpy: rliable 1.2.0 fails to import next to the pinned
pandas (its ``arch`` dependency breaks at import time) and would add arch, statsmodels and seaborn
for two functions of a few lines. The percentile-bootstrap below is rliable's method: resample
runs with replacement independently within each task (stratified), with a fixed random state.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auvbench.statistics import percentile_interval, score_matrix, stratified_resample

CONVERGENCE_WINDOW = 20
"""Episodes in the success window of ``steps_to_convergence`` (SPEC §7)."""
CONVERGENCE_RATE = 0.8
"""Rolling success rate that must hold after convergence (SPEC §7)."""
BOOTSTRAP_REPS = 50_000
"""Bootstrap resamples; rliable's default for ``get_interval_estimates``."""


@dataclass(frozen=True)
class EpisodeRecord:
    """What one evaluation episode did, as arrays (built by ``auvbench.evaluate.records``).

    T is the number of steps taken, n the number of obstacles. Index 0 of the ``T + 1`` rows is the
    state after ``reset``; row t is the state after step t.

    Attributes:
        positions: (T + 1, 2) AUV position, m.
        obstacle_positions: (T + 1, n, 2) obstacle centres, m (they move in dynamic scenarios).
        obstacle_radii: (n,) obstacle radii, m.
        obstacle_distances: (T + 1, n) centre distances AUV to obstacle, m.
        detected: (T, n) event-trigger flag E_d per step and obstacle (Eq. 5).
        in_unsafe_zone: (T, n) unsafe-zone flag E_r per step and obstacle.
        rewards: (T,) reward of each step.
        success: the episode ended at the target.
        collision: the episode ended in a collision.
        out_of_bounds: the episode ended outside the arena.
        seed: the ``reset`` seed, or None.
    """

    positions: np.ndarray
    obstacle_positions: np.ndarray
    obstacle_radii: np.ndarray
    obstacle_distances: np.ndarray
    detected: np.ndarray
    in_unsafe_zone: np.ndarray
    rewards: np.ndarray
    success: bool
    collision: bool
    out_of_bounds: bool
    seed: int | None = None

    def __post_init__(self) -> None:
        steps = len(self.rewards)
        n = len(self.obstacle_radii)
        expected = {
            "positions": (steps + 1, 2),
            "obstacle_positions": (steps + 1, n, 2),
            "obstacle_distances": (steps + 1, n),
            "detected": (steps, n),
            "in_unsafe_zone": (steps, n),
        }
        for name, shape in expected.items():
            got = np.shape(getattr(self, name))
            if got != shape:
                raise ValueError(f"EpisodeRecord.{name}: expected shape {shape}, got {got}")
        if steps == 0:
            raise ValueError("EpisodeRecord.rewards: an episode needs at least one step, got 0")


# Per episode (SPEC §7).


def success(record: EpisodeRecord) -> bool:
    """The episode reached the target (SPEC §4)."""
    return bool(record.success)


def collision(record: EpisodeRecord) -> bool:
    """The episode ended in a collision (SPEC §4)."""
    return bool(record.collision)


def out_of_bounds(record: EpisodeRecord) -> bool:
    """The episode ended outside the arena (SPEC §4)."""
    return bool(record.out_of_bounds)


def min_distance(record: EpisodeRecord) -> list[float]:
    """Closest centre distance to each obstacle over the episode, m, as the paper reports it."""
    return [float(d) for d in np.min(record.obstacle_distances, axis=0)]


def min_clearance(record: EpisodeRecord) -> list[float]:
    """Closest distance to each obstacle's surface over the episode, m (centre distance minus radius)."""
    return [d - float(r) for d, r in zip(min_distance(record), record.obstacle_radii, strict=True)]


def unsafe_steps(record: EpisodeRecord) -> int:
    """Steps that end inside any obstacle's unsafe zone (E_r = 1 for some obstacle)."""
    return int(np.count_nonzero(np.any(record.in_unsafe_zone, axis=1)))


def path_length(record: EpisodeRecord) -> float:
    """Length of the travelled polyline from the reset position, m."""
    return float(np.sum(np.hypot(*np.diff(record.positions, axis=0).T)))


def episode_length(record: EpisodeRecord) -> int:
    """Steps taken in the episode."""
    return len(record.rewards)


def episode_return(record: EpisodeRecord) -> float:
    """Undiscounted sum of the episode's rewards."""
    return float(np.sum(record.rewards))


def reward_per_step(record: EpisodeRecord) -> float:
    """Episode return divided by its length: the paper's learning-curve unit (Figures 5, 9, 15)."""
    return episode_return(record) / episode_length(record)


def trigger_rate(record: EpisodeRecord) -> float:
    """Fraction of steps in which some obstacle was detected (E_d = 1, Eq. 5)."""
    return float(np.count_nonzero(np.any(record.detected, axis=1))) / episode_length(record)


EPISODE_METRICS = (
    success,
    collision,
    out_of_bounds,
    min_distance,
    min_clearance,
    unsafe_steps,
    path_length,
    episode_length,
    episode_return,
    reward_per_step,
    trigger_rate,
)
"""Every per-episode metric; ``episode_metrics`` keys its result by their names."""


def episode_metrics(record: EpisodeRecord) -> dict[str, object]:
    """All per-episode metrics of SPEC §7 for one record, keyed by metric name."""
    return {metric.__name__: metric(record) for metric in EPISODE_METRICS}


# Per training run (SPEC §7).


@dataclass(frozen=True)
class MonitorLog:
    """One training run's episodes, as SB3's ``Monitor`` wrote them.

    Attributes:
        returns: (E,) episode returns ``r``.
        lengths: (E,) episode lengths ``l`` in steps.
        successes: (E,) the ``is_success`` flag of each episode's last info.
    """

    returns: np.ndarray
    lengths: np.ndarray
    successes: np.ndarray

    @property
    def reward_per_step(self) -> np.ndarray:
        """Return over length per episode: the learning curve of one run."""
        return self.returns / self.lengths


_TRUE = {"true", "1", "1.0"}
_FALSE = {"false", "0", "0.0"}


def _parse_success(value: str, path: Path, row: int) -> bool:
    text = value.strip().lower()
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    raise ValueError(f"{path}: row {row}: is_success must be True/False/1/0, got {value!r}")


def read_monitor_csv(path: str | Path) -> MonitorLog:
    """Read an SB3 ``Monitor`` CSV recorded with ``info_keywords=("is_success",)``.

    The file's first line is a ``#{json}`` comment, then a header with at least ``r``, ``l`` and
    ``is_success``.
    """
    path = Path(path)
    with path.open(newline="") as handle:
        first = handle.readline()
        if not first.startswith("#"):
            raise ValueError(f"{path}: not an SB3 Monitor file (first line should be '#{{json}}')")
        try:
            json.loads(first[1:])
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: Monitor header comment is not JSON: {error}") from None
        reader = csv.DictReader(handle)
        missing = {"r", "l", "is_success"} - set(reader.fieldnames or ())
        if missing:
            raise ValueError(
                f"{path}: missing column(s) {sorted(missing)}; record episodes with "
                "Monitor(env, filename, info_keywords=('is_success',))"
            )
        returns, lengths, successes = [], [], []
        for row_number, row in enumerate(reader, start=1):
            r, length, success = row["r"], row["l"], row["is_success"]
            if r is None or length is None or success is None:  # csv gives None for the fields a row lacks
                raise ValueError(f"{path}: row {row_number}: a short row {row!r} (still being written?)")
            try:
                returns.append(float(r))
                lengths.append(int(length))
            except ValueError:
                raise ValueError(
                    f"{path}: row {row_number}: r and l must be numbers, got {r!r} and {length!r}"
                ) from None
            successes.append(_parse_success(success, path, row_number))
    if not returns:
        raise ValueError(f"{path}: the Monitor file holds no episodes")
    return MonitorLog(np.array(returns, float), np.array(lengths, int), np.array(successes, bool))


def final_success(records: Sequence[EpisodeRecord]) -> float:
    """Success rate of the final, deterministic policy over its evaluation episodes.

    For the deterministic paper scenarios this is one episode, so 0.0 or 1.0; for random scenarios
    the rate over the held-out test seeds.
    """
    if not records:
        raise ValueError("final_success: no evaluation episodes")
    return float(np.mean([r.success for r in records]))


def steps_to_convergence(
    log: MonitorLog, window: int = CONVERGENCE_WINDOW, rate: float = CONVERGENCE_RATE
) -> int | None:
    """Training steps before the run converged, or None if it never did (SPEC §7).

    Convergence is the first window of ``window`` consecutive successful episodes after which the
    rolling ``window``-episode success rate never drops below ``rate``. The result is the cumulative
    number of steps of all episodes before that window starts.
    """
    s = log.successes.astype(int)
    if len(s) < window:
        return None
    sums = np.convolve(s, np.ones(window, int), mode="valid")  # sums[k]: episodes k .. k+window-1
    below = np.flatnonzero(sums < rate * window)
    # Windows starting after the last failing window satisfy the "never drops" condition.
    first_allowed = below[-1] + 1 if len(below) else 0
    full = np.flatnonzero(sums[first_allowed:] == window)
    if not len(full):
        return None
    start = first_allowed + int(full[0])
    return int(np.sum(log.lengths[:start]))


# Per method and scenario, over runs (SPEC §7).


def success_count(final_successes: Sequence[float]) -> int:
    """Runs whose final policy succeeded on every evaluation episode (paper: 3 of 3)."""
    return sum(1 for value in final_successes if value == 1.0)


def mean_min_distance(min_distances: Sequence[Sequence[float]]) -> list[float] | None:
    """Mean over runs of each obstacle's minimum centre distance, m.

    None when the runs saw different obstacle counts (random scenarios): per-obstacle means have no
    meaning there, use ``mean_min_clearance``.
    """
    if not min_distances or len({len(d) for d in min_distances}) != 1:
        return None
    return [float(v) for v in np.mean(np.asarray(min_distances, float), axis=0)]


def mean_min_clearance(clearances: Sequence[Sequence[float]]) -> float | None:
    """Mean over episodes of the clearance to the closest obstacle surface, m.

    Each entry is one episode's ``min_clearance`` list; episodes without obstacles are skipped.
    None if no episode had an obstacle.
    """
    closest = [min(c) for c in clearances if len(c)]
    return float(np.mean(closest)) if closest else None


def median_steps_to_convergence(steps: Sequence[int | None]) -> float | None:
    """Median of ``steps_to_convergence`` over runs; a run that never converged ranks last.

    None when the median itself falls on a run that never converged (or there are no runs).
    """
    if not steps:
        return None
    value = float(np.median([math.inf if s is None else s for s in steps]))
    return None if math.isinf(value) else value


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of all scores (rliable's ``aggregate_iqm``).

    Matches ``scipy.stats.trim_mean(scores, 0.25, axis=None)``: with n scores the lowest and
    highest ``floor(n / 4)`` are dropped, so for n < 4 it is the plain mean. Scores must be finite and at least
    one (a NaN sorted last was dropped as if an outlier).
    """
    flat = np.sort(score_matrix(scores, "iqm: scores").ravel())
    cut = len(flat) // 4
    return float(np.mean(flat[cut : len(flat) - cut]))


def _iqm_rows(samples: np.ndarray) -> np.ndarray:
    """IQM of each row of a (reps, n) array."""
    ordered = np.sort(samples, axis=1)
    cut = ordered.shape[1] // 4
    return ordered[:, cut : ordered.shape[1] - cut].mean(axis=1)


def iqm_with_ci(
    scores: np.ndarray, reps: int = BOOTSTRAP_REPS, seed: int = 0, confidence: float = 0.95
) -> tuple[float, tuple[float, float]]:
    """IQM of a (runs x tasks) score matrix with a stratified percentile-bootstrap CI.

    Each resample draws, independently for every task (column), ``runs`` runs with replacement,
    then takes the IQM of the resampled matrix; the CI is the percentile interval of those IQMs
    (rliable, Agarwal et al. 2021). A 1-D input is one task.
    """
    matrix = score_matrix(scores, "iqm_with_ci: scores")
    runs, tasks = matrix.shape
    resampled = stratified_resample(matrix, np.random.default_rng(seed), reps)  # (reps, runs, tasks)
    estimates = _iqm_rows(resampled.reshape(reps, runs * tasks))
    return iqm(matrix), percentile_interval(estimates, confidence)


@dataclass(frozen=True)
class LearningCurve:
    """Mean learning curve over runs with a 95% band (Figures 5, 9, 15).

    Attributes:
        episodes: (E,) episode index, from 1; E is the shortest run's episode count.
        mean: (E,) mean over runs of reward per step.
        ci95_low, ci95_high: (E,) Student-t 95% interval of the mean over runs, or None for one run.
    """

    episodes: np.ndarray
    mean: np.ndarray
    ci95_low: np.ndarray | None
    ci95_high: np.ndarray | None


def mean_learning_curve(curves: Sequence[np.ndarray], confidence: float = 0.95) -> LearningCurve:
    """Mean over runs of each run's per-episode reward per step, with a t-interval band.

    Runs are aligned by episode index and cut to the shortest run. The band is
    mean ± t_{(1+confidence)/2, n-1} s / sqrt(n) across the n runs: with the paper's 3 runs a
    bootstrap band would be far too narrow (3 runs have only 10 distinct resamples).
    """
    if not curves:
        raise ValueError("mean_learning_curve: no runs")
    length = min(len(c) for c in curves)
    if length == 0:
        raise ValueError("mean_learning_curve: a run has no episodes")
    stacked = np.stack([np.asarray(c, float)[:length] for c in curves])
    mean = stacked.mean(axis=0)
    episodes = np.arange(1, length + 1)
    n = stacked.shape[0]
    if n < 2:
        return LearningCurve(episodes, mean, None, None)
    from scipy.stats import t  # lazy: only the band needs scipy

    half = t.ppf((1.0 + confidence) / 2.0, n - 1) * stacked.std(axis=0, ddof=1) / math.sqrt(n)
    return LearningCurve(episodes, mean, mean - half, mean + half)
