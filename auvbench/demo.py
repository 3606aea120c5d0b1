"""Demo: one episode of the scripted avoidance controller, saved as a top-down picture.

    python -m auvbench.demo                      # auvbench/SingleObstacle-v0 -> demo.png
    python -m auvbench.demo --scenario auvbench/DynamicObstacle-v0 --out dynamic.png
"""

from __future__ import annotations

import argparse
import sys

import gymnasium as gym

import auvbench  # noqa: F401  (registers the ids)
from auvbench.controllers import AvoidanceController


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m auvbench.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="auvbench/SingleObstacle-v0", help="registered gym id")
    parser.add_argument("--seed", type=int, default=0, help="reset seed (the layout of random scenarios)")
    parser.add_argument("--out", default="demo.png", help="PNG file to write")
    args = parser.parse_args(argv)
    try:
        from PIL import Image
    except ImportError:
        print('the demo needs matplotlib (it brings pillow): pip install "auvbench[plot]"', file=sys.stderr)
        return 1
    with gym.make(args.scenario, render_mode="rgb_array") as env:
        env.reset(seed=args.seed)
        controller = AvoidanceController()
        terminated = truncated = False
        steps = 0
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(controller(env))
            steps += 1
        Image.fromarray(env.render()).save(args.out)
    outcome = "success" if info["is_success"] else "collision" if info["collision"] else "no success"
    closest = ", ".join(f"{d:.2f}" for d in info["min_distance"])
    print(f"{args.scenario}: {outcome} after {steps} steps; closest obstacle centre distances (m): {closest}")
    print(f"saved {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
