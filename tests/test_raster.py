"""The numpy renderer (auvbench/raster.py): what each frame shows, where, and that it needs no plotting package."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from auvbench.raster import DETECTION, OBSTACLE, TARGET, VEHICLE, WHITE, Canvas, FrameDrawer
from auvbench.scenarios import get


def pixel(canvas: Canvas, xy: tuple[float, float]) -> tuple[int, int]:
    col, row = np.rint(canvas.to_pixels(np.asarray(xy))[0]).astype(int)
    return int(row), int(col)


def test_canvas_keeps_the_arena_in_frame_with_y_down_and_equal_scale() -> None:
    layout = get("SingleObstacle-v0").fixed
    canvas = Canvas(layout)
    arena = layout.arena
    corners = canvas.to_pixels(np.array([(arena.x_min, arena.y_min), (arena.x_max, arena.y_max)]))
    assert (corners >= 0).all() and corners[1, 0] < 720 and corners[1, 1] < 480
    assert corners[1, 1] > corners[0, 1]  # y (starboard) points down the page
    one_metre = canvas.to_pixels(np.array([(0.0, 0.0), (1.0, 1.0)]))
    assert np.allclose(np.diff(one_metre, axis=0), canvas.scale)


def test_frame_shows_target_obstacles_their_circles_and_the_vehicle() -> None:
    with gym.make("auvbench/DynamicObstacle-v0", render_mode="rgb_array") as env:
        env.reset(seed=0)
        for _ in range(5):
            env.step(np.zeros(1, dtype=np.float32))
        frame = env.render()
        layout, world = env.unwrapped.layout, env.unwrapped.world
    assert frame.shape == (480, 720, 3) and frame.dtype == np.uint8
    canvas = Canvas(layout)
    assert tuple(frame[pixel(canvas, layout.target)]) == TARGET
    for obstacle, position in zip(layout.obstacles, world.obstacle_positions):
        assert tuple(frame[pixel(canvas, position)]) == OBSTACLE
        # the detection circle passes through the point straight ahead (up the page) at its radius
        row, col = pixel(canvas, (position[0], position[1] - layout.detection_radius(obstacle)))
        near = frame[row - 1 : row + 2, col - 1 : col + 2].reshape(-1, 3)
        assert any(tuple(p) == DETECTION for p in near)
    vehicle = world.vehicle
    assert tuple(frame[pixel(canvas, (vehicle.x, vehicle.y))]) == VEHICLE
    assert tuple(frame[470, 5]) == WHITE  # outside the arena


def test_the_layouts_fixed_part_is_drawn_once_and_redrawn_for_a_new_layout() -> None:
    scenario = get("RandomStatic-v1")
    drawer = FrameDrawer()
    first, second = scenario.layout(0), scenario.layout(1)
    frame_a = drawer.draw(first, [o.position for o in first.obstacles], [(0.0, 0.0)], (0.0, 0.0, 0.0), 0)
    cached = drawer._background
    drawer.draw(first, [o.position for o in first.obstacles], [(0.0, 0.0)], (0.0, 0.0, 0.0), 1)
    assert drawer._background is cached
    frame_b = drawer.draw(second, [o.position for o in second.obstacles], [(0.0, 0.0)], (0.0, 0.0, 0.0), 0)
    assert drawer._background is not cached and not np.array_equal(frame_a, frame_b)


def test_progress_bar_grows_with_the_steps() -> None:
    layout = get("SingleObstacle-v0").fixed
    drawer = FrameDrawer()
    bars = []
    for step in (0, layout.max_episode_steps // 2, layout.max_episode_steps):
        frame = drawer.draw(layout, [o.position for o in layout.obstacles], [(0.0, 0.0)], (0.0, 0.0, 0.0), step)
        bars.append(int((frame[1] != 255).any(axis=1).sum()))
    assert bars == [0, 360, 720]


def test_rgb_array_needs_no_matplotlib() -> None:
    code = (
        "import sys; sys.modules['matplotlib'] = None; import gymnasium as gym, auvbench; "
        "env = gym.make('auvbench/RandomDynamic-v1', render_mode='rgb_array'); env.reset(seed=0); "
        "print(env.render().shape)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "(480, 720, 3)", done.stderr


def test_the_video_command_writes_a_gif_of_an_episode(tmp_path) -> None:
    pytest.importorskip("PIL")
    from PIL import Image

    from auvbench.video import main

    out = tmp_path / "episode.gif"
    assert main(["--scenario", "auvbench/SingleObstacle-v0", "--out", str(out), "--every", "10"]) == 0
    with Image.open(out) as gif:
        assert gif.size == (360, 240) and gif.n_frames > 5
