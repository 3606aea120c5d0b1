"""PettingZoo's own API tests on every registered scenario and on several AUVs (SPEC §6)."""

import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

from auvbench.multiagent import env, parallel_env
from auvbench.scenarios import PAPER_SCENARIOS, names

CONFIGURATIONS = (
    [{"scenario": name} for name in names()]
    + [{"scenario": name, "n_auvs": 2} for name in PAPER_SCENARIOS]
    + [{"scenario": "DynamicObstacle-v0", "n_auvs": 3}, {"scenario": "RandomDynamic-v0", "obstacle_agents": False}]
    + [{"scenario": "DynamicObstacle-v0", "n_auvs": 2, "obstacle_agents": False, "observation": "oracle"}]
)


def _id(config: dict) -> str:
    return "-".join(f"{value}" for value in config.values())


@pytest.mark.parametrize("config", CONFIGURATIONS, ids=_id)
def test_parallel_api(config):
    parallel_api_test(parallel_env(**config), num_cycles=1000)


@pytest.mark.parametrize("config", CONFIGURATIONS, ids=_id)
def test_parallel_seed(config):
    parallel_seed_test(lambda: parallel_env(**config))


@pytest.mark.parametrize("config", CONFIGURATIONS, ids=_id)
def test_aec_api(config):
    api_test(env(**config), num_cycles=1000)
