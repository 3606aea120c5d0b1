"""An episode of the privileged controller as an animated GIF: ``python -m auvbench.video``.

    python -m auvbench.video                                     # DynamicObstacle-v0 -> episode.gif
    python -m auvbench.video --scenario auvbench/RandomDynamic-v3 --seed 10000 --out v3.gif

The frames are the env's own ``rgb_array`` frames (numpy, about a millisecond each); writing the GIF needs Pillow
(the ``video`` extra). The README's animation is ``docs/figures/episode.gif``, made by the first command with
``--out docs/figures/episode.gif``.
"""

from __future__ import annotations

import argparse
import io
import sys
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np

import auvbench.scenarios  # also registers the ids
from auvbench.cli_args import file_with_suffix, registered_scenario
from auvbench.controllers import AvoidanceController
from auvbench.extras import MissingExtraError, require_extra
from auvbench.files import write_atomic_bytes
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig


def episode_frames(scenario: str, seed: int, every: int = 1) -> tuple[list[np.ndarray], dict]:
    """The ``rgb_array`` frames of one episode of the privileged controller (every ``every``-th step, and the
    last) and the last step's info."""
    frames = []
    with gym.make(scenario, render_mode="rgb_array") as env:
        env.reset(seed=seed)
        walls = isinstance(auvbench.scenarios.get(scenario).random, BarrierLayoutConfig)  # v1 and later
        controller = AvoidanceController(plan_route=walls)
        frames.append(env.render())
        done, step, info = False, 0, {}
        while not done:
            _, _, terminated, truncated, info = env.step(controller(env))
            step += 1
            done = terminated or truncated
            if step % every == 0 or done:
                frames.append(env.render())
    return frames, info


def write_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float, scale: float = 1.0) -> Path:
    """Write ``frames`` (uint8 RGB arrays) as a looping GIF at ``fps`` frames per second, resized by ``scale``
    (atomically: an existing file is replaced only by the finished GIF)."""
    require_extra("video", "writing a GIF")
    from PIL import Image

    images = [Image.fromarray(frame) for frame in frames]
    if scale != 1.0:
        size = (max(int(images[0].width * scale), 1), max(int(images[0].height * scale), 1))
        images = [image.resize(size, Image.Resampling.BOX) for image in images]
    # one adaptive palette for the whole clip: the frames share their colours
    palette = images[-1].quantize(colors=32, method=Image.Quantize.MEDIANCUT)
    paletted = [image.quantize(palette=palette, dither=Image.Dither.NONE) for image in images]
    path = Path(path)
    gif = io.BytesIO()
    paletted[0].save(gif, format="GIF", save_all=True, append_images=paletted[1:], duration=int(1000 / fps), loop=0)
    write_atomic_bytes(path, gif.getvalue())
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m auvbench.video", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenario", type=registered_scenario, default="auvbench/DynamicObstacle-v0", help="registered gym id"
    )
    parser.add_argument("--seed", type=int, default=0, help="reset seed (the layout of random scenarios)")
    parser.add_argument(
        "--out",
        type=file_with_suffix(".gif"),
        default=Path("episode.gif"),
        help="GIF file to write (replaced if it exists, atomically)",
    )
    parser.add_argument("--every", type=int, default=2, help="keep every N-th step's frame (default 2)")
    parser.add_argument("--fps", type=float, default=12.0, help="frames per second of the GIF (default 12)")
    parser.add_argument("--scale", type=float, default=0.5, help="resize factor of the 720x480 frames (default 0.5)")
    args = parser.parse_args(argv)
    if args.every < 1 or args.fps <= 0 or not 0 < args.scale <= 1:
        parser.error("--every must be >= 1, --fps > 0 and --scale in (0, 1]")
    try:
        frames, info = episode_frames(args.scenario.gym_id, args.seed, args.every)
        path = write_gif(frames, args.out, args.fps, args.scale)
    except MissingExtraError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    outcome = "success" if info.get("is_success") else "collision" if info.get("collision") else "no success"
    print(f"{args.scenario.gym_id}: {outcome}; {len(frames)} frames -> {path} ({path.stat().st_size / 1e3:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
