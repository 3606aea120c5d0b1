"""Comparing methods over training runs, after rliable (Agarwal et al., "Deep RL at the edge of the statistical
precipice", NeurIPS 2021): its definitions, written here with numpy so that rliable (and its plotting stack)
need not be a dependency.

Scores are a ``(runs, tasks)`` matrix per method: one row per training run (seed), one column per scenario;
a 1-D array is one task. Uncertainty is always over runs, never over evaluation episodes:

* :func:`mean_with_ci`: the mean score with a **stratified percentile bootstrap** 95% CI (each resample draws,
  for every task independently, ``runs`` runs with replacement), as rliable's ``get_interval_estimates``;
* :func:`probability_of_improvement`: ``P(X > Y) = 1/T sum_t 1/(N M) sum_i sum_j S(x_it, y_jt)`` with
  ``S(x, y) = 1`` if ``x > y``, ``1/2`` if equal, ``0`` otherwise (rliable's ``probability_of_improvement``), and
  its stratified-bootstrap CI (the runs of X and of Y resampled independently);
* :func:`performance_profile`: the share of runs whose score exceeds ``tau`` for each ``tau`` (rliable's
  ``create_performance_profile``, run-score distributions), with a stratified-bootstrap band;
* :func:`permutation_test`: an exact one-sided permutation test of the difference of mean scores (every split
  of the pooled runs; a Monte-Carlo one past ``MAX_EXACT_SPLITS``), for the orderings a report states.

The interquartile mean lives with the other aggregate metrics (:func:`auvbench.metrics.iqm_with_ci`); use it
for continuous scores, never on a handful of 0/1 outcomes.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

BOOTSTRAP_REPS = 20_000
"""Bootstrap resamples per interval (rliable uses 2,000-50,000)."""
MAX_EXACT_SPLITS = 200_000
"""Largest number of splits :func:`permutation_test` enumerates (10 runs against 10 make 184,756); beyond it,
that many random splits."""


@dataclass(frozen=True)
class Interval:
    """A point estimate and its confidence interval."""

    value: float
    low: float
    high: float

    def contains(self, x: float) -> bool:
        return self.low <= x <= self.high


def score_matrix(scores: np.ndarray | list, name: str = "scores") -> np.ndarray:
    """``scores`` as a non-empty, finite (runs x tasks) float matrix (1-D: one task); a one-line ValueError
    naming ``name`` otherwise."""
    matrix = np.asarray(scores, dtype=float)
    if matrix.ndim == 1:
        matrix = matrix[:, None]
    if matrix.ndim != 2 or matrix.shape[0] == 0 or matrix.shape[1] == 0:
        raise ValueError(f"{name} must be a non-empty (runs x tasks) array, got shape {matrix.shape}")
    if not np.all(np.isfinite(matrix)):
        raise ValueError(f"{name} must be finite")
    return matrix


def stratified_resample(matrix: np.ndarray, rng: np.random.Generator, reps: int) -> np.ndarray:
    """``reps`` stratified resamples of a (runs, tasks) matrix: (reps, runs, tasks), runs drawn per task."""
    runs, tasks = matrix.shape
    rows = rng.integers(0, runs, size=(reps, runs, tasks))
    return matrix[rows, np.arange(tasks)]


def percentile_interval(estimates: np.ndarray, confidence: float) -> tuple[float, float]:
    """The central ``confidence`` percentile interval of bootstrap estimates."""
    tail = (1.0 - confidence) / 2.0 * 100.0
    low, high = np.percentile(estimates, [tail, 100.0 - tail])
    return float(low), float(high)


def mean_with_ci(
    scores: np.ndarray | list, reps: int = BOOTSTRAP_REPS, seed: int = 0, confidence: float = 0.95
) -> Interval:
    """Mean of a (runs x tasks) score matrix with its stratified percentile-bootstrap CI."""
    matrix = score_matrix(scores)
    resampled = stratified_resample(matrix, np.random.default_rng(seed), reps)
    low, high = percentile_interval(resampled.mean(axis=(1, 2)), confidence)
    return Interval(float(matrix.mean()), low, high)


def _improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) of stacked (..., runs_x, tasks) and (..., runs_y, tasks) arrays, averaged over tasks."""
    greater = (x[..., :, None, :] > y[..., None, :, :]).mean(axis=(-3, -2))
    ties = (x[..., :, None, :] == y[..., None, :, :]).mean(axis=(-3, -2))
    return (greater + 0.5 * ties).mean(axis=-1)


def probability_of_improvement(
    x: np.ndarray | list, y: np.ndarray | list, reps: int = BOOTSTRAP_REPS, seed: int = 0, confidence: float = 0.95
) -> Interval:
    """``P(X > Y)``: the chance that a run of method X scores above a run of method Y on a random task,
    ties counting one half; with the stratified-bootstrap CI."""
    a, b = score_matrix(x, "x"), score_matrix(y, "y")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"x and y must score the same tasks, got {a.shape[1]} and {b.shape[1]} columns")
    rng = np.random.default_rng(seed)
    estimates = np.empty(reps)
    chunk = max(1, 4_000_000 // (a.shape[0] * b.shape[0] * a.shape[1]))
    for start in range(0, reps, chunk):
        n = min(chunk, reps - start)
        estimates[start : start + n] = _improvement(stratified_resample(a, rng, n), stratified_resample(b, rng, n))
    low, high = percentile_interval(estimates, confidence)
    return Interval(float(_improvement(a, b)), low, high)


@dataclass(frozen=True)
class PerformanceProfile:
    """Share of runs scoring above each threshold, with a bootstrap band.

    Attributes:
        taus: (K,) thresholds.
        share: (K,) share of run scores (all runs and tasks) strictly above each tau.
        low, high: (K,) the band's bounds.
    """

    taus: np.ndarray
    share: np.ndarray
    low: np.ndarray
    high: np.ndarray


def performance_profile(
    scores: np.ndarray | list,
    taus: np.ndarray | None = None,
    reps: int = BOOTSTRAP_REPS,
    seed: int = 0,
    confidence: float = 0.95,
) -> PerformanceProfile:
    """Run-score distribution: for each ``tau`` (default 0, 0.01, ..., 1) the share of scores above it."""
    matrix = score_matrix(scores)
    thresholds = np.linspace(0.0, 1.0, 101) if taus is None else np.asarray(taus, dtype=float)
    share = (matrix.ravel()[None, :] > thresholds[:, None]).mean(axis=1)
    resampled = stratified_resample(matrix, np.random.default_rng(seed), reps).reshape(reps, -1)
    shares = np.stack([(resampled > tau).mean(axis=1) for tau in thresholds], axis=1)
    tail = (1.0 - confidence) / 2.0 * 100.0
    low, high = np.percentile(shares, [tail, 100.0 - tail], axis=0)
    return PerformanceProfile(thresholds, share, low, high)


def permutation_test(x: np.ndarray | list, y: np.ndarray | list, seed: int = 0) -> float:
    """One-sided p-value that mean(X) > mean(Y) by chance: the share of the splits of the pooled scores into
    groups of the two sizes whose mean difference is at least the observed one (exact when there are at most
    ``MAX_EXACT_SPLITS`` splits; otherwise that many random splits, seeded, counted with the observed split as
    ``(1 + k) / (1 + splits)`` so that the estimate is never 0). 1-D finite scores, one per run; differences
    within a rounding error of the observed one (relative to the scores' size) count as equal to it."""
    a, b = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if a.size == 0 or b.size == 0:
        raise ValueError(f"permutation_test: both groups need runs, got {a.size} and {b.size}")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError("permutation_test: scores must be finite")
    pooled = np.concatenate([a, b])
    n, total = a.size, pooled.sum()
    observed = a.mean() - b.mean()
    splits = math.comb(pooled.size, n)
    exact = splits <= MAX_EXACT_SPLITS
    if exact:
        chosen = np.fromiter(
            itertools.chain.from_iterable(itertools.combinations(range(pooled.size), n)), dtype=np.int64
        ).reshape(splits, n)
    else:
        rng = np.random.default_rng(seed)
        chosen = np.argsort(rng.random((MAX_EXACT_SPLITS, pooled.size)), axis=1)[:, :n]
    sums = pooled[chosen].sum(axis=1)
    differences = sums / n - (total - sums) / b.size
    tie = 1e-12 * max(1.0, float(np.abs(pooled).max()))  # scores of at most 1 in size: 1e-12, as before
    at_least = int(np.count_nonzero(differences >= observed - tie))
    return at_least / splits if exact else (1 + at_least) / (1 + MAX_EXACT_SPLITS)
