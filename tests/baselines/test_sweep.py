"""The sweep runner: local pool, Ray, skipping and resuming runs (baselines/sweep.py, SPEC §8)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from baselines.sweep import SCENARIO_GROUPS, build_parser, expand, specs_from_args, sweep
from baselines.train import RunPaths, RunSpec

CONFIGS = Path(__file__).parent / "configs"
REPO = Path(__file__).resolve().parents[2]


def tiny_specs(out: Path, seeds=(0, 1)) -> list[RunSpec]:
    return [
        RunSpec("et-sac", "Pendulum-v1", seed, out=out, episodes=None, timesteps=300, config_dir=CONFIGS)
        for seed in seeds
    ]


def test_groups_expand_to_the_paper_scenarios_and_all_methods():
    args = build_parser().parse_args(["--algos", "all", "--scenarios", "paper", "--seeds", "0", "1", "2"])
    specs = specs_from_args(args)
    assert len(specs) == 4 * 3 * 3 == 36
    assert {s.scenario for s in specs} == set(SCENARIO_GROUPS["paper"])
    assert {s.episodes for s in specs} == {500}
    assert expand(["paper", "auvbench/SingleObstacle-v0"], SCENARIO_GROUPS) == SCENARIO_GROUPS["paper"]


def test_an_unknown_method_is_named():
    args = build_parser().parse_args(["--algos", "et-td3"])
    with pytest.raises(ValueError, match="unknown method 'et-td3'"):
        specs_from_args(args)


@pytest.mark.slow
def test_a_tiny_sweep_runs_on_the_local_pool_then_skips_complete_runs(tmp_path):
    outcomes = sweep(tiny_specs(tmp_path), workers=2, progress=False)
    assert sorted(o.message for o in outcomes) == ["trained", "trained"]
    for spec in tiny_specs(tmp_path):
        assert json.loads(RunPaths(spec.run_dir).training.read_text())["timesteps"] == 300
    again = sweep(tiny_specs(tmp_path), workers=2, progress=False)
    assert [o.message for o in again] == ["skipped (complete)"] * 2


@pytest.mark.slow
def test_a_tiny_sweep_runs_on_a_local_ray_cluster(tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is optional: pip install 'auvbench[ray]'")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        outcomes = sweep(tiny_specs(tmp_path), backend="ray", progress=False)
    finally:
        ray.shutdown()
    assert sorted(o.message for o in outcomes) == ["trained", "trained"]
    for spec in tiny_specs(tmp_path):
        assert RunPaths(spec.run_dir).agent.is_file()


@pytest.mark.slow
def test_a_run_killed_after_a_checkpoint_is_resumed_by_the_sweep(tmp_path):
    spec = RunSpec("et-sac", "Pendulum-v1", 0, out=tmp_path, episodes=4, checkpoint_every=1, config_dir=CONFIGS)
    paths = RunPaths(spec.run_dir)
    command = [sys.executable, "-m", "baselines.train", "--algo", "et-sac", "--scenario", "Pendulum-v1"]
    command += ["--seed", "0", "--out", str(tmp_path), "--episodes", "4", "--checkpoint-every", "1"]
    command += ["--config-dir", str(CONFIGS)]
    env = dict(os.environ, PYTHONPATH=str(REPO))
    process = subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while not (paths.checkpoints / "latest.json").is_file():
            assert process.poll() is None, process.stderr.read().decode()
            assert time.monotonic() < deadline, "no checkpoint within 60 s"
            time.sleep(0.05)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
        process.stderr.close()
    assert not paths.agent.exists()
    before = pd.read_csv(paths.monitor, skiprows=1)
    checkpointed = json.loads((paths.checkpoints / "latest.json").read_text())["folder"]
    resumed_from = int(checkpointed.removeprefix("ep"))
    assert 1 <= resumed_from < 4

    outcomes = sweep([spec], workers=1, progress=False)

    assert [o.message for o in outcomes] == [f"resumed from episode {resumed_from}"]
    after = pd.read_csv(paths.monitor, skiprows=1)
    assert len(after) == 4  # the count continued from the checkpoint instead of restarting
    pd.testing.assert_frame_equal(after.iloc[:resumed_from], before.iloc[:resumed_from])
    training = json.loads(paths.training.read_text())
    assert training == training | {"episodes": 4, "timesteps": 800, "resumed_from_episode": resumed_from}
