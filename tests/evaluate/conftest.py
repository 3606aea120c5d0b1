"""Tiny SB3 agents trained on an auvbench scenario, shared by the evaluation tests."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

import auvbench  # noqa: F401  (registers the scenarios)

SCENARIO = "auvbench/SingleObstacle-v0"

AGENT_SPECS = {
    "sac_default": ("sac", {}),
    "sac_64x64": ("sac", {"net_arch": [64, 64]}),
    "sac_custom": ("sac", {"net_arch": {"pi": [32, 16], "qf": [48]}, "activation_fn": "Tanh"}),
    "ppo_default": ("ppo", {}),
    "ppo_custom": ("ppo", {"net_arch": {"pi": [24], "vf": [8]}, "activation_fn": "ReLU", "ortho_init": False}),
}
"""Name -> (algorithm, policy_kwargs; activation_fn given by its torch.nn name)."""


def train_agent(algo: str, policy_kwargs: dict, path: Path, steps: int = 120, env: gym.Env | None = None) -> Path:
    """Train an SB3 agent for a few steps (enough to move its weights off their initial values) and save it."""
    import torch
    from stable_baselines3 import PPO, SAC

    torch.set_num_threads(1)
    kwargs = dict(policy_kwargs)
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = getattr(torch.nn, kwargs["activation_fn"])
    env = env or gym.make(SCENARIO)
    if algo == "sac":
        model = SAC("MlpPolicy", env, learning_starts=60, batch_size=32, policy_kwargs=kwargs, seed=0)
    else:
        model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=2, policy_kwargs=kwargs, seed=0)
    model.learn(steps)
    model.save(path)
    return path


@pytest.fixture(scope="session")
def agent_zips(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Every agent of ``AGENT_SPECS``, trained once per test session."""
    folder = tmp_path_factory.mktemp("agents")
    return {name: train_agent(algo, kwargs, folder / f"{name}.zip") for name, (algo, kwargs) in AGENT_SPECS.items()}
