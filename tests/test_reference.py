"""The reference runs' plan, submissions and report (baselines/reference_plan.py, reference.py, report.py).

Two real, tiny ET-PPO runs (2 episodes, the 16x16 test config) in a repository made in tmp_path go
through the evaluator, a submission that validates and verifies, and the generated report.
"""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path

import pytest
import torch

from baselines import reference, report
from baselines.reference_plan import DEFAULT_OUT, PlannedRun, plan, sweep_commands
from baselines.sweep import build_parser, specs_from_args
from baselines.train import RunSpec, run

torch.set_num_threads(1)
TEST_CONFIGS = Path(__file__).parent / "baselines" / "configs"
SCENARIO = "auvbench/SingleObstacle-v0"


@pytest.fixture(scope="module")
def repo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A repository root with two complete ET-PPO runs (seeds 0, 1) and an interrupted one (seed 2)."""
    root = tmp_path_factory.mktemp("repo")
    for seed in (0, 1):
        spec = RunSpec("et-ppo", SCENARIO, seed, out=root / DEFAULT_OUT, episodes=2, config_dir=TEST_CONFIGS)
        run(spec)
    partial = root / PlannedRun("paper", "et-ppo", SCENARIO, 2).run_dir(DEFAULT_OUT)
    partial.mkdir(parents=True)
    shutil.copy(root / PlannedRun("paper", "et-ppo", SCENARIO, 0).run_dir(DEFAULT_OUT) / "monitor.csv", partial)
    return root


def test_plan_puts_seed_0_of_every_paper_pair_first_then_ablation_then_random_then_main():
    runs = plan()
    assert len(runs) == 36 + 18 + 24 + 100 and len(set(runs)) == len(runs)
    assert {(r.stage, r.seed) for r in runs[:12]} == {("paper", 0)}
    assert len({(r.algo, r.scenario) for r in runs[:12]}) == 12
    order = ["paper", "ablation", "random", "main"]
    assert [r.stage for r in runs] == sorted((r.stage for r in runs), key=order.index)
    assert {r.env_kwargs.get("reward") for r in runs if r.tag == "plain"} == {"plain"}
    assert {r.env_kwargs.get("observation") for r in runs if r.tag == "oracle"} == {"oracle"}


def test_the_main_stage_is_ten_seeds_of_five_methods_on_two_main_track_scenarios_at_one_step_budget():
    main = [r for r in plan() if r.stage == "main"]
    assert {r.scenario for r in main} == {"auvbench/RandomStatic-v3", "auvbench/RandomDynamic-v3"}
    assert {r.method for r in main} == {"et-ppo", "et-sac", "et-sac-per", "et-sac-ere", "et-sac-ere-blind"}
    assert {r.seed for r in main} == set(range(10))
    assert {(r.episodes, r.timesteps, r.heldout_every) for r in main} == {(None, 150_000, 10_000)}
    assert {r.seed for r in main[:10]} == {0}  # seed 0 of every pair first
    assert next(r.env_kwargs for r in main if r.tag == "blind") == {"observation": "blind"}


def test_sweep_commands_train_exactly_the_planned_runs():
    """The documented ``python -m baselines.sweep`` calls (shell-quoted JSON values) give the same runs."""
    import shlex

    specs = []
    for line in sweep_commands():
        args = build_parser().parse_args(shlex.split(line)[3:])
        specs += specs_from_args(args)
    got = {
        (s.algo, s.scenario, s.seed, s.tag, json.dumps(s.env_kwargs), s.episodes, s.timesteps, s.heldout_every)
        for s in specs
    }
    want = {
        (r.algo, r.scenario, r.seed, r.tag, json.dumps(r.env_kwargs), r.episodes, r.timesteps, r.heldout_every)
        for r in plan()
    }
    assert got == want


def test_collect_keeps_only_complete_runs(repo):
    entries = reference.collect(repo)
    assert [(e.scenario, e.method, e.seeds, e.episodes) for e in entries] == [(SCENARIO, "et-ppo", (0, 1), 2)]
    assert reference.collect(repo, min_seeds=3) == []


def test_submissions_validate_verify_and_rerun_is_a_no_op(repo, capsys):
    assert reference.main(["submissions", "--root", str(repo), "--no-build"]) == 0
    out = capsys.readouterr().out
    assert "evaluated" in out and "written" in out
    entry = reference.collect(repo)[0]
    result = json.loads((repo / entry.result_path).read_text())
    assert [a["path"] for a in result["agents"]] == [f"{d.as_posix()}/agent.zip" for d in entry.run_dirs]
    assert result["metrics"]["n_runs"] == 2
    submission = json.loads((repo / entry.submission_path).read_text())
    assert submission["method"]["name"] == "ET-PPO" and submission["seeds"] == [0, 1]
    assert submission["protocol"] == {"name": "budget", "episodes": 2, "timesteps": None}
    assert "seeds 2 not complete yet" in submission["method"]["description"]
    assert {f["kind"] for f in submission["figures"]} == {"trajectory", "distance", "learning_curve", "convergence"}
    before = (repo / entry.submission_path).read_bytes()
    assert reference.main(["submissions", "--root", str(repo), "--no-build", "--no-verify"]) == 0
    assert "up to date" in capsys.readouterr().out
    assert (repo / entry.submission_path).read_bytes() == before


def test_submissions_verify_what_changed_and_leave_the_rest_to_build(repo, tmp_path, monkeypatch):
    """``build`` re-evaluates every entry, so only a new or changed submission is verified before it."""
    root = tmp_path / "copy"
    shutil.copytree(repo, root)
    calls: list[tuple[str, ...]] = []
    monkeypatch.setattr(reference, "leaderboard_cli", lambda _root, *args: calls.append(args) or 0)
    entry = reference.collect(root)[0]
    (root / entry.submission_path).unlink(missing_ok=True)
    assert reference.main(["submissions", "--root", str(root)]) == 0
    file = entry.submission_path.as_posix()
    assert calls == [("validate", file), ("verify", file), ("build",)]
    calls.clear()
    assert reference.main(["submissions", "--root", str(root)]) == 0  # unchanged: build alone re-evaluates
    assert calls == [("validate", file), ("build",)]
    calls.clear()
    assert reference.main(["submissions", "--root", str(root), "--no-build"]) == 0  # no build: verify them all
    assert calls == [("validate", file), ("verify", file)]


def test_an_edited_agent_is_re_evaluated(repo, tmp_path):
    root = tmp_path / "copy"
    shutil.copytree(repo, root)
    entry = reference.collect(root)[0]
    if not (root / entry.result_path).is_file():
        reference.evaluate_entry(entry, root)
    assert reference.is_up_to_date(entry, root)
    shutil.copy(root / entry.run_dirs[1] / "agent.zip", root / entry.run_dirs[0] / "agent.zip")
    assert not reference.is_up_to_date(entry, root)


def test_compare_successes_verdicts():
    assert reference_verdicts() == [
        "matches",
        "fewer than the paper",
        "more than the paper",
        "already fewer than the paper",
        "already more than the paper",
        "consistent so far (2 of 3 runs)",
    ]


def reference_verdicts() -> list[str]:
    cases = [(3, 3, 3), (2, 3, 3), (2, 3, 1), (0, 1, 3), (2, 2, 1), (1, 2, 2)]
    return [report.compare_successes(ours, runs, paper) for ours, runs, paper in cases]


def fake_results(result: dict) -> dict:
    """Four methods and the two ablations on SingleObstacle from one real result, with edited success counts."""
    counts = {"et-ppo": 0, "et-sac": 1, "et-sac-per": 1, "et-sac-ere": 2, "et-sac-ere-plain": 1, "et-sac-ere-oracle": 2}
    results = {}
    for method, count in counts.items():
        copied = copy.deepcopy(result)
        copied["metrics"]["success_count"] = count
        copied["metrics"]["mean_min_distance"] = [3.0 + count]
        results[method] = copied
    return {SCENARIO: results}


def test_findings_are_computed_from_the_numbers(repo):
    entry = reference.collect(repo)[0]
    reference.evaluate_entry(entry, repo)
    results = fake_results(json.loads((repo / entry.result_path).read_text()))
    lines = report.findings(results)
    assert any("ET-SAC-ERE 2/2 vs 3/3: consistent so far (2 of 3 runs)" in line for line in lines)
    assert any("ET-PPO 0/2 vs 1/3: consistent so far (2 of 3 runs)" in line for line in lines)
    assert any("ET-SAC-ERE is the best method reproduces: ET-SAC-ERE has the highest" in line for line in lines)
    assert any("is the same as the paper's" in line for line in lines)
    assert "MultiObstacle-v0 (Table 2): no complete run yet, nothing to compare." in lines
    ablation = report.ablation_findings(results)
    assert any("plain reward) succeeds in 1/2 runs, a success rate lower than" in line for line in ablation)
    assert any("oracle observation) succeeds in 2/2 runs, a success rate equal to" in line for line in ablation)


def test_report_from_real_runs(repo):
    reference.main(["results", "--root", str(repo)])
    path = report.write_report(repo)
    text = path.read_text()
    assert "| ET-PPO | 2 (2 episodes) | " in text and "| 1 of 3 |" in text and "| 2.1888 |" in text
    assert "2 of 178 planned runs are complete." in text
    assert "- SingleObstacle-v0/et-ppo: seed 2" in text and "run_reference.sh" in text
    assert "CPU hours" in text and "| ET-PPO | 2 |" in text
    for link in [line for line in text.splitlines() if line.startswith("![")]:
        assert (path.parent / link.split("](")[1].rstrip(")")).is_file()
    assert (repo / "docs/figures/reproduction/SingleObstacle-v0/learning_curves.png").is_file()
    assert "(../leaderboard/reference/figures/SingleObstacle-v0/et-ppo/trajectories.png)" in text
    assert report.write_report(repo).read_text() == text


def test_distances_are_compared_per_obstacle_with_the_papers_table():
    paper = report.PAPER["auvbench/MultiObstacle-v0"]
    found = {
        "et-sac": {"metrics": {"mean_min_distance": [6.0, 7.0, 8.0]}},
        "et-sac-ere": {"metrics": {"mean_min_distance": [4.0, 5.0, 6.0]}},
    }
    lines = report.distance_findings("MultiObstacle-v0", paper, found)
    assert lines == [
        "MultiObstacle-v0: ordering by the closest obstacle's mean minimum distance, ours ET-SAC-ERE < ET-SAC, "
        "is the same as the paper's (ET-SAC-ERE < ET-SAC).",
        "MultiObstacle-v0: mean minimum distance per obstacle, ours vs the paper's: "
        "ET-SAC 6.00 / 7.00 / 8.00 vs 5.11 / 6.67 / 25.04 m (larger for 2 of 3 obstacles); "
        "ET-SAC-ERE 4.00 / 5.00 / 6.00 vs 5.02 / 4.20 / 6.00 m (larger for 2 of 3 obstacles).",
    ]


def test_the_readme_block_between_the_markers_is_replaced_and_nothing_else():
    text = f"intro\n{report.HEADLINE_START}\nold table\n{report.HEADLINE_END}\nrest\n"
    replaced = report.replace_between_markers(text, "new | table")
    assert replaced == f"intro\n{report.HEADLINE_START}\nnew | table\n{report.HEADLINE_END}\nrest\n"


def test_random_scenarios_are_compared_with_the_scripted_controller_on_the_same_seeds():
    seeds = [10_000, 10_001]
    result = {"evaluation": {"seeds": seeds}, "metrics": {"n_runs": 2}, "per_agent": [{"final_success": 0.5}] * 2}
    lines = report.random_findings({"auvbench/RandomStatic-v0": {"et-sac": result}})
    expected = report.controller_success_rate("auvbench/RandomStatic-v0", seeds)
    assert lines == [
        "RandomStatic-v0 (not in the paper): mean success rate over runs on the 2 held-out test seeds, ET-SAC 0.50 "
        "(2 runs). Best: ET-SAC. The privileged scripted controller (auvbench.controllers.AvoidanceController, "
        f"which reads the true world) reaches {expected:.2f} on the same seeds."
    ]
    assert expected == 1.0  # the controller solves both layouts (tests/test_env.py: >= 90 of the first 100)


def test_the_convergence_claim_of_figure_7_is_checked_from_the_medians():
    def claim(ere, sac):
        found = {m: {"metrics": {"median_steps_to_convergence": v}} for m, v in (("et-sac-ere", ere), ("et-sac", sac))}
        return report.convergence_findings("S", found)[0]

    assert "reproduces: ET-SAC-ERE's median is 10,000 steps earlier" in claim(2e4, 3e4)
    assert "does not reproduce: ET-SAC-ERE's median is 5,000 steps later" in claim(3e4, 2.5e4)
    assert "cannot be checked" in claim(None, 3e4)


def test_a_main_track_blind_twin_is_submitted_with_its_step_budget_and_reproduce_command(tmp_path, capsys):
    """The main stage's runs have an env-step budget (config.yml ``timesteps``) and the blind twin goes on the
    leaderboard beside the four methods (the paper-track ablations do not)."""
    scenario = "auvbench/RandomStatic-v3"
    spec = RunSpec(
        "et-sac-ere", scenario, 0, out=tmp_path / DEFAULT_OUT, episodes=None, timesteps=300,
        env_kwargs={"observation": "blind"}, tag="blind", config_dir=TEST_CONFIGS, heldout_every=200,
        heldout_seeds=5,
    )  # fmt: skip
    run(spec)
    [entry] = reference.collect(tmp_path)
    assert (entry.method, entry.episodes, entry.timesteps, entry.heldout_every) == (
        "et-sac-ere-blind", None, 300, 10_000
    )  # heldout_every is the plan's, the budget the run's own
    assert entry.is_submitted and entry.env_kwargs == {"observation": "blind"}
    assert reference.main(["submissions", "--root", str(tmp_path), "--no-build", "--no-verify"]) == 0
    submission = json.loads((tmp_path / entry.submission_path).read_text())
    assert submission["method"]["name"] == "ET-SAC-ERE (blind)"
    assert submission["protocol"] == {"name": "budget", "episodes": None, "timesteps": 300}
    description = submission["method"]["description"]
    assert "300 env steps per run, seeds 0 (1 2 3 4 5 6 7 8 9 not complete yet)" in description
    assert "--timesteps 300 --heldout-every 10000 --tag blind --env-kwarg 'observation=\"blind\"'" in description
    assert len(description) <= 500
    assert reference.Entry(scenario, "et-sac-ere-plain", "et-sac-ere", {}, (0,), (0,), ()).is_submitted is False
