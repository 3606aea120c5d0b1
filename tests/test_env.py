"""AUVEnv through gym.make, parametrised over every registered id (SPEC §3-§5)."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import auvbench
from auvbench import scenarios
from auvbench.controllers import AvoidanceController, straight_ahead

IDS = [scenarios.get(name).gym_id for name in scenarios.names()]
PAPER_IDS = [scenarios.get(name).gym_id for name in scenarios.PAPER_SCENARIOS]
INFO_KEYS = {
    "position", "heading", "speed", "rudder", "obstacle_positions", "obstacle_distances", "detected",
    "in_unsafe_zone", "is_success", "collision", "out_of_bounds", "unsafe", "reward_terms", "layout_seed",
}


def rollout(env, seed, policy, max_steps=300):
    """Run one episode; returns the list of (obs, reward, terminated, truncated, info)."""
    obs, info = env.reset(seed=seed)
    steps = [(obs, 0.0, False, False, info)]
    for _ in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(env))
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return steps


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id):
    from gymnasium.utils.env_checker import check_env

    with gym.make(env_id) as env:
        check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env

    with gym.make(env_id) as env:
        check_env(env, warn=True)


@pytest.mark.parametrize("env_id", IDS)
def test_registration_has_the_time_limit(env_id):
    """300 steps on the paper's scenarios and v0; 400 on v1 and v2, whose three walls make the route about 200 m;
    500 on v3, whose walls stand farther apart (about 240 m)."""
    expected = 500 if env_id.endswith("-v3") else 400 if env_id.endswith(("-v1", "-v2")) else 300
    assert gym.spec(env_id).max_episode_steps == expected


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout(env_id):
    actions = np.random.default_rng(7).uniform(-1, 1, size=(300, 1)).astype(np.float32)
    runs = []
    for _ in range(2):
        with gym.make(env_id) as env:
            it = iter(actions)
            runs.append(rollout(env, 123, lambda _env, it=it: next(it)))
    assert len(runs[0]) == len(runs[1])
    for a, b in zip(runs[0], runs[1], strict=True):
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
        np.testing.assert_array_equal(a[4]["position"], b[4]["position"])


@pytest.mark.parametrize("env_id", IDS)
def test_info_keys_and_final_minima(env_id):
    with gym.make(env_id) as env:
        steps = rollout(env, 10_000, lambda _env: straight_ahead())
    assert set(steps[0][4]) >= INFO_KEYS
    final = steps[-1][4]
    n = len(final["obstacle_distances"])
    assert len(final["min_distance"]) == n and len(final["min_clearance"]) == n
    assert final["min_distance"] == pytest.approx(
        [min(s[4]["obstacle_distances"][i] for s in steps) for i in range(n)]
    )
    assert set(final["reward_terms"]) == {
        "target", "obstacle", "unsafe", "collision", "out_of_bounds", "success", "progress"
    }
    assert sum(final["reward_terms"].values()) == pytest.approx(steps[-1][1])


@settings(max_examples=8, deadline=None)
@given(
    env_index=st.integers(0, len(IDS) - 1),
    seed=st.integers(0, 10_999),
    actions=st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=300),
)
def test_observations_stay_in_the_space(env_index, seed, actions):
    with gym.make(IDS[env_index]) as env:
        obs, _ = env.reset(seed=seed)
        assert env.observation_space.contains(obs)
        for value in actions:
            obs, reward, terminated, truncated, _ = env.step(np.array([value], dtype=np.float32))
            assert env.observation_space.contains(obs)
            assert np.isfinite(reward)
            if terminated or truncated:
                break


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_actions_raise(bad):
    with gym.make("auvbench/SingleObstacle-v0") as env:
        env.reset(seed=0)
        with pytest.raises(ValueError, match="action"):
            env.unwrapped.step(np.array([bad], dtype=np.float32))


def test_wrong_shape_and_clipping():
    with gym.make("auvbench/SingleObstacle-v0") as env:
        env.reset(seed=0)
        with pytest.raises(ValueError, match="exactly one rudder command"):
            env.unwrapped.step(np.zeros(2))
        env.unwrapped.step(np.array([5.0]))
        clipped = env.unwrapped.world.vehicle.delta
    with gym.make("auvbench/SingleObstacle-v0") as env:
        env.reset(seed=0)
        env.unwrapped.step(np.array([1.0]))
        assert env.unwrapped.world.vehicle.delta == clipped


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"dynamcs": "nomoto"}, TypeError, "dynamcs"),
        ({"dynamics": "remus200"}, ValueError, "remus200"),
        ({"observation": "lidar"}, ValueError, "lidar"),
        ({"obstacle_slots": 0}, ValueError, "obstacle_slots"),
        ({"reward": "sparse"}, ValueError, "sparse"),
        ({"reward_coefficients": {"k_t": -1.0}}, ValueError, "k_t"),
        ({"reward_coefficients": {"k_zz": 1.0}}, ValueError, r"^unknown reward field\(s\) \['k_zz'\]; valid fields "),
        ({"sensor_range": -2.0}, ValueError, "sensor_range"),
        ({"current": (0.3,)}, ValueError, "current"),
        ({"action_delay": -1}, ValueError, "action_delay"),
        ({"rudder_failure": {"step": 5, "kind": "melted"}}, ValueError, "melted"),
        ({"rudder_failure": 5}, ValueError, "^rudder_failure must be a dict of step, kind and factor"),
        ({"reward_coefficients": 5}, ValueError, "^reward_coefficients must be a dict of RewardConfig fields, got 5$"),
        ({"render_mode": "ascii"}, ValueError, "ascii"),
    ],
)
def test_bad_kwargs_raise_named_errors(kwargs, error, message):
    with pytest.raises(error, match=message):
        gym.make("auvbench/SingleObstacle-v0", **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "size"),
    [({}, 6), ({"obstacle_slots": 3}, 10), ({"observation": "oracle"}, 10), ({"observation": "sonar"}, 20),
     ({"observation": "sonar", "sonar_rays": 8}, 12)],
)
def test_observation_modes(kwargs, size):
    with gym.make("auvbench/MultiObstacle-v0", **kwargs) as env:
        obs, _ = env.reset(seed=0)
        assert obs.shape == (size,) and env.observation_space.shape == (size,)
        for _ in range(40):
            obs, *_ = env.step(np.zeros(1, dtype=np.float32))
        assert env.observation_space.contains(obs)


def test_et_slot_reads_the_nearest_detected_obstacle():
    """After 54 straight steps the vehicle is at x = 40.5: 4.5 m from the obstacle centre, 3 m from its surface."""
    with gym.make("auvbench/SingleObstacle-v0") as env:
        obs, _ = env.reset(seed=0)
        assert obs[4:].tolist() == [1.0, 1.0]  # nothing detected at the start (Eq. 6-7 with E_d = 0)
        for _ in range(54):
            obs, *_ = env.step(np.zeros(1, dtype=np.float32))
        assert obs[4] == pytest.approx(3.0 / 4.5, abs=1e-4)
        assert obs[5] == pytest.approx(0.0, abs=1e-4)


@pytest.mark.parametrize("env_id", PAPER_IDS)
def test_nomoto_model_under_the_same_ids(env_id):
    with gym.make(env_id, dynamics="nomoto") as env:
        steps = rollout(env, 0, AvoidanceController())
    assert steps[-1][4]["is_success"]


def test_unsafe_penalty_once_per_entry():
    with gym.make("auvbench/SingleObstacle-v0") as env:
        steps = rollout(env, 0, lambda _env: straight_ahead())
    unsafe_terms = [s[4]["reward_terms"].get("unsafe", 0.0) for s in steps[1:]]
    assert unsafe_terms.count(-5.0) == 1
    assert steps[-1][4]["collision"] and steps[-1][4]["reward_terms"]["collision"] == -20.0


def test_current_drifts_the_vehicle():
    with gym.make("auvbench/SingleObstacle-v0", current=(0.3, np.pi / 2)) as env:
        env.reset(seed=0)
        for _ in range(40):
            _, _, terminated, _, info = env.step(np.zeros(1, dtype=np.float32))
        assert not terminated
        assert info["position"][1] == pytest.approx(0.3 * 20.0, rel=0.05)


def test_rudder_failure_stuck_and_delay():
    with gym.make("auvbench/SingleObstacle-v0", rudder_failure={"step": 2, "kind": "stuck"}) as env:
        env.reset(seed=0)
        for action in (1.0, 1.0, -1.0, -1.0, -1.0):
            env.step(np.array([action], dtype=np.float32))
        world = env.unwrapped.world
        assert world.vehicle.delta > 0  # stuck at its starboard angle of step 2
    with gym.make("auvbench/SingleObstacle-v0", action_delay=2) as env:
        env.reset(seed=0)
        env.step(np.array([1.0], dtype=np.float32))
        env.step(np.array([1.0], dtype=np.float32))
        assert env.unwrapped.world.vehicle.delta == 0.0  # the first command arrives on the third step
        env.step(np.array([1.0], dtype=np.float32))
        assert env.unwrapped.world.vehicle.delta > 0.0


@pytest.mark.parametrize("env_id", PAPER_IDS)
def test_straight_line_collides(env_id):
    with gym.make(env_id) as env:
        steps = rollout(env, 0, lambda _env: straight_ahead())
    assert steps[-1][4]["collision"]


@pytest.mark.parametrize("env_id", PAPER_IDS)
def test_scripted_controller_solves_paper_scenarios(env_id):
    with gym.make(env_id) as env:
        steps = rollout(env, 0, AvoidanceController())
    final = steps[-1][4]
    assert final["is_success"]
    assert len(steps) - 1 < 300
    assert min(final["min_distance"]) >= 4.0


@pytest.mark.parametrize("name", scenarios.RANDOM_SCENARIOS)
def test_scripted_controller_solves_random_test_seeds(name):
    env_id = scenarios.get(name).gym_id
    successes = 0
    with gym.make(env_id) as env:
        for seed in list(scenarios.TEST_SEEDS)[:100]:
            successes += rollout(env, seed, AvoidanceController())[-1][4]["is_success"]
    assert successes >= 90


def test_reset_without_seed_draws_training_layouts():
    with gym.make("auvbench/RandomStatic-v0") as env:
        env.reset(seed=5)
        seeds = set()
        for _ in range(5):
            _, info = env.reset()
            seeds.add(info["layout_seed"])
        assert all(s in scenarios.TRAIN_SEEDS for s in seeds) and len(seeds) > 1
        _, info = env.reset(options={"layout_seed": 10_500})
        assert info["layout_seed"] == 10_500


@pytest.mark.parametrize("env_id", ["auvbench/RandomStatic-v0", "auvbench/RandomStatic-v3"])
def test_a_bad_layout_seed_is_refused_in_one_line_and_relabels_nothing(env_id):
    """Layout seeds are int64 (the batched env and the layout kernel hold them so): 2**63 was an OverflowError
    on v1+ after the env had already taken the seed as its episode's label; a float or a string was cast."""
    with gym.make(env_id) as env:
        env.reset(seed=3)
        with pytest.raises(ValueError, match=r"^seed must be from 0 to 2\*\*63 - 1, got 9223372036854775808$"):
            env.reset(seed=2**63)
        for bad in (3.7, "12", True):
            with pytest.raises(ValueError, match=r'^options\["layout_seed"\] must be an int from 0 to 2\*\*63 - 1'):
                env.reset(options={"layout_seed": bad})
        assert env.step(np.zeros(1, dtype=np.float32))[4]["layout_seed"] == 3
        assert env.reset(seed=2**63 - 1)[1]["layout_seed"] == 2**63 - 1
    vector = gym.make_vec(env_id, num_envs=2)
    vector.reset(seed=1)
    with pytest.raises(ValueError, match=r"^the seed of sub-env 1 must be from 0 to 2\*\*63 - 1"):
        vector.reset(seed=2**63 - 1)
    assert vector.step(np.zeros((2, 1), dtype=np.float32))[4]["layout_seed"].tolist() == [1, 2]


def test_rgb_array_render():
    with gym.make("auvbench/DynamicObstacle-v0", render_mode="rgb_array") as env:
        env.reset(seed=0)
        env.step(np.zeros(1, dtype=np.float32))
        frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (480, 720, 3)
    assert frame.std() > 0


def test_import_is_quiet_light_and_registers_everything():
    """Light: no heavy package comes with ``import auvbench`` (its import time is a benchmark, not a test)."""
    heavy = ("torch", "stable_baselines3", "matplotlib", "pandas", "onnxruntime", "ray")
    code = (
        "import sys; import auvbench; import gymnasium as gym;"
        f"loaded = [m for m in {heavy!r} if m in sys.modules]; assert not loaded, loaded;"
        f"assert all(i in gym.registry for i in {IDS!r})"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout == "" and result.stderr == ""
    assert auvbench.__version__


@pytest.mark.parametrize("env_id", ["auvbench/DynamicObstacle-v0", "auvbench/RandomStatic-v1"])
def test_info_keys_are_stable_and_values_plain(env_id):
    """Every step's info has the reset's keys; its values are plain Python (a tuple, lists, floats, bools), which
    cost nothing to build: numpy arrays would add about 2 µs to a 9 µs step. The batched env's info holds arrays
    (tested in tests/test_vector_env.py); the episode's minima, once per episode, are arrays."""
    with gym.make(env_id) as env:
        steps = rollout(env, 10_000, lambda _env: straight_ahead())
    reset_info, final = steps[0][4], steps[-1][4]
    n = len(env.unwrapped.layout.obstacles)
    assert set(reset_info) | {"min_distance", "min_clearance"} == set(final)
    for info in (reset_info, final):
        assert isinstance(info["position"], tuple) and len(info["position"]) == 2
        for key in ("obstacle_positions", "obstacle_distances", "detected", "in_unsafe_zone"):
            assert isinstance(info[key], list) and len(info[key]) == n, key
        for key in ("heading", "speed", "rudder"):
            assert isinstance(info[key], float), key
        for key in ("is_success", "collision", "out_of_bounds", "unsafe"):
            assert isinstance(info[key], bool), key
        assert all(isinstance(v, float) for v in info["reward_terms"].values())
    for key in ("min_distance", "min_clearance"):
        assert isinstance(final[key], np.ndarray) and final[key].shape == (n,), key
    assert set(reset_info["reward_terms"]) == set(final["reward_terms"])  # the same keys from reset on
    assert all(v == 0.0 for v in reset_info["reward_terms"].values())
