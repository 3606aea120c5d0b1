"""``info_format="arrays"`` (auvbench/array_info.py): flat keys, fixed shapes, the same env, the batched env alike."""

import gymnasium as gym
import numpy as np
import pytest

import auvbench  # noqa: F401

IDS = [
    "auvbench/SingleObstacle-v0",
    "auvbench/DynamicObstacle-v0",
    "auvbench/RandomDynamic-v0",
    "auvbench/RandomStatic-v1",
]
TERMS = ("target", "obstacle", "unsafe", "collision", "out_of_bounds", "success", "progress")


def episode(env: gym.Env, seed: int, steps: int = 400) -> list[tuple]:
    """(observation, reward, terminated, truncated, info) of the reset and every step of one episode."""
    rng = np.random.default_rng(seed)
    observation, info = env.reset(seed=seed)
    out = [(observation, 0.0, False, False, info)]
    for _ in range(steps):
        out.append(env.step(rng.uniform(-1, 1, size=1).astype(np.float32)))
        if out[-1][2] or out[-1][3]:
            break
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_the_env_is_the_same_and_the_info_is_the_default_one_padded(env_id):
    for seed in (0, 1):
        plain = episode(gym.make(env_id), seed)
        arrays = episode(gym.make(env_id, info_format="arrays"), seed)
        assert len(plain) == len(arrays)
        slots = gym.make(env_id).unwrapped.max_obstacles
        keys = None
        for (obs, reward, terminated, truncated, info), (obs_a, reward_a, terminated_a, truncated_a, info_a) in zip(
            plain, arrays
        ):
            assert np.array_equal(obs, obs_a) and (reward, terminated, truncated) == (
                reward_a,
                terminated_a,
                truncated_a,
            )
            keys = keys or set(info_a)
            assert set(info_a) == keys  # the same keys in every info, the reset's too
            n = len(info["obstacle_distances"])
            assert info_a["position"].shape == (2,) and tuple(info_a["position"]) == info["position"]
            for key, fill in (("obstacle_distances", np.nan), ("detected", False), ("in_unsafe_zone", False)):
                assert info_a[key].shape == (slots,)
                assert list(info_a[key][:n]) == list(info[key])
                assert np.all(info_a[key][n:] == fill) or np.all(np.isnan(info_a[key][n:]))
            assert info_a["obstacle_positions"].shape == (slots, 2)
            assert [tuple(p) for p in info_a["obstacle_positions"][:n]] == list(info["obstacle_positions"])
            assert {name: info_a[f"reward_{name}"] for name in TERMS} == info["reward_terms"]
            for key in (
                "heading",
                "speed",
                "rudder",
                "is_success",
                "collision",
                "out_of_bounds",
                "unsafe",
                "layout_seed",
            ):
                assert info_a[key] == info[key]
            assert "reward_terms" not in info_a
        final, final_a = plain[-1][4], arrays[-1][4]
        for key in ("min_distance", "min_clearance"):
            assert np.array_equal(final_a[key][: len(final[key])], final[key])
            assert final_a[key].shape == (slots,)


def test_the_batched_env_gives_the_same_keys_with_a_batch_axis():
    env_id, n = "auvbench/RandomStatic-v1", 3
    sync = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, info_format="arrays") for _ in range(n)])
    batch = gym.make_vec(env_id, num_envs=n, info_format="arrays")
    sync.reset(seed=5)
    batch.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(150):  # past the first episode ends (autoresets included)
        action = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        *_, info = sync.step(action)
        *_, info_b = batch.step(action)
        public = {key for key in info if not key.startswith("_")}
        assert public == {key for key in info_b if not key.startswith("_")}
        for key in public:
            ours, theirs = np.asarray(info_b[key]), np.asarray(info[key])
            assert ours.shape == theirs.shape, key
            np.testing.assert_allclose(ours.astype(float), theirs.astype(float), rtol=0, atol=1e-9, err_msg=key)


def test_an_unknown_format_is_named():
    with pytest.raises(ValueError, match=r"info_format must be one of \['python', 'arrays'\], got 'numpy'"):
        gym.make("auvbench/SingleObstacle-v0", info_format="numpy")
