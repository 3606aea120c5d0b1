"""Where an episode on a barrier layout ends (baselines/episode_endings.py): roles read from the layout kernel's
order, the obstacle collided with found from the episode's minimum distances."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import auvbench  # noqa: F401  (registers the ids)
from auvbench.controllers import straight_ahead
from auvbench.scenarios import get
from baselines import episode_endings
from baselines.episode_endings import ending_names, ending_shares, episode_ending, obstacle_roles

BARRIER_IDS = ["RandomStatic-v3", "RandomDynamic-v3", "RandomStaticHard-v3", "RandomDynamicHard-v3", "RandomStatic-v1"]


@pytest.mark.parametrize("name", BARRIER_IDS)
def test_the_roles_follow_the_kernel_walls_then_plugs_then_movers(name):
    scenario = get(name)
    config = scenario.random
    for seed in [0, 1, 2, 9999, 10000, 10500, 10999]:
        layout = scenario.layout(seed)
        roles = obstacle_roles(layout, config)
        assert len(roles) == len(layout.obstacles)
        xs = {}
        for role, obstacle in zip(roles, layout.obstacles):
            xs.setdefault(role, []).append(obstacle.position[0])
            assert (role == "mover") == (obstacle.motion is not None)
        walls = [np.array(xs[f"wall {b}"]) for b in range(1, config.n_barriers + 1)]
        for wall_xs in walls:  # one wall: centres within the jitter of one x, from one arena edge to the other
            assert wall_xs.max() - wall_xs.min() <= 2 * config.jitter
        centres = [w.mean() for w in walls]
        assert centres == sorted(centres)
        for b in range(1, max(config.n_barriers - 1, 1) + 1):  # the plug past wall b, before the next wall
            (plug_x,) = xs[f"plug {b}"]
            assert centres[b - 1] < plug_x < (centres[b] if b < len(centres) else np.inf)


def test_the_columns_follow_the_course():
    assert ending_names(get("RandomDynamic-v3").random) == (
        "success",
        "collision: wall 1",
        "collision: plug 1",
        "collision: mover",
        "collision: wall 2",
        "collision: plug 2",
        "collision: wall 3",
        "out of bounds",
        "time-out",
    )
    assert "collision: mover" not in ending_names(get("RandomStatic-v3").random)


def _episode(seed: int, **flags) -> dict:
    layout = get("RandomStatic-v3").layout(seed)
    far = [1e3] * len(layout.obstacles)
    return {"seed": seed, "success": False, "collision": False, "out_of_bounds": False, "min_distance": far, **flags}


def test_a_collision_is_named_by_the_obstacle_within_its_collision_radius():
    layout = get("RandomStatic-v3").layout(10000)
    roles = obstacle_roles(layout, get("RandomStatic-v3").random)
    plug = roles.index("plug 2")
    episode = _episode(10000, collision=True)
    radius = layout.collision_radius(layout.obstacles[plug])
    episode["min_distance"][plug] = radius - 0.3
    assert episode_ending(episode, layout, roles) == "collision: plug 2"
    episode["min_distance"][plug] = radius + 4e-7  # on the circle, as a record rounded to 6 decimals can read
    assert episode_ending(episode, layout, roles) == "collision: plug 2"
    wall = roles.index("wall 2")
    episode["min_distance"][wall] = layout.collision_radius(layout.obstacles[wall]) - 0.1  # both: the deeper one
    episode["min_distance"][plug] = radius - 0.2
    assert episode_ending(episode, layout, roles) == "collision: plug 2"
    episode["min_distance"][wall] = episode["min_distance"][plug] = 1e3
    with pytest.raises(ValueError, match="layout seed 10000: a collision with no obstacle within its collision radius"):
        episode_ending(episode, layout, roles)


def test_success_out_of_bounds_and_the_step_limit():
    layout = get("RandomStatic-v3").layout(10000)
    roles = obstacle_roles(layout, get("RandomStatic-v3").random)
    assert episode_ending(_episode(10000, success=True), layout, roles) == "success"
    assert episode_ending(_episode(10000, out_of_bounds=True), layout, roles) == "out of bounds"
    assert episode_ending(_episode(10000), layout, roles) == "time-out"


def test_holding_the_rudder_at_zero_ends_at_the_first_wall_or_the_arena_edge_and_the_shares_sum_to_one():
    env = gym.make("auvbench/RandomStatic-v3")
    episodes = []
    for seed in range(10000, 10020):
        env.reset(seed=seed)
        while True:
            _, _, terminated, truncated, info = env.step(straight_ahead())
            if terminated or truncated:
                break
        episodes.append(
            {
                "seed": seed,
                "success": info["is_success"],
                "collision": info["collision"],
                "out_of_bounds": info["out_of_bounds"],
                "min_distance": info["min_distance"].tolist(),
            }
        )
    result = {"scenario": {"id": "auvbench/RandomStatic-v3"}, "per_agent": [{"episodes": episodes}]}
    shares = ending_shares(result)
    assert sum(shares.values()) == pytest.approx(1.0)
    assert shares["success"] == 0.0
    # on the drawn heading (within 45 degrees of the channel) the first wall is in the way, else the arena's edge
    assert shares["collision: wall 1"] > 0.5 and shares["collision: wall 1"] + shares["out of bounds"] >= 0.9
    assert shares["time-out"] == 0.0


def test_a_scenario_without_walls_is_refused():
    result = {"scenario": {"id": "auvbench/RandomStatic-v0"}, "per_agent": [{"episodes": []}]}
    with pytest.raises(ValueError, match="RandomStatic-v0 is not a barrier scenario"):
        episode_endings.ending_shares(result)


def test_the_pass_rates_divide_each_ending_by_the_episodes_that_reached_its_obstacle():
    config = get("RandomStatic-v3").random
    names = ending_names(config)
    shares = dict.fromkeys(names, 0.0)
    shares.update({"success": 0.1, "collision: wall 1": 0.5, "collision: plug 1": 0.1, "collision: wall 3": 0.2})
    shares["out of bounds"] = 0.1
    rates = episode_endings.pass_rates(shares, config)
    assert rates == pytest.approx({"wall 1": 0.5, "plug 1": 0.8, "wall 2": 1.0, "plug 2": 1.0, "wall 3": 0.5})
    shares.update({"collision: wall 1": 1.0, "collision: plug 1": 0.0, "collision: wall 3": 0.0, "success": 0.0})
    shares["out of bounds"] = 0.0
    rates = episode_endings.pass_rates(shares, config)
    assert rates["wall 1"] == 0.0 and np.isnan(rates["plug 1"])  # nothing got past the first wall
