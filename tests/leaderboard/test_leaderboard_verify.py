"""``verify``: re-evaluation through the safe evaluator, compared value by value (SPEC §9).

The end-to-end tests train two tiny PPO agents (a few hundred steps, with SB3 Monitor logs), evaluate them
with ``python -m auvbench.evaluate`` into a real result, and wrap it in a submission.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from leaderboard_helpers import README_TEXT, save

from auvbench.leaderboard.__main__ import main
from auvbench.leaderboard.build import LEADERBOARD_JSON, README
from auvbench.leaderboard.validate import validate_submission
from auvbench.leaderboard.verify import EXACT, compare, reevaluate, verify_submission

SCENARIO = "auvbench/SingleObstacle-v0"
TIMESTEPS = 256


def test_compare_names_each_differing_value():
    claimed = {"a": 1, "b": [1.0, 2.0], "c": {"d": None, "path": "x.zip"}, "e": True, "f": "sac"}
    recomputed = {"a": 2, "b": [1.0, 2.5], "c": {"d": 0.0, "path": "y.zip"}, "e": True, "f": "ppo", "g": 3}
    assert compare(claimed, recomputed, EXACT, "metrics") == [
        "metrics.a: claimed 1, re-evaluated 2",
        "metrics.b[1]: claimed 2.0, re-evaluated 2.5",
        "metrics.c.d: claimed None, re-evaluated 0.0",
        "metrics.f: claimed 'sac', re-evaluated 'ppo'",
        "metrics.g: missing; re-evaluated 3",
    ]
    assert compare([1, 2], [1], EXACT, "x") == ["x: claimed 2 values, re-evaluated 1"]
    assert compare(True, 1, EXACT, "x") == ["x: claimed True, re-evaluated 1"]


def test_one_exact_tolerance():
    # The evaluator keeps 6 decimals, so 2e-6 absorbs one last-digit flip and no more.
    assert compare(0.123456, 0.123457, EXACT, "x") == []
    assert compare(0.12345, 0.12346, EXACT, "x") == ["x: claimed 0.12345, re-evaluated 0.12346"]
    assert compare(3, 3.0, EXACT, "x") == []
    # A clearance inflated by 4.5% no longer hides in a 5% "stochastic" tolerance.
    assert compare(3.045, 3.0, EXACT, "x") == ["x: claimed 3.045, re-evaluated 3.0"]
    assert compare(3, 2, EXACT, "x") == ["x: claimed 3, re-evaluated 2"]


def test_trajectory_values_agree_within_a_millimetre_and_nothing_else_does():
    """Another CPU moves a trajectory by micrometres (Intel-evaluated entries re-evaluated on AMD: up to 1.5e-4 m
    in a minimum distance); distances, returns and path lengths agree within 1e-3, every rate and count stays
    within 2e-6, so a success rate cannot be nudged by a single episode of 1,000."""
    where = "per_agent[0].episodes[24].min_distance[5]"
    assert compare(1.500408, 1.500557, EXACT, where) == []
    assert compare(-38.235949, -38.235978, EXACT, "per_agent[1].episodes[55].episode_return") == []
    assert compare(0.5, 0.5012, EXACT, "per_agent[0].mean_min_clearance") == [
        "per_agent[0].mean_min_clearance: claimed 0.5, re-evaluated 0.5012"
    ]
    assert compare(0.801, 0.8, EXACT, "per_agent[0].final_success") == [
        "per_agent[0].final_success: claimed 0.801, re-evaluated 0.8"
    ]
    assert compare(0.8005, 0.8, EXACT, "metrics.iqm_final_success.value") != []
    assert compare(12.0005, 12.0, EXACT, "per_agent[0].mean_episode_length") != []  # a count's mean: exact


@pytest.fixture(scope="module")
def evaluated_repo(tmp_path_factory) -> tuple[Path, dict]:
    """A repository root with two tiny trained PPO agents, their Monitor logs and the evaluator's result."""
    torch = pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor

    from auvbench.evaluate.__main__ import main as evaluate_main

    torch.set_num_threads(1)
    root = tmp_path_factory.mktemp("repo")
    (root / README).parent.mkdir(parents=True)
    (root / README).write_text(README_TEXT)
    folder = "leaderboard/submissions/tiny-ppo"
    for seed in (0, 1):
        run = root / folder / f"seed{seed}"
        run.mkdir(parents=True)
        env = Monitor(gym.make(SCENARIO), str(run), info_keywords=("is_success",))
        model = PPO(
            "MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=seed, device="cpu",
            policy_kwargs={"net_arch": [8]},
        )  # fmt: skip
        model.learn(TIMESTEPS)
        model.save(run / "agent.zip")
        env.close()
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(root)  # the evaluator records the paths as given: relative to the repository root
        status = evaluate_main(
            [f"{folder}/seed0/agent.zip", f"{folder}/seed1/agent.zip", "--scenario", SCENARIO,
             "--logs", f"{folder}/seed*/monitor.csv", "--out", f"{folder}/result.json", "--no-progress",
             "--plots", f"{folder}/figures"]
        )  # fmt: skip
    assert status == 0
    return root, json.loads((root / folder / "result.json").read_text())


def write_submission(root: Path, name: str, result: dict) -> Path:
    return save(
        root,
        name,
        {
            "schema_version": 1,
            "method": {"name": "tiny PPO"},
            "submitter": {"name": "Test Suite", "contact": "tests"},
            "date": "2026-12-13",
            "protocol": {"name": "budget", "episodes": None, "timesteps": TIMESTEPS},
            "seeds": [0, 1],
            "result": result,
        },
    )


@pytest.mark.slow
def test_a_correct_submission_verifies(evaluated_repo):
    root, result = evaluated_repo
    path = write_submission(root, "tiny-ppo", result)
    outcome = verify_submission(validate_submission(path, root), root, reevaluate)
    assert outcome.differences == ()
    assert outcome.verified
    assert outcome.summary() == (
        "re-evaluated: every metric agrees (tolerance relative 0, absolute 2e-06; "
        "trajectory values relative 0, absolute 0.001)"
    )
    path.unlink()


@pytest.mark.slow
def test_an_edited_success_count_does_not_verify(evaluated_repo, capsys):
    root, result = evaluated_repo
    claimed = result["metrics"]["success_count"]
    edited = copy.deepcopy(result)
    edited["metrics"]["success_count"] = claimed + 1
    path = write_submission(root, "edited", edited)
    outcome = verify_submission(validate_submission(path, root), root, reevaluate)
    assert not outcome.verified
    assert outcome.differences == (f"metrics.success_count: claimed {claimed + 1}, re-evaluated {claimed}",)
    assert main(["verify", str(path), "--root", str(root)]) == 1
    assert capsys.readouterr().err.splitlines() == [
        f"leaderboard/submissions/edited.json: not verified: metrics.success_count: claimed {claimed + 1}, "
        f"re-evaluated {claimed}"
    ]
    path.unlink()


@pytest.mark.slow
def test_a_swapped_agent_does_not_verify(evaluated_repo):
    """Re-hashing after swapping the two agents passes validation, but the numbers no longer match."""
    root, result = evaluated_repo
    swapped = copy.deepcopy(result)
    swapped["agents"] = swapped["agents"][::-1]
    path = write_submission(root, "swapped", swapped)
    outcome = verify_submission(validate_submission(path, root), root, reevaluate)
    assert not outcome.verified
    assert any(line.startswith("per_agent[0].") for line in outcome.differences)
    path.unlink()


@pytest.mark.slow
def test_build_marks_a_reproduced_entry_verified(evaluated_repo, capsys):
    root, result = evaluated_repo
    path = write_submission(root, "tiny-ppo", result)
    assert main(["build", "--root", str(root)]) == 0
    [entry] = json.loads((root / LEADERBOARD_JSON).read_text())["entries"]
    assert entry["verified"] is True
    assert entry["agents"] == [{"path": a["path"], "sha256": a["sha256"]} for a in result["agents"]]
    assert main(["check", "--root", str(root)]) == 0
    assert main(["verify", str(path), "--root", str(root)]) == 0
    assert "verified: leaderboard/submissions/tiny-ppo.json" in capsys.readouterr().out
    path.unlink()


@pytest.mark.slow
def test_new_writes_a_submission_that_validates_and_verifies(evaluated_repo, capsys):
    root, _ = evaluated_repo
    folder = root / "leaderboard/submissions/tiny-ppo"
    out = root / "leaderboard/submissions/new.json"
    figures = sorted((folder / "figures").glob("*.png"))
    status = main(
        ["new", str(folder / "result.json"), "--out", str(out), "--root", str(root), "--method", "tiny PPO",
         "--submitter", "Test Suite", "--contact", "tests", "--seeds", "0", "1", "--timesteps", str(TIMESTEPS),
         "--link", "code=https://example.org/tiny-ppo", "--figures", *map(str, figures)]
    )  # fmt: skip
    assert status == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "valid: leaderboard/submissions/new.json (auvbench/SingleObstacle-v0, 2 runs)"
    )
    data = json.loads(out.read_text())
    assert data["protocol"] == {"name": "budget", "episodes": None, "timesteps": TIMESTEPS}
    assert data["result_file"]["path"] == "leaderboard/submissions/tiny-ppo/result.json"
    assert [(f["kind"], Path(f["path"]).name) for f in data["figures"]] == [
        ("distance", "distances.png"),
        ("learning_curve", "learning_curve.png"),
        ("convergence", "steps_to_convergence.png"),
        ("trajectory", "trajectories.png"),
    ]
    assert verify_submission(validate_submission(out, root), root, reevaluate).verified
    arguments = [
        "new", str(folder / "result.json"), "--out", str(out), "--root", str(root), "--method", "other",
        "--submitter", "Test Suite", "--contact", "tests", "--seeds", "0", "1", "--timesteps", str(TIMESTEPS),
    ]  # fmt: skip
    written = out.read_bytes()
    assert main(arguments) == 1  # a file the user may have edited is not replaced
    assert capsys.readouterr().err == f"new: {out} exists; give --force to replace it\n"
    assert out.read_bytes() == written
    assert main([*arguments, "--force"]) == 0
    assert json.loads(out.read_text())["method"] == {"name": "other"}
    out.unlink()
