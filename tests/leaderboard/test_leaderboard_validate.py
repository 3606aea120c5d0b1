"""``validate``: every failure is one line naming the JSON path and the value (SPEC §9)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from leaderboard_helpers import REGISTRY, save, write_file

from auvbench.leaderboard.__main__ import main
from auvbench.leaderboard.validate import (
    MAX_RESULT_BYTES,
    InvalidSubmissionError,
    Registered,
    registered_scenarios,
    resolve_inside,
    validate_submission,
)


def problems_of(path: Path, root: Path, registry=REGISTRY) -> list[str]:
    with pytest.raises(InvalidSubmissionError) as caught:
        validate_submission(path, root, registry)
    return caught.value.problems


def test_valid_submission_passes(repo, make_submission):
    path, data = make_submission()
    valid = validate_submission(path, repo, REGISTRY)
    assert valid.rel_path == "leaderboard/submissions/et-sac.json"
    assert valid.scenario_name == "SingleObstacle"
    assert not valid.retired
    assert valid.result == data["result"]


def test_registry_comes_from_the_scenarios_package():
    versions = registered_scenarios()
    assert versions["SingleObstacle"] == Registered(0, randomised=False, versions=(0,))
    assert versions["RandomStatic"] == Registered(3, randomised=True, versions=(0, 1, 2, 3))  # v0-v2 stay registered
    assert versions["RandomStatic"].live_versions == (0, 1, 2, 3)
    assert {"SingleObstacle", "MultiObstacle", "DynamicObstacle", "RandomStatic", "RandomDynamic"} <= set(versions)


def test_referenced_result_file_is_checked_and_loaded(repo, make_submission):
    def reference(data):
        result = data.pop("result")
        data["result_file"] = write_file(
            repo, "leaderboard/submissions/et-sac/result.json", json.dumps(result).encode()
        )

    path, _ = make_submission(edit=reference)
    assert validate_submission(path, repo, REGISTRY).result["metrics"]["success_count"] == 2
    (repo / "leaderboard/submissions/et-sac/result.json").write_text("{}")
    lines = problems_of(path, repo)
    assert lines[0].startswith("$.result_file.sha256: 'leaderboard/submissions/et-sac/result.json' has sha256")


def test_a_result_file_is_bounded_by_the_result_limit_not_the_10_mb_one(repo, make_submission):
    """Ten runs of 1,000 held-out episodes make a result of about 13 MB: it is accepted; above 32 MB it is not."""
    rel = "leaderboard/submissions/et-sac/result.json"

    def reference(data):
        text = json.dumps(data.pop("result")).encode()
        data["result_file"] = write_file(repo, rel, text + b" " * (13_000_000 - len(text)))

    path, _ = make_submission(edit=reference)
    assert validate_submission(path, repo, REGISTRY).result["metrics"]["success_count"] == 2

    def too_large(data):
        text = json.dumps(data.pop("result")).encode()
        data["result_file"] = write_file(repo, rel, text + b" " * (MAX_RESULT_BYTES + 1 - len(text)))

    path, _ = make_submission(edit=too_large)
    assert problems_of(path, repo) == [
        f"$.result_file.path: {rel!r} is {MAX_RESULT_BYTES + 1} bytes, more than the {MAX_RESULT_BYTES} allowed"
    ]


def test_result_file_content_is_schema_checked(repo, make_submission):
    def reference(data):
        result = data.pop("result")
        result["metrics"]["n_runs"] = "three"
        data["result_file"] = write_file(repo, "leaderboard/r.json", json.dumps(result).encode())

    path, _ = make_submission(edit=reference)
    assert problems_of(path, repo) == ["leaderboard/r.json: $.metrics.n_runs: 'three' is not of type 'integer'"]


def test_both_or_neither_result_forms_are_refused(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d.update(result_file={"path": "x.json", "sha256": "0" * 64}))
    assert "$: needs exactly one of 'result' (embedded) and 'result_file' (a path with its sha256)" in problems_of(
        path, repo
    )
    path, _ = make_submission(edit=lambda d: d.pop("result"))
    assert problems_of(path, repo) == [
        "$: needs exactly one of 'result' (embedded) and 'result_file' (a path with its sha256)"
    ]


def test_edited_agent_fails_its_sha256(repo, make_submission):
    path, data = make_submission()
    agent = repo / data["result"]["agents"][1]["path"]
    agent.write_bytes(b"a different agent")
    [line] = problems_of(path, repo)
    assert line.startswith("$.result.agents[1].sha256: 'leaderboard/submissions/et-sac/seed1/agent.zip' has sha256 ")
    assert line.endswith(f"the submission says {data['result']['agents'][1]['sha256']}")


def test_large_files_are_refused(repo, make_submission):
    path, data = make_submission()
    (repo / data["result"]["agents"][0]["path"]).write_bytes(b"\0" * 10_000_001)
    assert problems_of(path, repo) == [
        "$.result.agents[0].path: 'leaderboard/submissions/et-sac/seed0/agent.zip' is 10000001 bytes, more than "
        "the 10000000 allowed"
    ]


def test_missing_log_is_named(repo, make_submission):
    path, data = make_submission()
    (repo / data["result"]["logs"][0]["path"]).unlink()
    assert problems_of(path, repo) == [
        "$.result.logs[0].path: no file 'leaderboard/submissions/et-sac/seed0/monitor.csv' in the repository"
    ]


@pytest.mark.parametrize(
    ("bad_path", "expected"),
    [
        (
            "leaderboard/../../outside.zip",
            "$.result.agents[0].path: path 'leaderboard/../../outside.zip' must not "
            "contain '..', '.' or empty components",
        ),
        ("/etc/passwd", "$.result.agents[0].path: '/etc/passwd' does not match"),
        ("C:\\agents\\a.zip", "$.result.agents[0].path: 'C:\\\\agents\\\\a.zip' does not match"),
    ],
)
def test_paths_must_stay_inside_the_repository(repo, make_submission, bad_path, expected):
    path, _ = make_submission(edit=lambda d: d["result"]["agents"][0].update(path=bad_path))
    [line] = problems_of(path, repo)
    assert line.startswith(expected)


def test_symbolic_link_out_of_the_repository_is_refused(repo, make_submission, tmp_path_factory):
    outside = tmp_path_factory.mktemp("outside") / "agent.zip"
    outside.write_bytes(b"agent elsewhere")
    os.symlink(outside, repo / "leaderboard" / "link.zip")
    path, _ = make_submission(edit=lambda d: d["result"]["agents"][0].update(path="leaderboard/link.zip"))
    assert problems_of(path, repo) == [
        "$.result.agents[0].path: path 'leaderboard/link.zip' leaves the repository (through a symbolic link)"
    ]


def test_resolve_inside_accepts_a_plain_relative_path(tmp_path):
    assert resolve_inside(tmp_path, "a/b.zip") == (tmp_path / "a" / "b.zip").resolve()


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="ab./\\:C~", min_size=1, max_size=12))
def test_resolve_inside_never_leaves_the_root(tmp_path_factory, rel):
    root = tmp_path_factory.getbasetemp() / "root"
    try:
        target = resolve_inside(root, rel)
    except ValueError:
        return
    assert target.is_relative_to(root.resolve())
    assert target != root.resolve()


def test_unregistered_scenario_and_version(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d["result"]["scenario"].update(id="auvbench/Maze-v0"))
    assert problems_of(path, repo) == [
        "$.result.scenario.id: 'auvbench/Maze-v0' is not a registered scenario "
        "(registered: RandomStatic, SingleObstacle)"
    ]
    path, _ = make_submission(edit=lambda d: d["result"]["scenario"].update(id="Maze"))
    assert problems_of(path, repo) == ["$.result.scenario.id: 'Maze' does not match '^auvbench/[A-Za-z]+-v[0-9]+$'"]
    path, _ = make_submission(edit=lambda d: d["result"]["scenario"].update(id="auvbench/SingleObstacle-v3", version=3))
    assert problems_of(path, repo) == [
        "$.result.scenario.version: 3 is not registered (SingleObstacle is at version 0)"
    ]
    path, _ = make_submission(edit=lambda d: d["result"]["scenario"].update(id="auvbench/SingleObstacle-v1"))
    assert problems_of(path, repo) == [
        "$.result.scenario.id: 'auvbench/SingleObstacle-v1' names version 1, but version is 0"
    ]


def test_inconsistent_metrics_each_get_a_line(repo, make_submission):
    path, _ = make_submission(success_count=4, iqm_return={"value": -50.0, "ci95": [-40.0, -60.0]})
    assert problems_of(path, repo) == [
        "$.result.metrics.success_count: 4 is more than n_runs = 3",
        "$.result.metrics.iqm_return.ci95: [-40.0, -60.0] has its low end above its high end",
    ]


def test_protocol_episodes_must_match_the_monitor_logs(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d["result"]["logs"][2].update(episodes=480))
    assert problems_of(path, repo) == [
        "$.result.logs[2].episodes: 480, but $.protocol.episodes says 500 training episodes per run"
    ]
    budget = {"name": "budget", "episodes": None, "timesteps": 100_000}
    path, _ = make_submission(edit=lambda d: d.update(protocol=budget))
    assert validate_submission(path, repo, REGISTRY).data["protocol"] == budget


def test_env_kwargs_may_not_change_the_registered_task(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(max_episode_steps=900))
    assert problems_of(path, repo) == [
        "$.result.evaluation.env_kwargs.max_episode_steps: 900: gymnasium.make's own argument, not an env kwarg "
        "(it changes the registered task or its checks)"
    ]
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(scenario="Other-v0"))
    assert problems_of(path, repo) == [
        "$.result.evaluation.env_kwargs.scenario: 'Other-v0': the scenario is the evaluated id, an env kwarg may "
        "not replace it"
    ]
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(info_format="arrays"))
    assert problems_of(path, repo) == [
        "$.result.evaluation.env_kwargs.info_format: 'arrays': shapes the env's info only, not a task: evaluate "
        "without it"
    ]


def test_random_scenarios_are_evaluated_on_the_canonical_seeds(repo, make_submission):
    def random_scenario(data):
        data["result"]["scenario"].update(id="auvbench/RandomStatic-v0", name="RandomStatic", randomised=True)
        data["result"]["evaluation"].update(seeds=[10_000, 42, 7], episodes_per_agent=3)

    path, _ = make_submission(edit=random_scenario)
    assert problems_of(path, repo) == [
        "$.result.evaluation.seeds: 3 seeds [10000, 42, 7], but the canonical protocol of RandomStatic-v0 is "
        "seeds 10000-10099, 100 episodes per agent, deterministic actions; evaluate without --seeds or --episodes"
    ]
    path, _ = make_submission(edit=lambda d: d["result"]["evaluation"].update(episodes_per_agent=2))
    assert problems_of(path, repo) == [
        "$.result.evaluation.episodes_per_agent: 2, but $.result.evaluation.seeds has 1 seeds"
    ]


def test_run_counts_must_agree(repo, make_submission):
    def drop_a_run(data):
        data["seeds"] = [0, 1]
        data["result"]["logs"].pop()

    path, _ = make_submission(edit=drop_a_run)
    assert problems_of(path, repo) == [
        "$.result.metrics.n_runs: 3, but $.result.logs has 2 Monitor logs",
        "$.seeds: 2 seeds [0, 1], but $.result.metrics.n_runs is 3",
    ]


def test_training_seeds_are_ints_an_int64_holds(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d.update(seeds=[0.0, 1, 2]))
    assert problems_of(path, repo) == [
        "$.seeds[0]: 0.0 is not written as an integer (training seeds are ints: 0, 1, 2)"
    ]
    path, _ = make_submission(edit=lambda d: d.update(seeds=[10**30, 1, 2]))
    [problem] = problems_of(path, repo)
    assert problem.startswith("$.seeds[0]: ") and "9223372036854775807" in problem, problem


def test_the_same_agent_twice_is_refused(repo, make_submission):
    path, _ = make_submission(edit=lambda d: d["result"]["agents"].__setitem__(2, d["result"]["agents"][0]))
    assert problems_of(path, repo) == [
        "$.result.agents[2].sha256: same file as $.result.agents[0]; each run needs its own agent"
    ]


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda d: d.pop("method"), "$: 'method' is a required property"),
        (
            lambda d: d["result"]["metrics"].update(mean_min_distance=[-1.0]),
            "$.result.metrics.mean_min_distance[0]: -1.0 is less than the minimum of 0",
        ),
        (lambda d: d["protocol"].update(episodes=400), "$.protocol.episodes: 500 was expected"),
        (
            lambda d: d["protocol"].update(name="budget", episodes=None),
            "$.protocol: a budget needs episodes or timesteps (or both), got neither",
        ),
        (
            lambda d: d.update(verified=True),
            "$: Additional properties are not allowed ('verified' was unexpected)",
        ),
        (
            lambda d: d["links"][0].update(url="javascript:alert(1)"),
            "$.links[0].url: 'javascript:alert(1)' does not match '^https?://[^\\\\s\"\\'<>]+$'",
        ),
        (lambda d: d["method"].update(name="<b>bold</b>"), "$.method.name: '<b>bold</b>' does not match"),
        (lambda d: d.update(date="2026-02-30"), "$.date: '2026-02-30' is not a calendar date (YYYY-MM-DD)"),
        (
            lambda d: d["result"]["auvbench"].update(commit="HEAD"),
            "$.result.auvbench.commit: 'HEAD' does not match",
        ),
    ],
)
def test_schema_and_field_errors_name_the_path_and_value(repo, make_submission, edit, expected):
    path, _ = make_submission(edit=edit)
    [line] = problems_of(path, repo)
    assert line.startswith(expected)


def test_claimed_verified_flag_is_never_accepted(repo, make_submission):
    # `verified` is set by verify/build only: neither the submission nor its result block may claim it.
    path, _ = make_submission(edit=lambda d: d["result"].update(verified=True))
    assert problems_of(path, repo) == ["$.result: Additional properties are not allowed ('verified' was unexpected)"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"a": NaN}', "$: NaN is not valid JSON"),
        ('{"a": 1, "a": 2}', "$: duplicate key(s) 'a'"),
        ('{"a": ', "$: not valid JSON: Expecting value at line 1 column 7"),
        ("[1, 2]", "$: [1, 2] is not of type 'object'"),
    ],
)
def test_untrusted_json_is_parsed_strictly(repo, text, expected):
    path = save(repo, "broken", None)
    path.write_text(text)
    assert problems_of(path, repo)[0] == expected


def test_cli_validate_exit_status_and_lines(repo, make_submission, capsys):
    good, _ = make_submission("Good")
    bad, _ = make_submission("Bad", success_count=7)
    assert main(["validate", str(good), "--root", str(repo)]) == 0
    assert "valid: leaderboard/submissions/good.json (auvbench/SingleObstacle-v0, 3 runs)" in capsys.readouterr().out
    assert main(["validate", str(good), str(bad), "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines() == [
        "leaderboard/submissions/bad.json: $.result.metrics.success_count: 7 is more than n_runs = 3"
    ]


def test_entries_of_a_registered_older_version_stay_live():
    """The frozen v0 random scenarios stay registered beside v1: their entries are verified and ranked, not
    retired; an entry of a version no longer registered is retired."""
    from auvbench.leaderboard.validate import ValidSubmission

    def submission(version, versions):
        result = {"scenario": {"version": version}}
        return ValidSubmission("s.json", "0" * 64, {}, result, "RandomStatic", 1, registered_versions=versions)

    assert not submission(0, (0, 1)).retired
    assert not submission(1, (0, 1)).retired
    assert submission(0, (1,)).retired
