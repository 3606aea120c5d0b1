"""Several AUVs in one scenario: routes, mutual perception, collisions, removal (SPEC §6)."""

import math

import numpy as np
import pytest

from auvbench import perception as pc
from auvbench.multiagent import AUV_RADIUS, auv_layouts, parallel_env, routes
from auvbench.scenarios import PAPER_SCENARIOS, Scenario, ScenarioSpec, get

OPEN_WATER = Scenario("OpenWater", 0, "no obstacles", fixed=ScenarioSpec(name="OpenWater", obstacles=()))
STRAIGHT = np.zeros(1, dtype=np.float32)


@pytest.mark.parametrize("name", PAPER_SCENARIOS)
def test_routes_cross_at_the_midpoint_of_the_scenario_route(name):
    layout = get(name).layout(0)
    pairs = routes(layout, 3)
    assert pairs[0] == (layout.start, layout.target)
    for (x, y, psi), (tx, ty) in pairs:
        assert math.hypot(tx - x, ty - y) == pytest.approx(95.0)
        assert psi == pytest.approx(math.atan2(ty - y, tx - x))
        assert ((x + tx) / 2, (y + ty) / 2) == pytest.approx((47.5, 0.0))
    (_, (t1x, t1y)), (_, (t2x, t2y)) = pairs[1], pairs[2]
    assert (t1x, t1y) == pytest.approx((t2x, -t2y))  # mirror images across the scenario route


def test_each_auv_world_holds_the_others_as_obstacles():
    layout = get("DynamicObstacle").layout(0)
    layouts = auv_layouts(layout, 3)
    assert auv_layouts(layout, 1) == [layout]
    starts = [r[0] for r in routes(layout, 3)]
    for i, own in enumerate(layouts):
        assert own.start == starts[i]
        assert own.obstacles[:3] == layout.obstacles
        hulls = own.obstacles[3:]
        assert [h.position for h in hulls] == [s[:2] for j, s in enumerate(starts) if j != i]
        assert all(h.radius == AUV_RADIUS and h.motion is None for h in hulls)


def test_crossing_auvs_collide_and_are_rewarded_as_a_collision():
    env = parallel_env(OPEN_WATER, n_auvs=2)
    env.reset(seed=0)
    seen = False
    while env.agents:
        observations, rewards, terminations, _, infos = env.step(dict.fromkeys(env.agents, STRAIGHT))
        if env.agents:
            info = infos["auv_0"]
            distance = info["obstacle_distances"][0]
            detected = distance <= AUV_RADIUS + env.layout.sensor_range
            assert info["detected"] == [detected]
            if detected:  # the other AUV fills the event-triggered slot (Eq. 6, 8)
                seen = True
                expected = pc.normalised_distance(distance - AUV_RADIUS, env.layout.sensor_range)
                assert observations["auv_0"][4] == pytest.approx(expected, abs=1e-6)
    assert seen
    assert terminations == {"auv_0": True, "auv_1": True}
    for agent in ("auv_0", "auv_1"):
        assert infos[agent]["collision"] and not infos[agent]["is_success"]
        assert infos[agent]["reward_terms"]["collision"] == -20.0
        assert infos[agent]["obstacle_distances"][0] <= AUV_RADIUS + 0.5
        assert rewards[agent] == pytest.approx(sum(infos[agent]["reward_terms"].values()))


def test_a_finished_auv_leaves_agents_and_its_hull_stays():
    env = parallel_env(OPEN_WATER, n_auvs=2)
    env.reset(seed=0)
    port = np.array([-1.0], dtype=np.float32)  # auv_1 turns toward -y and leaves the arena at y = -40
    while "auv_1" in env.agents:
        _, _, terminations, _, infos = env.step({"auv_0": STRAIGHT, "auv_1": port})
        assert "auv_0" in env.agents
    assert terminations == {"auv_0": False, "auv_1": True} and infos["auv_1"]["out_of_bounds"]
    hull = infos["auv_1"]["position"]
    assert env.agents == ["auv_0"]
    for _ in range(3):
        _, _, _, _, infos = env.step({"auv_0": STRAIGHT})
        assert set(infos) == {"auv_0"}
        assert np.asarray(infos["auv_0"]["obstacle_positions"]).tolist() == [list(hull)]


def test_invalid_auv_counts_are_rejected():
    for n_auvs in (0, 4, 1.0):
        with pytest.raises(ValueError, match="n_auvs"):
            parallel_env("DynamicObstacle-v0", n_auvs=n_auvs)
    with pytest.raises(ValueError, match="n_auvs must be 1 on the random scenario RandomStatic-v0"):
        parallel_env("RandomStatic-v0", n_auvs=2)


def test_auv_agents_come_first_and_obstacle_agents_follow():
    env = parallel_env("DynamicObstacle-v0", n_auvs=3)
    env.reset(seed=0)
    assert env.agents == ["auv_0", "auv_1", "auv_2", "obstacle_0", "obstacle_1"]
    assert env.observation_space("obstacle_0").shape == (4 + 4 * 3,)
    scripted = parallel_env("DynamicObstacle-v0", n_auvs=2, obstacle_agents=False)
    scripted.reset(seed=0)
    assert scripted.possible_agents == scripted.agents == ["auv_0", "auv_1"]
