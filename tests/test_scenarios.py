"""Scenario specs, the registry and the random generators (SPEC §5)."""

import json
import math

import pytest

from auvbench import scenarios
from auvbench.scenarios import Motion, Obstacle, ScenarioSpec
from auvbench.scenarios.random_layouts import corridor_exists, straight_line_collides

PAPER_OBSTACLES = {
    "SingleObstacle": [(45.0, 0.0)],
    "MultiObstacle": [(25.0, 1.5), (50.0, -1.5), (72.0, 1.5)],
    "DynamicObstacle": [(25.0, 12.5), (50.0, -1.5), (86.0, -24.0)],
}


def test_registry_names_and_lookup():
    names = scenarios.names()
    for name in ("SingleObstacle-v0", "MultiObstacle-v0", "DynamicObstacle-v0", "RandomStatic-v0", "RandomDynamic-v0"):
        assert name in names
    assert scenarios.get("SingleObstacle") is scenarios.get("auvbench/SingleObstacle-v0")
    assert scenarios.get("SingleObstacle-v0").gym_id == "auvbench/SingleObstacle-v0"
    with pytest.raises(KeyError, match="SingleObstacel"):
        scenarios.get("SingleObstacel")
    with pytest.raises(KeyError, match="v7"):
        scenarios.get("SingleObstacle-v7")
    assert set(scenarios.VERSION_HISTORY) == set(names)


@pytest.mark.parametrize("name", sorted(PAPER_OBSTACLES))
def test_paper_scenarios_have_the_spec_numbers(name):
    layout = scenarios.get(name).layout(0)
    assert [o.position for o in layout.obstacles] == PAPER_OBSTACLES[name]
    assert layout.target == (95.0, 0.0) and layout.target_radius == 1.0
    assert layout.start == (0.0, 0.0, 0.0)
    assert (layout.arena.x_min, layout.arena.x_max, layout.arena.y_min, layout.arena.y_max) == (-10, 110, -40, 40)
    assert layout.max_episode_steps == 300 and layout.dt == 0.5 and layout.substeps == 5
    for obstacle in layout.obstacles:
        assert obstacle.radius == 1.5
        assert layout.collision_radius(obstacle) == 2.0
        assert layout.unsafe_radius(obstacle) == 4.0
        assert layout.detection_radius(obstacle) == 6.0


def test_dynamic_obstacle_motions():
    first, second, third = scenarios.get("DynamicObstacle").layout(0).obstacles
    assert second.motion is None
    assert first.motion == Motion(end_a=(25.0, 15.0), end_b=(25.0, -15.0), speed=0.75, toward="b")
    assert third.motion == Motion(end_a=(86.0, -24.0), end_b=(58.0, 24.0), speed=0.6, toward="b")


@pytest.mark.parametrize("name", scenarios.names())
def test_layouts_round_trip_through_json(name):
    layout = scenarios.get(name).layout(10_000)
    restored = ScenarioSpec.from_dict(json.loads(json.dumps(layout.to_dict())))
    assert restored == layout


@pytest.mark.parametrize("name", ["RandomStatic-v0", "RandomDynamic-v0", "RandomStaticHard-v0", "RandomDynamicHard-v0"])
def test_random_layouts_are_seeded_and_solvable(name):
    scenario = scenarios.get(name)
    config = scenario.random
    assert scenario.layout(10_003) == scenario.layout(10_003)
    layouts = [scenario.layout(seed) for seed in range(10_000, 10_040)]
    assert len({json.dumps(layout.to_dict()) for layout in layouts}) == len(layouts)
    for layout in layouts:
        assert config.n_obstacles[0] <= len(layout.obstacles) <= config.n_obstacles[1]
        assert layout.sensor_range == 25.0
        assert corridor_exists(layout)
        assert straight_line_collides(layout)
        start = (layout.start[0], layout.start[1])
        for obstacle in layout.obstacles:
            assert config.radius[0] <= obstacle.radius <= config.radius[1]
            assert obstacle.distance_to(start) > layout.unsafe_radius(obstacle)
            assert obstacle.distance_to(layout.target) > layout.unsafe_radius(obstacle)
            if obstacle.motion is not None:
                assert obstacle.motion.speed <= 0.8
        if config.moving_probability > 0:
            assert any(o.motion is not None for o in layout.obstacles)
        else:
            assert all(o.motion is None for o in layout.obstacles)


def test_train_and_test_seeds_are_disjoint():
    assert set(scenarios.TRAIN_SEEDS).isdisjoint(scenarios.TEST_SEEDS)
    assert (min(scenarios.TEST_SEEDS), max(scenarios.TEST_SEEDS)) == (10_000, 10_999)


@pytest.mark.parametrize("name", ["RandomDynamicHard-v0", "RandomDynamicHard-v1", "RandomStaticHard-v1"])
def test_hard_variants_carry_perturbations(name):
    layout = scenarios.get(name).layout(10_000)
    p = layout.perturbations
    assert 0.1 <= p.current.speed <= 0.3
    assert p.range_noise_std > 0 and p.bearing_noise_std > 0 and p.action_delay == 1
    assert p.rudder_failure is not None and p.rudder_failure.kind == "weakened"


def _spec(**changes):
    base = {"name": "Test", "obstacles": (Obstacle(position=(45.0, 0.0), radius=1.5),)}
    base.update(changes)
    return ScenarioSpec(**base)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"obstacles": (Obstacle(position=(45.0, 0.0), radius=1.5), {"position": (60.0, 0.0), "radius": -1.0})},
            r"scenario Test: obstacle 2: obstacle: radius must be > 0, got -1.0",
        ),
        ({"obstacles": (Obstacle(position=(95.0, 1.0), radius=1.5),)}, r"obstacle 1: target \(95.0, 0.0\) lies inside"),
        ({"obstacles": (Obstacle(position=(1.0, 0.0), radius=1.5),)}, r"obstacle 1: start .* collision zone"),
        ({"target_radius": 0.0}, r"target_radius must be > 0, got 0.0"),
        ({"sensor_range": math.nan}, r"sensor_range must be a finite number"),
        ({"target": (500.0, 0.0)}, r"target \(500.0, 0.0\) is outside the arena"),
        ({"max_episode_steps": 0}, r"max_episode_steps must be an int >= 1, got 0"),
        ({"unsafe_margin": 0.1}, r"unsafe_margin must be >= collision_margin"),
    ],
)
def test_bad_specs_name_the_field(changes, message):
    with pytest.raises(ValueError, match=message):
        _spec(**changes)


def test_bad_motion_and_misspelled_field():
    with pytest.raises(ValueError, match="must lie on its motion segment"):
        Obstacle(position=(0.0, 50.0), radius=1.0, motion=Motion(end_a=(0.0, 0.0), end_b=(10.0, 0.0), speed=1.0))
    with pytest.raises(ValueError, match="motion: speed must be > 0"):
        Motion(end_a=(0.0, 0.0), end_b=(10.0, 0.0), speed=0.0)
    with pytest.raises(TypeError, match="radious"):
        Obstacle(position=(0.0, 0.0), radious=1.0)


def test_straight_line_check_on_the_paper_scenarios():
    """SPEC §5: the straight line collides in all three paper scenarios; without obstacles it does not."""
    for name in PAPER_OBSTACLES:
        assert straight_line_collides(scenarios.get(name).layout(0))
    assert not straight_line_collides(ScenarioSpec(name="Empty", obstacles=()))
    beside = ScenarioSpec(name="Beside", obstacles=(Obstacle(position=(45.0, 2.5), radius=1.5),))
    assert straight_line_collides(beside) is False  # 2.5 m off the line, the collision circle is 2 m
