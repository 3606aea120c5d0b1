"""Where the batched env's time goes at 1024 envs: the parts of one batch step, each timed alone in a tight loop
(the best of 3 repeats), after 50 steps of uniformly random actions.

Alone, each part runs on the state after those steps (none of them moves the vehicles), with warm caches;
``--in-sequence`` also times the same methods inside 250 real steps (each wrapped in a timer; nested calls are
counted in their callers too). ``benchmarks/cold_batch_rate.py`` times the real sequence with its cold autoresets.
Run: ``python benchmarks/batch_step_parts.py [--env ID] [--in-sequence]``.
"""

from __future__ import annotations

import argparse
import time
import timeit
from collections import Counter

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
    parser.add_argument("--in-sequence", action="store_true", help="also time the parts inside real steps")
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
        "  applied commands (action delay, rudder failure)": lambda: env._applied_commands(commands),
        # the dynamics without storing the result: repeated, _advance_vehicle would drive every vehicle away
        "  dynamics (vectorised RK4 and its numpy around it)": lambda: env._step_dynamics(
            env.vehicle, commands, env._static["current"], env.dt, env.substeps
        ),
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
    print(f"{args.env} x{n}; each part alone, on the state after 50 steps:")
    for name, function in parts.items():
        print(f"{name}: {_best_us(function, args.number):.1f} µs")
    if args.in_sequence:
        _in_sequence(env, rng, steps=250)


def _in_sequence(env, rng: np.random.Generator, steps: int) -> None:
    """The step's methods timed inside ``steps`` real steps of uniformly random actions (µs per step)."""
    spent: Counter = Counter()
    clock = time.perf_counter
    for name in ("_applied_commands", "_advance_vehicle", "_move_obstacles", "_post_step_rows", "_sensor_noise",
                 "_reset_envs", "_put_barrier_layouts", "_info"):  # fmt: skip
        method = getattr(env, name)

        def timed(*arguments, _method=method, _name=name, **keywords):
            start = clock()
            result = _method(*arguments, **keywords)
            spent[_name] += clock() - start
            return result

        setattr(env, name, timed)
    actions = [rng.uniform(-1.0, 1.0, (env.num_envs, 1)) for _ in range(steps)]
    start = clock()
    for action in actions:
        env.step(action)
    print(f"in sequence, {steps} steps: a step {(clock() - start) / steps * 1e6:.1f} µs")
    for name, seconds in spent.most_common():
        print(f"  {name}: {seconds / steps * 1e6:.1f} µs")


if __name__ == "__main__":
    main()
