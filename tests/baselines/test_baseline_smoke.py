"""Smoke test: each method trains briefly with its shipped config and leaves an agent stock SB3 loads."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from baselines.algorithms import ALGORITHMS, EVALUATOR_ALGOS, STOCK_CLASSES
from baselines.reference_plan import is_run_complete
from baselines.train import RunPaths, RunSpec, evaluator_available, run

SCENARIO = "auvbench/SingleObstacle-v0"
REPO = Path(__file__).resolve().parents[2]

LOAD_WITH_STOCK_CLASSES = """
import sys
import numpy as np
import stable_baselines3
block_baselines = sys.argv[1] == "block"
if block_baselines:
    sys.modules["baselines"] = None  # any import of the project's code now fails
for path, name in zip(sys.argv[2::2], sys.argv[3::2]):
    cls = getattr(stable_baselines3, name)
    custom = {"replay_buffer_class": None, "replay_buffer_kwargs": {}} if block_baselines else None
    model = cls.load(path, device="cpu", custom_objects=custom)
    assert type(model) is cls, type(model)
    action, _ = model.predict(np.zeros(6, dtype=np.float32), deterministic=True)
    assert action.shape == (1,) and np.all(np.abs(action) <= 1)
print("loaded")
"""


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    pytest.importorskip("auvbench")
    out = tmp_path_factory.mktemp("runs")
    specs = {algo: RunSpec(algo, SCENARIO, 0, out=out, episodes=None, timesteps=1200) for algo in ALGORITHMS}
    outcomes = {algo: run(spec) for algo, spec in specs.items()}
    return specs, outcomes


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_each_method_trains_and_is_evaluated(trained, algo):
    specs, outcomes = trained
    paths = RunPaths(specs[algo].run_dir)
    training = json.loads(paths.training.read_text())
    assert training["timesteps"] >= 1200
    assert paths.monitor.read_text().splitlines()[1] == "r,l,t,is_success,layout_seed"
    if evaluator_available():
        assert outcomes[algo] == "trained, result.json written"
        result = json.loads(paths.result.read_text())
        assert result["agents"][0]["algo"] == EVALUATOR_ALGOS[algo]


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["installed", "block"])
def test_every_agent_loads_with_the_stock_sb3_class(trained, mode):
    specs, _ = trained
    argv = []
    for algo, spec in specs.items():
        argv += [str(RunPaths(spec.run_dir).agent), STOCK_CLASSES[algo].__name__]
    env = dict(os.environ, PYTHONPATH=str(REPO))
    done = subprocess.run(
        [sys.executable, "-c", LOAD_WITH_STOCK_CLASSES, mode, *argv],
        cwd="/" if mode == "block" else REPO,
        env=env if mode == "installed" else {k: v for k, v in env.items() if k != "PYTHONPATH"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "loaded"


@pytest.mark.slow
def test_a_trained_run_without_result_is_only_evaluated(trained):
    if not evaluator_available():
        pytest.skip("auvbench.evaluate is not importable")
    specs, _ = trained
    paths = RunPaths(specs["et-ppo"].run_dir)
    trained_at = paths.agent.stat().st_mtime_ns
    paths.result.unlink()
    assert run(specs["et-ppo"]) == "trained before, result.json written"
    assert paths.agent.stat().st_mtime_ns == trained_at
    assert json.loads(paths.result.read_text())["agents"][0]["algo"] == "ppo"


@pytest.mark.slow
def test_a_run_killed_between_its_agent_and_its_training_record_trains_again(trained):
    """``train`` saves ``agent.zip`` before ``training.json``: a run killed between the two was once evaluated as
    "trained before", leaving a complete-looking run without its training record (``main_report`` then failed)."""
    if not evaluator_available():
        pytest.skip("auvbench.evaluate is not importable")
    specs, _ = trained
    paths = RunPaths(specs["et-sac"].run_dir)
    paths.training.unlink()
    paths.result.unlink()
    assert not is_run_complete(specs["et-sac"].run_dir)
    outcome = run(specs["et-sac"])
    assert not outcome.startswith("trained before") and outcome.endswith("result.json written"), outcome
    assert json.loads(paths.training.read_text())["timesteps"] > 0
    assert is_run_complete(specs["et-sac"].run_dir)
