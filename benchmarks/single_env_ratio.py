"""The single env's step time over Pendulum-v1's, rounds interleaved in one process (median of per-round ratios):
the quick check behind row 1 of docs/speed.md, for comparing two revisions on a noisy machine.

Run: ``python benchmarks/single_env_ratio.py``; for another revision, with auvbench imported from a worktree of it:
``git worktree add /tmp/rev <commit> && PYTHONPATH=/tmp/rev python benchmarks/single_env_ratio.py``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import auvbench

PEER = "Pendulum-v1"
IDS = ("auvbench/MultiObstacle-v0", "auvbench/RandomStatic-v3", "auvbench/RandomDynamic-v3")


def _timed(env_id: str, steps: int, reset_times: list[float]) -> Callable[[], float]:
    """µs per step of ``steps`` uniformly random actions, resetting after each episode (as row 1); the µs of
    each reset are appended to ``reset_times``."""
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    clock = time.perf_counter

    def run() -> float:
        start = clock()
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                reset_start = clock()
                env.reset()
                reset_times.append((clock() - reset_start) * 1e6)
        return (clock() - start) / steps * 1e6

    run()  # warm-up: compilation and caches
    reset_times.clear()
    return run


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args(argv)
    reset_times: dict[str, list[float]] = {env_id: [] for env_id in (PEER, *IDS)}
    runs = {env_id: _timed(env_id, args.steps, reset_times[env_id]) for env_id in (PEER, *IDS)}
    ratios: dict[str, list[float]] = {env_id: [] for env_id in IDS}
    peer_times: list[float] = []
    for _ in range(args.rounds):
        times = {env_id: run() for env_id, run in runs.items()}
        peer_times.append(times[PEER])
        for env_id in IDS:
            ratios[env_id].append(times[env_id] / times[PEER])
    print(f"auvbench from {auvbench.__file__}; {PEER}: {np.median(peer_times):.1f} µs a step (median of {args.rounds})")
    for env_id in IDS:
        resets = reset_times[env_id]
        reset_share = sum(resets) / (args.rounds * args.steps)  # µs of resets per step
        print(
            f"{env_id}: {np.median(ratios[env_id]):.2f}x {PEER}'s step time (median of {args.rounds} rounds); "
            f"a reset {np.median(resets):.0f} µs (median of {len(resets)}), {reset_share:.2f} µs a step on "
            f"average; the steps alone {np.median(ratios[env_id]) - reset_share / np.median(peer_times):.2f}x"
        )


if __name__ == "__main__":
    main()
