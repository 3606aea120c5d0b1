"""Starts and targets of several AUVs sharing a scenario, and the per-AUV layouts (SPEC §6).

Each AUV lives in its own :class:`~auvbench.world.World`, whose layout is the scenario's with that AUV's start and
target and with every other AUV added as a circular obstacle of radius :data:`AUV_RADIUS`. The other AUVs thus reach
an AUV's observation through the same event-triggered slot (Eq. 5-9), reward (Eq. 13-15) and collision test as any
moving obstacle: their collision, unsafe and detection circles are ``0.8 + 0.5``, ``0.8 + 2.5`` and
``0.8 + sensor_range`` m from the vehicle's centre.

Routes (interpretation: the paper has a single vehicle). ``auv_0`` keeps the scenario's own route, so that with one
AUV the view is the single-agent task. ``auv_1`` and ``auv_2`` fly copies of that route rotated by +45 and -45 deg
about its midpoint, mirror images of each other across the ``auv_0`` route: in the paper scenarios the three routes
cross at (47.5, 0), which every AUV reaches at the same moment at cruise speed, so that straight-line transits
collide there.
"""

from __future__ import annotations

import dataclasses
import math

from auvbench.perception import wrap_angle
from auvbench.scenarios.spec import Obstacle, ScenarioSpec

AUV_RADIUS = 0.8  # m, the REMUS 100's half-length (SPEC §2): an AUV as an obstacle for the others
ROUTE_ROTATIONS = (0.0, math.pi / 4.0, -math.pi / 4.0)  # rad, per AUV, about the scenario route's midpoint
MAX_AUVS = len(ROUTE_ROTATIONS)

Pose = tuple[float, float, float]  # x (m), y (m), heading (rad)


def routes(layout: ScenarioSpec, n_auvs: int) -> list[tuple[Pose, tuple[float, float]]]:
    """``(start, target)`` of each AUV: the layout's route rotated by :data:`ROUTE_ROTATIONS` about its midpoint."""
    if isinstance(n_auvs, bool) or not isinstance(n_auvs, int) or not 1 <= n_auvs <= MAX_AUVS:
        raise ValueError(f"n_auvs must be an int in [1, {MAX_AUVS}], got {n_auvs!r}")
    (sx, sy, heading), target = layout.start, layout.target
    middle = ((sx + target[0]) / 2.0, (sy + target[1]) / 2.0)
    result: list[tuple[Pose, tuple[float, float]]] = [(layout.start, layout.target)]
    for angle in ROUTE_ROTATIONS[1:n_auvs]:
        start = _rotated((sx, sy), middle, angle)
        result.append(((start[0], start[1], wrap_angle(heading + angle)), _rotated(target, middle, angle)))
    return result


def _rotated(point: tuple[float, float], centre: tuple[float, float], angle: float) -> tuple[float, float]:
    """``point`` turned by ``angle`` (rad, +x toward +y) about ``centre``."""
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = point[0] - centre[0], point[1] - centre[1]
    return (centre[0] + c * dx - s * dy, centre[1] + s * dx + c * dy)


def auv_layouts(layout: ScenarioSpec, n_auvs: int) -> list[ScenarioSpec]:
    """The layout each AUV's world runs: its own route, the scenario's obstacles first, then the other AUVs (in
    agent order) as static obstacles of radius :data:`AUV_RADIUS` at their starts, moved by the env every step.

    With one AUV this is ``layout`` itself. A route that starts or ends in an obstacle's zone raises the
    scenario's own ValueError, naming the obstacle.
    """
    pairs = routes(layout, n_auvs)
    if n_auvs == 1:
        return [layout]
    hulls = [Obstacle(position=(start[0], start[1]), radius=AUV_RADIUS) for start, _ in pairs]
    return [
        dataclasses.replace(
            layout,
            name=f"{layout.name}/auv_{i}",
            start=start,
            target=target,
            obstacles=layout.obstacles + tuple(h for j, h in enumerate(hulls) if j != i),
        )
        for i, (start, target) in enumerate(pairs)
    ]
