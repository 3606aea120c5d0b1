"""Where the single env's time goes on a main-track id: the parts of a reset, and the step kernel with CPython's exact
``hypot`` (the single env's) against the C library's, each timed alone in a tight loop (the best of 5 repeats).

The parts add up to less than a reset inside an episode loop, whose calls run colder than each part's own loop;
``benchmarks/single_env_ratio.py`` times the real sequence. Run: ``python benchmarks/single_env_parts.py``.
"""

from __future__ import annotations

import argparse
import timeit

import gymnasium as gym
import numpy as np

import auvbench  # noqa: F401 - registers the ids
from auvbench import accel, fast_step
from auvbench.scenarios import barrier_layouts
from auvbench.world import World


def _best_us(function, number: int) -> float:
    return min(timeit.repeat(function, number=number, repeat=5)) / number * 1e6


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="auvbench/RandomStatic-v3")
    parser.add_argument("--number", type=int, default=3000)
    args = parser.parse_args(argv)
    env = gym.make(args.env)
    env.reset(seed=3)
    unwrapped = env.unwrapped
    for _ in range(5):
        env.step(np.zeros(1, dtype=np.float32))
    config = unwrapped.scenario.random
    seed = np.array([5], dtype=np.int64)
    obstacles, scalars = barrier_layouts.draw_arrays(config, seed)
    layout, model, step = unwrapped.layout, unwrapped.model, unwrapped._fast
    world = World(layout, model, detect_events=False)
    slots, max_obstacles = unwrapped.observation_type.slots, unwrapped.max_obstacles
    parts = {
        "env.reset() (gym.make's wrappers, a fresh training layout)": lambda: env.reset(),
        "  the layout kernel (draw_arrays, one seed)": lambda: barrier_layouts.draw_arrays(config, seed),
        "  the layout's spec (spec_from_arrays, unchecked)": lambda: barrier_layouts.spec_from_arrays(
            config, "layout", obstacles[0], scalars[0], check=False
        ),
        "  World(layout, model, detect_events=False)": lambda: World(layout, model, detect_events=False),
        "  fast_step.layout_step into the env's arrays": lambda: fast_step.layout_step(
            layout, model, unwrapped.reward_config, slots, max_obstacles, step
        ),
        "  fast_step.start_episode (first observation, events)": lambda: fast_step.start_episode(
            step, world, unwrapped.np_random
        ),
    }
    print(f"{args.env}: {len(layout.obstacles)} obstacles in the timed layout")
    for name, function in parts.items():
        print(f"{name}: {_best_us(function, args.number):.2f} µs")
    c_hypot = accel.direct_entry(accel.vector_kernel_functions()["post_step"], step.arguments)
    kernels = {
        "step kernel, CPython's hypot (the single env's)": step.post_step,
        "step kernel, C library's hypot": c_hypot,
    }
    for name, kernel in kernels.items():
        print(f"{name}: {_best_us(lambda kernel=kernel: kernel(*step.arguments), 10 * args.number):.3f} µs")


if __name__ == "__main__":
    main()
