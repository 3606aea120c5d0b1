"""Moving obstacles as agents: agent sets, spaces, actions, observations (SPEC §6)."""

import dataclasses
import math

import numpy as np
import pytest

from auvbench.multiagent import parallel_env
from auvbench.scenarios import Scenario, get

STRAIGHT = np.zeros(1, dtype=np.float32)


def test_dynamic_obstacle_has_one_agent_per_moving_obstacle():
    env = parallel_env("DynamicObstacle-v0", n_auvs=1)
    observations, infos = env.reset(seed=0)
    assert env.agents == ["auv_0", "obstacle_0", "obstacle_1"] == env.possible_agents
    assert [infos[a]["obstacle_index"] for a in ("obstacle_0", "obstacle_1")] == [0, 2]
    assert [env.action_space(a).high[0] for a in ("obstacle_0", "obstacle_1")] == [np.float32(0.75), np.float32(0.6)]
    assert {env.observation_space(a).dtype for a in env.agents} == {env.action_space(a).dtype for a in env.agents}
    assert {env.observation_space(a).dtype for a in env.agents} == {np.dtype(np.float32)}  # SuperSuit pads them
    assert env.action_space("auv_0").shape == (1,)
    assert env.observation_space("auv_0").shape == (6,)
    assert env.observation_space("obstacle_0").shape == (4 + 4,)
    np.testing.assert_array_equal(observations["obstacle_0"], [25.0, 12.5, 0.0, -0.75, 0.0, 0.0, 0.0, 1.0])


def test_static_scenarios_have_no_obstacle_agents():
    for name in ("SingleObstacle-v0", "MultiObstacle-v0", "RandomStatic-v0", "RandomStatic-v3", "RandomStaticHard-v3"):
        env = parallel_env(name)
        env.reset(seed=1)
        assert env.possible_agents == env.agents == ["auv_0"]


@pytest.mark.parametrize("seed, moving", [(0, 3), (1, 1), (4, 2)])
def test_random_layouts_use_a_prefix_of_the_fixed_obstacle_agents(seed, moving):
    env = parallel_env("RandomDynamic-v0")
    env.reset(seed=seed)
    assert env.possible_agents == ["auv_0"] + [f"obstacle_{k}" for k in range(6)]
    assert env.agents == ["auv_0"] + [f"obstacle_{k}" for k in range(moving)]
    layout = get("RandomDynamic-v0").layout(seed)
    speeds = [o.motion.speed for o in layout.obstacles if o.motion is not None]
    assert [env.obstacle_motion(f"obstacle_{k}").speed for k in range(moving)] == speeds


BARRIER_DYNAMIC = [f"{family}-v{version}" for version in (1, 2, 3) for family in ("RandomDynamic", "RandomDynamicHard")]


@pytest.mark.parametrize("name", BARRIER_DYNAMIC)
def test_barrier_families_have_one_obstacle_agent_per_mover(name):
    """A barrier layout holds ``n_movers`` moving obstacles after its walls and plugs, whose number varies with the
    seed: every episode's agents are the possible agents, and ``obstacle_k`` is the layout's k-th mover."""
    scenario = get(name)
    env = parallel_env(name)
    assert env.possible_agents == ["auv_0"] + [f"obstacle_{k}" for k in range(scenario.random.n_movers)]
    assert env.possible_agents == ["auv_0", "obstacle_0"]
    assert env.action_space("obstacle_0").high[0] == np.float32(scenario.random.mover_speed[1])
    obstacle_counts = set()
    for seed in (*range(12), 9_999, 10_000, 10_999):
        _, infos = env.reset(seed=seed)
        assert env.agents == env.possible_agents, seed
        layout = scenario.layout(seed)
        movers = [i for i, o in enumerate(layout.obstacles) if o.motion is not None]
        assert [infos[f"obstacle_{k}"]["obstacle_index"] for k in range(len(movers))] == movers, seed
        assert [env.obstacle_motion(f"obstacle_{k}") for k in range(len(movers))] == [
            layout.obstacles[i].motion for i in movers
        ]
        obstacle_counts.add(len(layout.obstacles))
    assert len(obstacle_counts) > 1  # the mover's index moves with the walls


def test_possible_agents_of_random_dynamic_v3_are_its_episodes_agents():
    env = parallel_env("RandomDynamic-v3")
    for seed in range(20):
        env.reset(seed=seed)
        assert env.agents == env.possible_agents == ["auv_0", "obstacle_0"], seed
        for _ in range(3):
            env.step({"auv_0": STRAIGHT, "obstacle_0": np.zeros(2, dtype=np.float32)})
            assert env.agents == env.possible_agents, seed


def test_obstacle_velocity_is_clipped_by_norm_to_its_speed():
    env = parallel_env("DynamicObstacle-v0")
    env.reset(seed=0)
    _, _, _, _, infos = env.step({"auv_0": STRAIGHT, "obstacle_0": [3.0, 4.0], "obstacle_1": [0.1, 0.0]})
    x, y = infos["auv_0"]["obstacle_positions"][0]
    assert (x, y) == pytest.approx((25.0 + 0.6 * 0.75 * 0.5, 12.5 + 0.8 * 0.75 * 0.5))
    assert infos["auv_0"]["obstacle_positions"][2] == pytest.approx((86.0 + 0.1 * 0.5, -24.0))
    assert tuple(infos["auv_0"]["obstacle_positions"][1]) == (50.0, -1.5)  # static obstacles stay


def test_obstacle_observation_holds_its_state_and_the_auvs():
    env = parallel_env("DynamicObstacle-v0")
    env.reset(seed=0)
    observations, _, _, _, infos = env.step({"auv_0": STRAIGHT, "obstacle_0": [0.0, -0.75], "obstacle_1": [0.0, 0.6]})
    auv = infos["auv_0"]
    for agent, index, velocity in (("obstacle_0", 0, (0.0, -0.75)), ("obstacle_1", 2, (0.0, 0.6))):
        obs = observations[agent]
        assert env.observation_space(agent).contains(obs)
        assert obs.dtype == np.float32
        np.testing.assert_array_equal(obs[:2], np.asarray(auv["obstacle_positions"][index], dtype=np.float32))
        np.testing.assert_array_equal(obs[2:4], np.float32(velocity))
        np.testing.assert_array_equal(obs[4:7], np.float32([*auv["position"], auv["heading"]]))
        assert obs[7] == 1.0


def test_invalid_actions_name_the_agent():
    env = parallel_env("DynamicObstacle-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="obstacle_1"):
        env.step({"auv_0": STRAIGHT, "obstacle_0": [0.0, 0.0], "obstacle_1": [math.nan, 0.0]})
    with pytest.raises(ValueError, match="obstacle_0"):
        env.step({"auv_0": STRAIGHT, "obstacle_0": [0.0, 0.0, 1.0], "obstacle_1": [0.0, 0.0]})
    with pytest.raises(ValueError, match=r"missing \['obstacle_1'\]"):
        env.step({"auv_0": STRAIGHT, "obstacle_0": [0.0, 0.0]})
    with pytest.raises(ValueError, match=r"unknown agents \['auv0'\]"):
        env.step({"auv_0": STRAIGHT, "auv0": STRAIGHT, "obstacle_0": [0.0, 0.0], "obstacle_1": [0.0, 0.0]})
    with pytest.raises(ValueError, match="rudder"):
        env.step({"auv_0": [math.inf], "obstacle_0": [0.0, 0.0], "obstacle_1": [0.0, 0.0]})


def test_obstacle_agents_end_with_the_last_auv():
    env = parallel_env("DynamicObstacle-v0")
    env.reset(seed=0)
    still = {"obstacle_0": [0.0, 0.0], "obstacle_1": [0.0, 0.0]}
    while env.agents:
        _, rewards, terminations, truncations, _ = env.step({"auv_0": STRAIGHT, **still})
    assert terminations == {"auv_0": True, "obstacle_0": True, "obstacle_1": True}
    assert not any(truncations.values())
    assert rewards["obstacle_0"] == rewards["obstacle_1"] == 0.0


def test_time_limit_truncates_every_agent():
    short = dataclasses.replace(get("DynamicObstacle").fixed, max_episode_steps=3)
    env = parallel_env(Scenario("ShortDynamic", 0, "three steps", fixed=short))
    env.reset(seed=0)
    for _ in range(3):
        _, _, terminations, truncations, _ = env.step(
            {"auv_0": STRAIGHT, "obstacle_0": [0.0, 0.0], "obstacle_1": [0.0, 0.0]}
        )
    assert truncations == dict.fromkeys(["auv_0", "obstacle_0", "obstacle_1"], True)
    assert not any(terminations.values()) and env.agents == []


def test_spaces_are_cached_objects():
    env = parallel_env("RandomDynamic-v0", n_auvs=1)
    for agent in env.possible_agents:
        assert env.observation_space(agent) is env.observation_space(agent)
        assert env.action_space(agent) is env.action_space(agent)


def test_render_rgb_array():
    env = parallel_env("DynamicObstacle-v0", n_auvs=2, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    env.close()
