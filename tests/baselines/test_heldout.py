"""Held-out learning curves (baselines/heldout.py): scored on test seeds, without changing what is learned."""

import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from auvbench.evaluate import evaluate_policy
from auvbench.scenarios import TEST_SEEDS
from baselines.heldout import COLUMNS, read_curve, score_policy, steps_to_threshold, truncate_curve, write_curve
from baselines.train import RunPaths, RunSpec, train

CONFIGS = Path(__file__).parent / "configs"
SCENARIO = "auvbench/RandomStatic-v3"


def spec(out: Path, **kwargs) -> RunSpec:
    defaults = {
        "algo": "et-sac", "scenario": SCENARIO, "seed": 0, "out": out, "config_dir": CONFIGS,
        "episodes": None, "timesteps": 600, "evaluate": False,
    }  # fmt: skip
    return RunSpec(**(defaults | kwargs))


def actor_weights(agent: Path) -> dict[str, torch.Tensor]:
    with zipfile.ZipFile(agent) as archive, archive.open("policy.pth") as stream:
        state = torch.load(stream, weights_only=True)
    return {key: value for key, value in state.items() if key.startswith("actor.")}


def test_the_curve_is_scored_every_n_steps_and_does_not_change_what_is_learned(tmp_path):
    plain = spec(tmp_path / "plain")
    curved = spec(tmp_path / "curved", heldout_every=200, heldout_seeds=4)
    train(plain)
    train(curved)
    rows = read_curve(RunPaths(curved.run_dir).heldout)
    assert [row["timesteps"] for row in rows] == [200, 400, 600]
    assert all(0.0 <= row[name] <= 1.0 for row in rows for name in ("success", "collision", "out_of_bounds"))
    assert not RunPaths(plain.run_dir).heldout.exists()
    # the same training episodes and the same weights: scoring draws nothing from the training's generators
    plain_monitor = pd.read_csv(RunPaths(plain.run_dir).monitor, skiprows=1)
    curved_monitor = pd.read_csv(RunPaths(curved.run_dir).monitor, skiprows=1)
    assert plain_monitor["r"].tolist() == curved_monitor["r"].tolist()
    a, b = actor_weights(RunPaths(plain.run_dir).agent), actor_weights(RunPaths(curved.run_dir).agent)
    assert a.keys() == b.keys() and all(torch.equal(a[key], b[key]) for key in a)


def test_a_blind_run_is_scored_blind(tmp_path, monkeypatch):
    import baselines.heldout as heldout

    curved = spec(tmp_path, heldout_every=300, heldout_seeds=3, env_kwargs={"observation": "blind"}, timesteps=300)
    seen, original = [], heldout.score_policy

    def recording(predict, scenario, n_seeds, env_kwargs=None):
        seen.append(dict(env_kwargs))
        return original(predict, scenario, n_seeds, env_kwargs)

    monkeypatch.setattr(heldout, "score_policy", recording)
    train(curved)
    assert seen and all(kwargs == {"observation": "blind"} for kwargs in seen)


def test_scores_are_the_shares_of_the_evaluators_records():
    def turn_left(observations):
        return np.full((len(observations), 1), 0.3)

    scores = score_policy(turn_left, SCENARIO, 8)
    records = evaluate_policy(turn_left, SCENARIO, seeds=list(TEST_SEEDS[:8]), progress=False, batched=True).records
    assert scores["success"] == np.mean([r.success for r in records])
    assert scores["collision"] == np.mean([r.collision for r in records])
    assert scores["out_of_bounds"] == np.mean([r.out_of_bounds for r in records])
    assert scores["detected"] == np.mean([r.detected.any() for r in records])


def test_steps_to_threshold_is_the_first_evaluation_at_or_above_it():
    rows = [{"timesteps": t, "success": s} for t, s in [(10, 0.1), (20, 0.5), (30, 0.4), (40, 0.9)]]
    assert steps_to_threshold(rows, 0.5) == 20
    assert steps_to_threshold(rows, 0.8) == 40
    assert steps_to_threshold(rows, 0.95) is None
    assert steps_to_threshold([], 0.5) is None


def test_resuming_keeps_the_rows_up_to_the_checkpoint(tmp_path):
    path = tmp_path / "heldout.csv"
    rows = [
        {"timesteps": t, "episodes": t // 100, "success": 0.25, "collision": 0.5, "out_of_bounds": 0.25, "detected": 1}
        for t in (100, 200, 300)
    ]
    write_curve(path, rows)
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    assert read_curve(path) == rows
    truncate_curve(path, 250)
    assert [row["timesteps"] for row in read_curve(path)] == [100, 200]
    truncate_curve(tmp_path / "absent.csv", 100)  # a run without a curve resumes as before
    assert not (tmp_path / "absent.csv").exists()


@pytest.mark.parametrize(("field", "value"), [("heldout_every", 0), ("heldout_seeds", 0), ("heldout_seeds", 1001)])
def test_bad_curve_settings_are_refused_naming_the_field(tmp_path, field, value):
    with pytest.raises(ValueError, match=field):
        spec(tmp_path, **{field: value})
