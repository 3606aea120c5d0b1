"""Every ``gymnasium.register`` call of auvbench, one per registered scenario (SPEC §5)."""

from __future__ import annotations

import gymnasium as gym

from auvbench.scenarios import get, names


def register_envs() -> None:
    """Register ``auvbench/<Scenario>-v<version>`` for every scenario of the registry (idempotent)."""
    for versioned_name in names():
        scenario = get(versioned_name)
        if scenario.gym_id in gym.registry:
            continue
        gym.register(
            id=scenario.gym_id,
            entry_point="auvbench.env:AUVEnv",
            vector_entry_point="auvbench.vector_env:AUVVectorEnv",
            kwargs={"scenario": scenario.versioned_name},
            max_episode_steps=scenario.max_episode_steps,
        )
