"""``python -m auvbench.evaluate`` end to end: a tiny agent trained here is scored through the CLI (SPEC §7)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import jsonschema
import pytest
from conftest import SCENARIO, train_agent
from zips import payload, rewrite_zip

from auvbench.evaluate.__main__ import build_parser, main, parse_env_kwarg, parse_seeds
from auvbench.evaluate.result import load_schema

REPO = Path(__file__).resolve().parents[2]


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "auvbench.evaluate", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"},
    )


@pytest.mark.slow
def test_tiny_trained_agents_evaluate_end_to_end(tmp_path) -> None:
    from stable_baselines3.common.monitor import Monitor

    for seed in (0, 1):
        run = tmp_path / "runs" / f"seed{seed}"
        run.mkdir(parents=True)
        env = Monitor(gym.make(SCENARIO), str(run / "monitor.csv"), info_keywords=("is_success",))
        train_agent("sac", {"net_arch": [64, 64]}, run / "agent.zip", steps=300, env=env)
        env.close()
    done = run_cli(
        "runs/seed0/agent.zip",
        "runs/seed1/agent.zip",
        "--scenario",
        SCENARIO,
        "--logs",
        "runs/seed*/monitor.csv",
        "--out",
        "entry.json",
        "--plots",
        "figures",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "episode" in done.stderr  # the progress bar
    result = json.loads((tmp_path / "entry.json").read_text())
    jsonschema.validate(result, load_schema())
    assert [a["algo"] for a in result["agents"]] == ["sac", "sac"]
    assert [log["path"] for log in result["logs"]] == ["runs/seed0/monitor.csv", "runs/seed1/monitor.csv"]
    assert sum(log["total_steps"] for log in result["logs"]) <= 600
    assert result["metrics"]["n_runs"] == 2 and result["metrics"]["learning_curve"] is not None
    assert result["scenario"]["id"] == SCENARIO
    figures = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert figures == ["distances.png", "learning_curve.png", "steps_to_convergence.png", "trajectories.png"]


def test_a_random_scenario_gets_its_test_seed_trajectories(agent_zips, tmp_path) -> None:
    agent = str(agent_zips["sac_64x64"])
    done = run_cli(agent, "--scenario", "auvbench/RandomStatic-v0", "--episodes", "3", "--out", "r.json",
                   "--plots", "figures", "--no-progress", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["test_seed_trajectories.png"]


def test_malicious_zip_fails_with_one_line_and_runs_nothing(agent_zips, tmp_path, capsys) -> None:
    target = tmp_path / "pwned"
    evil = rewrite_zip(agent_zips["ppo_default"], tmp_path / "evil.zip", members={"policy.pth": payload(target)})
    assert main([str(evil), "--scenario", SCENARIO]) == 1
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    # a bare pickle is not even torch's zip format: refused before torch.load sees it
    assert len(lines) == 1 and "member 'policy.pth': refused: not torch's zip format" in lines[0]
    assert not target.exists()
    assert captured.out == ""


def test_failures_exit_1_with_one_line(agent_zips, tmp_path, capsys) -> None:
    cases = [
        ([str(tmp_path / "missing.zip"), "--scenario", SCENARIO], "missing.zip"),
        ([str(agent_zips["sac_64x64"]), "--scenario", "auvbench/Nowhere-v0"], "unknown scenario 'auvbench/Nowhere-v0'"),
        ([str(agent_zips["sac_64x64"]), "--scenario", SCENARIO, "--logs", "none*.csv"], "'none*.csv' matches no file"),
        ([str(agent_zips["sac_64x64"]), "--scenario", SCENARIO, "--algo", "ppo"], "--algo ppo but the zip holds a SAC"),
        ([str(agent_zips["sac_64x64"]), "--scenario", SCENARIO, "--env-kwarg", "obstacle_slots=2"], "shape (6,)"),
    ]
    for argv, message in cases:
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("auvbench.evaluate: error: ") and message in err, err


def test_stdout_result_and_seeds(agent_zips, capsys) -> None:
    argv = [str(agent_zips["ppo_default"]), "--scenario", SCENARIO, "--seeds", "10005,10007:10009", "--no-progress",
            "--json"]  # fmt: skip
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["evaluation"]["seeds"] == [10005, 10007, 10008]
    assert result["agents"][0]["algo"] == "ppo"


def test_help_documents_every_flag(capsys) -> None:
    parser = build_parser()
    for action in parser._actions:
        assert action.help, f"{action.option_strings or action.dest} has no help"
    with pytest.raises(SystemExit) as exit_info:
        parser.parse_args(["--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    for flag in (
        "--scenario",
        "--logs",
        "--out",
        "--plots",
        "--algo",
        "--episodes",
        "--seeds",
        "--trust",
        "--env-kwarg",
        "--json",
    ):
        assert flag in text


def test_argument_parsers() -> None:
    assert parse_seeds("3:6,9") == [3, 4, 5, 9]
    assert parse_env_kwarg("observation=oracle") == ("observation", "oracle")
    assert parse_env_kwarg("current=[0.2, 1.5]") == ("current", [0.2, 1.5])
    assert parse_env_kwarg("obstacle_slots=3") == ("obstacle_slots", 3)
    with pytest.raises(Exception, match="expected key=value"):
        parse_env_kwarg("oracle")
    with pytest.raises(Exception, match="neither an int nor a start:stop range"):
        parse_seeds("a:b")


def test_docs_list_every_flag() -> None:
    docs = (REPO / "docs" / "evaluation.md").read_text()
    for action in build_parser()._actions:
        for flag in action.option_strings:
            if flag not in ("-h", "--help"):
                assert f"`{flag}" in docs, f"{flag} is not documented in docs/evaluation.md"


def test_docstring_examples_run() -> None:
    import doctest

    import auvbench.evaluate.rollout

    assert doctest.testmod(auvbench.evaluate.rollout).failed == 0


def test_bad_episode_count_is_an_argument_error(capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["agent.zip", "--scenario", SCENARIO, "--episodes", "0"])
    assert exit_info.value.code == 2
    assert "--episodes: must be >= 1, got 0" in capsys.readouterr().err


def test_import_is_light() -> None:
    """Importing the evaluation package loads neither torch nor matplotlib (they load when needed)."""
    code = "import sys, auvbench.evaluate; print(sorted({'torch', 'matplotlib', 'tqdm'} & set(sys.modules)))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert done.stdout.strip() == "[]", done.stderr


@pytest.mark.parametrize("scenario", ["auvbench/RandomDynamic-v0", "auvbench/MultiObstacle-v0"])
def test_the_leaderboards_re_evaluation_reproduces_the_evaluator_exactly(agent_zips, scenario, monkeypatch) -> None:
    """verify re-runs the evaluator's own code path (batched on random scenarios): every number agrees."""
    from auvbench.evaluate import evaluate_agent_files
    from auvbench.evaluate.result import dumps_result
    from auvbench.leaderboard.verify import EXACT, compare, reevaluate

    agent = agent_zips["sac_64x64"]
    monkeypatch.chdir(agent.parent)
    # the canonical protocol (100 test seeds on a random v0 scenario), the only one reevaluate runs
    claimed = json.loads(dumps_result(evaluate_agent_files([agent.name], scenario, progress=False, log_paths=())))
    recomputed = reevaluate(claimed, agent.parent)
    for block in ("metrics", "per_agent"):
        assert compare(claimed[block], recomputed[block], EXACT, block) == []


def test_the_re_evaluation_holds_one_agents_episodes_at_a_time(agent_zips, monkeypatch) -> None:
    """A main-track entry lists ten runs; the sandbox's memory limit holds only if the re-evaluation keeps each
    agent's episode records only while that agent is scored (three runs of 1,000 episodes peaked above 2 GiB
    when all were kept). Every number still agrees with the evaluator's."""
    import gc
    import weakref

    from auvbench.evaluate import agents as agents_module
    from auvbench.evaluate import evaluate_agent_files
    from auvbench.evaluate.result import dumps_result
    from auvbench.leaderboard.verify import EXACT, compare, reevaluate

    agent = agent_zips["sac_64x64"]
    monkeypatch.chdir(agent.parent)
    scenario = "auvbench/RandomDynamic-v0"
    claimed = json.loads(dumps_result(evaluate_agent_files([agent.name] * 3, scenario, progress=False)))
    original, alive = agents_module.evaluate_agent, []

    def evaluate_one(*args, **kwargs):
        gc.collect()
        alive.append(sum(ref() is not None for ref in refs))
        evaluation = original(*args, **kwargs)
        refs.append(weakref.ref(evaluation))
        return evaluation

    refs: list = []
    monkeypatch.setattr(agents_module, "evaluate_agent", evaluate_one)
    recomputed = reevaluate(claimed, agent.parent)
    assert alive == [0, 0, 0]
    for block in ("metrics", "per_agent"):
        assert compare(claimed[block], recomputed[block], EXACT, block) == []
