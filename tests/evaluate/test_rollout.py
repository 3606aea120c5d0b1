"""evaluate_policy and its seeds (SPEC §5: random scenarios use the held-out test seeds)."""

from __future__ import annotations

import numpy as np
import pytest

from auvbench.evaluate import evaluate_policy
from auvbench.evaluate.rollout import DEFAULT_RANDOM_EPISODES, resolve_seeds
from auvbench.scenarios import TEST_SEEDS, get
from auvbench.scenarios.protocol import protocol_for


def test_resolve_seeds_defaults() -> None:
    assert resolve_seeds(get("SingleObstacle"), None, None) == [10_000]
    v0 = get("RandomStatic-v0")
    assert resolve_seeds(v0, None, None) == list(range(10_000, 10_000 + DEFAULT_RANDOM_EPISODES))
    # the default is the scenario's canonical protocol, whatever its version (all 1000 test seeds from v1 on)
    newest = get("RandomStatic")
    assert resolve_seeds(newest, None, None) == list(protocol_for(newest).seeds)
    assert resolve_seeds(get("RandomStatic"), None, 3) == [10_000, 10_001, 10_002]
    assert resolve_seeds(get("RandomStatic"), [5, 7], None) == [5, 7]


@pytest.mark.parametrize(
    ("seeds", "n", "message"),
    [
        ([], None, "seeds must not be empty"),
        ([1, 2], 3, "n_episodes=3 but 2 seeds were given"),
        (None, 0, "n_episodes must be an int >= 1, got 0"),
        (None, len(TEST_SEEDS) + 1, "n_episodes must be <= 1000"),
    ],
)
def test_resolve_seeds_errors(seeds, n, message) -> None:
    with pytest.raises(ValueError, match=message):
        resolve_seeds(get("RandomStatic"), seeds, n)


def test_evaluate_policy_accepts_any_callable_and_is_deterministic() -> None:
    calls = []

    def turn(obs):
        calls.append(obs.shape)
        return [0.25]  # a plain list: any action the env accepts

    first = evaluate_policy(turn, "auvbench/SingleObstacle-v0", progress=False)
    second = evaluate_policy(turn, "SingleObstacle-v0", n_episodes=2, progress=False)
    assert first.seeds == [10_000] and second.seeds == [10_000, 10_001]
    np.testing.assert_array_equal(first.records[0].positions, second.records[1].positions)
    assert calls[0] == (6,)
    assert list(first.layout["obstacles"][0]["position"]) == [45.0, 0.0]
    assert first.deterministic is True


def test_random_scenario_draws_a_layout_per_test_seed() -> None:
    evaluation = evaluate_policy(lambda obs: np.zeros(1), "auvbench/RandomStatic-v0", n_episodes=4, progress=False)
    assert evaluation.seeds == [10_000, 10_001, 10_002, 10_003]
    assert evaluation.layout is None
    counts = {len(r.obstacle_radii) for r in evaluation.records}
    radii = {tuple(r.obstacle_radii) for r in evaluation.records}
    assert len(radii) == 4, f"four seeds gave only {len(radii)} layouts ({counts} obstacles)"


def test_env_kwargs_reach_the_env() -> None:
    shapes = []
    evaluate_policy(
        lambda obs: shapes.append(obs.shape) or np.zeros(1),
        "MultiObstacle",
        env_kwargs={"observation": "oracle"},
        progress=False,
    )
    assert shapes[0] == (4 + 2 * 3,)  # oracle: every one of the 3 obstacles has a slot
    with pytest.raises(ValueError, match="observation must be one of"):
        evaluate_policy(lambda obs: np.zeros(1), "MultiObstacle", env_kwargs={"observation": "x"}, progress=False)


def _steer_away(observation: np.ndarray) -> np.ndarray:
    """A batch-capable policy that reacts to the observation: rudder away from the slot's bearing."""
    batch = np.atleast_2d(np.asarray(observation))
    return np.clip(-2.0 * batch[:, 5:6] * (batch[:, 4:5] < 1.0) + batch[:, 1:2] - batch[:, 0:1], -1.0, 1.0)


@pytest.mark.parametrize("name", ["RandomStatic-v0", "RandomDynamicHard-v0", "RandomStatic-v1", "RandomDynamicHard-v1"])
def test_batched_evaluation_equals_the_single_env(name: str) -> None:
    single = evaluate_policy(lambda obs: _steer_away(obs)[0], name, n_episodes=12, progress=False)
    batched = evaluate_policy(_steer_away, name, n_episodes=12, progress=False, batched=True)
    assert batched.seeds == single.seeds
    for a, b in zip(single.records, batched.records, strict=True):
        assert (a.seed, a.success, a.collision, a.out_of_bounds) == (b.seed, b.success, b.collision, b.out_of_bounds)
        assert len(a.rewards) == len(b.rewards)
        np.testing.assert_allclose(a.rewards, b.rewards, rtol=0, atol=1e-9)
        np.testing.assert_allclose(a.positions, b.positions, rtol=0, atol=1e-9)
