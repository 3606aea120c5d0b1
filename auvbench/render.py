"""Top-down view of a world: target, obstacles with their collision, unsafe and detection circles, the vehicle
and its trail.

The env's frames (``rgb_array``, ``human``) are drawn with numpy by :mod:`auvbench.raster` (about a millisecond a
frame, no extra package); ``human`` shows them in a matplotlib window (the ``plot`` extra). :func:`draw_layout`
draws a layout on matplotlib axes for the paper's figures.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auvbench.scenarios.spec import ScenarioSpec
from auvbench.world import World

FIGURE_SIZE = (9.0, 6.0)  # inches
DPI = 80  # 720 x 480 pixels


def _pyplot(backend: str | None) -> Any:
    try:
        import matplotlib
    except ImportError as error:
        raise ImportError('rendering needs matplotlib: pip install "auvbench[plot]"') from error
    if backend is not None:
        matplotlib.use(backend, force=False)
    import matplotlib.pyplot as plt

    return plt


def draw_layout(ax: Any, layout: ScenarioSpec, obstacle_positions: list[tuple[float, float]] | None = None) -> None:
    """Draw the arena, the target and every obstacle with its three circles on matplotlib axes ``ax``."""
    from matplotlib.patches import Circle, Rectangle

    arena = layout.arena
    ax.add_patch(
        Rectangle(
            (arena.x_min, arena.y_min),
            arena.x_max - arena.x_min,
            arena.y_max - arena.y_min,
            fill=False,
            edgecolor="0.3",
            linewidth=1.0,
        )
    )
    ax.add_patch(Circle(layout.target, layout.target_radius, color="black", zorder=3))
    positions = obstacle_positions if obstacle_positions is not None else [o.position for o in layout.obstacles]
    for obstacle, position in zip(layout.obstacles, positions):
        if obstacle.motion is not None:
            a, b = obstacle.motion.end_a, obstacle.motion.end_b
            ax.plot([a[0], b[0]], [a[1], b[1]], linestyle=":", color="tab:red", linewidth=1.0)
        ax.add_patch(Circle(position, layout.detection_radius(obstacle), fill=False, edgecolor="tab:green"))
        ax.add_patch(Circle(position, layout.unsafe_radius(obstacle), fill=False, edgecolor="tab:blue"))
        ax.add_patch(Circle(position, layout.collision_radius(obstacle), fill=False, edgecolor="tab:orange"))
        ax.add_patch(Circle(position, obstacle.radius, color="tab:red", zorder=3))
    ax.set_xlim(arena.x_min - 2.0, arena.x_max + 2.0)
    ax.set_ylim(arena.y_max + 2.0, arena.y_min - 2.0)  # y to starboard points down the page (SPEC §1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m, starboard)")


class TopDownRenderer:
    """Renders a world as an RGB array (``rgb_array``) or in a window (``human``), frames ``(480, 720, 3)``."""

    def __init__(self, render_mode: str) -> None:
        from auvbench.raster import FrameDrawer

        self.render_mode = render_mode
        self._drawer = FrameDrawer()
        self._plt: Any = None
        self._image: Any = None
        if render_mode == "human":
            self._plt = _pyplot(None)
            self._plt.ion()
            self._figure = self._plt.figure(figsize=FIGURE_SIZE, dpi=DPI)
            self._ax = self._figure.add_axes((0.0, 0.0, 1.0, 1.0))
            self._ax.set_axis_off()

    def frame(self, layout: ScenarioSpec, world: World, trail: list[tuple[float, float]]) -> np.ndarray:
        """The frame of ``world`` as a ``(480, 720, 3)`` uint8 array."""
        vehicle = world.vehicle
        return self._drawer.draw(
            layout, world.obstacle_positions, trail, (vehicle.x, vehicle.y, vehicle.psi), world.steps
        )

    def render(self, layout: ScenarioSpec, world: World, trail: list[tuple[float, float]]) -> np.ndarray | None:
        frame = self.frame(layout, world, trail)
        if self.render_mode != "human":
            return frame
        if self._image is None:
            self._image = self._ax.imshow(frame)
        else:
            self._image.set_data(frame)
        self._ax.set_title(f"{layout.name}  step {world.steps}  t = {world.steps * layout.dt:.1f} s")
        self._plt.pause(0.001)
        return None

    def close(self) -> None:
        if self._plt is not None:
            self._plt.close(self._figure)
            self._plt = None
