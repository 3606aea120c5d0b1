"""pytest-benchmark pairs (docs/speed.md): ``pytest benchmarks`` (each group is auvbench beside its peer).

Nothing here asserts a speed. CI runs ``pytest benchmarks --benchmark-disable``, which calls every workload
once at its smallest size to keep the benchmarks working; ``python -m benchmarks.report`` prints the ratios.
"""

from __future__ import annotations

import pytest

from auvbench.accel import thread_limit
from benchmarks import workloads as wl


def _run(benchmark, make, full: int, smoke: int, rounds: int = 5) -> None:
    """Time ``make(size)()`` over ``rounds`` rounds (one call at the smoke size when benchmarks are disabled)."""
    size = smoke if benchmark.disabled else full
    run = make(size)
    if not benchmark.disabled:
        run()  # warm-up: compilation and caches are not the env's steady speed
    steps = benchmark.pedantic(run, rounds=rounds, iterations=1)
    benchmark.extra_info["env_steps_per_call"] = steps


@pytest.mark.benchmark(group="1-single-env-step")
@pytest.mark.parametrize("env_id", [wl.SINGLE_ENV, wl.MAIN_SINGLE_ENV, wl.PEER_ENV])
def test_single_env_steps(benchmark, env_id):
    _run(benchmark, lambda n: wl.single_env(env_id, n), full=4_000, smoke=50)


@pytest.mark.benchmark(group="2-batched-env")
@pytest.mark.parametrize(
    ("env_id", "num_envs", "mode"),
    [
        (wl.SINGLE_ENV, 1024, "vector_entry_point"),
        (wl.EVALUATION_ENV, 1024, "vector_entry_point"),
        (wl.PEER_ENV, 64, "sync"),
    ],
)
def test_vector_env_steps(benchmark, env_id, num_envs, mode):
    smoke_envs = 4 if benchmark.disabled else num_envs
    _run(benchmark, lambda n: wl.vector_env(env_id, smoke_envs, n, mode), full=40, smoke=3)


@pytest.mark.benchmark(group="3-main-cold-batched-env")
@pytest.mark.parametrize("num_threads", [1, 2])
@pytest.mark.parametrize("env_id", wl.MAIN_ENVS)
def test_main_batched_env_with_cold_autoresets(benchmark, env_id, num_threads):
    """Barrier layouts are never cached: every autoreset draws a fresh training layout. ``num_threads``: the
    batched env's threads for its per-sub-env loop (the same floats on any count)."""
    smoke_envs = 4 if benchmark.disabled else 1024
    threads = min(num_threads, thread_limit())
    _run(
        benchmark,
        lambda n: wl.vector_env(env_id, smoke_envs, n, "vector_entry_point", num_threads=threads),
        full=40,
        smoke=3,
    )


@pytest.mark.benchmark(group="3-main-layout-draw")
@pytest.mark.parametrize("env_id", wl.MAIN_ENVS)
def test_main_layout_draw(benchmark, env_id):
    from auvbench.scenarios import get

    scenario = get(env_id)
    scenario.layout(0)  # compiles (or loads) the kernel
    seeds = iter(range(10_000, 10_000 + 100_000))
    benchmark.pedantic(lambda: scenario.layout(next(seeds)), rounds=3 if benchmark.disabled else 500, iterations=1)


@pytest.mark.benchmark(group="4-sb3-training")
@pytest.mark.parametrize("algo", ["SAC", "PPO"])
@pytest.mark.parametrize("env_id", [wl.TRAINING_ENV, wl.PEER_ENV])
def test_sb3_training_steps(benchmark, algo, env_id):
    pytest.importorskip("stable_baselines3")
    full = 400 if algo == "SAC" else 1024
    _run(benchmark, lambda n: wl.sb3_training(algo, env_id, n), full=full, smoke=8, rounds=3)


@pytest.mark.benchmark(group="4-sb3-ppo-vec-env")
@pytest.mark.parametrize("n_envs", [16, 1], ids=["make_vec_env-16", "gym.make"])
def test_sb3_ppo_on_the_batched_vec_env(benchmark, n_envs):
    """PPO on ``auvbench.sb3.make_vec_env(id, 16)`` beside PPO on one ``gym.make`` env (goal: >= 4x steps/s)."""
    pytest.importorskip("stable_baselines3")
    _run(benchmark, lambda n: wl.sb3_ppo_vec(wl.TRAINING_ENV, n_envs, n), full=2048, smoke=256, rounds=3)


@pytest.mark.benchmark(group="5-evaluation")
@pytest.mark.parametrize("batched", [True, False], ids=["rollout_batch", "single-env"])
def test_evaluation_of_test_seeds(benchmark, batched):
    count = 4 if benchmark.disabled else len(wl.TEST_SEEDS)
    seeds = range(wl.TEST_SEEDS.start, wl.TEST_SEEDS.start + count)
    wl.evaluation(wl.EVALUATION_ENV, seeds, batched=True)()  # draws the layouts once, for both
    steps = benchmark.pedantic(wl.evaluation(wl.EVALUATION_ENV, seeds, batched), rounds=1, iterations=1)
    benchmark.extra_info["env_steps_per_call"] = steps


@pytest.mark.benchmark(group="6-render-frame")
@pytest.mark.parametrize("env_id", ["auvbench/DynamicObstacle-v0", "auvbench/RandomDynamic-v3", "Pendulum-v1"])
def test_rgb_array_frame(benchmark, env_id):
    """One ``env.render()`` in ``rgb_array`` mid-episode (goal: <= 2 ms; Pendulum draws with pygame)."""
    if env_id == "Pendulum-v1":
        pytest.importorskip("pygame")
    import gymnasium as gym
    import numpy as np

    with gym.make(env_id, render_mode="rgb_array") as env:
        env.reset(seed=10_000)
        for _ in range(60):
            env.step(np.full(env.action_space.shape, 0.1, dtype=np.float32))
        env.render()  # the first frame draws the layout's fixed part
        benchmark.pedantic(env.render, rounds=3 if benchmark.disabled else 300, iterations=1)


@pytest.mark.benchmark(group="7-agent-format")
@pytest.mark.parametrize("agent_format", ["sb3-zip", "onnx"])
def test_evaluation_of_an_agent_file(benchmark, agent_format, tmp_path_factory):
    """One committed agent on the main track's 1,000 test seeds, as its zip and as its ONNX export."""
    from pathlib import Path

    pytest.importorskip("torch")
    path = str(Path(__file__).resolve().parents[1] / wl.AGENT_ZIP)
    if agent_format == "onnx":
        pytest.importorskip("onnxruntime")
        from auvbench.export import export_zip

        onnx_path = tmp_path_factory.mktemp("onnx") / "policy.onnx"
        onnx_path.write_bytes(export_zip(path).data)
        path = str(onnx_path)
    count = 4 if benchmark.disabled else len(wl.TEST_SEEDS)
    run = wl.agent_evaluation(path, wl.AGENT_ENV, range(wl.TEST_SEEDS.start, wl.TEST_SEEDS.start + count))
    run()  # warm-up: numba compiles the batched env, the layouts are drawn once
    steps = benchmark.pedantic(run, rounds=1 if benchmark.disabled else 3, iterations=1)
    benchmark.extra_info["env_steps_per_call"] = steps


@pytest.mark.benchmark(group="7-dynamics-batch")
@pytest.mark.parametrize("kind", wl.DYNAMICS_KINDS)
def test_dynamics_of_a_batch(benchmark, kind):
    """The batched env's two RK4 definitions for REMUS 100 over 1024 vehicles (no peer: a design choice)."""
    from auvbench import accel

    if not accel.numba_available():
        pytest.skip("numba not available")
    _run(benchmark, lambda n: wl.dynamics_batch(kind, n), full=100, smoke=1)
