"""The timed workloads of docs/speed.md, each a callable doing one unit of work and returning its env steps.

Every target is a pair (auvbench and its peer) built from the same function with the same settings, so a
ratio compares like with like. :mod:`benchmarks.test_speed` times them with pytest-benchmark and
:mod:`benchmarks.report` interleaves their rounds in one process and prints the ratio table.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import auvbench  # noqa: F401 - registers the ids
from auvbench.scenarios.registry import MAIN_TRACK

Workload = Callable[[], int]

PEER_ENV = "Pendulum-v1"
SINGLE_ENV = "auvbench/MultiObstacle-v0"
TRAINING_ENV = "auvbench/SingleObstacle-v0"
EVALUATION_ENV = "auvbench/RandomDynamic-v0"
MAIN_ENVS = tuple(f"auvbench/{name}" for name in MAIN_TRACK)  # the barrier layouts of the main track (v3)
MAIN_SINGLE_ENV = MAIN_ENVS[0]  # the newest RandomStatic
TEST_SEEDS = range(10_000, 11_000)
AGENT_ENV = "auvbench/RandomStatic-v1"
AGENT_ZIP = "leaderboard/reference/pilot/runs/RandomStatic-v1/et-sac-ere/seed0/agent.zip"
"""A committed ET-SAC-ERE agent (64x64 MLP) of a v1 pilot, timed as its zip and as its ONNX export."""


def single_env(env_id: str, steps: int = 2_000, seed: int = 0) -> Workload:
    """``steps`` calls of ``env.step`` through ``gym.make`` (its wrappers), resetting after each episode."""
    env = gym.make(env_id)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]

    def run() -> int:
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return steps

    return run


def vector_env(env_id: str, num_envs: int, steps: int, mode: str, seed: int = 0, **env_kwargs: Any) -> Workload:
    """``steps`` batched steps of ``gym.make_vec(env_id, num_envs, vectorization_mode=mode, **env_kwargs)``,
    actions drawn uniformly; the first call also resets. Returns env steps (``steps * num_envs``)."""
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode, **env_kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]

    def run() -> int:
        for action in actions:
            env.step(action)
        return steps * num_envs

    return run


def warm_layouts(env_id: str, num_envs: int, steps: int, calls: int, seed: int = 0) -> None:
    """Draw (and cache) every random layout that ``calls`` calls of a fresh :func:`vector_env` workload of
    this size will reset into.

    Random layouts are drawn once per process (about 13 ms each, the corridor search); a workload seeded the
    same way resets into the same layouts, so this untimed run leaves the timed calls measuring the env alone.
    """
    run = vector_env(env_id, num_envs, steps, "vector_entry_point", seed)
    for _ in range(calls):
        run()


def sb3_training(algo: str, env_id: str, steps: int, seed: int = 0) -> Workload:
    """``model.learn(steps)`` of SB3's SAC or PPO with its default hyperparameters (one env, CPU).

    The model is built once (and, for SAC, past ``learning_starts``), so each call times learning alone.
    """
    import torch
    from stable_baselines3 import PPO, SAC

    torch.set_num_threads(1)  # the same for both envs; keeps a 2-core machine from oversubscribing
    env = gym.make(env_id)
    if algo == "SAC":
        model: Any = SAC("MlpPolicy", env, seed=seed, learning_starts=100, device="cpu")
    elif algo == "PPO":
        model = PPO("MlpPolicy", env, seed=seed, n_steps=256, batch_size=64, device="cpu")
    else:
        raise ValueError(f"algo must be SAC or PPO, got {algo!r}")
    model.learn(total_timesteps=max(steps, 256 if algo == "PPO" else 101))

    def run() -> int:
        model.learn(total_timesteps=steps, reset_num_timesteps=False)
        return steps

    return run


def sb3_ppo_vec(env_id: str, n_envs: int, steps: int, seed: int = 0) -> Workload:
    """``model.learn(steps)`` of SB3's PPO on ``auvbench.sb3.make_vec_env(env_id, n_envs)`` (``n_envs`` > 1) or on
    one ``gym.make`` env (``n_envs`` = 1), the same hyperparameters per sample: rollouts of 256 samples
    (``n_steps`` = 256 / ``n_envs``), minibatches of 64, SB3's 10 epochs; one torch thread, CPU."""
    import torch
    from stable_baselines3 import PPO

    from auvbench.sb3 import make_vec_env

    torch.set_num_threads(1)
    if 256 % n_envs:
        raise ValueError(f"n_envs must divide the 256-sample rollout, got {n_envs}")
    env: Any = gym.make(env_id) if n_envs == 1 else make_vec_env(env_id, n_envs, seed=seed)
    model = PPO("MlpPolicy", env, seed=seed, n_steps=256 // n_envs, batch_size=64, device="cpu")
    model.learn(total_timesteps=256)

    def run() -> int:
        model.learn(total_timesteps=steps, reset_num_timesteps=False)
        return steps

    return run


def zero_policy_batch(observations: np.ndarray) -> np.ndarray:
    """Rudder amidships for every sub-env."""
    return np.zeros((len(observations), 1), dtype=np.float32)


def evaluation(env_id: str, seeds: range, batched: bool) -> Workload:
    """One episode per test seed with the zero policy: :func:`auvbench.vector_env.rollout_batch`, or the
    evaluator's single-env loop (:func:`auvbench.evaluate.rollout.evaluate_policy`)."""
    from auvbench.evaluate.rollout import evaluate_policy
    from auvbench.vector_env import rollout_batch

    def run() -> int:
        if batched:
            records = rollout_batch(zero_policy_batch, env_id, list(seeds))
        else:
            records = evaluate_policy(
                lambda obs: np.zeros(1, dtype=np.float32), env_id, seeds=list(seeds), progress=False
            ).records
        return sum(len(r.rewards) for r in records)

    return run


def agent_evaluation(path: str, env_id: str, seeds: range) -> Workload:
    """The evaluator's whole evaluation of one agent file (load, batched rollout, result) on ``seeds``: an SB3
    zip through the safe loader and torch, or an ONNX model through ONNX Runtime."""
    from auvbench.evaluate.agents import evaluate_agent_files

    def run() -> int:
        result = evaluate_agent_files([path], env_id, seeds=list(seeds), progress=False)
        return sum(e["episode_length"] for e in result["per_agent"][0]["episodes"])

    return run


def layout_draws(env_id: str, seeds: range) -> list[float]:
    """Seconds to draw each layout of ``seeds`` as its :class:`ScenarioSpec` (what ``env.reset`` does;
    v1 layouts have no cache, so every draw is cold)."""
    import time

    from auvbench.scenarios import get

    scenario = get(env_id)
    scenario.layout(seeds[0] - 1)  # compiles (or loads) the kernel
    times = []
    for seed in seeds:
        start = time.perf_counter()
        scenario.layout(seed)
        times.append(time.perf_counter() - start)
    return times


DYNAMICS_KINDS = ("vectorised substep", "compiled scalar kernel in a loop")


def dynamics_batch(kind: str, steps: int, n: int = 1024) -> Workload:
    """``steps`` 0.5 s control steps of ``n`` REMUS 100 vehicles, by the batched env's vectorised substep
    (``accel.batch_stepper``) or by the compiled scalar kernel in a row loop (``accel._compiled``'s loop); the
    two definitions of the RK4 step in the batched env (docs/architecture.md, "Dynamics"). Needs numba."""
    from auvbench import accel
    from auvbench.dynamics import get_model

    model = get_model("remus100")
    compiled = accel._compiled(model.name)
    if compiled is None:
        raise RuntimeError("numba is not available: the compiled dynamics cannot be timed")
    rng = np.random.default_rng(0)
    states = np.tile(np.array(model.initial_state()), (n, 1))
    states[:, 2] = rng.uniform(-3.0, 3.0, n)
    commands = rng.uniform(-0.3, 0.3, n)
    currents = np.zeros((n, 2))
    if kind == DYNAMICS_KINDS[0]:
        stepper = accel.batch_stepper(model)
    elif kind == DYNAMICS_KINDS[1]:
        step_all, p, coefficients = compiled[1], model.params, tuple(model._coefficients)

        def stepper(states, commands, currents, dt, substeps):
            out = np.empty_like(states)
            step_all(states, commands, currents, dt, substeps, p.delta_max, p.t_delta, coefficients, out)
            return out
    else:
        raise ValueError(f"kind must be one of {DYNAMICS_KINDS}, got {kind!r}")

    def run() -> int:
        for _ in range(steps):
            stepper(states, commands, currents, 0.5, 5)
        return steps * n

    return run
