"""The v1, v2 and v3 random scenarios: barrier layouts, their generator, and the task properties of SPEC §5."""

from __future__ import annotations

import dataclasses
import itertools
import math

import gymnasium as gym
import numpy as np
import pytest

import auvbench  # noqa: F401 - registers the ids
from auvbench.blind import ROUTES, follow, select_route
from auvbench.properties import LIMITS, controller_episodes, straight_collisions
from auvbench.scenarios import TEST_SEEDS, TRAIN_SEEDS, VERSION_HISTORY, Scenario, get, names
from auvbench.scenarios import barrier_layouts as bl
from auvbench.scenarios.registry import MAIN_TRACK, V1_RANDOM, V2_RANDOM
from auvbench.scenarios.spec import Obstacle, ScenarioSpec, unchecked

CONFIGS = {name: get(name).random for name in MAIN_TRACK}
SAMPLE = np.arange(0, 11_000, 7)  # 1,572 seeds across the training and test ranges


def test_splitmix64_matches_its_published_first_output():
    """SplitMix64 from state 0 first returns 0xE220A8397B1DCDAF (Steele, Lea & Flood's reference code);
    draw 0 of seed 0 is that output's 53 high bits."""
    assert bl.uniforms(0)[0, 0] == (0xE220A8397B1DCDAF >> 11) / 2.0**53
    u = bl.uniforms(np.arange(1000))
    assert u.shape == (1000, bl.DRAWS_PER_LAYOUT)
    assert u.min() >= 0.0 and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 0.002  # 128,000 draws: standard error 0.0008


def test_a_layout_is_a_pure_function_of_its_seed():
    config = CONFIGS["RandomDynamic-v3"]
    assert bl.generate(config, "RandomDynamic", 10_007) == bl.generate(config, "RandomDynamic", 10_007)
    assert bl.generate(config, "RandomDynamic", 10_007) != bl.generate(config, "RandomDynamic", 10_008)
    obstacles, scalars = bl.draw_arrays(config, [3, 10_007, 3])
    assert np.array_equal(obstacles[0], obstacles[2]) and np.array_equal(scalars[0], scalars[2])


@pytest.mark.parametrize("name", MAIN_TRACK)
def test_compiled_and_pure_python_kernels_give_the_same_floats(name):
    config = CONFIGS[name]
    compiled = bl.draw_arrays(config, SAMPLE[:300])
    obstacles = np.zeros_like(compiled[0])
    scalars = np.zeros_like(compiled[1])
    with np.errstate(over="ignore"):
        bl.layout_batch(config.parameters(), SAMPLE[:300].astype(np.int64), obstacles, scalars)
    assert np.array_equal(compiled[0], obstacles) and np.array_equal(compiled[1], scalars)


@pytest.mark.parametrize("name", (*V1_RANDOM, *V2_RANDOM, *MAIN_TRACK))
def test_a_reset_builds_the_spec_the_checks_pass_unchanged(name):
    """``generate`` (every reset) builds its spec without the checks; on the sample, every version's layouts pass
    them (the checked constructor raises otherwise) and give the same spec, field for field."""
    config = get(name).random
    obstacles, scalars = bl.draw_arrays(config, SAMPLE)
    for seed, rows, row_scalars in zip(SAMPLE, obstacles, scalars):
        checked = bl.spec_from_arrays(config, name, rows, row_scalars)
        fast = bl.spec_from_arrays(config, name, rows, row_scalars, check=False)
        assert fast == checked and repr(fast) == repr(checked), seed  # repr: the same types (10.0, not 10)
    assert bl.generate(config, name, int(SAMPLE[5])) == bl.spec_from_arrays(config, name, obstacles[5], scalars[5])


def test_only_the_registered_families_skip_the_checks(monkeypatch):
    """A reset of a registered id builds its spec unchecked; a family of the user's own is checked."""
    calls = []
    original = bl.spec_from_arrays
    monkeypatch.setattr(bl, "spec_from_arrays", lambda *a, check=True: calls.append(check) or original(*a, check=check))
    registered = get("RandomStatic-v3")
    registered.layout(5)
    Scenario("Own", 0, "a user's family", random=dataclasses.replace(registered.random, sensor_range=20.0)).layout(5)
    assert calls == [False, True]


def test_a_copy_of_a_registered_scenario_is_checked():
    """Trust goes with the registered Scenario object, not its family: a user's Scenario on a registered family
    keeps the name check (and every other)."""
    family = get("RandomStatic-v3").random
    with pytest.raises(ValueError, match="name must be a non-empty string"):
        Scenario("", 0, "a user's scenario on a registered family", random=family).layout(5)


def test_an_unchecked_spec_takes_the_defaults_of_the_fields_left_out():
    spec = unchecked(ScenarioSpec, name="x", obstacles=())
    assert spec == ScenarioSpec(name="x", obstacles=())
    assert spec.perturbations is not unchecked(ScenarioSpec, name="x", obstacles=()).perturbations  # a factory
    with pytest.raises(TypeError, match="field obstacles has no default"):
        unchecked(ScenarioSpec, name="x")
    with pytest.raises(TypeError, match="no field named typo"):
        unchecked(Obstacle, position=(0.0, 0.0), radius=1.0, typo=3)


@pytest.mark.parametrize("name", MAIN_TRACK)
def test_every_layout_is_valid_walls_are_tight_and_have_one_gap(name):
    """Across the sample: the spec validates, the count is within the declared bounds, adjacent collision
    circles of a wall overlap (no route slips between them), each wall reaches both arena edges and leaves one
    gap of the configured free width, and the plug sits on the start-target line."""
    config = CONFIGS[name]
    obstacles, scalars = bl.draw_arrays(config, SAMPLE)
    low, high = config.n_obstacles
    y_min, y_max = config.arena[2], config.arena[3]
    for seed, rows, row_scalars in zip(SAMPLE, obstacles, scalars):
        count = int(row_scalars[8])
        assert low <= count <= high, seed
        spec = bl.spec_from_arrays(config, name, rows, row_scalars)
        assert len(spec.obstacles) == count
        static = [o for o in spec.obstacles if not o.is_moving]
        plugs = max(config.n_barriers - 1, 1)
        walls = static[:-plugs]
        plug = static[-plugs]  # the first plug stands on the start-target line
        start, target = spec.start, spec.target
        line_y = start[1] + (plug.position[0] - start[0]) / (target[0] - start[0]) * (target[1] - start[1])
        assert plug.position[1] == pytest.approx(line_y, abs=1e-9)
        by_wall: dict[int, list] = {}
        for obstacle in walls:
            wall = min(range(config.n_barriers), key=lambda b: abs(obstacle.position[0] - _wall_x(walls, b, config)))
            by_wall.setdefault(wall, []).append(obstacle)
        assert len(by_wall) == config.n_barriers
        for members in by_wall.values():
            members.sort(key=lambda o: o.position[1])
            reach = [o.radius + bl.COLLISION_MARGIN for o in members]
            assert members[0].position[1] - reach[0] <= y_min and members[-1].position[1] + reach[-1] >= y_max
            gaps = []
            for a, b, ra, rb in zip(members, members[1:], reach, reach[1:]):
                free = math.dist(a.position, b.position) - ra - rb
                if free > 0:
                    gaps.append(b.position[1] - rb - (a.position[1] + ra))
                else:
                    assert free <= -config.overlap + 1e-9
            assert len(gaps) == 1, seed
            assert config.gap_width[0] - 1e-9 <= gaps[0] <= config.gap_width[1] + 1e-9


def _wall_x(walls, b, config):
    """The mean x of the b-th wall (walls are ``barrier_spacing`` >= 44 m apart, their members within 1.5 m)."""
    xs = sorted(o.position[0] for o in walls)
    groups, current = [], [xs[0]]
    for x in xs[1:]:
        if x - current[-1] > 10:
            groups.append(current)
            current = []
        current.append(x)
    groups.append(current)
    return sum(groups[b]) / len(groups[b])


def test_movers_patrol_inside_the_arena_between_the_walls():
    config = CONFIGS["RandomDynamic-v3"]
    obstacles, scalars = bl.draw_arrays(config, SAMPLE)
    for rows, row_scalars in zip(obstacles, scalars):
        spec = bl.spec_from_arrays(config, "RandomDynamic", rows, row_scalars)
        movers = [o for o in spec.obstacles if o.is_moving]
        assert len(movers) == 1
        motion = movers[0].motion
        for end in (motion.end_a, motion.end_b):
            assert spec.arena.contains(*end)
        walls = [o for o in spec.obstacles if not o.is_moving]
        clearance = min(
            abs(o.position[0] - motion.end_a[0]) - o.radius - movers[0].radius for o in walls
        )  # the walls stand across x, the mover patrols along y
        assert clearance > 0


def test_every_version_is_registered_and_a_bare_name_is_the_newest():
    for name in ("RandomStatic", "RandomDynamic", "RandomStaticHard", "RandomDynamicHard"):
        assert {f"{name}-v0", f"{name}-v1", f"{name}-v2", f"{name}-v3"} <= set(names())
        assert get(name).version == 3
        assert get(f"{name}-v0").version == 0
        assert get(f"{name}-v0").random is not get(f"{name}-v1").random
        assert "v0 stays registered" in VERSION_HISTORY[f"{name}-v1"][0]
        assert VERSION_HISTORY[f"{name}-v2"][0] == VERSION_HISTORY[f"{name}-v1"][0]
        assert "v1 stays registered and frozen" in VERSION_HISTORY[f"{name}-v2"][1]
        assert VERSION_HISTORY[f"{name}-v3"][:2] == VERSION_HISTORY[f"{name}-v2"]
        assert "v2 stays registered and frozen" in VERSION_HISTORY[f"{name}-v3"][2]
        assert gym.spec(f"auvbench/{name}-v3").max_episode_steps == 500
        assert gym.spec(f"auvbench/{name}-v2").max_episode_steps == 400
        assert gym.spec(f"auvbench/{name}-v1").max_episode_steps == 400
        assert gym.spec(f"auvbench/{name}-v0").max_episode_steps == 300
        tracks = (get(f"{name}-v1").track, get(f"{name}-v2").track, get(f"{name}-v3").track)
        assert tracks == ("v1-random", "v2-random", "main")
    with pytest.raises(KeyError, match="unknown scenario 'RandomStatic-v4'"):
        get("RandomStatic-v4")


@pytest.mark.parametrize("name", V2_RANDOM)
def test_v2_layouts_are_v1_layouts_seen_farther_with_a_larger_target(name):
    """v2 changes the sensor range (25 -> 40 m), the target radius (1 -> 3 m) and the default slots (4 -> 10);
    walls, gaps, plugs, movers, start and target are v1's, seed for seed."""
    v1, v2 = get(name.replace("-v2", "-v1")), get(name)
    for seed in (0, 17, 10_000, 10_999):
        old, new = v1.layout(seed), v2.layout(seed)
        assert new.obstacles == old.obstacles and new.start == old.start and new.target == old.target
        assert (old.sensor_range, new.sensor_range) == (25.0, 40.0)
        assert (old.target_radius, new.target_radius) == (1.0, 3.0)
    assert (v1.observation_slots, v2.observation_slots) == (4, 10)


@pytest.mark.parametrize("name", MAIN_TRACK)
def test_v3_spreads_v2_walls_apart_and_pays_for_progress(name):
    """v3 draws v2's quantities from the same uniforms: the same start, the same gaps across the channel and the
    same obstacle radii; the walls stand 60-66 m apart (first at 55-60 m) instead of 44-48 m (44-50 m); the reward
    adds the progress term with k_p = 1, the rest of v2's reward unchanged."""
    v2, v3 = get(name.replace("-v3", "-v2")), get(name)
    for seed in (0, 17, 10_000, 10_999):
        old, new = v2.layout(seed), v3.layout(seed)
        assert new.start == old.start and new.target[1] == old.target[1]
        assert sorted(o.radius for o in new.obstacles) == sorted(o.radius for o in old.obstacles)
        xs = sorted(o.position[0] for o in new.obstacles if o.radius >= 5.0)  # wall obstacles (plugs are <= 4 m)
        walls = [[xs[0]]]
        for x in xs[1:]:
            (walls[-1].append(x) if x - walls[-1][-1] < 20.0 else walls.append([x]))
        lines = [sum(wall) / len(wall) for wall in walls]
        assert len(lines) == 3 and 55.0 - 1.5 <= lines[0] <= 60.0 + 1.5
        assert all(60.0 - 3.0 <= b - a <= 66.0 + 3.0 for a, b in itertools.pairwise(lines)), lines
        assert 222.0 <= new.target[0] <= 232.0 and new.sensor_range == old.sensor_range == 40.0
    assert v3.observation_slots == v2.observation_slots == 10
    assert dict(v3.reward_defaults) == {**dict(v2.reward_defaults), "k_p": 1.0}
    assert gym.make(v3.gym_id).unwrapped.reward_config.k_p == 1.0
    assert gym.make(v2.gym_id).unwrapped.reward_config.k_p == 0.0


def test_the_layouts_randomise_start_heading_and_target():
    layouts = [get("RandomStatic-v3").layout(seed) for seed in TEST_SEEDS[:200]]
    for values in (
        [layout.start[1] for layout in layouts],
        [layout.start[2] for layout in layouts],
        [layout.target[0] for layout in layouts],
        [layout.target[1] for layout in layouts],
    ):
        assert np.std(values) > 0.1 and len(set(values)) == 200


def test_blind_observation_zeroes_every_obstacle_field_and_keeps_the_header():
    with (
        gym.make("auvbench/RandomStatic-v2") as sighted,
        gym.make("auvbench/RandomStatic-v2", observation="blind") as blind,
    ):
        seen, _ = sighted.reset(seed=10_003)
        hidden, _ = blind.reset(seed=10_003)
        assert blind.observation_space == sighted.observation_space
        detected_any = False
        for _ in range(120):
            seen, _, done, _, _ = sighted.step(np.zeros(1, np.float32))
            hidden, _, done_blind, _, _ = blind.step(np.zeros(1, np.float32))
            np.testing.assert_array_equal(hidden[:4], seen[:4])
            assert not hidden[4:].any()
            detected_any |= bool(seen[4] < 1.0)
            assert done == done_blind
            if done:
                break
        assert detected_any  # the sighted twin did see something the blind one did not
    vector = gym.make_vec("auvbench/RandomStatic-v2", num_envs=3, observation="blind")
    observations, _ = vector.reset(seed=10_003)
    assert not observations[:, 4:].any()
    observations, *_ = vector.step(np.zeros((3, 1)))
    assert not observations[:, 4:].any() and observations[:, :4].any()


def test_default_slots_are_four_on_v1_and_ten_on_v2():
    assert gym.make("auvbench/RandomStatic-v2").observation_space.shape == (24,)
    assert gym.make("auvbench/RandomStatic-v1").observation_space.shape == (12,)
    assert gym.make("auvbench/RandomStatic-v0").observation_space.shape == (6,)
    assert gym.make("auvbench/RandomStatic-v2", obstacle_slots=1).observation_space.shape == (6,)


def test_the_blind_family_is_large_and_follows_its_routes():
    assert len(ROUTES) >= 50
    assert len({route.name for route in ROUTES}) == len(ROUTES)
    # On the v0 layouts (fixed start and target, obstacles near the x axis) the family's wide boxes succeed:
    # the follower really flies the route.
    box = next(route for route in ROUTES if route.name == "box +30 m")
    assert follow(box, "RandomStatic-v0", TEST_SEEDS[:100]).mean() > 0.8


# The SPEC §5 properties on the first 100 held-out seeds (the note and docs/scenario_properties.json give all
# 1,000). Deterministic: the same seeds give the same numbers every run.
@pytest.mark.parametrize("name", MAIN_TRACK)
def test_going_straight_at_the_target_collides_on_every_layout(name):
    assert straight_collisions(name, TEST_SEEDS[:200]).all()


@pytest.mark.parametrize("name", MAIN_TRACK)
def test_the_best_blind_route_fails_and_the_privileged_controller_succeeds(name):
    selection = select_route(name, TRAIN_SEEDS[:150], TEST_SEEDS[:100])
    assert selection.test_success <= LIMITS["blind_route"]
    episodes = controller_episodes(name, TEST_SEEDS[:100])
    assert episodes["success"].mean() >= LIMITS["controller"]
    assert episodes["detected"][episodes["success"]].mean() >= LIMITS["detection"]


def test_the_committed_measurements_cover_v1_v2_and_the_main_track_and_meet_every_bound():
    """docs/scenario_properties.json (``python -m auvbench.properties``, all 1,000 held-out seeds) feeds the
    README's scenario table: it must cover every v1, v2 and main-track id and meet SPEC §5's bounds."""
    import json

    from auvbench.properties import meets_limits
    from auvbench.scenarios.table import PROPERTIES_FILE

    measured = json.loads(PROPERTIES_FILE.read_text())
    assert set(measured) == set(MAIN_TRACK) | set(V2_RANDOM) | set(V1_RANDOM)
    for name, result in measured.items():
        assert result["n_test_seeds"] == len(TEST_SEEDS) and result["test_seeds"] == [10_000, 10_999]
        assert result["blind_route"]["family_size"] == len(ROUTES)
        assert all(meets_limits(result).values()), (name, meets_limits(result))


def test_the_barrier_scenarios_penalise_ending_early_more_than_the_paper():
    """A v1 route takes about 270 steps: with the paper's -20 a crash at the first wall paid as well as reaching
    the target, so v1 defaults to -100 for a collision or leaving the arena; reward_coefficients overrides it."""
    assert gym.make("auvbench/RandomStatic-v1").unwrapped.reward_config.collision_penalty == -100.0
    v1 = gym.make("auvbench/RandomStatic-v2").unwrapped.reward_config
    assert (v1.collision_penalty, v1.out_of_bounds_penalty) == (-100.0, -100.0)
    assert (v1.unsafe_penalty, v1.success_bonus, v1.k_t) == (-5.0, 15.0, 0.5)  # the rest is the paper's
    paper = gym.make("auvbench/SingleObstacle-v0").unwrapped.reward_config
    assert (paper.collision_penalty, paper.out_of_bounds_penalty) == (-20.0, -20.0)
    overridden = gym.make("auvbench/RandomStatic-v2", reward_coefficients={"collision_penalty": -20.0})
    assert overridden.unwrapped.reward_config.collision_penalty == -20.0
    assert overridden.unwrapped.reward_config.out_of_bounds_penalty == -100.0
    with gym.make("auvbench/RandomStatic-v2") as env:
        env.reset(seed=10_000)
        for _ in range(400):
            _, _, terminated, truncated, info = env.step(np.zeros(1, np.float32))
            if terminated or truncated:
                break
        ended = "collision" if info["collision"] else "out_of_bounds"
        assert info[ended] and info["reward_terms"][ended] == -100.0


def test_the_blind_cli_names_the_route_and_both_rates(capsys):
    from auvbench.blind import main

    assert main(["--scenario", "auvbench/RandomStatic-v2", "--train-seeds", "20", "--test-seeds", "20"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("auvbench/RandomStatic-v2: best blind route '") and "of 61:" in line
    assert "on 20 training seeds" in line and "on 20 held-out seeds" in line
    with pytest.raises(SystemExit):
        main(["--scenario", "auvbench/SingleObstacle-v0"])
    assert "has one fixed layout" in capsys.readouterr().err


def test_the_properties_cli_writes_its_measurements(tmp_path):
    import json

    from auvbench.properties import main

    out = tmp_path / "properties.json"
    out.write_text(json.dumps({"RandomStatic-v1": {"kept": True}}))  # what the file held is kept
    assert main(["--scenario", "auvbench/RandomStatic-v2", "--test-seeds", "5", "--out", str(out)]) == 0
    assert json.loads(out.read_text())["RandomStatic-v1"] == {"kept": True}
    measured = json.loads(out.read_text())["RandomStatic-v2"]
    assert measured["n_test_seeds"] == 5 and measured["test_seeds"] == [10_000, 10_004]
    assert measured["straight_collides"] == 1.0 and 0.0 <= measured["controller"] <= 1.0
    assert measured["blind_route"]["family_size"] == len(ROUTES)
