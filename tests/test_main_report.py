"""The main-track report (baselines/main_report.py): read from run files, verdicts computed, figures drawn."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from baselines import main_report
from baselines.heldout import write_curve
from baselines.reference_plan import DEFAULT_OUT, plan

STATIC = "auvbench/RandomStatic-v3"


def write_run(root: Path, method: str, scenario: str, seed: int, success: float, curve: list[float]) -> None:
    planned = next(
        r for r in plan() if r.stage == "main" and r.method == method and r.scenario == scenario and r.seed == seed
    )
    folder = root / planned.run_dir(DEFAULT_OUT)
    folder.mkdir(parents=True)
    successes = round(success * 1000)
    episodes = [  # the evaluator's per-episode records: the successes first, the others left the arena
        {"seed": 10000 + k, "success": k < successes, "collision": False, "out_of_bounds": k >= successes}
        for k in range(1000)
    ]
    result = {
        "scenario": {"id": scenario},
        "per_agent": [{"final_success": success, "episodes": episodes}],
        "evaluation": {"seeds": list(range(10000, 11000))},
        "metrics": {"median_steps_to_convergence": None},
    }
    (folder / "result.json").write_text(json.dumps(result))
    (folder / "training.json").write_text(json.dumps({"timesteps": 150_000, "wall_time_s": 3600.0}))
    rows = [
        {
            "timesteps": 10_000 * (k + 1),
            "episodes": 10 * k,
            "success": s,
            "collision": 1 - s,
            "out_of_bounds": 0.0,
            "detected": 1.0,
        }
        for k, s in enumerate(curve)
    ]
    write_curve(folder / "heldout.csv", rows)


@pytest.fixture(scope="module")
def repo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("repo")
    (root / ".git").mkdir()
    for seed in range(10):
        write_run(root, "et-sac-ere", STATIC, seed, 0.8 + 0.02 * seed, [0.1, 0.6, 0.85])
        write_run(root, "et-sac-ere-blind", STATIC, seed, 0.02, [0.0, 0.01, 0.02])
        if seed < 3:
            write_run(root, "et-sac", STATIC, seed, 0.75 + 0.1 * seed, [0.2, 0.4, 0.7])
    # an incomplete run: a folder without result.json is not read
    (root / next(r for r in plan() if r.stage == "main" and r.method == "et-ppo").run_dir(DEFAULT_OUT)).mkdir(
        parents=True
    )
    return root


def test_only_complete_runs_are_read(repo):
    runs = main_report.load_runs(repo)
    assert len(runs) == 23
    assert {r.method for r in runs} == {"et-sac-ere", "et-sac-ere-blind", "et-sac"}
    assert all(r.test_episodes == 1000 for r in runs)


def test_sensing_matters_is_significant_with_ten_runs_against_ten(repo):
    runs = main_report.load_runs(repo)
    sentence = main_report.ordering(runs, "et-sac-ere", "et-sac-ere-blind", STATIC)
    assert "P(improvement) 1.00 [1.00, 1.00]" in sentence
    assert "p = 0.0000" in sentence and ": significant at 0.05" in sentence


def test_an_ordering_of_three_runs_against_ten_overlapping_ones_is_not_significant(repo):
    runs = main_report.load_runs(repo)
    # ET-SAC 0.75, 0.85, 0.95 against ET-SAC-ERE 0.80-0.98
    sentence = main_report.ordering(runs, "et-sac", "et-sac-ere", STATIC)
    assert "not significant" in sentence


def test_the_table_gives_steps_to_threshold_from_the_held_out_curve(repo):
    table = "\n".join(main_report.method_table(main_report.load_runs(repo), STATIC))
    assert "| ET-SAC-ERE | 10 | 0.89 [" in table
    assert "| 20k (10 of 10) | 30k (10 of 10) | never (0 of 10) |" in table  # thresholds 0.5, 0.8; convergence
    assert "| ET-SAC-ERE (blind) | 10 | 0.02 [0.02, 0.02] |" in table
    assert "| ET-PPO | 0 | — |" in table


def test_the_curve_table_gives_the_mean_held_out_success_at_fixed_steps(repo):
    table = main_report.curve_table(main_report.load_runs(repo), STATIC)
    assert table[0] == "| method | runs | 30k | 60k | 90k | 120k | 150k |"
    # the test runs' curves stop at 30k: later columns have no evaluation
    assert "| ET-SAC-ERE | 10 | 0.85 | — | — | — | — |" in table
    assert "| ET-SAC-ERE (blind) | 10 | 0.02 | — | — | — | — |" in table


def test_the_endings_table_gives_the_mean_share_of_each_ending_over_runs(repo):
    table = main_report.endings_table(main_report.load_runs(repo), STATIC)
    assert table[0] == (
        "| method | runs | success | wall 1 | plug 1 | wall 2 | plug 2 | wall 3 | out of bounds | time-out |"
    )
    assert "| ET-SAC-ERE (blind) | 10 | 0.02 | 0.00 | 0.00 | 0.00 | 0.00 | 0.00 | 0.98 | 0.00 |" in table
    assert "| ET-SAC | 3 | 0.85 | 0.00 | 0.00 | 0.00 | 0.00 | 0.00 | 0.15 | 0.00 |" in table
    assert not any(row.startswith("| ET-PPO") for row in table)  # no complete run
    rates = main_report.pass_rate_table(main_report.load_runs(repo), STATIC)
    assert rates[0] == "| method | wall 1 | plug 1 | wall 2 | plug 2 | wall 3 |"
    assert "| ET-SAC-ERE (blind) | 1.00 | 1.00 | 1.00 | 1.00 | 1.00 |" in rates  # no collision: every one passed


def test_the_report_and_its_figures_are_written(repo):
    path = main_report.write_report(repo)
    text = path.read_text()
    assert "23 of 100 planned main-track runs are complete" in text
    assert "**RandomStatic-v3, does sensing matter?** ET-SAC-ERE 0.89 against ET-SAC-ERE (blind) 0.02" in text
    assert (
        "**RandomStatic-v3, which method is best?** Highest mean: ET-SAC-ERE (0.89 over 10 runs). "
        "ET-SAC-ERE 0.89 against ET-SAC 0.85"
        in text
    )
    assert "**RandomDynamic-v3, does sensing matter?** ET-SAC-ERE against ET-SAC-ERE (blind): not enough" in text
    figures = repo / "docs/figures/reproduction/RandomStatic-v3"
    assert (figures / "test_success_curves.png").stat().st_size > 0
    assert (figures / "performance_profiles.png").stat().st_size > 0
    assert "](figures/reproduction/RandomStatic-v3/test_success_curves.png)" in text
    assert not (repo / "docs/figures/reproduction/RandomDynamic-v3").exists()


def test_the_status_says_when_every_planned_run_is_complete():
    assert main_report.status_line(86, 100, 35.44) == (
        "86 of 100 planned main-track runs are complete (35.4 CPU hours of training so far)."
    )
    assert main_report.status_line(100, 100, 41.06) == (
        "All 100 planned main-track runs are complete (41.1 CPU hours of training)."
    )
