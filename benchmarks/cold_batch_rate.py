"""The batched env's cold-autoreset rate at 1024 envs on the main-track ids (row 2 of docs/speed.md): the quick
check for comparing two revisions on a noisy machine, as ``benchmarks/single_env_ratio.py`` does for the single env.

Each round is a fresh workload (:func:`benchmarks.workloads.vector_env`: uniformly random actions, autoresets into
fresh training layouts, nothing cached) after one untimed call for numba's compilation; prints the median rate.
Run: ``python benchmarks/cold_batch_rate.py``; for another revision, with auvbench imported from a worktree of it:
``git worktree add /tmp/rev <commit> && PYTHONPATH=/tmp/rev python benchmarks/cold_batch_rate.py``.
"""

from __future__ import annotations

import argparse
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


if __name__ == "__main__":
    main()
