"""SPEC §7 metrics on small hand-made records whose answers are worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import trim_mean

from auvbench import metrics
from auvbench.metrics import EpisodeRecord, MonitorLog


def make_record(**overrides: object) -> EpisodeRecord:
    """Four steps along x (3-4-5 triangle first), one obstacle of radius 1.5 at (4, 3) and one at (10, 0)."""
    positions = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [6.0, 4.0], [6.0, 0.0]])
    obstacles = np.array([[4.0, 3.0], [10.0, 0.0]])
    obstacle_positions = np.repeat(obstacles[None], 5, axis=0)
    distances = np.linalg.norm(positions[:, None, :] - obstacle_positions, axis=2)
    fields = {
        "positions": positions,
        "obstacle_positions": obstacle_positions,
        "obstacle_radii": np.array([1.5, 2.0]),
        "obstacle_distances": distances,
        "detected": np.array([[1, 0], [1, 1], [0, 0], [0, 1]], bool),
        "in_unsafe_zone": np.array([[1, 0], [1, 0], [0, 0], [0, 0]], bool),
        "rewards": np.array([-1.0, -0.5, -0.5, 14.0]),
        "success": True,
        "collision": False,
        "out_of_bounds": False,
        "seed": 7,
    }
    fields.update(overrides)
    return EpisodeRecord(**fields)


def test_episode_metrics_hand_computed() -> None:
    record = make_record()
    got = metrics.episode_metrics(record)
    # distances to (4, 3): 5, sqrt(2), sqrt(2), sqrt(5), sqrt(13) -> sqrt(2); to (10, 0): 10, ..., 4
    assert got["min_distance"] == pytest.approx([math.sqrt(2), 4.0])
    assert got["min_clearance"] == pytest.approx([math.sqrt(2) - 1.5, 2.0])
    assert got["path_length"] == pytest.approx(5.0 + 0.0 + 3.0 + 4.0)
    assert got["episode_length"] == 4
    assert got["episode_return"] == pytest.approx(12.0)
    assert got["reward_per_step"] == pytest.approx(3.0)
    assert got["unsafe_steps"] == 2
    assert got["trigger_rate"] == pytest.approx(3 / 4)
    assert (got["success"], got["collision"], got["out_of_bounds"]) == (True, False, False)
    assert set(got) == {m.__name__ for m in metrics.EPISODE_METRICS}


def test_record_rejects_inconsistent_shapes() -> None:
    with pytest.raises(ValueError, match=r"EpisodeRecord.detected: expected shape \(4, 2\), got \(3, 2\)"):
        make_record(detected=np.zeros((3, 2), bool))


def log(successes: list[int], lengths: list[int] | None = None) -> MonitorLog:
    lengths = lengths or [10] * len(successes)
    return MonitorLog(np.zeros(len(successes)), np.array(lengths), np.array(successes, bool))


def test_steps_to_convergence_immediate() -> None:
    assert metrics.steps_to_convergence(log([1] * 20)) == 0


def test_steps_to_convergence_after_failures() -> None:
    # 5 failures of 7 steps, then 30 successes of 10 steps: converges at the start of episode 5
    assert metrics.steps_to_convergence(log([0] * 5 + [1] * 30, [7] * 5 + [10] * 30)) == 35


def test_steps_to_convergence_needs_the_rate_to_hold() -> None:
    # A first run of 20 successes, then 5 failures drop the rolling rate to 15/20 < 0.8;
    # the second run of 20 successes (from episode 25) is the convergence window.
    successes = [1] * 20 + [0] * 5 + [1] * 20
    assert metrics.steps_to_convergence(log(successes)) == 250


def test_steps_to_convergence_tolerates_rare_failures() -> None:
    # After 20 successes, one failure in every 5 episodes keeps the rolling rate at exactly 0.8.
    successes = [1] * 20 + [0, 1, 1, 1, 1] * 8
    assert metrics.steps_to_convergence(log(successes)) == 0


def test_steps_to_convergence_never() -> None:
    assert metrics.steps_to_convergence(log([1] * 19)) is None
    assert metrics.steps_to_convergence(log([1, 0] * 30)) is None
    # converged, but the final rolling window is at 0.75
    assert metrics.steps_to_convergence(log([1] * 40 + [0] * 5)) is None


def test_read_monitor_csv(tmp_path) -> None:
    path = tmp_path / "monitor.csv"
    path.write_text(
        '#{"t_start": 1.0, "env_id": "auvbench/SingleObstacle-v0"}\n'
        "r,l,t,is_success\n-10.0,100,1.5,False\n12.0,120,3.0,True\n"
    )
    got = metrics.read_monitor_csv(path)
    np.testing.assert_array_equal(got.lengths, [100, 120])
    np.testing.assert_array_equal(got.successes, [False, True])
    np.testing.assert_allclose(got.reward_per_step, [-0.1, 0.1])


def test_read_monitor_csv_names_missing_column(tmp_path) -> None:
    path = tmp_path / "monitor.csv"
    path.write_text('#{"t_start": 1.0}\nr,l,t\n1.0,2,0.1\n')
    with pytest.raises(ValueError, match=r"missing column\(s\) \['is_success'\]"):
        metrics.read_monitor_csv(path)


def test_read_monitor_csv_names_bad_value(tmp_path) -> None:
    path = tmp_path / "monitor.csv"
    path.write_text('#{"t_start": 1.0}\nr,l,t,is_success\n1.0,2,0.1,maybe\n')
    with pytest.raises(ValueError, match="row 1: is_success must be True/False/1/0, got 'maybe'"):
        metrics.read_monitor_csv(path)


@pytest.mark.parametrize(
    ("last_row", "message"),
    [
        ("-2.0,1", r"row 2: a short row .* \(still being written\?\)"),  # was AttributeError on None.strip()
        ("-2.0", r"row 2: a short row"),  # was TypeError from int(None)
        ("x,1,0.1,True", r"row 2: r and l must be numbers, got 'x' and '1'"),
    ],
)
def test_read_monitor_csv_names_a_half_written_row(tmp_path, last_row, message) -> None:
    """``reference_plan status`` reads the logs of running runs, whose last row may be half written."""
    path = tmp_path / "monitor.csv"
    path.write_text('#{"t_start": 1.0}\nr,l,t,is_success\n-1.0,10,0.1,False\n' + last_row)
    with pytest.raises(ValueError, match=message):
        metrics.read_monitor_csv(path)


def test_final_success_and_count() -> None:
    records = [make_record(), make_record(success=False, collision=True)]
    assert metrics.final_success(records) == 0.5
    assert metrics.success_count([1.0, 0.0, 1.0, 0.5]) == 2


def test_mean_min_distance_and_clearance() -> None:
    assert metrics.mean_min_distance([[2.0, 4.0], [4.0, 8.0]]) == [3.0, 6.0]
    assert metrics.mean_min_distance([[2.0], [4.0, 8.0]]) is None
    assert metrics.mean_min_clearance([[1.0, 3.0], [], [2.0]]) == 1.5
    assert metrics.mean_min_clearance([[]]) is None


def test_median_steps_to_convergence_ranks_never_last() -> None:
    assert metrics.median_steps_to_convergence([300, 100, 200]) == 200
    assert metrics.median_steps_to_convergence([300, None, 100]) == 300
    assert metrics.median_steps_to_convergence([None, None, 100]) is None
    assert metrics.median_steps_to_convergence([100, 200]) == 150


def test_iqm_matches_scipy_trim_mean() -> None:
    assert metrics.iqm(np.array([1.0, 2.0, 6.0])) == 3.0  # n < 4: plain mean
    assert metrics.iqm(np.array([0.0, 1.0, 2.0, 100.0])) == 1.5  # drops 0 and 100
    rng = np.random.default_rng(3)
    scores = rng.normal(size=(9, 3))
    assert metrics.iqm(scores) == pytest.approx(trim_mean(scores, 0.25, axis=None))


def test_iqm_ci_of_constant_scores_is_a_point() -> None:
    value, (low, high) = metrics.iqm_with_ci(np.ones(3), reps=200)
    assert (value, low, high) == (1.0, 1.0, 1.0)


def test_iqm_ci_two_point_bootstrap_is_exact() -> None:
    # Two runs scoring 0 and 1: a resample's IQM is 0, 0.5 or 1 with probability 1/4, 1/2, 1/4,
    # so the 2.5% and 97.5% percentiles are 0 and 1; the fixed seed makes it reproducible.
    value, ci = metrics.iqm_with_ci(np.array([0.0, 1.0]), reps=4000)
    assert value == 0.5
    assert ci == (0.0, 1.0)
    assert metrics.iqm_with_ci(np.array([0.0, 1.0]), reps=4000) == (value, ci)


def test_iqm_ci_is_stratified_by_task() -> None:
    # Task 0 always scores 0, task 1 always 1: resampling within each task keeps one of each,
    # so the IQM of every resample is 0.5 and the interval collapses.
    scores = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    assert metrics.iqm_with_ci(scores, reps=500) == (0.5, (0.5, 0.5))


def test_mean_learning_curve_t_band() -> None:
    curve = metrics.mean_learning_curve([np.array([1.0, 2.0, 9.0]), np.array([3.0, 2.0])])
    np.testing.assert_array_equal(curve.episodes, [1, 2])
    np.testing.assert_allclose(curve.mean, [2.0, 2.0])
    # n = 2: s = sqrt(2) at episode 1, t_{0.975, 1} = 12.7062; half width = 12.7062 * sqrt(2)/sqrt(2)
    np.testing.assert_allclose(curve.ci95_low, [2.0 - 12.7062047, 2.0], rtol=1e-6)
    np.testing.assert_allclose(curve.ci95_high, [2.0 + 12.7062047, 2.0], rtol=1e-6)


def test_mean_learning_curve_single_run_has_no_band() -> None:
    curve = metrics.mean_learning_curve([np.array([1.0, 2.0])])
    assert curve.ci95_low is None and curve.ci95_high is None
