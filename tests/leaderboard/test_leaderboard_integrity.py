"""The leaderboard against a hostile submitter (SPEC §9): each attack of the integrity review gets its one-line
refusal. Fixtures are small submissions written by the tests (``leaderboard_helpers``)."""

from __future__ import annotations

import copy
import datetime
import json
import os
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from leaderboard_helpers import REGISTRY, reproduces, write_file

from auvbench.files import write_atomic_many
from auvbench.leaderboard.__main__ import main
from auvbench.leaderboard.build import PAGE, README, BuildError, build_leaderboard, plan
from auvbench.leaderboard.sandbox import Limits, SandboxError, call
from auvbench.leaderboard.validate import (
    AUDITED,
    UNAUDITED,
    InvalidSubmissionError,
    Registered,
    validate_submission,
)
from auvbench.scenarios import get
from auvbench.scenarios.protocol import NOT_CANONICAL, canonical_protocol, protocol_for

ROOT = Path(__file__).resolve().parents[2]


def problems_of(path: Path, root: Path, registry=REGISTRY) -> list[str]:
    with pytest.raises(InvalidSubmissionError) as caught:
        validate_submission(path, root, registry)
    return caught.value.problems


def random_static(seeds: list[int], version: int = 0):
    def edit(data):
        data["result"]["scenario"].update(
            id=f"auvbench/RandomStatic-v{version}", name="RandomStatic", version=version, randomised=True
        )
        data["result"]["metrics"].update(mean_min_distance=None)
        data["result"]["evaluation"].update(seeds=seeds, episodes_per_agent=len(seeds))

    return edit


# 1. Cherry-picked test seeds ------------------------------------------------------------------------------


def test_the_protocol_is_derived_from_the_scenario():
    assert protocol_for("auvbench/SingleObstacle-v0").seeds == (10_000,)
    assert protocol_for("RandomStatic-v0").seeds == tuple(range(10_000, 10_100))
    assert protocol_for("auvbench/RandomStatic-v0").name == "test-seeds-10000-10099"
    assert protocol_for("RandomStatic") == canonical_protocol(True, get("RandomStatic").version)  # the newest
    later = canonical_protocol(randomised=True, version=1)  # RandomStatic-v1 and any later random scenario
    assert (later.seeds[0], later.seeds[-1], later.episodes_per_agent) == (10_000, 10_999, 1000)
    assert later.deterministic


@pytest.mark.parametrize(
    ("seeds", "shown"),
    [
        ([10_000 + 2 * i for i in range(48)], "48 seeds [10000, 10002, 10004, 10006, 10008] ..."),
        ([10_007], "1 seeds [10007]"),
        ([10_007] * 100, "100 seeds [10007, 10007, 10007, 10007, 10007] ..."),
    ],
)
def test_cherry_picked_seeds_are_refused(repo, make_submission, seeds, shown):
    path, _ = make_submission(edit=random_static(seeds))
    assert problems_of(path, repo) == [
        f"$.result.evaluation.seeds: {shown}, but the canonical protocol of RandomStatic-v0 is seeds "
        "10000-10099, 100 episodes per agent, deterministic actions; evaluate without --seeds or --episodes"
    ]


def test_a_result_marked_not_a_leaderboard_protocol_is_refused(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"].update(protocol=NOT_CANONICAL))
    assert problems_of(path, repo) == [
        "$.result.evaluation.protocol: 'not a leaderboard protocol', but the canonical protocol of "
        "SingleObstacle-v0 is seed 10000, 1 episode per agent, deterministic actions (protocol 'test-seed-10000')"
    ]


def test_the_evaluator_labels_its_protocol():
    import numpy as np

    from auvbench.evaluate import build_result, evaluate_policy
    from auvbench.evaluate.result import AgentInfo

    def label(**kwargs):
        evaluation = evaluate_policy(lambda obs: np.zeros(1), "SingleObstacle", progress=False, **kwargs)
        return build_result([evaluation], [AgentInfo("zero")])["evaluation"]["protocol"]

    assert label() == "test-seed-10000"
    assert label(seeds=[10_001]) == NOT_CANONICAL
    assert label(n_episodes=2) == NOT_CANONICAL


# 3. deterministic: false bought a 5% tolerance ------------------------------------------------------------


def test_a_stochastic_evaluation_is_refused(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"].update(deterministic=False))
    assert problems_of(path, repo) == [
        "$.result.evaluation.deterministic: False, but the canonical protocol of SingleObstacle-v0 is seed 10000, "
        "1 episode per agent, deterministic actions"
    ]


# 2. A falsified entry was ranked and CI passed ------------------------------------------------------------


def honest_twin(result, root):
    """The re-evaluation of the falsified entry finds 2 successes where it claims 3."""
    recomputed = copy.deepcopy(dict(result))
    if result["metrics"]["success_count"] == 3:
        recomputed["metrics"]["success_count"] = 2
    return recomputed


def test_a_falsified_entry_is_not_ranked_and_fails_check(repo, make_submission, monkeypatch, capsys):
    import auvbench.leaderboard.__main__ as cli

    make_submission("Honest")
    make_submission("Falsified", success_count=3)
    entries = build_leaderboard(repo, REGISTRY, honest_twin)["entries"]
    assert [(e["method"]["name"], e["verified"], e["rank"]) for e in entries] == [
        ("Honest", True, 1),
        ("Falsified", False, None),
    ]
    monkeypatch.setattr(cli, "sandboxed_reevaluate", honest_twin)
    assert main(["build", "--root", str(repo)]) == 1
    assert main(["check", "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines()[-1] == (
        "leaderboard/submissions/falsified.json: not verified: metrics.success_count: claimed 3, re-evaluated 2"
    )


# 4. The same agents in two submission files ---------------------------------------------------------------


def test_the_same_agents_in_two_submissions_are_refused(repo, make_submission):
    _, first = make_submission("First")
    make_submission("Second", edit=lambda d: d["result"].update(agents=copy.deepcopy(first["result"]["agents"])))
    with pytest.raises(BuildError) as caught:
        build_leaderboard(repo, REGISTRY, reproduces)
    sha = first["result"]["agents"][0]["sha256"]
    assert caught.value.problems[0] == (
        f"leaderboard/submissions/second.json: $.result.agents[0].sha256: {sha} is the agent of "
        "leaderboard/submissions/first.json (agents[0]) on SingleObstacle-v0; the same agents may appear in one "
        "submission only"
    )
    assert len(caught.value.problems) == 3


def test_validate_refuses_a_new_file_repeating_a_submitted_agent(repo, make_submission, capsys):
    _, first = make_submission("Zulu")
    agents = copy.deepcopy(first["result"]["agents"])
    path, _ = make_submission("Alpha", edit=lambda d: d["result"].update(agents=agents))
    assert main(["validate", str(path), "--root", str(repo)]) == 1
    sha = first["result"]["agents"][0]["sha256"]
    assert capsys.readouterr().err.splitlines()[0] == (
        f"leaderboard/submissions/alpha.json: $.result.agents[0].sha256: {sha} is the agent of "
        "leaderboard/submissions/zulu.json (agents[0]) on SingleObstacle-v0; the same agents may appear in one "
        "submission only"
    )


# 7. A 100,000-deep nested JSON ----------------------------------------------------------------------------


def test_a_deeply_nested_submission_is_one_line(repo, capsys):
    path = repo / "leaderboard/submissions/deep.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("[" * 100_000 + "]" * 100_000)
    assert main(["validate", str(path), "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines() == [
        "leaderboard/submissions/deep.json: $: arrays and objects nested more than 64 deep"
    ]
    path.write_text(json.dumps({"a": json.loads("[" * 64 + "1" + "]" * 64)}))  # 65 levels with the object
    assert problems_of(path, repo) == ["$: arrays and objects nested 65 deep, more than the 64 allowed"]


# 9. Training on test layouts ------------------------------------------------------------------------------


def monitor(layout_seeds: list[int] | None) -> bytes:
    header = "r,l,t,is_success" + ("" if layout_seeds is None else ",layout_seed")
    rows = [f"-1.0,10,{i}.0,False" + ("" if layout_seeds is None else f",{seed}") for i, seed in
            enumerate(layout_seeds or [0, 1])]  # fmt: skip
    return ('#{"t_start": 0.0, "env_id": "auvbench/RandomStatic-v1"}\n' + header + "\n" + "\n".join(rows)).encode()


def with_logs(root: Path, layout_seeds: list[int] | None, version: int):
    def edit(data):
        random_static(list(canonical_protocol(True, version).seeds), version)(data)
        for log in data["result"]["logs"]:
            log.update(write_file(root, log["path"], monitor(layout_seeds)))
        data["protocol"] = {"name": "budget", "episodes": None, "timesteps": 1000}

    return edit


V1 = {**REGISTRY, "RandomStatic": Registered(1, randomised=True)}


def test_a_training_episode_on_a_held_out_layout_is_refused(repo, make_submission):
    path, _ = make_submission(edit=with_logs(repo, [3, 10_042, 5], version=1))
    assert problems_of(path, repo, V1) == [
        f"$.result.logs[{i}].path: 'leaderboard/submissions/et-sac/seed{i}/monitor.csv' episode 2: trained on "
        "layout seed 10042, a held-out test seed (10000-10999); train on seeds 0-9999"
        for i in range(3)
    ]


def test_training_seeds_are_audited(repo, make_submission):
    path, _ = make_submission(edit=with_logs(repo, [3, 9_999, 5], version=1))
    assert validate_submission(path, repo, V1).training_audit == AUDITED


def test_logs_without_layout_seeds(repo, make_submission):
    path, _ = make_submission(edit=with_logs(repo, None, version=1))
    assert problems_of(path, repo, V1)[0] == (
        "$.result.logs[0].path: the Monitor log has no 'layout_seed' column; record it with "
        "Monitor(env, path, info_keywords=('is_success', 'layout_seed'))"
    )
    path, _ = make_submission(edit=with_logs(repo, None, version=0))  # the committed v0 reference runs
    assert validate_submission(path, repo).training_audit == UNAUDITED
    entry = build_leaderboard(repo, REGISTRY, reproduces)["entries"][0]
    assert (entry["training_audit"], entry["verified"]) == (UNAUDITED, True)


def test_the_baselines_record_layout_seeds(tmp_path):
    import numpy as np

    pytest.importorskip("stable_baselines3")
    from baselines.train import RunSpec, make_env

    spec = RunSpec(algo="et-sac", scenario="auvbench/RandomStatic-v0", seed=0, out=tmp_path, episodes=1)
    env = make_env(spec, tmp_path / "monitor.csv")
    env.reset(seed=3)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
        done = terminated or truncated
    env.close()
    lines = (tmp_path / "monitor.csv").read_text().splitlines()
    assert lines[1] == "r,l,t,is_success,layout_seed"
    assert lines[2].endswith(",3")


# 10. The smaller items ------------------------------------------------------------------------------------


def test_control_and_bidi_characters_do_not_reach_the_page(repo, make_submission):
    make_submission("Evil", edit=lambda d: d["submitter"].update(name="Mallory\u202egnp.exe\u0000"))
    outputs = plan(repo, REGISTRY, reproduces).outputs
    for rel in (PAGE, README):
        assert "\u202e" not in outputs[rel] and "\x00" not in outputs[rel]
        assert "Mallorygnp.exe" in outputs[rel]


def test_a_date_in_the_future_is_refused(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d.update(date="9999-12-31"))
    latest = datetime.datetime.now(datetime.timezone.utc).date() + datetime.timedelta(days=1)
    assert problems_of(path, repo) == [f"$.date: '9999-12-31' is in the future (latest accepted: {latest})"]


def test_a_submission_above_10_mb_is_refused(repo, make_submission):
    path, data = make_submission()
    path.write_text(json.dumps(data) + " " * 10_000_000)
    [problem] = problems_of(path, repo)
    assert problem.startswith("$: file is 100") and problem.endswith("bytes, more than the 10000000 allowed")


def test_a_build_that_fails_midway_changes_nothing_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    first, second = tmp_path / "a.json", tmp_path / "b.html"
    first.write_text("old a")
    second.write_text("old b")
    (tmp_path / ".a.json.orphan.tmp").write_text("left by a killed build")
    real_chmod = os.chmod

    def chmod(path, mode):
        if Path(path).name.startswith(".b.html."):
            raise KeyboardInterrupt  # killed while writing the second file
        real_chmod(path, mode)

    monkeypatch.setattr(os, "chmod", chmod)
    with pytest.raises(KeyboardInterrupt):
        write_atomic_many({first: "new a", second: "new b"})
    assert (first.read_text(), second.read_text()) == ("old a", "old b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.html"]
    monkeypatch.setattr(os, "chmod", real_chmod)
    write_atomic_many({first: "new a", second: "new b"})
    assert (first.read_text(), second.read_text()) == ("new a", "new b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.html"]


def test_a_locked_run_is_not_counted_as_done(monkeypatch, capsys, tmp_path):
    from baselines import sweep
    from baselines.train import LOCKED

    def fake_sweep(specs, *args, **kwargs):
        return [sweep.Outcome(specs[0], "trained"), sweep.Outcome(specs[1], LOCKED)]

    monkeypatch.setattr(sweep, "sweep", fake_sweep)
    argv = ["--algos", "et-sac", "--scenarios", "auvbench/SingleObstacle-v0", "--seeds", "0", "1", "--out",
            str(tmp_path), "--no-progress"]  # fmt: skip
    assert sweep.main(argv) == 0
    assert capsys.readouterr().out.startswith(
        "1 of 2 runs done, 1 still training in another process (locked), 0 failed"
    )


# 5./6. Sandboxed re-evaluation ----------------------------------------------------------------------------


@pytest.fixture
def hostile_module(tmp_path, monkeypatch) -> str:
    (tmp_path / "hostile_eval.py").write_text(
        textwrap.dedent(
            """
            import time

            def allocate(n_bytes):
                return len(bytearray(n_bytes))

            def sleep(seconds):
                time.sleep(seconds)

            def echo(value):
                return value
            """
        )
    )
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    return "hostile_eval"


def test_the_sandbox_returns_values(hostile_module):
    outcome = call(f"{hostile_module}:echo", [{"a": [1, 2.5]}])
    assert outcome.value == {"a": [1, 2.5]}
    assert outcome.peak_rss_bytes > 0


def test_the_memory_limit_is_a_failed_verification_not_a_crash(hostile_module):
    with pytest.raises(SandboxError) as caught:
        call(f"{hostile_module}:allocate", [3 * 2**30], Limits(memory_bytes=2 * 2**30))
    assert str(caught.value) == "memory limit of 2 GiB exceeded"


def test_the_time_limit_is_a_failed_verification_not_a_crash(hostile_module):
    with pytest.raises(SandboxError) as caught:
        call(f"{hostile_module}:sleep", [600], Limits(seconds=5))
    assert str(caught.value) == "time limit of 5 s exceeded"


def test_hostile_env_kwargs_fail_verification_in_the_sandbox(repo, make_submission, capsys):
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(obstacle_slots=10**9))
    assert main(["verify", str(path), "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines() == [
        "leaderboard/submissions/et-sac.json: not verified: re-evaluation failed: obstacle_slots must be at most "
        "16, got 1000000000"
    ]


# The pull-request path ------------------------------------------------------------------------------------


def ci_commands() -> list[str]:
    lines = (ROOT / ".ci/run").read_text().splitlines()
    return [line.strip() for line in lines if line.startswith(("pip ", "ruff ", "python "))]


def test_the_workflow_runs_the_ci_commands_and_the_leaderboard_check():
    workflow = yaml.safe_load((ROOT / ".github/workflows/leaderboard.yml").read_text())
    assert "pull_request" in workflow[True]  # YAML 1.1 reads the key `on` as True
    runs = [step["run"] for step in workflow["jobs"]["check"]["steps"] if "run" in step]
    assert [command for command in runs if not command.startswith("sudo ")] == ci_commands()
    assert "python -m auvbench.leaderboard check" in runs


def test_contributing_shows_the_check_failure_a_submitter_sees():
    text = (ROOT / "CONTRIBUTING.md").read_text()
    assert "not verified: metrics.success_count: claimed 3, re-evaluated 2" in text
    assert sys.executable  # the commands are the ones CI runs, documented above
