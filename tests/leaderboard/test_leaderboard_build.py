"""``build`` and ``check``: deterministic, ranked, generated from submissions only (SPEC §9)."""

from __future__ import annotations

import copy
import json
import os

import pytest
from leaderboard_helpers import (
    RANKING_CASE,
    REGISTRY,
    make_ranking_case,
    reproduces,
    result_block,
    save,
    submission,
)

from auvbench.files import current_umask, write_atomic
from auvbench.leaderboard.__main__ import main
from auvbench.leaderboard.build import (
    LEADERBOARD_JSON,
    PAGE,
    README,
    BuildError,
    build_leaderboard,
    plan,
    stale_outputs,
    task_name,
    write_outputs,
)
from auvbench.leaderboard.validate import Registered
from auvbench.statistics import mean_with_ci


def test_rank_by_success_then_distance_then_steps(repo, make_submission):
    make_ranking_case(make_submission)
    entries = build_leaderboard(repo, REGISTRY, reproduces)["entries"]
    assert [(e["method"]["name"], e["rank"]) for e in entries] == [
        ("Bravo", 1),
        ("Charlie", 2),
        ("Delta", 3),
        ("Alpha", 4),
        ("Echo", 4),
        ("Foxtrot", 6),
    ]
    assert {e["method"]["name"]: e["rank"] for e in entries} == {name: rank for name, *_, rank in RANKING_CASE}
    alpha = entries[3]
    assert alpha["metrics"]["min_distance"] == 4.0
    assert alpha["task"] == "auvbench/SingleObstacle-v0"
    assert alpha["verified"] is True
    assert alpha["verification"] == (
        "re-evaluated: every metric agrees (tolerance relative 0, absolute 2e-06; "
        "trajectory values relative 0, absolute 0.001)"
    )
    assert alpha["submission"]["path"] == "leaderboard/submissions/alpha.json"


def test_re_evaluations_at_once_give_the_same_leaderboard(repo, make_submission):
    """``check`` re-evaluates with one sandbox child per core; the document is the one of one at a time."""
    make_ranking_case(make_submission)
    calls = []

    def slow_reproduces(result, root):
        calls.append(result["scenario"]["id"])
        return reproduces(result, root)

    one_at_a_time = plan(repo, REGISTRY, slow_reproduces).outputs
    at_once = plan(repo, REGISTRY, slow_reproduces, workers=3).outputs
    assert at_once == one_at_a_time
    assert len(calls) == 2 * len(RANKING_CASE)


def test_build_is_deterministic_and_stably_formatted(repo, make_submission):
    make_ranking_case(make_submission)
    first = plan(repo, REGISTRY, reproduces).outputs
    second = plan(repo, REGISTRY, reproduces).outputs
    assert first == second
    text = first[LEADERBOARD_JSON]
    document = json.loads(text)
    assert text == json.dumps(document, sort_keys=True, indent=2, ensure_ascii=False) + "\n"
    assert document["schema_version"] == 3


def test_readme_table_is_regenerated_between_the_markers(repo, make_submission):
    make_ranking_case(make_submission)
    readme = plan(repo, REGISTRY, reproduces).outputs[README]
    assert readme.startswith("# Leaderboard\n\nIntro kept as is.\n\n")
    assert readme.endswith("\n\nFooter kept too.\n")
    assert "old table" not in readme
    assert "### `auvbench/SingleObstacle-v0`" in readme
    assert (
        "| 1 | Bravo | 3/3 | 100% | 2.50 | 3.00 | 9000 | 0.67 [0.00, 1.00] | -50.00 [-60.00, -40.00] | "
        "paper (500 episodes) | yes | Ada Lovelace | 2026-12-01 |"
    ) in readme
    assert "| 4 | Alpha | 2/3 | 100% | 4.00 (4.00, 5.00) | 3.00 | 3000 |" in readme
    assert "| 6 | Foxtrot | 2/3 | 100% | 4.00 | 3.00 | — |" in readme


def test_readme_without_markers_is_an_error(repo, make_submission):
    make_submission()
    (repo / README).write_text("# Leaderboard\n")
    with pytest.raises(BuildError, match=r"leaderboard/README\.md: needs the lines"):
        plan(repo, REGISTRY, reproduces)


def test_missing_readme_is_an_error(repo):
    (repo / README).unlink()
    with pytest.raises(BuildError, match=r"leaderboard/README\.md: missing"):
        plan(repo, REGISTRY, reproduces)


def test_no_submissions_gives_an_empty_leaderboard(repo):
    result = plan(repo, REGISTRY, reproduces)
    assert result.leaderboard["entries"] == []
    assert "No submissions yet" in result.outputs[README]


def test_check_finds_hand_edits(repo, make_submission):
    make_submission("Bravo")
    outputs = plan(repo, REGISTRY, reproduces).outputs
    write_outputs(repo, outputs)
    assert stale_outputs(repo, plan(repo, REGISTRY, reproduces).outputs) == []
    path = repo / LEADERBOARD_JSON
    path.write_text(path.read_text().replace('"success_count": 2', '"success_count": 3'))
    (repo / PAGE).unlink()
    assert stale_outputs(repo, plan(repo, REGISTRY, reproduces).outputs) == [
        "leaderboard/leaderboard.json: differs from what `python -m auvbench.leaderboard build` produces",
        "leaderboard/index.html: missing; run `python -m auvbench.leaderboard build`",
    ]


@pytest.mark.slow  # the real re-evaluation imports torch (in its sandbox)
def test_cli_build_then_check(repo, make_submission, capsys):
    make_submission("Bravo")
    assert main(["check", "--root", str(repo)]) == 1
    assert "leaderboard/leaderboard.json: missing" in capsys.readouterr().err
    # The fixture's agents are not real zips: the real re-evaluation refuses them. build still writes the
    # leaderboard (the entry listed unranked, with its reason) but fails, and so does check (what CI runs).
    reason = (
        "not verified: re-evaluation failed: leaderboard/submissions/bravo/seed0/agent.zip: refused: "
        "not a readable zip file (BadZipFile: File is not a zip file)"
    )
    assert main(["build", "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines() == [f"leaderboard/submissions/bravo.json: {reason} (listed unranked)"]
    entry = json.loads((repo / LEADERBOARD_JSON).read_text())["entries"][0]
    assert (entry["verified"], entry["rank"], entry["verification"]) == (False, None, reason)
    assert main(["check", "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines() == [f"leaderboard/submissions/bravo.json: {reason}"]
    readme = repo / README
    readme.write_text(readme.read_text().replace("| — | Bravo |", "| 1 | Bravo (best) |"))
    assert main(["check", "--root", str(repo)]) == 1
    assert capsys.readouterr().err.splitlines() == [
        f"leaderboard/submissions/bravo.json: {reason}",
        "leaderboard/README.md: differs from what `python -m auvbench.leaderboard build` produces",
    ]


def test_check_passes_when_every_entry_verifies(repo, make_submission, capsys, monkeypatch):
    import auvbench.leaderboard.__main__ as cli

    monkeypatch.setattr(cli, "sandboxed_reevaluate", reproduces)
    make_submission("Bravo")
    assert main(["build", "--root", str(repo)]) == 0
    assert main(["check", "--root", str(repo)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "leaderboard up to date: 1 entries, every current entry verified"


def test_an_invalid_submission_stops_the_build(repo, make_submission):
    make_submission("Good")
    make_submission("Bad", success_count=9)
    with pytest.raises(BuildError) as caught:
        build_leaderboard(repo, REGISTRY, reproduces)
    assert caught.value.problems == [
        "leaderboard/submissions/bad.json: $.result.metrics.success_count: 9 is more than n_runs = 3"
    ]


def test_a_version_bump_retires_old_entries(repo, make_submission):
    def at_version_1(data):
        data["result"]["scenario"].update(id="auvbench/SingleObstacle-v1", version=1)

    make_submission("Old")
    make_submission("New", edit=at_version_1, success_count=0)
    bumped = {**REGISTRY, "SingleObstacle": Registered(1, randomised=False)}
    result = plan(repo, bumped, reproduces)
    entries = result.leaderboard["entries"]
    assert [(e["method"]["name"], e["scenario"]["version"], e["retired"], e["rank"]) for e in entries] == [
        ("New", 1, False, 1),
        ("Old", 0, True, None),
    ]
    readme = result.outputs[README]
    assert readme.index("### `auvbench/SingleObstacle-v1`") < readme.index("## Retired entries")
    assert "| Old | auvbench/SingleObstacle-v0 | 2/3 |" in readme
    page = result.outputs[PAGE]
    assert page.index('id="scenario-SingleObstacle-v1"') < page.index('id="track-retired"')
    assert page.index('id="track-retired"') < page.index('<details class="entry retired" id="entry-old"')

    def evaluator(result, root):
        assert result["scenario"]["version"] == 1, "retired entries must not be re-evaluated"
        return copy.deepcopy(result)

    old = plan(repo, bumped, evaluator).leaderboard["entries"][1]
    assert old["verified"] is False
    assert old["verification"] == (
        "not verified: scenario SingleObstacle is now at version 1; entries for version 0 are retired and "
        "not re-evaluated"
    )


def test_random_scenarios_rank_by_success_rate_then_clearance(repo, make_submission):
    def random_scenario(rates, clearance):
        def edit(data):
            result = data["result"]
            result["scenario"].update(id="auvbench/RandomStatic-v0", name="RandomStatic", randomised=True)
            seeds = list(range(10_000, 10_100))  # the canonical protocol of RandomStatic-v0
            result["evaluation"].update(seeds=seeds, episodes_per_agent=len(seeds))
            result["metrics"].update(mean_min_distance=None, mean_min_clearance=clearance, success_count=0)
            for agent, rate in zip(result["per_agent"], rates, strict=True):
                agent["final_success"] = rate

        return edit

    make_submission("Close", edit=random_scenario([0.9, 0.8, 1.0], 2.0))  # none at 100%: success_count 0 for all
    make_submission("Wide", edit=random_scenario([0.5, 0.4, 0.6], 3.5))
    make_submission("Unknown", edit=random_scenario([0.5, 0.4, 0.6], None))
    entries = build_leaderboard(repo, REGISTRY, reproduces)["entries"]
    assert [(e["method"]["name"], e["rank"], e["metrics"]["mean_final_success"]) for e in entries] == [
        ("Close", 1, 0.9),
        ("Wide", 2, 0.5),
        ("Unknown", 3, 0.5),
    ]
    assert {e["scenario"]["randomised"] for e in entries} == {True}
    close = entries[0]["metrics"]
    assert close["final_success_per_run"] == [0.9, 0.8, 1.0]
    interval = mean_with_ci([0.9, 0.8, 1.0])  # the stratified bootstrap over runs, seeded: the page's whisker
    assert close["mean_final_success_ci95"] == [round(interval.low, 6), round(interval.high, 6)]
    assert 0.8 <= interval.low < 0.9 < interval.high <= 1.0
    readme = plan(repo, REGISTRY, reproduces).outputs[README]
    assert "| 1 | Close | 90% of seeds | 100% | — | 2.00 | 2000 |" in readme
    assert "| 2 | Wide | 50% of seeds | 100% | — | 3.50 | 2000 |" in readme


def test_env_kwargs_make_a_separate_task(repo, make_submission):
    make_submission("Plain", success_count=1)
    make_submission("Oracle", edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(observation="oracle"))
    entries = build_leaderboard(repo, REGISTRY, reproduces)["entries"]
    assert [(e["method"]["name"], e["task"], e["rank"]) for e in entries] == [
        ("Plain", "auvbench/SingleObstacle-v0", 1),
        ("Oracle", "auvbench/SingleObstacle-v0 observation=oracle", 1),
    ]
    assert task_name("auvbench/X-v0", {"current": [0.2, 1.5], "reward": "plain"}) == (
        "auvbench/X-v0 current=[0.2, 1.5] reward=plain"
    )


def test_submitted_text_cannot_inject_markup(repo, make_submission):
    make_submission("Mallory", edit=lambda d: d["submitter"].update(name="<script>alert(1)</script> | x"))
    outputs = plan(repo, REGISTRY, reproduces).outputs
    assert "| &lt;script&gt;alert(1)&lt;/script&gt; \\| x |" in outputs[README]
    assert "<script>alert" not in outputs[PAGE]
    assert "&lt;script&gt;alert(1)&lt;/script&gt; | x" in outputs[PAGE]


def test_verification_by_an_evaluator_sets_verified(repo, make_submission):
    _, data = make_submission("Bravo")
    honest = build_leaderboard(repo, REGISTRY, evaluator=lambda result, root: copy.deepcopy(data["result"]))
    assert honest["entries"][0]["verified"] is True
    assert honest["entries"][0]["verification"].startswith("re-evaluated: every metric agrees")

    def fewer_successes(result, root):
        recomputed = copy.deepcopy(data["result"])
        recomputed["metrics"]["success_count"] = 1
        return recomputed

    edited = build_leaderboard(repo, REGISTRY, evaluator=fewer_successes)["entries"][0]
    assert edited["verified"] is False
    assert edited["verification"] == "not verified: metrics.success_count: claimed 2, re-evaluated 1"


def test_success_is_ranked_as_a_share_of_the_runs(repo):
    """4 successes of 6 runs once outranked 3 of 3: the count grew with the runs submitted."""
    for name, n_runs, successes in (("Perfect", 3, 3), ("Many", 6, 4)):
        data = submission(repo, name)
        data["result"] = result_block(repo, f"leaderboard/submissions/{name.lower()}", n_runs=n_runs,
                                      success_count=successes)  # fmt: skip
        data["seeds"] = list(range(n_runs))
        save(repo, name.lower(), data)
    ranks = {e["method"]["name"]: e["rank"] for e in build_leaderboard(repo, REGISTRY, reproduces)["entries"]}
    assert ranks == {"Perfect": 1, "Many": 2}


def _moved_by(offset: float, who: str = ""):
    """An evaluator that gives the claim with the trajectory values ``mean_min_distance`` and
    ``mean_min_clearance`` moved by ``offset`` (for the submission whose agents' paths hold ``who``): a claim
    nudged within the verification's 1e-3, or another CPU's last float bits."""

    def evaluator(result, root):
        recomputed = copy.deepcopy(dict(result))
        if who in result["agents"][0]["path"]:
            metrics = recomputed["metrics"]
            metrics["mean_min_distance"] = [d + offset for d in metrics["mean_min_distance"]]
            metrics["mean_min_clearance"] += offset
        return recomputed

    return evaluator


def test_a_claim_nudged_within_the_tolerance_gains_no_rank(repo, make_submission):
    """Two entries tied on success and steps: one claims 0.99 mm more distance than its agents give. It
    verifies (trajectory values agree within 1e-3), but shows and ranks by the re-evaluated distance: a tie."""
    make_submission("Honest", success_count=2, mean_min_distance=[4.0], median_steps_to_convergence=3000.0)
    make_submission("Nudged", success_count=2, mean_min_distance=[4.00099], median_steps_to_convergence=3000.0)
    entries = build_leaderboard(repo, REGISTRY, _moved_by(-0.00099, "nudged"))["entries"]
    by_name = {entry["method"]["name"]: entry for entry in entries}
    assert by_name["Nudged"]["verified"] is True
    assert by_name["Nudged"]["metrics"]["min_distance"] == pytest.approx(4.0, abs=1e-12)
    assert by_name["Nudged"]["metrics"]["mean_min_clearance"] == pytest.approx(3.0 - 0.00099)
    assert [by_name[name]["rank"] for name in ("Honest", "Nudged")] == [1, 1]  # 4.0 m each
    claimed = {e["method"]["name"]: e["rank"] for e in build_leaderboard(repo, REGISTRY, reproduces)["entries"]}
    assert claimed == {"Honest": 2, "Nudged": 1}  # what ranking on the claim gave


def test_check_takes_another_cpus_trajectory_floats_but_no_other_difference(repo, make_submission):
    make_submission("Bravo")
    write_outputs(repo, plan(repo, REGISTRY, reproduces).outputs)
    another_cpu = plan(repo, REGISTRY, _moved_by(1.5e-4)).outputs
    assert another_cpu[LEADERBOARD_JSON] != (repo / LEADERBOARD_JSON).read_text()
    assert stale_outputs(repo, another_cpu) == []
    assert stale_outputs(repo, plan(repo, REGISTRY, _moved_by(2e-3)).outputs) == [  # beyond 1e-3: not verified
        "leaderboard/leaderboard.json: differs from what `python -m auvbench.leaderboard build` produces",
        "leaderboard/README.md: differs from what `python -m auvbench.leaderboard build` produces",
        "leaderboard/index.html: differs from what `python -m auvbench.leaderboard build` produces",
    ]
    path = repo / LEADERBOARD_JSON
    committed = path.read_text()
    for edit in ('"rank": 2', '"rank": 1.000001', '"rank": 1.0'):  # a rank is an int, equal: not within 2e-6
        path.write_text(committed.replace('"rank": 1', edit))
        assert stale_outputs(repo, another_cpu) == [
            "leaderboard/leaderboard.json: differs from what `python -m auvbench.leaderboard build` produces",
        ], edit
    path.write_text(committed.replace('"success_count": 2', '"success_count": 2.000001'))
    assert stale_outputs(repo, another_cpu)[0].startswith("leaderboard/leaderboard.json: differs")
    path.write_text(committed)
    readme = repo / README
    readme.write_text(readme.read_text().replace("| Bravo |", "| Bravo (best) |"))
    assert stale_outputs(repo, another_cpu) == [  # the table must render from the committed document
        "leaderboard/README.md: differs from what `python -m auvbench.leaderboard build` produces",
    ]


def test_write_atomic_replaces_whole_files_only(tmp_path, monkeypatch):
    target = tmp_path / "leaderboard.json"
    write_atomic(target, "old\n")
    assert target.read_text() == "old\n"
    assert target.stat().st_mode & 0o777 == 0o666 & ~current_umask()  # as open() would, not mkstemp's 0o600

    def failing_replace(source, destination):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(target, "new\n")
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["leaderboard.json"]


def test_detection_rate_is_the_share_of_test_episodes_with_a_detection():
    from auvbench.leaderboard.build import detection_rate

    agents = [
        {"episodes": [{"trigger_rate": 0.0}, {"trigger_rate": 0.25}]},
        {"episodes": [{"trigger_rate": 0.0}, {"trigger_rate": 0.0}]},
    ]
    assert detection_rate(agents) == 0.25


def test_main_track_scenarios_show_their_reference_lines_before_any_entry(repo, make_submission):
    """Every main-track (v3 random) scenario gets a section with the blind-route and privileged-controller rates of
    docs/scenario_properties.json, even with no entry; the paper track is labelled with what it shows."""
    import json as json_module

    measured = {
        "blind_route": {"name": "bend 0.5 -10 m", "test_success": 0.029, "train_success": 0.04, "family_size": 61},
        "controller": 0.999,
        "n_test_seeds": 1000,
    }
    (repo / "docs").mkdir(exist_ok=True)
    (repo / "docs" / "scenario_properties.json").write_text(json_module.dumps({"RandomStatic-v3": measured}))
    make_submission("Old")
    result = plan(repo, REGISTRY, reproduces)
    readme = result.outputs[README]
    main = readme.index("## Main track: the v3 random scenarios")
    assert main < readme.index("## Paper reproduction track") < readme.index("### `auvbench/SingleObstacle-v0`")
    assert (
        "### `auvbench/RandomStatic-v3`\n\nReference lines on 1000 held-out layouts: best blind route 2.9%, "
        "privileged controller 99.9%.\n\nNo submissions yet"
    ) in readme
    assert "### `auvbench/RandomDynamic-v3`\n\nReference lines not measured" in readme
    assert "A memorised route solves them" in readme
    records = {s["id"]: s for s in result.leaderboard["scenarios"]}
    assert records["auvbench/RandomStatic-v3"]["reference_lines"]["privileged_controller"] == 0.999
    assert records["auvbench/SingleObstacle-v0"] == {
        "id": "auvbench/SingleObstacle-v0",
        "track": "paper",
        "reference_lines": None,
    }
    assert result.leaderboard["entries"][0]["scenario"]["track"] == "paper"
    page = result.outputs["leaderboard/index.html"]
    assert 'id="track-main"' in page and "privileged controller 99.9%" in page
    assert 'data-track="paper"' in page
