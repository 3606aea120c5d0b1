"""Where the batched env's time goes at 1024 envs: the parts of one batch step, each timed alone in a tight loop
(the best of 3 repeats), after 50 steps of uniformly random actions.

The parts add up to about a whole step; ``benchmarks/cold_batch_rate.py`` times the real sequence with its cold
autoresets. Run: ``python benchmarks/batch_step_parts.py [--env ID]``.
"""

from __future__ import annotations

import argparse
import timeit

import gymnasium as gym
import numpy as np

import auvbench  # noqa: F401 - registers the ids
from auvbench.reward import TERM_NAMES

RESET_ROWS = 13  # about the autoresets of one batch step under random actions on the main-track ids


def _best_us(function, number: int) -> float:
    return min(timeit.repeat(function, number=number, repeat=3)) / number * 1e6


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="auvbench/RandomDynamicHard-v3")
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--number", type=int, default=500)
    args = parser.parse_args(argv)
    n = args.num_envs
    env = gym.make_vec(args.env, num_envs=n, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        env.step(rng.uniform(-1.0, 1.0, (n, 1)))
    actions = rng.uniform(-1.0, 1.0, (n, 1))
    commands = actions[:, 0] * env.model.delta_max
    rows = np.arange(n)
    reset_rows = np.linspace(0, n - 1, RESET_ROWS).astype(np.int64)
    ended = np.zeros(n, dtype=bool)
    ended[reset_rows] = True
    parts = {
        "whole step (env.step)": lambda: env.step(actions),
        "  applied commands (action delay, rudder failure)": lambda: env._applied_commands(commands),
        "  dynamics (vectorised RK4 and its numpy around it)": lambda: env._advance_vehicle(commands),
        "  obstacle motion": lambda: env._move_obstacles(),
        "  events, reward, observation of every row (with the sensor noise)": lambda: env._post_step_rows(
            rows, np.zeros((len(TERM_NAMES), n)), np.zeros(n)
        ),
        f"  autoresets of {RESET_ROWS} rows (training seeds, layouts, first observations)": lambda: env._reset_envs(
            reset_rows, [None] * n
        ),
        f"    of which the {RESET_ROWS} layouts": lambda: env._put_barrier_layouts(reset_rows),
        f"  info, {RESET_ROWS} rows ended": lambda: env._info(ended, {}),
        "  info, no row ended": lambda: env._info(np.zeros(n, dtype=bool), {}),
    }
    print(f"{args.env} x{n}")
    for name, function in parts.items():
        print(f"{name}: {_best_us(function, args.number):.1f} µs")


if __name__ == "__main__":
    main()
