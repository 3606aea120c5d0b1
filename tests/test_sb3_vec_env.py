"""``auvbench.sb3.make_vec_env``: SB3's VecEnv over the native batched env, step by step as DummyVecEnv + Monitor."""

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor

from auvbench.sb3 import MONITOR_KEYWORDS, make_vec_env

REPO = Path(__file__).resolve().parents[1]
IDS = ["auvbench/SingleObstacle-v0", "auvbench/DynamicObstacle-v0", "auvbench/RandomStatic-v1"]


def reference(env_id: str, n_envs: int, seed: int, **env_kwargs) -> VecEnv:
    """What an SB3 user builds: DummyVecEnv of gym.make envs in Monitor with the project's info_keywords."""
    return sb3_make_vec_env(
        env_id,
        n_envs=n_envs,
        seed=seed,
        env_kwargs=env_kwargs,
        wrapper_class=lambda env: Monitor(env, info_keywords=MONITOR_KEYWORDS),
        vec_env_cls=DummyVecEnv,
    )


def actions(rng: np.random.Generator, n_envs: int) -> np.ndarray:
    """Random rudder commands, env 0 amidships (the straight line: it runs into the first obstacle)."""
    out = rng.uniform(-1, 1, (n_envs, 1)).astype(np.float32)
    out[0] = 0.0
    return out


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("limit", [None, 60])
def test_every_step_equals_dummy_vec_env_of_monitored_gym_make_envs(env_id, limit):
    n, ends, truncations = 4, 0, 0
    kwargs = {} if limit is None else {"max_episode_steps": limit}
    ours, theirs = make_vec_env(env_id, n, seed=7, **kwargs), reference(env_id, n, seed=7, **kwargs)
    np.testing.assert_allclose(ours.reset(), theirs.reset(), atol=1e-6)
    rng = np.random.default_rng(0)
    for _ in range(500):
        action = actions(rng, n)
        obs, rewards, dones, infos = ours.step(action)
        obs_r, rewards_r, dones_r, infos_r = theirs.step(action)
        np.testing.assert_allclose(obs, obs_r, atol=1e-6)
        np.testing.assert_allclose(rewards, rewards_r, atol=1e-6)
        assert rewards.dtype == rewards_r.dtype and np.array_equal(dones, dones_r)
        for info, info_r in zip(infos, infos_r, strict=True):
            assert {key: info[key] for key in MONITOR_KEYWORDS} == {key: info_r[key] for key in MONITOR_KEYWORDS}
        for i in np.flatnonzero(dones):
            ends += 1
            info, info_r = infos[i], infos_r[i]
            np.testing.assert_allclose(info["terminal_observation"], info_r["terminal_observation"], atol=1e-6)
            assert info["TimeLimit.truncated"] == info_r["TimeLimit.truncated"]
            truncations += info["TimeLimit.truncated"]
            episode, episode_r = info["episode"], info_r["episode"]
            assert set(episode) == set(episode_r) == {"r", "l", "t", *MONITOR_KEYWORDS}
            assert episode["r"] == pytest.approx(episode_r["r"], abs=1e-5)
            assert {k: episode[k] for k in ("l", *MONITOR_KEYWORDS)} == {
                k: episode_r[k] for k in ("l", *MONITOR_KEYWORDS)
            }
            if "min_distance" in info_r:  # the single env adds it at its scenario's limit, not at a shorter make's
                np.testing.assert_allclose(info["min_distance"], info_r["min_distance"], atol=1e-9)
    assert ends >= 8 and (limit is None or truncations >= 1)  # autoresets (and a time limit) were exercised


def test_the_vec_env_interface():
    venv = make_vec_env("auvbench/RandomStatic-v1", 3, seed=0)
    assert isinstance(venv, VecEnv) and venv.num_envs == 3
    obs = venv.reset()
    assert obs.shape == (3, *venv.observation_space.shape) and obs.dtype == venv.observation_space.dtype
    assert all(venv.observation_space.contains(row) for row in obs)
    obs, rewards, dones, infos = venv.step(np.zeros((3, 1), dtype=np.float32))
    assert rewards.shape == (3,) and rewards.dtype == np.float32 and dones.dtype == bool
    assert isinstance(infos, list) and len(infos) == 3 and all(isinstance(info, dict) for info in infos)
    assert venv.env_is_wrapped(Monitor) == [True] * 3 and venv.env_is_wrapped(gym.Wrapper) == [False] * 3
    assert venv.get_attr("num_envs") == [3, 3, 3]
    with pytest.raises(NotImplementedError, match="rows of one batched env"):
        venv.env_method("reset")
    with pytest.raises(ValueError, match="sets autoreset_mode"):
        make_vec_env("auvbench/RandomStatic-v1", 2, autoreset_mode="NextStep")


def test_seeding_as_sb3():
    first = make_vec_env("auvbench/RandomStatic-v1", 4, seed=11)
    again = make_vec_env("auvbench/RandomStatic-v1", 4)
    again.seed(11)
    assert np.array_equal(first.reset(), again.reset())
    assert [info["layout_seed"] for info in first.reset_infos] == [11, 12, 13, 14]
    first.set_options({"layout_seed": 5})
    first.reset()
    assert [info["layout_seed"] for info in first.reset_infos] == [5, 5, 5, 5]


def test_vec_monitor_on_top_records_the_same_episodes():
    venv = VecMonitor(make_vec_env("auvbench/SingleObstacle-v0", 3, seed=1), info_keywords=MONITOR_KEYWORDS)
    venv.reset()
    rng = np.random.default_rng(1)
    seen = 0
    for _ in range(400):
        _, _, dones, infos = venv.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
        for i in np.flatnonzero(dones):
            seen += 1
            assert infos[i]["episode"]["l"] >= 1 and "is_success" in infos[i]["episode"]
    assert seen >= 3


def test_ppo_trains_on_16_envs_and_its_monitor_log_is_evaluated(tmp_path):
    venv = make_vec_env("auvbench/SingleObstacle-v0", 16, seed=0, monitor_file=str(tmp_path / "monitor.csv"))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=2, seed=0, device="cpu")
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(3072)  # 192 steps per env: past the first episode ends
    assert model.num_timesteps == 3072
    assert any(not np.array_equal(a.numpy(), b.detach().numpy()) for a, b in zip(before, model.policy.parameters()))
    assert len(model.ep_info_buffer) >= 1 and {"r", "l", "t"} <= set(model.ep_info_buffer[0])
    venv.close()
    lines = (tmp_path / "monitor.csv").read_text().splitlines()
    assert lines[1] == "r,l,t,is_success,layout_seed" and len(lines) - 2 == len(model.ep_info_buffer)
    model.save(tmp_path / "agent.zip")
    argv = [sys.executable, "-m", "auvbench.evaluate", "agent.zip", "--scenario", "SingleObstacle", "--logs",
            "monitor.csv", "--no-progress", "--json"]  # fmt: skip
    done = subprocess.run(
        argv, cwd=tmp_path, capture_output=True, text=True, env={"PYTHONPATH": str(REPO)}, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
