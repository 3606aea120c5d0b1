"""Where SB3 PPO's time goes, on ``auvbench.sb3.make_vec_env(id, 16)`` and on one ``gym.make`` env: the rollouts
(env steps and the policy's forward passes) against the gradient epochs, per sample.

The speed table's row "SB3 PPO on auvbench.sb3.make_vec_env" asks for 4x the steps/s of PPO on one env with the
same hyperparameters per sample (:func:`benchmarks.workloads.sb3_ppo_vec`: 256-sample rollouts, minibatches of
64, 10 epochs, one torch thread). Both sides then run the same gradient epochs on every sample, so no env,
however fast, can make the batched side faster than ``(rollout + train on one env) / (train)`` per sample: this
script measures that ceiling beside the ratio reached.

Run: ``python -m benchmarks.ppo_time_split`` (about two minutes; the rounds of the two sides interleaved).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

from benchmarks import workloads as wl


def _timed_model(n_envs: int) -> tuple[Any, dict[str, float]]:
    """A PPO model as :func:`benchmarks.workloads.sb3_ppo_vec` builds it, its ``collect_rollouts`` and ``train``
    timed into the returned dict (seconds, summed)."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    from auvbench.sb3 import make_vec_env

    torch.set_num_threads(1)
    env: Any = gym.make(wl.TRAINING_ENV) if n_envs == 1 else make_vec_env(wl.TRAINING_ENV, n_envs, seed=0)
    model = PPO("MlpPolicy", env, seed=0, n_steps=256 // n_envs, batch_size=64, device="cpu")
    model.learn(total_timesteps=256)  # warm-up: compilation, first allocations
    seconds = {"collect_rollouts": 0.0, "train": 0.0}

    def timed(name: str, method: Callable[..., Any]) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                seconds[name] += time.perf_counter() - start

        return call

    # Instance attributes shadow the methods that BaseAlgorithm.learn calls on self.
    model.collect_rollouts = timed("collect_rollouts", model.collect_rollouts)
    model.train = timed("train", model.train)
    return model, seconds


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=7, help="interleaved rounds per side (default 7)")
    parser.add_argument("--steps", type=int, default=4_096, help="samples learned per round (default 4096)")
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.steps < 256 or args.steps % 256:
        parser.error(f"--rounds must be >= 1 and --steps a multiple of 256, got {args.rounds} and {args.steps}")
    sides = {n: _timed_model(n) for n in (16, 1)}
    per_round: dict[int, list[tuple[float, float, float, float]]] = {n: [] for n in sides}
    for _ in range(args.rounds):
        for n, (model, seconds) in sides.items():
            seconds.update(collect_rollouts=0.0, train=0.0)
            start = time.perf_counter()
            model.learn(total_timesteps=args.steps, reset_num_timesteps=False)
            total = time.perf_counter() - start
            rollout, train = seconds["collect_rollouts"], seconds["train"]
            to_us = 1e6 / args.steps  # total, rollouts, gradient epochs, the rest of learn(), per sample
            per_round[n].append((total * to_us, rollout * to_us, train * to_us, (total - rollout - train) * to_us))
    print(f"SB3 PPO on {wl.TRAINING_ENV}: µs per sample, median of {args.rounds} rounds of {args.steps} samples")
    print("| side | total | rollouts | gradient epochs | rest |")
    print("| --- | --- | --- | --- | --- |")
    for n, rounds in per_round.items():
        total, rollout, train, rest = (statistics.median(r[i] for r in rounds) for i in range(4))
        side = f"make_vec_env x{n}" if n > 1 else "gym.make x1"
        print(f"| {side} | {total:.0f} | {rollout:.0f} | {train:.0f} | {rest:.0f} |")
    ratios = [one[0] / vec[0] for one, vec in zip(per_round[1], per_round[16])]
    ceilings = [one[0] / vec[2] for one, vec in zip(per_round[1], per_round[16])]
    print(f"steps/s ratio reached (x16 over x1, median of per-round ratios): {statistics.median(ratios):.2f}x")
    print(
        "ceiling with free rollouts on the x16 side, (x1 total) / (x16 gradient epochs): "
        f"{statistics.median(ceilings):.2f}x"
    )


if __name__ == "__main__":
    main()
