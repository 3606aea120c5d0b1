"""One training run: folder layout, budget, seeding, checkpoints (baselines/train.py, SPEC §8)."""

import json
import zipfile
from pathlib import Path

import pandas as pd
import pytest
import yaml

from baselines.checkpoint import latest_checkpoint
from baselines.train import RunPaths, RunSpec, main, run, train

CONFIGS = Path(__file__).parent / "configs"


def spec(tmp_path, **kwargs) -> RunSpec:
    defaults = {"algo": "et-sac", "scenario": "Pendulum-v1", "seed": 0, "out": tmp_path, "config_dir": CONFIGS}
    return RunSpec(**(defaults | kwargs))


def monitor(paths: RunPaths) -> pd.DataFrame:
    return pd.read_csv(paths.monitor, skiprows=1)


def test_run_folder_holds_config_monitor_checkpoint_and_agent(tmp_path):
    run_spec = spec(tmp_path, episodes=2, checkpoint_every=1)
    assert run(run_spec) == "trained"
    paths = RunPaths(tmp_path / "Pendulum-v1" / "et-sac" / "seed0")
    assert run_spec.run_dir == paths.root
    config = yaml.safe_load(paths.config.read_text())
    assert config["episodes"] == 2 and config["timesteps"] == 400 and config["max_episode_steps"] == 200
    assert config["hyperparameters"]["policy_kwargs"] == {"net_arch": [16, 16]}
    assert config["versions"]["stable_baselines3"]
    assert len(monitor(paths)) == 2
    training = json.loads(paths.training.read_text())
    assert training["episodes"] == 2 and training["timesteps"] == 400
    checkpoint = latest_checkpoint(paths.checkpoints)
    # the last episode ends training before its checkpoint is due
    assert checkpoint.episodes_done == 1 and checkpoint.num_timesteps == 200
    assert {p.name for p in checkpoint.folder.iterdir()} == {"model.zip", "replay_buffer.pkl", "state.json"}
    members = zipfile.ZipFile(paths.agent).namelist()
    assert "policy.pth" in members
    assert run(run_spec) == "skipped (complete)"


def test_the_final_agent_carries_no_optimizer_moments(tmp_path):
    import torch

    run_spec = spec(tmp_path, episodes=2, checkpoint_every=1)
    train(run_spec)
    paths = RunPaths(run_spec.run_dir)
    checkpoint_zip = latest_checkpoint(paths.checkpoints).folder / "model.zip"
    with zipfile.ZipFile(paths.agent) as archive, archive.open("critic.optimizer.pth") as stream:
        final_state = torch.load(stream, weights_only=True)
    with zipfile.ZipFile(checkpoint_zip) as archive, archive.open("critic.optimizer.pth") as stream:
        checkpoint_state = torch.load(stream, weights_only=True)
    assert final_state["state"] == {} and final_state["param_groups"]
    assert checkpoint_state["state"]  # the checkpoint keeps Adam's moments to resume exactly
    assert paths.agent.stat().st_size < checkpoint_zip.stat().st_size


def test_the_timestep_budget_overrides_the_episode_budget(tmp_path):
    summary = train(spec(tmp_path, episodes=None, timesteps=300))
    assert summary["timesteps"] == 300 and summary["episodes"] == 1


def test_the_same_seed_gives_the_same_run_and_another_seed_another(tmp_path):
    rewards = []
    for out, seed in [("a", 0), ("b", 0), ("c", 1)]:
        run_spec = spec(tmp_path / out, seed=seed, episodes=2)
        train(run_spec)
        rewards.append(monitor(RunPaths(run_spec.run_dir))["r"].tolist())
    assert rewards[0] == rewards[1]
    assert rewards[0] != rewards[2]


def test_resuming_with_other_settings_is_refused(tmp_path):
    train(spec(tmp_path, episodes=2, checkpoint_every=1))
    RunPaths(spec(tmp_path).run_dir).agent.unlink()
    with pytest.raises(ValueError, match=r"other settings .*episodes"):
        train(spec(tmp_path, episodes=3, checkpoint_every=1))


def test_cli_rejects_an_unknown_method(capsys):
    with pytest.raises(SystemExit):
        main(["--algo", "et-td3", "--scenario", "Pendulum-v1", "--seed", "0"])
    assert "invalid choice: 'et-td3'" in capsys.readouterr().err


def test_result_files_are_named_relative_to_the_working_directory_when_inside_it(tmp_path, monkeypatch):
    from baselines.train import shown_path

    monkeypatch.chdir(tmp_path / "..")
    inside = tmp_path / "runs" / "agent.zip"
    assert shown_path(inside) == f"{tmp_path.name}/runs/agent.zip"
    monkeypatch.chdir(tmp_path)
    outside = tmp_path.parent / "elsewhere" / "agent.zip"
    assert shown_path(outside) == str(outside)


def test_et_ppo_steps_n_envs_of_the_batched_vec_env_into_one_monitor_log(tmp_path):
    """A config's n_envs (ET-PPO only) trains on auvbench.sb3.make_vec_env; config.yml records it."""
    (tmp_path / "configs").mkdir()
    text = (CONFIGS / "et-ppo.yml").read_text().replace("  n_steps: 128\n", "  n_envs: 4\n  n_steps: 32\n")
    (tmp_path / "configs" / "et-ppo.yml").write_text(text)
    run_spec = spec(
        tmp_path,
        algo="et-ppo",
        scenario="auvbench/SingleObstacle-v0",
        episodes=6,
        config_dir=tmp_path / "configs",
        evaluate=False,
    )
    train(run_spec)
    paths = RunPaths(run_spec.run_dir)
    config = yaml.safe_load(paths.config.read_text())
    assert config["hyperparameters"]["n_envs"] == 4 and config["hyperparameters"]["n_steps"] == 32
    log = monitor(paths)
    assert list(log.columns) == ["r", "l", "t", "is_success", "layout_seed"]
    assert len(log) >= 6  # the last step may end more than one of the 4 envs' episodes
    assert json.loads(paths.training.read_text())["episodes"] == len(log)


def test_n_envs_is_for_et_ppo_only(tmp_path):
    from baselines.config import load_hyperparameters

    (tmp_path / "et-sac.yml").write_text("default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  n_envs: 4\n")
    with pytest.raises(ValueError, match=r"n_envs is for \['et-ppo'\] only, not et-sac"):
        load_hyperparameters("et-sac", "Pendulum-v1", tmp_path)
    (tmp_path / "et-ppo.yml").write_text("default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  n_envs: 0\n")
    with pytest.raises(ValueError, match="n_envs must be an integer >= 1, got 0"):
        load_hyperparameters("et-ppo", "Pendulum-v1", tmp_path)
