"""Demo: one episode of the scripted avoidance controller, saved as a top-down picture.

    python -m auvbench.demo                      # auvbench/SingleObstacle-v0 -> demo.png
    python -m auvbench.demo --scenario auvbench/DynamicObstacle-v0 --out dynamic.png
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import gymnasium as gym

import auvbench  # noqa: F401  (registers the ids)
from auvbench.cli_args import file_with_suffix, registered_scenario
from auvbench.controllers import AvoidanceController
from auvbench.files import write_atomic_bytes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m auvbench.demo", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenario", type=registered_scenario, default="auvbench/SingleObstacle-v0", help="registered gym id"
    )
    parser.add_argument("--seed", type=int, default=0, help="reset seed (the layout of random scenarios)")
    parser.add_argument(
        "--out",
        type=file_with_suffix(".png"),
        default=Path("demo.png"),
        help="PNG file to write (replaced if it exists, atomically)",
    )
    args = parser.parse_args(argv)
    if not args.out.parent.is_dir():
        parser.error(f"--out: folder {args.out.parent} does not exist")
    try:
        from PIL import Image
    except ImportError:
        print('the demo needs matplotlib (it brings pillow): pip install "auvbench[plot]"', file=sys.stderr)
        return 1
    scenario_id = args.scenario.gym_id
    with gym.make(scenario_id, render_mode="rgb_array") as env:
        env.reset(seed=args.seed)
        controller = AvoidanceController()
        terminated = truncated = False
        steps = 0
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(controller(env))
            steps += 1
        picture = io.BytesIO()
        Image.fromarray(env.render()).save(picture, format="PNG")
    write_atomic_bytes(args.out, picture.getvalue())
    outcome = "success" if info["is_success"] else "collision" if info["collision"] else "no success"
    closest = ", ".join(f"{d:.2f}" for d in info["min_distance"])
    print(f"{scenario_id}: {outcome} after {steps} steps; closest obstacle centre distances (m): {closest}")
    print(f"saved {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
