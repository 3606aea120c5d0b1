"""The native batched env equals the single env, sub-env by sub-env (SPEC §3-§5)."""

from __future__ import annotations

from collections import Counter

import gymnasium as gym
import numpy as np
import pytest
from mirror_layout import mirror_scenario

import auvbench
from auvbench import reward, vector_env, vector_kernels
from auvbench.accel import KERNELS
from auvbench.env import AUVEnv
from auvbench.evaluate.rollout import run_episode
from auvbench.scenarios import Arena, Obstacle, Scenario, ScenarioSpec, get, names
from auvbench.vector_env import AUVVectorEnv, rollout_batch

IDS = [get(name).gym_id for name in names()]
TOLERANCE = 1e-9


@pytest.fixture(params=["compiled", "python"])
def post_step_path(request, monkeypatch):
    """Run a test through the compiled loops and through the same functions as plain Python (no numba)."""
    if request.param == "python":
        python_kernels = {name: getattr(vector_kernels, name) for name in KERNELS}
        monkeypatch.setattr(vector_env, "vector_kernel_functions", lambda **options: python_kernels)
    elif not auvbench.accel.numba_available():
        pytest.skip("numba not available")
    return request.param


def _compare_state_info(info: dict, i: int, single_info: dict) -> None:
    """The batch's ``position``, ``heading`` and ``obstacle_distances`` (NaN-padded) equal the single env's."""
    np.testing.assert_allclose(info["position"][i], single_info["position"], rtol=0, atol=TOLERANCE)
    assert info["heading"][i] == pytest.approx(single_info["heading"], abs=TOLERANCE)
    count = len(single_info["obstacle_distances"])
    np.testing.assert_allclose(info["obstacle_distances"][i][:count], single_info["obstacle_distances"], atol=TOLERANCE)
    assert np.isnan(info["obstacle_distances"][i][count:]).all()


def _compare(
    env_id: str | Scenario,
    n_envs: int = 3,
    n_steps: int = 320,
    seed: int = 7,
    actions: np.ndarray | None = None,
    **kwargs,
) -> Counter:
    """Step the batch and ``n_envs`` single envs (reset(seed=seed + i), reset() after an episode) side by side;
    returns how often each branch of the step was reached (collisions, unsafe entries, slot ties, ...)."""
    if isinstance(env_id, Scenario):  # an unregistered scenario: the env classes themselves
        batch = AUVVectorEnv(n_envs, env_id, **kwargs)
        limit = env_id.fixed.max_episode_steps
        singles = [gym.wrappers.TimeLimit(AUVEnv(env_id, **kwargs), limit) for _ in range(n_envs)]
    else:
        batch = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kwargs)
        singles = [gym.make(env_id, **kwargs) for _ in range(n_envs)]
    if actions is None:
        actions = np.random.default_rng(seed).uniform(-1.3, 1.3, (n_steps, n_envs, 1)).astype(np.float32)
    n_steps = len(actions)
    reached: Counter = Counter()
    observations, info = batch.reset(seed=seed)
    for i, env in enumerate(singles):
        single_obs, single_info = env.reset(seed=seed + i)
        np.testing.assert_allclose(observations[i], single_obs, rtol=0, atol=TOLERANCE)
        assert info["layout_seed"][i] == single_info["layout_seed"]
        _compare_state_info(info, i, single_info)
    done = [False] * n_envs
    episodes_ended = 0
    for t in range(n_steps):
        observations, rewards, terminated, truncated, info = batch.step(actions[t])
        for i, env in enumerate(singles):
            if done[i]:  # next-step autoreset: the action is ignored, the reset observation returned
                single_obs, single_info = env.reset()
                expected = (0.0, False, False)
                assert info["layout_seed"][i] == single_info["layout_seed"]
            else:
                single_obs, reward, term, trunc, single_info = env.step(actions[t, i])
                expected = (reward, term, trunc)
                for key in ("is_success", "collision", "out_of_bounds", "unsafe"):
                    assert info[key][i] == single_info[key], (t, i, key)
                for name, value in single_info["reward_terms"].items():  # every term by name, not only the sum
                    assert info["reward_terms"][name][i] == pytest.approx(value, abs=TOLERANCE), (t, i, name)
                _count_branches(reached, single_obs, single_info, trunc)
                if term or trunc:
                    episodes_ended += 1
                    count = len(single_info["min_distance"])
                    np.testing.assert_allclose(
                        info["min_distance"][i][:count], single_info["min_distance"], rtol=0, atol=TOLERANCE
                    )
            done[i] = expected[1] or expected[2]
            context = f"{env_id} {kwargs} step {t} env {i}"
            _compare_state_info(info, i, single_info)
            np.testing.assert_allclose(observations[i], single_obs, rtol=0, atol=TOLERANCE, err_msg=context)
            assert rewards[i] == pytest.approx(expected[0], abs=TOLERANCE), context
            assert (bool(terminated[i]), bool(truncated[i])) == expected[1:], context
    assert episodes_ended >= n_envs  # every sub-env went through at least one autoreset
    reached["autoreset"] += episodes_ended
    reached["sensor noise"] += int(((batch._static["range_std"] > 0) | (batch._static["bearing_std"] > 0)).sum())
    current = batch._static["current"]
    reached["rows the vectorised RK4 hands to the scalar kernel"] += int(
        (current[:, 0] ** 2 + current[:, 1] ** 2 > vector_kernels.MAX_CURRENT_SQ).sum()
    )
    batch.close()
    return reached


def _count_branches(reached: Counter, obs: np.ndarray, info: dict, truncated: bool) -> None:
    """Count the branches of one single-env step (the batch was just checked equal to it)."""
    for flag in ("collision", "out_of_bounds", "is_success"):
        reached[flag] += bool(info[flag])
    reached["truncation"] += bool(truncated)
    reached["unsafe entry"] += info["reward_terms"]["unsafe"] != 0.0
    reached["obstacle term"] += info["reward_terms"]["obstacle"] != 0.0
    slots = obs[4:].reshape(-1, 2)
    seen = slots[slots[:, 0] < 1.0]
    # Two detected obstacles at exactly the same distance: the slots are sorted by bearing.
    reached["slot distance tie"] += bool(len(seen) > 1 and (seen[1:, 0] == seen[:-1, 0]).any())


@pytest.mark.parametrize("env_id", IDS)
def test_batch_equals_single_env_on_every_id(env_id, post_step_path):
    _compare(env_id)


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("auvbench/DynamicObstacle-v0", {"observation": "oracle"}),
        ("auvbench/RandomDynamic-v0", {"observation": "oracle", "obstacle_slots": 2}),
        ("auvbench/RandomDynamicHard-v0", {"observation": "sonar", "sonar_rays": 8}),
        ("auvbench/RandomStatic-v0", {"obstacle_slots": 3, "dynamics": "nomoto", "reward": "plain"}),
        ("auvbench/MultiObstacle-v0", {"reward_coefficients": {"unsafe_penalty_mode": "per_step", "k_o2": 0.5}}),
        ("auvbench/RandomDynamic-v2", {"reward_coefficients": {"k_p": 0.8}}),
        (
            "auvbench/MultiObstacle-v0",
            {"sensor_noise": (0.3, 0.05), "action_delay": 2, "rudder_failure": {"step": 30, "kind": "stuck"}},
        ),
        ("auvbench/SingleObstacle-v0", {"current": (0.25, 1.2), "sensor_range": 10.0}),
        ("auvbench/RandomStatic-v3", {"sensor_noise": (0.3, 0.0)}),  # range noise only: one normal per item
        ("auvbench/RandomDynamic-v3", {"sensor_noise": (0.0, 0.05)}),  # bearing noise only
        ("auvbench/RandomStatic-v0", {"observation": "sonar", "sonar_rays": 8, "sensor_noise": (0.3, 0.05)}),
    ],
)
def test_batch_equals_single_env_with_kwargs(env_id, kwargs, post_step_path):
    _compare(env_id, **kwargs)


def test_make_vec_returns_the_native_batch_for_every_id():
    for env_id in IDS:
        env = gym.make_vec(env_id, num_envs=4)
        assert isinstance(env, AUVVectorEnv)
        assert env.observation_space.shape == (4, *gym.make(env_id).observation_space.shape)
        assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
        observations, _ = env.reset(seed=0)
        assert env.observation_space.contains(observations)


def test_per_env_seeds_and_layouts():
    env = AUVVectorEnv(3, "RandomDynamic")
    _, info = env.reset(seed=100)
    assert info["layout_seed"].tolist() == [100, 101, 102]
    _, info = env.reset(seed=[5, 9, 5])
    assert info["layout_seed"].tolist() == [5, 9, 5]
    assert env.layout(0) == env.layout(2) != env.layout(1)
    _, info = env.reset(seed=0, options={"layout_seed": 10_000})
    assert info["layout_seed"].tolist() == [10_000] * 3


def test_non_finite_actions_are_refused():
    env = AUVVectorEnv(2, "SingleObstacle")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([[0.0], [np.nan]]))


def test_disabled_autoreset_and_reset_mask():
    env = AUVVectorEnv(2, "SingleObstacle", autoreset_mode="Disabled", max_episode_steps=3)
    first, _ = env.reset(seed=0)
    for _ in range(3):
        _, _, _, truncated, _ = env.step(np.zeros((2, 1)))
    assert truncated.all()
    _, _, _, truncated, _ = env.step(np.zeros((2, 1)))  # no autoreset: the episodes run on
    assert truncated.all()
    observations, _ = env.reset(options={"reset_mask": np.array([True, False])})
    np.testing.assert_array_equal(observations[0], first[0])
    assert env.steps.tolist() == [0, 4]


def test_rollout_batch_equals_single_env_episodes():
    def policy(observations):
        return np.clip(-2.0 * (observations[..., :1] - observations[..., 1:2]), -1.0, 1.0)

    seeds = [10_000, 10_001, 10_002]
    records = rollout_batch(policy, "auvbench/RandomDynamic-v0", seeds, batch_size=2)
    env = gym.make("auvbench/RandomDynamic-v0")
    for seed, record in zip(seeds, records):
        expected = run_episode(env, lambda obs: policy(obs[None])[0], seed)
        assert record.seed == seed
        assert (record.success, record.collision, record.out_of_bounds) == (
            expected.success,
            expected.collision,
            expected.out_of_bounds,
        )
        for field in ("positions", "obstacle_positions", "obstacle_distances", "rewards"):
            np.testing.assert_allclose(getattr(record, field), getattr(expected, field), rtol=0, atol=TOLERANCE)
        for field in ("detected", "in_unsafe_zone"):
            np.testing.assert_array_equal(getattr(record, field), getattr(expected, field))


@pytest.mark.parametrize(
    "name", ["RandomStatic-v1", "RandomDynamicHard-v1", "RandomDynamic-v3", "RandomDynamicHard-v3"]
)
def test_barrier_layouts_drawn_into_the_tables_equal_the_spec_path(name):
    """The batched env writes barrier layouts straight from the layout kernel (``put_barrier_layouts``); the
    tables, the observations and every step's rewards equal those of the path through each layout's
    ScenarioSpec, bit for bit (movers, currents and rudder failures included)."""
    direct, through_specs = AUVVectorEnv(48, name), AUVVectorEnv(48, name)
    assert direct._draws_barriers
    through_specs._draws_barriers = False
    first, _ = direct.reset(seed=10_000)
    second, _ = through_specs.reset(seed=10_000)
    np.testing.assert_array_equal(first, second)
    for a, b in ((direct, through_specs),):
        for table in ("_float_table", "_bool_table", "vehicle", "obstacle_positions", "obstacle_velocities"):
            np.testing.assert_array_equal(getattr(a, table), getattr(b, table))
    rng = np.random.default_rng(0)
    for _ in range(300):  # long enough for autoresets into fresh training layouts
        actions = rng.uniform(-1.0, 1.0, (48, 1))
        for x, y in zip(direct.step(actions), through_specs.step(actions)):
            if isinstance(x, np.ndarray):
                np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(direct.layout_seed, through_specs.layout_seed)


@pytest.mark.parametrize(
    "name, kwargs",
    [
        ("RandomStatic-v3", {}),
        ("RandomDynamicHard-v3", {}),  # sensor noise, movers, currents, rudder failures
        ("RandomDynamic-v3", {"observation": "blind"}),
        ("MultiObstacle-v0", {"observation": "oracle"}),
        ("DynamicObstacle-v0", {"observation": "sonar"}),
    ],
)
def test_threads_give_the_floats_of_one_thread(name, kwargs):
    """``num_threads`` spreads the kernel's loop over sub-envs across numba's threads; every output (observations,
    rewards, flags, info arrays) equals the one-thread env's bit for bit, through autoresets into fresh layouts."""
    if not auvbench.accel.numba_available() or auvbench.accel.thread_limit() < 2:
        pytest.skip("needs numba and 2 threads")
    one, two = AUVVectorEnv(61, name, **kwargs), AUVVectorEnv(61, name, num_threads=2, **kwargs)
    assert two._post_step is not one._post_step
    for x, y in zip(one.reset(seed=3), two.reset(seed=3)):
        _assert_same(x, y)
    rng = np.random.default_rng(1)
    for _ in range(250):
        actions = rng.uniform(-1.0, 1.0, (61, 1))  # 61: SIMD remainders and uneven thread chunks
        for x, y in zip(one.step(actions), two.step(actions)):
            _assert_same(x, y)
    np.testing.assert_array_equal(one.layout_seed, two.layout_seed)


def _assert_same(x, y) -> None:
    if isinstance(x, dict):
        assert x.keys() == y.keys()
        for key in x:
            _assert_same(x[key], y[key])
    else:
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("num_threads", [1, 2])
@pytest.mark.parametrize("copy_env", ["pickle", "deepcopy"])
def test_a_copy_taken_mid_episode_steps_as_the_original(copy_env, num_threads):
    """Pickling and deep-copying rebuild the views of the tables and flags and the compiled functions (a copied
    view would stop seeing its table: the copy's episodes would never end); the copy then steps as the original,
    through terminations and autoresets into fresh layouts."""
    import copy
    import pickle

    if num_threads > auvbench.accel.thread_limit():
        pytest.skip("needs 2 threads")
    env = AUVVectorEnv(16, "RandomDynamicHard-v3", num_threads=num_threads)
    env.reset(seed=5)
    rng = np.random.default_rng(2)
    for _ in range(40):
        env.step(rng.uniform(-1.0, 1.0, (16, 1)))
    twin = pickle.loads(pickle.dumps(env)) if copy_env == "pickle" else copy.deepcopy(env)
    assert np.shares_memory(twin.collision, twin._flags) and np.shares_memory(twin._static["mask"], twin._bool_table)
    ended = 0
    for _ in range(200):
        actions = rng.uniform(-1.0, 1.0, (16, 1))
        for x, y in zip(env.step(actions), twin.step(actions)):
            _assert_same(x, y)
        ended += int(np.sum(env._needs_reset))
    assert ended > 0  # the comparison went through episode ends
    np.testing.assert_array_equal(env.layout_seed, twin.layout_seed)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2", 10_000])
def test_a_bad_thread_count_is_refused_in_one_line(bad):
    limit = r"\d+ \((NUMBA_NUM_THREADS|the CPU count)\)"
    with pytest.raises(ValueError, match=rf"^num_threads must be an int from 1 to {limit}, got .+$"):
        AUVVectorEnv(2, "SingleObstacle", num_threads=bad)


def test_the_equivalence_tests_reach_every_branch_of_the_step(post_step_path):
    """The batch equals the single env through every branch of the step, and the counts prove each was reached:
    collisions, leaving the arena, successes, truncations, unsafe entries, the obstacle term, slot-distance ties,
    sensor noise, autoresets and rows the vectorised RK4 hands back to the scalar kernel."""
    n_steps = 400
    straight = np.zeros((n_steps, 3, 1), dtype=np.float32)  # sub-env 0 flies straight: ties, unsafe entry, success
    straight[:, 1:] = np.random.default_rng(3).uniform(-1.3, 1.3, (n_steps, 2, 1))
    reached = _compare(mirror_scenario(), actions=straight)
    reached += _compare(mirror_scenario(max_episode_steps=40), actions=np.full((200, 3, 1), 0.6, np.float32))
    reached += _compare("auvbench/MultiObstacle-v0", current=(0.8, 1.2), sensor_noise=(0.3, 0.05))
    reached += _compare("auvbench/RandomDynamic-v3")
    expected = [
        "collision", "out_of_bounds", "is_success", "truncation", "unsafe entry", "obstacle term",
        "slot distance tie", "sensor noise", "autoreset", "rows the vectorised RK4 hands to the scalar kernel",
    ]  # fmt: skip
    assert {name: reached[name] for name in expected if reached[name] == 0} == {}


def _edge_of_reach_scenario() -> Scenario:
    """One 1.5 m obstacle at centre distance 6.0 m from the start (its reach: detected by the true distance) whose
    body-frame distance is 6.000000000000001 m (so it is not measured)."""
    px, py, psi = -4.74183031551439, 3.6762814444583403, 0.5388071011869591
    spec = ScenarioSpec(
        name="Edge", obstacles=(Obstacle((px, py), 1.5),), start=(0.0, 0.0, psi), target=(40.0, 0.0),
        arena=Arena(-10.0, 50.0, -15.0, 15.0), sensor_range=4.5,
    )  # fmt: skip
    return Scenario(name="Edge", version=0, description="test layout", fixed=spec)


def test_an_obstacle_at_the_edge_of_its_reach_is_seen_as_the_single_env_sees_it(post_step_path):
    """Centre distance 6.0 m (its reach), body-frame distance 6.000000000000001 m: the single env measures the body
    frame (Eq. 1-2), so the slot is empty; the batch must measure it the same way."""
    scenario = _edge_of_reach_scenario()
    single, _ = AUVEnv(scenario).reset(seed=0)
    batch, _ = AUVVectorEnv(1, scenario).reset(seed=0)
    assert single[4:].tolist() == [1.0, 1.0]  # undetected
    assert batch[0].tobytes() == single.tobytes()


def test_the_obstacle_term_of_a_nearest_obstacle_measured_beyond_its_reach(post_step_path):
    """The obstacle term reads the nearest detected obstacle's true bearing, which the loop keeps from measuring it;
    at the edge of its reach (centre distance 6.0 m: detected; body frame 6.000000000000001 m: not measured) the
    kernel computes that bearing itself, and the term equals the reference's (reward.reward_terms)."""
    scenario = _edge_of_reach_scenario()
    single = AUVEnv(scenario)
    single.reset(seed=0)
    expected = reward.reward_terms(single.reward_config, single.world)["obstacle"]
    batch = AUVVectorEnv(1, scenario)
    batch.reset(seed=0)
    terms = np.zeros((len(reward.TERM_NAMES), 1))
    batch._post_step_rows(np.arange(1), terms, np.zeros(1))
    assert expected != 0.0 and batch.detected[0, 0] and batch._observations[0, 4:].tolist() == [1.0, 1.0]
    assert terms[reward.TERM_NAMES.index("obstacle"), 0] == pytest.approx(expected, rel=0, abs=1e-12)


def test_step_arrays_name_the_kernel_arguments_in_order():
    import inspect

    assert vector_kernels.StepArrays._fields == tuple(inspect.signature(vector_kernels.post_step).parameters)


def test_a_layout_without_obstacles_runs_batched_as_single():
    """A fixed layout with no obstacles (zero slots) resets and steps like the single env."""
    scenario = Scenario("Empty", 0, "no obstacles", fixed=ScenarioSpec(name="Empty", obstacles=()))
    batch, single = AUVVectorEnv(3, scenario), AUVEnv(scenario)
    observations, _ = batch.reset(seed=0)
    expected, _ = single.reset(seed=0)
    np.testing.assert_array_equal(observations[0], expected)
    for command in (0.5, -1.0, 0.2):
        observations, rewards, *_ = batch.step(np.full((3, 1), command))
        expected, reward, *_ = single.step(np.array([command], dtype=np.float32))
        np.testing.assert_allclose(observations[0], expected, rtol=0, atol=1e-6)
        assert rewards[0] == pytest.approx(reward, abs=1e-9)
