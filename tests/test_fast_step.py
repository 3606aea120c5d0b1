"""The fused single-env step equals the reference step (World, reward, observation, info modules) bit for bit."""

from __future__ import annotations

from collections import Counter

import gymnasium as gym
import numpy as np
import pytest
from mirror_layout import mirror_scenario

from auvbench.env import AUVEnv
from auvbench.scenarios import Scenario, get, names

IDS = [get(name).gym_id for name in names()]


def _make(env_id: str | Scenario, **kwargs) -> gym.Env:
    """``gym.make(env_id)``, or for an unregistered scenario the env with its time limit."""
    if isinstance(env_id, Scenario):
        return gym.wrappers.TimeLimit(AUVEnv(env_id, **kwargs), env_id.fixed.max_episode_steps)
    return gym.make(env_id, **kwargs)


def _reference_env(env_id: str | Scenario, **kwargs) -> gym.Env:
    """An env whose every layout runs the reference step."""
    env = _make(env_id, **kwargs)
    env.unwrapped._fast_constants = lambda: None
    env.unwrapped._fast = None
    return env


def assert_same_info(a: dict, b: dict, context: str) -> None:
    """Equal infos: the same keys in the same order, arrays of the same dtype and shape with the same bytes."""
    assert list(a) == list(b), context
    for key, value in a.items():
        if isinstance(value, np.ndarray):
            other = b[key]
            assert isinstance(other, np.ndarray) and value.dtype == other.dtype, f"{context}: {key}"
            assert value.shape == other.shape and value.tobytes() == other.tobytes(), f"{context}: {key}"
        elif isinstance(value, dict):  # reward_terms: the same values of the same types
            assert [(k, type(v), v) for k, v in value.items()] == [(k, type(v), v) for k, v in b[key].items()], context
        else:
            assert value == b[key], f"{context}: {key}"


def _assert_same_episodes(
    env_id: str | Scenario, n_steps: int = 400, actions: np.ndarray | None = None, **kwargs
) -> Counter:
    """Step the fused and the reference env side by side; returns how often each branch was reached."""
    fast, reference = _make(env_id, **kwargs), _reference_env(env_id, **kwargs)
    if actions is None:
        actions = np.random.default_rng(3).uniform(-1.2, 1.2, (n_steps, 1)).astype(np.float32)
    reached: Counter = Counter()

    def reset_both(seed: int | None) -> None:
        """Reset both envs; their first observations and infos are the same too (the fused env's observation
        comes from the step kernel)."""
        previous_count = len(fast.unwrapped.layout.obstacles)
        out_fast, out_reference = fast.reset(seed=seed), reference.reset(seed=seed)
        assert out_fast[0].tobytes() == out_reference[0].tobytes(), f"{env_id} {kwargs} reset"
        assert_same_info(out_fast[1], out_reference[1], f"{env_id} {kwargs} reset")
        # The fused env detects the reset's events with its kernel (World(detect_events=False)).
        assert fast.unwrapped.world.events == reference.unwrapped.world.events, f"{env_id} {kwargs} reset"
        assert fast.unwrapped.world.min_distances == reference.unwrapped.world.min_distances
        reached["reset"] += 1
        count = len(fast.unwrapped.layout.obstacles)
        reached["padded obstacle columns"] += count < fast.unwrapped.max_obstacles
        reached["a layout of another obstacle count"] += count != previous_count

    reset_both(11)
    used_fast = False
    for t, action in enumerate(actions):
        used_fast |= fast.unwrapped._fast is not None
        assert reference.unwrapped._fast is None
        out_fast, out_reference = fast.step(action), reference.step(action)
        context = f"{env_id} {kwargs} step {t}"
        assert out_fast[0].tobytes() == out_reference[0].tobytes(), context
        assert out_fast[1:4] == out_reference[1:4], context
        assert_same_info(out_fast[4], out_reference[4], context)
        assert fast.unwrapped.world.events == reference.unwrapped.world.events, context
        assert fast.unwrapped.world.min_distances == reference.unwrapped.world.min_distances, context
        vehicles = fast.unwrapped.world.vehicle, reference.unwrapped.world.vehicle
        assert type(vehicles[0]) is type(vehicles[1]) and vehicles[0] == vehicles[1], context
        info, world = out_fast[4], fast.unwrapped.world
        for flag in ("collision", "out_of_bounds", "is_success"):
            reached[flag] += bool(info[flag])
        reached["truncation"] += bool(out_fast[3])
        reached["unsafe entry"] += world.events.entered_unsafe
        reached["obstacle term"] += info["reward_terms"]["obstacle"] != 0.0
        reach = [o.radius + world.layout.sensor_range for o in world.layout.obstacles]
        reached["obstacle out of reach"] += any(d > r + 1.0 for d, r in zip(info["obstacle_distances"], reach))
        in_reach = sum(d <= r for d, r in zip(info["obstacle_distances"], reach))
        slots = out_fast[0][4:].reshape(-1, 2)
        seen = slots[slots[:, 0] < 1.0]
        reached["range noise brings an obstacle into reach"] += bool(len(seen) > in_reach)
        reached["slot distance tie"] += bool(len(seen) > 1 and (seen[1:, 0] == seen[:-1, 0]).any())
        if out_fast[2] or out_fast[3]:
            reset_both(None)
    assert used_fast
    return reached


@pytest.mark.parametrize("env_id", IDS)
def test_fused_step_equals_reference_on_every_id(env_id):
    _assert_same_episodes(env_id)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"obstacle_slots": 3, "reward": "plain"},
        {"reward_coefficients": {"unsafe_penalty_mode": "per_step", "k_t": 0.7}},
        {"reward_coefficients": {"k_p": 0.8}},
        {"reward_coefficients": {"unsafe_penalty": -3, "collision_penalty": -50, "k_t": 1}},  # ints: floats in both
        {"dynamics": "nomoto", "current": (0.2, -1.0)},
        {"action_delay": 2, "rudder_failure": {"step": 20, "kind": "stuck"}},
        {"rudder_failure": {"step": 10, "kind": "weakened", "factor": 0.3}, "sensor_range": 12.0},
        {"sensor_noise": (0.4, 0.06), "obstacle_slots": 2},
        {"observation": "blind", "sensor_noise": (0.4, 0.06)},
    ],
)
def test_fused_step_equals_reference_with_kwargs(kwargs):
    _assert_same_episodes("auvbench/DynamicObstacle-v0", **kwargs)
    _assert_same_episodes("auvbench/RandomDynamic-v0", **kwargs)


def test_the_equivalence_tests_reach_every_branch_of_the_step():
    """The fused step equals the reference through every branch, and the counts prove each was reached."""
    straight = np.zeros((300, 1), dtype=np.float32)  # the mirrored layout flown straight: ties, unsafe, success
    reached = _assert_same_episodes(mirror_scenario(), actions=straight)
    circling = np.full((200, 1), 0.6, dtype=np.float32)  # a turn held: truncated by a short limit
    reached += _assert_same_episodes(mirror_scenario(max_episode_steps=40), actions=circling)
    reached += _assert_same_episodes("auvbench/MultiObstacle-v0")
    reached += _assert_same_episodes("auvbench/RandomDynamic-v3", sensor_noise=(0.3, 0.05))
    expected = [
        "collision", "out_of_bounds", "is_success", "truncation", "unsafe entry", "obstacle term",
        "obstacle out of reach", "slot distance tie", "range noise brings an obstacle into reach",
        "padded obstacle columns", "a layout of another obstacle count",
    ]  # fmt: skip
    assert {name: reached[name] for name in expected if reached[name] == 0} == {}


@pytest.mark.parametrize("copy_env", ["pickle", "deepcopy"])
def test_a_copy_taken_mid_episode_steps_on_like_the_original(copy_env):
    """The step's arrays and compiled entry point are not pickled: they are rebuilt from the world (SuperSuit's
    vector envs cloudpickle their envs; Gymnasium wrappers deepcopy them)."""
    import copy
    import pickle

    env = gym.make("auvbench/RandomDynamicHard-v3")
    env.reset(seed=4)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (60, 1)).astype(np.float32)
    for action in actions[:25]:
        env.step(action)
    twin = pickle.loads(pickle.dumps(env)) if copy_env == "pickle" else copy.deepcopy(env)
    for t, action in enumerate(actions[25:]):
        a, b = env.step(action), twin.step(action)
        assert a[0].tobytes() == b[0].tobytes() and a[1:4] == b[1:4], t
        assert_same_info(a[4], b[4], f"step {t}")


@pytest.mark.parametrize("keep", ["reference", "deepcopy"])
def test_a_world_kept_past_its_episode_keeps_its_last_events(keep):
    """The fused env's world builds its events and running minima from the kernel's arrays when first read: one
    kept unread while the env resets into another layout (whose episode then writes those arrays), or deep-copied
    unread, still gives its own episode's last events and minima, as the reference world does."""
    import copy

    fast, reference = _make("auvbench/RandomStatic-v3"), _reference_env("auvbench/RandomStatic-v3")
    actions = np.random.default_rng(5).uniform(-1.0, 1.0, (12, 1)).astype(np.float32)
    fast.reset(seed=5)
    reference.reset(seed=5)
    for action in actions:
        assert not fast.step(action)[2] and not reference.step(action)[2]
    kept = fast.unwrapped.world if keep == "reference" else copy.deepcopy(fast.unwrapped.world)
    assert kept._source is not None or keep == "deepcopy"  # still deferred when kept
    fast.reset(seed=6)
    fast.step(actions[0])
    assert kept.events == reference.unwrapped.world.events
    assert kept.min_distances == reference.unwrapped.world.min_distances


@pytest.mark.parametrize("which", ["the env's", "a deep copy"])
def test_the_reference_world_step_runs_on_the_fused_env_s_world(which):
    """``World.step`` (the reference step, public for the multi-agent view) runs on the fused env's world and its
    copies as on the reference env's world: the deferred events do not hide ``World._events``."""
    import copy

    fast, reference = _make("auvbench/DynamicObstacle-v0"), _reference_env("auvbench/DynamicObstacle-v0")
    fast.reset(seed=3)
    reference.reset(seed=3)
    for action in np.full((5, 1), 0.4, dtype=np.float32):
        fast.step(action)
        reference.step(action)
    world = fast.unwrapped.world if which == "the env's" else copy.deepcopy(fast.unwrapped.world)
    for command in (0.1, -0.2, 0.05):
        assert world.step(command) == reference.unwrapped.world.step(command)
    assert world.vehicle == reference.unwrapped.world.vehicle
    assert world.min_distances == reference.unwrapped.world.min_distances


def test_a_new_layout_takes_the_reward_config_the_env_holds_then():
    """The step arrays a new layout takes over from the last one do not keep its reward coefficients: after
    ``env.reward_config`` is replaced, the next layout's fused step pays what the reference terms give."""
    import dataclasses

    from auvbench.reward import reward_terms

    env = AUVEnv("RandomStatic-v3")
    env.reset(seed=1)
    env.reward_config = dataclasses.replace(env.reward_config, k_t=10 * env.reward_config.k_t)
    env.reset(seed=2)
    _, _, _, _, info = env.step(np.array([0.3], dtype=np.float32))
    assert info["reward_terms"] == reward_terms(env.reward_config, env.world)


def test_a_reward_config_replaced_on_the_same_layout_is_paid_from_the_next_reset():
    """A fixed layout keeps its step arrays across resets, but not the coefficients of a reward replaced since."""
    import dataclasses

    from auvbench.reward import reward_terms

    env = AUVEnv("MultiObstacle-v0")
    env.reset(seed=1)
    env.reward_config = dataclasses.replace(env.reward_config, k_t=7.0)
    env.reset(seed=1)
    _, _, _, _, info = env.step(np.array([0.3], dtype=np.float32))
    assert info["reward_terms"] == reward_terms(env.reward_config, env.world)


def test_layouts_beyond_the_familys_declared_obstacle_count_get_arrays_of_their_size():
    """A family of the user's own whose layouts hold more obstacles than its ``n_obstacles`` declares: the fused
    step grows its arrays and still equals the reference."""
    import dataclasses

    from auvbench.scenarios import ScenarioSpec
    from auvbench.scenarios.random_layouts import RandomLayoutConfig
    from auvbench.scenarios.spec import Obstacle

    @dataclasses.dataclass(frozen=True)
    class GrowingFamily(Scenario):
        def layout(self, seed: int) -> ScenarioSpec:
            obstacles = tuple(Obstacle((20.0 + 10 * j, 3.0), 1.0) for j in range(1 + seed % 5))
            return ScenarioSpec(name="growing", obstacles=obstacles)

    declared = RandomLayoutConfig(n_obstacles=(1, 3))
    scenario = GrowingFamily("Growing", 0, "more obstacles than declared", random=declared)
    fast, reference = AUVEnv(scenario), AUVEnv(scenario)
    reference._fast_constants = lambda: None
    reference._fast = None
    action = np.array([0.2], dtype=np.float32)
    for seed in (0, 4, 1, 3):
        a, b = fast.reset(seed=seed), reference.reset(seed=seed)
        assert a[0].tobytes() == b[0].tobytes() and fast.world.events == reference.world.events, seed
        assert_same_info(a[1], b[1], f"reset {seed}")
        for t in range(5):
            a, b = fast.step(action), reference.step(action)
            assert a[0].tobytes() == b[0].tobytes() and a[1:4] == b[1:4], (seed, t)
            assert_same_info(a[4], b[4], f"seed {seed} step {t}")
    assert fast._fast.positions.shape[1] == 5
