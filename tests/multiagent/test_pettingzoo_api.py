"""PettingZoo's own API tests on every registered scenario and on several AUVs (SPEC §6)."""

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

from auvbench.multiagent import env, parallel_env
from auvbench.scenarios import PAPER_SCENARIOS, names

# By design, not defects: AUVs and obstacles have different spaces, and a random layout with fewer moving obstacles
# than the family's maximum (v0 only) leaves some possible_agents out of the episode.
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


# The ids whose layouts all hold the same moving obstacles (docs/multiagent.md, "SuperSuit").
SUPERSUIT_RECIPE_IDS = ("DynamicObstacle-v0", "RandomStatic-v3", "RandomDynamic-v3", "RandomDynamicHard-v3")


def _supersuit_recipe(name: str):
    """The README's SuperSuit recipe: every agent padded to one space, black death, one vector env."""
    ss = pytest.importorskip("supersuit")  # the peers extra
    everyone = ss.black_death_v3(ss.pad_action_space_v0(ss.pad_observations_v0(parallel_env(name))))
    return ss.pettingzoo_env_to_vec_env_v1(everyone)


@pytest.mark.parametrize("name", SUPERSUIT_RECIPE_IDS)
def test_supersuit_recipe_vectorises_every_possible_agent(name):
    venv = _supersuit_recipe(name)
    observations, _ = venv.reset(seed=0)
    assert venv.num_envs == len(parallel_env(name).possible_agents) == observations.shape[0]
    actions = np.zeros((venv.num_envs, *venv.action_space.shape), dtype=np.float32)
    for _ in range(5):
        observations, rewards, terminations, truncations, _ = venv.step(actions)
        assert not (terminations.any() or truncations.any())
    assert observations.shape[0] == rewards.shape[0] == venv.num_envs


def test_supersuit_recipe_rejects_a_v0_layout_with_fewer_movers_than_possible_agents():
    """Seed 0 of RandomDynamic-v0 has 3 of the family's at most 6 moving obstacles: black death pads only agents that
    finish, so the vector env finds 3 agents missing at reset (the documented limit; obstacle_agents=False works)."""
    with pytest.raises(AssertionError, match="agent death"):
        _supersuit_recipe("RandomDynamic-v0").reset(seed=0)
