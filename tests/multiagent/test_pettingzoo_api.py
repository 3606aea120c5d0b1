"""PettingZoo's own API tests on every registered scenario and on several AUVs (SPEC §6)."""

import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

from auvbench.multiagent import env, parallel_env
from auvbench.scenarios import PAPER_SCENARIOS, names

# By design, not defects: AUVs and obstacles have different spaces, and a random layout with fewer moving obstacles
# than the family's maximum leaves some possible_agents out of the episode.
pytestmark = [
    pytest.mark.filterwarnings("ignore:Agents have different observation space sizes"),
    pytest.mark.filterwarnings("ignore:Observations are different shapes"),
    pytest.mark.filterwarnings("ignore:No agents present but not all possible_agents"),
]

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
