"""The single env's call of the step kernel: ``post_step_row`` on its two buffers (6 arguments) against
``post_step`` on the same 30 arrays, both through their compiled entry points (``accel.direct_entry``), rounds
interleaved in one process (docs/speed.md, "What runs where").

Run: ``python benchmarks/kernel_call.py``. Prints the median µs a call of each and the difference per array that
the 6-argument call does not unbox.
"""

from __future__ import annotations

import argparse
import timeit

import gymnasium as gym
import numpy as np

from auvbench.accel import direct_entry, vector_kernel_functions

IDS = ("auvbench/MultiObstacle-v0", "auvbench/RandomStatic-v3")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args(argv)
    post_step = vector_kernel_functions(exact=True)["post_step"]
    for env_id in IDS:
        env = gym.make(env_id).unwrapped
        env.reset(seed=1)
        step = env._fast
        arrays = tuple(step.arguments)
        whole = direct_entry(post_step, arrays)
        calls = {"post_step_row (6 arguments)": (step.post_step, step.call), "post_step (30 arrays)": (whole, arrays)}
        times: dict[str, list[float]] = {name: [] for name in calls}
        for _ in range(args.rounds):
            for name, (function, arguments) in calls.items():
                seconds = timeit.timeit(lambda f=function, a=arguments: f(*a), number=args.calls)
                times[name].append(seconds / args.calls * 1e6)
        medians = {name: float(np.median(values)) for name, values in times.items()}
        row, whole_time = medians["post_step_row (6 arguments)"], medians["post_step (30 arrays)"]
        print(
            f"{env_id} ({len(env.layout.obstacles)} obstacles, {step.positions.shape[1]} columns): "
            + ", ".join(f"{name} {value:.2f} µs" for name, value in medians.items())
            + f"; {(whole_time - row) * 1e3 / 24:.0f} ns per array not unboxed (median of {args.rounds} rounds)"
        )


if __name__ == "__main__":
    main()
