"""Eq. 10-16 against hand-computed cases, on the functions and on a world."""

import math

import gymnasium as gym
import numpy as np
import pytest

from auvbench.dynamics import get_model
from auvbench.reward import (
    RewardConfig,
    event_reward,
    normalised_target_distance,
    obstacle_gain,
    obstacle_reward,
    progress_reward,
    reward_terms,
    target_reward,
    total_reward,
)
from auvbench.scenarios import get
from auvbench.world import World

DIAGONAL = math.hypot(110.0, 40.0)  # 117.047 m: the paper arena's largest |x| and |y|


def test_normalised_target_distance():
    """Eq. 10 at the start of a paper scenario: 95 / (117.047 - 1)."""
    assert normalised_target_distance(95.0, 110.0, 40.0, 1.0) == pytest.approx(95.0 / (DIAGONAL - 1.0))
    assert normalised_target_distance(95.0, 110.0, 40.0, 1.0) == pytest.approx(0.818633, abs=1e-6)


def test_target_reward():
    """Eq. 11: r_t = -k_t (rho_bar_t + |psi - oh| / pi)."""
    assert target_reward(0.5, 0.8, 0.0, 0.0) == pytest.approx(-0.4)
    assert target_reward(0.5, 0.8, math.pi / 2, 0.0) == pytest.approx(-0.5 * (0.8 + 0.5))
    # the heading error is wrapped: 350 deg off is 10 deg off
    assert target_reward(0.5, 0.0, math.radians(350.0), 0.0) == pytest.approx(-0.5 * 10.0 / 180.0)


def test_obstacle_gain_and_reward():
    """Eq. 13-14 with the paper's k_o1 = 0.05, k_o2 = 0.35."""
    assert obstacle_gain(0.05, 0.35, 1.0) == pytest.approx(0.4)
    assert obstacle_gain(0.05, 0.35, 0.0) == pytest.approx(0.05)
    assert obstacle_reward(0.4, 0.5, 0.25) == pytest.approx(-0.4 * (0.5 + 0.75))
    assert obstacle_reward(0.05, 1.0, -1.0) == pytest.approx(0.0)


def test_event_reward_once_and_per_step():
    """Eq. 15: -5 on entering an unsafe zone (once by default, per step if asked), -20, -20, +15."""
    once = RewardConfig()
    terms = event_reward(once, entered_unsafe=False, inside_unsafe=True, collision=False, out_of_bounds=False,
                         success=False)
    assert terms["unsafe"] == 0.0
    terms = event_reward(once, entered_unsafe=True, inside_unsafe=True, collision=True, out_of_bounds=False,
                         success=False)
    assert terms == {"unsafe": -5.0, "collision": -20.0, "out_of_bounds": 0.0, "success": 0.0}
    per_step = RewardConfig(unsafe_penalty_mode="per_step")
    terms = event_reward(per_step, entered_unsafe=False, inside_unsafe=True, collision=False, out_of_bounds=True,
                         success=False)
    assert terms == {"unsafe": -5.0, "collision": 0.0, "out_of_bounds": -20.0, "success": 0.0}
    terms = event_reward(once, entered_unsafe=False, inside_unsafe=False, collision=False, out_of_bounds=False,
                         success=True)
    assert terms["success"] == 15.0


def test_total_reward_is_the_sum():
    """Eq. 16."""
    assert total_reward({"target": -0.25, "obstacle": -0.5, "unsafe": -5.0}) == pytest.approx(-5.75)


def _world_with_vehicle_at(x: float, y: float, psi: float) -> World:
    world = World(get("SingleObstacle").layout(0), get_model("remus100"))
    world.vehicle = world.vehicle._replace(x=x, y=y, psi=psi)
    world.events = world._events(previous_unsafe=[False], previous_target_distance=None)
    return world


def test_reward_terms_inside_unsafe_zone():
    """Vehicle at (41, 0) heading 0, obstacle (45, 0) of radius 1.5: rho = 4 m (detected and unsafe).

    rho_bar_o = (4 - 1.5) / 4.5, alpha = 0, k_o = 0.4 -> r_o = -0.4 (0.4444 + 1);
    rho_t = 54 m -> r_t = -0.5 * 54 / 116.047.
    """
    terms = reward_terms(RewardConfig(), _world_with_vehicle_at(41.0, 0.0, 0.0))
    assert terms["obstacle"] == pytest.approx(-0.4 * ((1.0 - 2.5 / 4.5) + 1.0))
    assert terms["target"] == pytest.approx(-0.5 * 54.0 / (DIAGONAL - 1.0))
    assert terms["unsafe"] == -5.0  # entered from outside
    plain = reward_terms(RewardConfig(mode="plain"), _world_with_vehicle_at(41.0, 0.0, 0.0))
    assert plain["obstacle"] == pytest.approx(-0.05 * ((1.0 - 2.5 / 4.5) + 1.0))


def test_reward_terms_detected_but_safe_and_abeam():
    """Vehicle at (45, -5.5) heading 0: obstacle 5.5 m to starboard (alpha = +pi/2), detected, not unsafe."""
    terms = reward_terms(RewardConfig(), _world_with_vehicle_at(45.0, -5.5, 0.0))
    assert terms["obstacle"] == pytest.approx(-0.05 * ((1.0 - 4.0 / 4.5) + 0.5))
    assert terms["unsafe"] == 0.0


def test_reward_terms_nothing_detected():
    terms = reward_terms(RewardConfig(), _world_with_vehicle_at(0.0, 0.0, 0.0))
    assert terms["obstacle"] == 0.0
    assert terms["target"] == pytest.approx(-0.5 * 95.0 / (DIAGONAL - 1.0))


def test_reward_config_errors_name_the_field():
    with pytest.raises(ValueError, match="reward mode"):
        RewardConfig(mode="sparse")
    with pytest.raises(ValueError, match="k_o2"):
        RewardConfig(k_o2=-1.0)
    with pytest.raises(ValueError, match="k_o3"):
        RewardConfig.from_any({"k_o3": 1.0})


def test_progress_term_is_the_approach_times_k_p():
    """The progress term (not in the paper): k_p (rho_t before - rho_t after); 54 m -> 53 m with k_p 2 pays 2."""
    assert progress_reward(2.0, 54.0 - 53.0) == 2.0
    assert progress_reward(0.0, -0.75) == 0.0
    world = _world_with_vehicle_at(41.0, 0.0, 0.0)  # 54 m from the target (95, 0)
    world.vehicle = world.vehicle._replace(x=42.0)
    world.events = world._events(world.events.unsafe, world.events.target_distance)
    assert world.events.target_distance == 53.0 and world.events.approach == 1.0
    assert reward_terms(RewardConfig(k_p=2.0), world)["progress"] == 2.0
    assert reward_terms(RewardConfig(), world)["progress"] == 0.0  # the paper's reward has no progress term


def test_progress_terms_of_an_episode_sum_to_the_distance_gained():
    """Potential-based: the per-step terms telescope to k_p (rho_t at the start - rho_t at the end)."""
    env = gym.make("auvbench/RandomStatic-v2", reward_coefficients={"k_p": 0.5})
    _, info = env.reset(seed=3)
    tx, ty = env.unwrapped.layout.target
    start = math.hypot(tx - info["position"][0], ty - info["position"][1])
    total = 0.0
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(np.array([0.3], dtype=np.float32))
        total += info["reward_terms"]["progress"]
        if terminated or truncated:
            break
    end = math.hypot(tx - info["position"][0], ty - info["position"][1])
    assert total == pytest.approx(0.5 * (start - end), abs=1e-9)


def test_negative_progress_coefficient_is_refused():
    with pytest.raises(ValueError, match=r"k_p must be finite and >= 0, got -1\.0"):
        RewardConfig(k_p=-1.0)


def test_coefficient_vector_orders_the_values_by_coefficient_names():
    from auvbench.reward import COEFFICIENT_NAMES, coefficient_vector

    config = RewardConfig(
        k_t=0.1, k_o1=0.2, k_o2=0.3, unsafe_penalty=-4.0, collision_penalty=-5.0,
        out_of_bounds_penalty=-6.0, success_bonus=7.0, k_p=0.8,
    )  # fmt: skip
    assert COEFFICIENT_NAMES[-1] == "k_p"
    assert coefficient_vector(config) == (0.1, 0.2, 0.3, -4.0, -5.0, -6.0, 7.0, 0.8)
    assert coefficient_vector(RewardConfig(mode="plain", k_o2=0.3))[2] == 0.0  # k_o2 is not applied in plain mode


def test_coefficients_are_floats_and_must_be_numbers():
    config = RewardConfig(unsafe_penalty=-3, collision_penalty=-50, k_t=1)
    assert [type(getattr(config, name)) for name in ("unsafe_penalty", "collision_penalty", "k_t")] == [float] * 3
    assert (config.unsafe_penalty, config.collision_penalty, config.k_t) == (-3.0, -50.0, 1.0)
    with pytest.raises(ValueError, match="reward coefficient success_bonus must be a number, got '15'"):
        RewardConfig(success_bonus="15")
    with pytest.raises(ValueError, match="reward coefficient k_p must be a number, got True"):
        RewardConfig(k_p=True)


@pytest.mark.parametrize("value", [1e308, -1e7, float("nan"), float("-inf")])
def test_a_coefficient_that_could_make_a_return_infinite_is_refused(value):
    """``reward_coefficients={"k_t": 1e308}`` once ran every episode and failed only when the evaluator wrote a
    return of -inf; now the env refuses it in one line."""
    with pytest.raises(ValueError, match=r"^reward coefficient collision_penalty must be finite and at most 1e\+06"):
        RewardConfig(collision_penalty=value)
    assert RewardConfig(collision_penalty=-1e6).collision_penalty == -1e6


def test_named_terms_is_the_dict_of_the_names_and_values_in_order():
    from auvbench.reward import TERM_NAMES, named_terms

    values = [0.5 * index - 1.0 for index in range(len(TERM_NAMES))]
    terms = named_terms(values)
    assert list(terms.items()) == list(zip(TERM_NAMES, values))
    assert all(type(value) is float for value in terms.values())
