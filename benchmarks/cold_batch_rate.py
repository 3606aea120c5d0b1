"""The batched env's cold-autoreset rate at 1024 envs on the main-track ids (row 2 of docs/speed.md): the quick
check for comparing two revisions on a noisy machine, as ``benchmarks/single_env_ratio.py`` does for the single env.

Each round is a fresh workload (:func:`benchmarks.workloads.vector_env`: uniformly random actions, autoresets into
fresh training layouts, nothing cached) after one untimed call for numba's compilation; prints the median rate.
Run: ``python benchmarks/cold_batch_rate.py``; for another revision, with auvbench imported from a worktree of it:
``git worktree add /tmp/rev <commit> && PYTHONPATH=/tmp/rev python benchmarks/cold_batch_rate.py``.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

import numpy as np

# Run as a script, benchmarks.workloads is found in this checkout, after PYTHONPATH (another revision's, if given).
sys.path.append(str(Path(__file__).resolve().parents[1]))

import auvbench
from benchmarks.workloads import MAIN_ENVS, vector_env


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=100, help="batched steps per round")
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--num-threads", type=int, default=1, help="AUVVectorEnv's num_threads")
    parser.add_argument("--env", action="append", choices=MAIN_ENVS, help="only this id (repeatable); default: all")
    parser.add_argument(
        "--profile", action="store_true", help="also profile one more round: the shares of the step kernel, the RK4 "
        "and the sensor noise, and the step kernel's time relative to the RK4's (a ratio a busy machine moves less)"
    )
    args = parser.parse_args(argv)
    threads = {"num_threads": args.num_threads} if args.num_threads != 1 else {}
    print(f"auvbench from {auvbench.__file__}")
    for env_id in args.env or MAIN_ENVS:
        rates = []
        for round_seed in range(args.rounds):
            run = vector_env(env_id, args.num_envs, args.steps, "vector_entry_point", seed=round_seed, **threads)
            run()  # compilation (first round) and the first resets; the timed call autoresets into fresh layouts
            start = time.perf_counter()
            steps = run()
            rates.append(steps / (time.perf_counter() - start))
        print(
            f"{env_id} x{args.num_envs}, {args.num_threads} thread(s): {np.median(rates):,.0f} env-steps/s "
            f"(median of {args.rounds} rounds)"
        )
        if args.profile:
            print(f"  {profile(run)}")


def profile(run) -> str:
    """One more call of ``run`` under cProfile: total time, and the step kernel's, RK4's and noise's parts."""
    profiler = cProfile.Profile()
    profiler.enable()
    run()
    profiler.disable()
    stats = pstats.Stats(profiler).stats  # (file, line, name) -> (calls, calls, own time, cumulative time, callers)
    total = sum(entry[2] for entry in stats.values())
    own = {name: entry[2] for (_, _, name), entry in stats.items()}
    cumulative = {name: entry[3] for (_, _, name), entry in stats.items()}
    kernel, rk4, noise = own["post_step"], own["remus100_substep"], cumulative.get("_sensor_noise", 0.0)
    return (
        f"profiled: {total * 1e3:.0f} ms; step kernel {kernel / total:.0%}, RK4 {rk4 / total:.0%}, sensor noise "
        f"{noise / total:.0%}; step kernel / RK4 {kernel / rk4:.2f}"
    )


if __name__ == "__main__":
    main()
