"""rliable's definitions (auvbench/statistics.py) against hand-computed cases."""

import math

import numpy as np
import pytest

from auvbench.metrics import iqm, iqm_with_ci
from auvbench.statistics import mean_with_ci, performance_profile, permutation_test, probability_of_improvement


def test_probability_of_improvement_counts_ties_as_half():
    # pairs (x, y): (1, 0) win, (1, 2) loss, (2, 0) win, (2, 2) tie -> (1 + 0 + 1 + 0.5) / 4
    assert probability_of_improvement([1, 2], [0, 2], reps=200).value == pytest.approx(0.625)
    # averaged over tasks: task 1 all wins, task 2 all losses
    assert probability_of_improvement([[1, 0], [1, 0]], [[0, 1], [0, 1]], reps=200).value == pytest.approx(0.5)


def test_probability_of_improvement_is_complementary_and_its_interval_brackets_it():
    rng = np.random.default_rng(1)
    x, y = rng.random(10), rng.random(10) * 0.5
    forward, backward = probability_of_improvement(x, y), probability_of_improvement(y, x)
    assert forward.value + backward.value == pytest.approx(1.0)
    assert forward.low <= forward.value <= forward.high <= 1.0
    certain = probability_of_improvement(np.ones(5), np.zeros(5))
    assert (certain.value, certain.low, certain.high) == (1.0, 1.0, 1.0)


def test_the_bootstrap_is_stratified_by_task():
    # one task always 1, the other always 0: every stratified resample has mean 0.5 exactly
    interval = mean_with_ci(np.array([[1.0, 0.0]] * 4))
    assert (interval.value, interval.low, interval.high) == (0.5, 0.5, 0.5)
    spread = mean_with_ci([0.0, 0.0, 1.0, 1.0])
    assert spread.value == 0.5 and spread.low < 0.5 < spread.high


def test_performance_profile_is_the_share_strictly_above_tau():
    profile = performance_profile([0.1, 0.5, 0.9], taus=[0.0, 0.5, 0.9, 1.0], reps=500)
    assert profile.share.tolist() == pytest.approx([1.0, 1 / 3, 0.0, 0.0])
    assert np.all(profile.low <= profile.share) and np.all(profile.share <= profile.high)
    assert len(performance_profile([0.2, 0.4], reps=10).taus) == 101


def test_the_exact_permutation_test_gives_the_smallest_p_of_its_sizes():
    # 3 runs against 3: the observed split is 1 of C(6, 3) = 20
    assert permutation_test([1, 1, 1], [0, 0, 0]) == pytest.approx(1 / 20)
    assert permutation_test(np.ones(10), np.zeros(10)) == pytest.approx(1 / math.comb(20, 10))
    assert permutation_test([0, 0, 0], [1, 1, 1]) == 1.0
    # equal groups: every split's difference is 0, at least the observed 0
    assert permutation_test([0.5, 0.5], [0.5, 0.5]) == 1.0


def test_the_permutation_test_falls_back_to_random_splits_when_there_are_too_many():
    rng = np.random.default_rng(0)
    x, y = rng.random(15) + 0.5, rng.random(15)
    assert permutation_test(x, y) < 0.01
    # the observed split counts among the random ones: never p = 0 (it was, for 11 runs far above 11 others)
    assert permutation_test(range(100, 111), range(11)) == pytest.approx(1 / (1 + 200_000))


def test_the_permutation_test_takes_ties_relative_to_the_scores_size():
    # [a+.1, a+.2] against [a+.2, a+.1]: every split's difference is 0 or +-0.1, 5 of 6 at least the observed 0
    for a in (0.0, 1e6):
        assert permutation_test([a + 0.1, a + 0.2], [a + 0.2, a + 0.1]) == pytest.approx(5 / 6), a


@pytest.mark.parametrize(
    "call",
    [
        lambda: mean_with_ci([]),
        lambda: mean_with_ci([[np.nan]]),
        lambda: probability_of_improvement([[1, 2]], [[1, 2, 3]]),
        lambda: permutation_test([], [1.0]),
        lambda: permutation_test([np.nan, 0.5], [0.1, 0.2]),  # gave p = 0.0, read as significant
        lambda: permutation_test([np.inf, 0.5], [0.1, 0.2]),
        lambda: iqm([1.0, 2.0, 3.0, np.nan]),  # the NaN, sorted last, was dropped as an outlier: 2.5
        lambda: iqm_with_ci(np.zeros((3, 0)), reps=10),
    ],
)
def test_bad_scores_are_refused(call):
    with pytest.raises(ValueError):
        call()
