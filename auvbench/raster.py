"""The env's frames drawn with numpy: the top-down view as a ``(480, 720, 3)`` uint8 array in about a millisecond.

What Gymnasium's classic-control envs do with pygame, done with array slices so rendering needs no extra package:
the layout's fixed part (background, arena, target and the static obstacles with their detection, unsafe and
collision circles) is drawn once per layout and copied; each frame adds the moving obstacles with their circles
and tracks, the vehicle's trail, the vehicle and a bar of elapsed steps along the top edge. Circles are drawn as
points along their circumference (work in proportion to the perimeter, not the area), discs and the vehicle as
masks over their bounding boxes.
The paper's figures stay in matplotlib (``auvbench.render.draw_layout``).

Geometry: x to the right, y (starboard) down the page, as in the paper's figures (SPEC §1); equal scale on
both axes; the arena plus a 2 m margin fits the frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auvbench.scenarios.spec import ScenarioSpec

HEIGHT, WIDTH = 480, 720
MARGIN_M = 2.0  # world margin around the arena, m

Color = tuple[int, int, int]
WHITE: Color = (255, 255, 255)
ARENA: Color = (77, 77, 77)
TARGET: Color = (0, 0, 0)
OBSTACLE: Color = (214, 39, 40)  # matplotlib's tab: colours, as in the paper's figures
DETECTION: Color = (44, 160, 44)
UNSAFE: Color = (31, 119, 180)
COLLISION: Color = (255, 127, 14)
TRACK: Color = (214, 39, 40)
VEHICLE: Color = (148, 103, 189)
PROGRESS: Color = (200, 200, 200)


class Canvas:
    """World-to-pixel transform of one layout's arena, and the drawing primitives on a frame."""

    def __init__(self, layout: ScenarioSpec, height: int = HEIGHT, width: int = WIDTH) -> None:
        arena = layout.arena
        self.x0, self.y0 = arena.x_min - MARGIN_M, arena.y_min - MARGIN_M
        span_x = arena.x_max - arena.x_min + 2 * MARGIN_M
        span_y = arena.y_max - arena.y_min + 2 * MARGIN_M
        self.scale = min(width / span_x, height / span_y)  # px per m
        self.offset_col = (width - span_x * self.scale) / 2
        self.offset_row = (height - span_y * self.scale) / 2
        self.height, self.width = height, width

    def to_pixels(self, xy: np.ndarray) -> np.ndarray:
        """World points ``(n, 2)`` in m -> pixel ``(n, 2)`` (column, row) as floats."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        cols = self.offset_col + (xy[:, 0] - self.x0) * self.scale
        rows = self.offset_row + (xy[:, 1] - self.y0) * self.scale
        return np.stack([cols, rows], axis=1)

    def _plot(self, frame: np.ndarray, cols: np.ndarray, rows: np.ndarray, color: Color) -> None:
        cols = np.rint(cols).astype(np.intp)
        rows = np.rint(rows).astype(np.intp)
        inside = (cols >= 0) & (cols < self.width) & (rows >= 0) & (rows < self.height)
        frame[rows[inside], cols[inside]] = color

    def polyline(self, frame: np.ndarray, points_m: np.ndarray, color: Color, thickness: int = 1) -> None:
        """A line through world points ``(n, 2)``, sampled every half pixel; ``thickness`` 1 or 2 px."""
        pixels = self.to_pixels(points_m)
        if len(pixels) == 1:
            pixels = np.repeat(pixels, 2, axis=0)
        start, delta = pixels[:-1], np.diff(pixels, axis=0)
        counts = np.maximum(np.ceil(np.abs(delta).max(axis=1) * 2).astype(np.intp), 1) + 1
        segment = np.repeat(np.arange(len(counts)), counts)
        fraction = (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)) / np.repeat(
            counts - 1, counts
        )
        samples = start[segment] + delta[segment] * fraction[:, None]
        for shift in range(thickness):
            self._plot(frame, samples[:, 0] + shift, samples[:, 1], color)
            self._plot(frame, samples[:, 0], samples[:, 1] + shift, color)

    def circle(self, frame: np.ndarray, centre_m: Sequence[float], radius_m: float, color: Color) -> None:
        """A 1 px circle outline: points along the circumference, 0.7 px apart."""
        (col, row), radius = self.to_pixels(np.asarray(centre_m))[0], radius_m * self.scale
        count = max(int(2 * math.pi * radius / 0.7), 8)
        angles = np.linspace(0.0, 2 * math.pi, count, endpoint=False)
        self._plot(frame, col + radius * np.cos(angles), row + radius * np.sin(angles), color)

    def disc(self, frame: np.ndarray, centre_m: Sequence[float], radius_m: float, color: Color) -> None:
        """A filled disc (at least one pixel)."""
        (col, row), radius = self.to_pixels(np.asarray(centre_m))[0], max(radius_m * self.scale, 0.5)
        r0, r1 = max(int(row - radius), 0), min(int(row + radius) + 2, self.height)
        c0, c1 = max(int(col - radius), 0), min(int(col + radius) + 2, self.width)
        if r0 >= r1 or c0 >= c1:
            return
        rows, cols = np.ogrid[r0:r1, c0:c1]
        mask = (rows - row) ** 2 + (cols - col) ** 2 <= radius**2
        frame[r0:r1, c0:c1][mask] = color

    def polygon(self, frame: np.ndarray, points_m: np.ndarray, color: Color) -> None:
        """A filled convex polygon (vertices in either order)."""
        pixels = self.to_pixels(points_m)
        r0, r1 = max(int(pixels[:, 1].min()), 0), min(int(pixels[:, 1].max()) + 2, self.height)
        c0, c1 = max(int(pixels[:, 0].min()), 0), min(int(pixels[:, 0].max()) + 2, self.width)
        if r0 >= r1 or c0 >= c1:
            return
        rows, cols = np.mgrid[r0:r1, c0:c1]
        signs = []
        for (ax, ay), (bx, by) in zip(pixels, np.roll(pixels, -1, axis=0)):
            signs.append((bx - ax) * (rows - ay) - (by - ay) * (cols - ax))
        stacked = np.stack(signs)
        mask = np.all(stacked >= 0, axis=0) | np.all(stacked <= 0, axis=0)
        frame[r0:r1, c0:c1][mask] = color


def draw_obstacle(
    frame: np.ndarray, canvas: Canvas, layout: ScenarioSpec, index: int, position: Sequence[float]
) -> None:
    """Obstacle ``index`` of ``layout`` at ``position``: its track if it moves, its three circles, its body."""
    obstacle = layout.obstacles[index]
    if obstacle.motion is not None:
        canvas.polyline(frame, np.array([obstacle.motion.end_a, obstacle.motion.end_b], dtype=float), TRACK)
    canvas.circle(frame, position, layout.detection_radius(obstacle), DETECTION)
    canvas.circle(frame, position, layout.unsafe_radius(obstacle), UNSAFE)
    canvas.circle(frame, position, layout.collision_radius(obstacle), COLLISION)
    canvas.disc(frame, position, obstacle.radius, OBSTACLE)


def background(layout: ScenarioSpec, canvas: Canvas) -> np.ndarray:
    """The fixed part of a layout's frames: white, the arena's edge, the target and the static obstacles."""
    frame = np.full((canvas.height, canvas.width, 3), 255, dtype=np.uint8)
    arena = layout.arena
    corners = [
        (arena.x_min, arena.y_min),
        (arena.x_max, arena.y_min),
        (arena.x_max, arena.y_max),
        (arena.x_min, arena.y_max),
        (arena.x_min, arena.y_min),
    ]
    canvas.polyline(frame, np.asarray(corners), ARENA)
    canvas.disc(frame, layout.target, layout.target_radius, TARGET)
    for index, obstacle in enumerate(layout.obstacles):
        if obstacle.motion is None:
            draw_obstacle(frame, canvas, layout, index, obstacle.position)
    return frame


def vehicle_triangle(x: float, y: float, heading: float, size: float = 2.5) -> np.ndarray:
    """The vehicle's marker: a triangle pointing along ``heading`` (rad), ``size`` m nose to centre."""
    return np.array(
        [
            (x + size * math.cos(heading), y + size * math.sin(heading)),
            (x + 0.6 * size * math.cos(heading + 2.5), y + 0.6 * size * math.sin(heading + 2.5)),
            (x + 0.6 * size * math.cos(heading - 2.5), y + 0.6 * size * math.sin(heading - 2.5)),
        ]
    )


class FrameDrawer:
    """Draws frames of one env; the background is redrawn only when the layout changes (a new random layout)."""

    def __init__(self, height: int = HEIGHT, width: int = WIDTH) -> None:
        self.height, self.width = height, width
        self._layout: ScenarioSpec | None = None
        self._canvas: Canvas | None = None
        self._background: np.ndarray | None = None

    def _prepare(self, layout: ScenarioSpec) -> Canvas:
        if self._layout is not layout or self._canvas is None:
            self._canvas = Canvas(layout, self.height, self.width)
            self._background = background(layout, self._canvas)
            self._layout = layout
        return self._canvas

    def draw(
        self,
        layout: ScenarioSpec,
        obstacle_positions: Sequence[Sequence[float]],
        trail: Sequence[Sequence[float]],
        vehicle: tuple[float, float, float],
        step: int,
    ) -> np.ndarray:
        """One frame: ``vehicle`` is (x, y, heading) in m and rad, ``trail`` the positions so far, ``step`` the
        steps taken (the bar along the top edge shows ``step / layout.max_episode_steps``)."""
        canvas = self._prepare(layout)
        assert self._background is not None
        frame = self._background.copy()
        for index, position in enumerate(obstacle_positions):
            if layout.obstacles[index].motion is not None:  # the static ones are in the background
                draw_obstacle(frame, canvas, layout, index, position)
        canvas.polyline(frame, np.asarray(trail, dtype=float), VEHICLE, thickness=2)
        canvas.polygon(frame, vehicle_triangle(*vehicle), VEHICLE)
        done = int(self.width * min(step / max(layout.max_episode_steps, 1), 1.0))
        frame[:4, :done] = PROGRESS
        return frame
