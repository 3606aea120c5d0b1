"""Scripted controllers with privileged access to the world state, for tests, demos and sanity baselines.

:class:`AvoidanceController` picks, every step, the course closest to the target's bearing whose straight-line
prediction (obstacles extrapolated at their current velocity) keeps a margin outside every unsafe circle, and
holds it with a PD heading loop that corrects for the current's crab angle. It is not a learner; it shows that
a scenario is solvable by this vehicle within its turning radius.

With ``plan_route=True`` (used for the v1, v2 and v3 random scenarios, whose walls a course search alone does not get
through) it first plans a route around the static obstacles on a grid (:func:`distance_field`, a wavefront
from the target over cells outside every unsafe circle plus a margin) and steers for a point some metres
ahead on that route instead of for the target; the course search still handles the turn and moving obstacles.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auvbench.perception import wrap_angle
from auvbench.world import World


def straight_ahead(_observation: Any = None) -> np.ndarray:
    """The zero-rudder action: the vehicle goes straight on."""
    return np.zeros(1, dtype=np.float32)


class AvoidanceController:
    """Privileged course-search controller; call it with the (unwrapped) env or a :class:`World`.

    A candidate course is predicted as a turn at ``turn_radius`` onto the course, then a straight run, beside the
    obstacles extrapolated at their current velocities; the course nearest the target bearing whose prediction
    keeps ``margin`` outside every unsafe circle (and inside the arena) wins.
    """

    def __init__(
        self,
        margin: float = 2.0,  # m kept outside every unsafe circle by the predicted path
        horizon: float = 30.0,  # s of prediction
        time_step: float = 1.0,  # s between predicted points
        course_step: float = math.radians(5.0),
        max_deviation: float = math.radians(150.0),
        turn_radius: float = 20.0,  # m, conservative against the remus100's 17 m at full rudder
        heading_gain: float = 4.0,  # rudder fraction per rad of heading error
        yaw_rate_gain: float = 1.5,  # rudder fraction per rad/s of yaw rate
        hysteresis: float = math.radians(6.0),
        plan_route: bool = False,
        plan_cell: float = 1.0,  # m, grid cell of the route plan
        plan_margin: float = 1.5,  # m kept outside every static unsafe circle by the plan
        plan_lookahead: float = 24.0,  # m along the planned route to the point steered for
        plan_check: float = 16.0,  # m of a course checked for clearance at least, when following the plan
        plan_static_slack: float = 3.0,  # m: static obstacles count this much farther off when following the plan
    ) -> None:
        self.margin = margin
        self.heading_gain = heading_gain
        self.yaw_rate_gain = yaw_rate_gain
        self.hysteresis = hysteresis
        self.turn_radius = turn_radius
        count = round(max_deviation / course_step)
        offsets = np.arange(-count, count + 1) * course_step
        self._offsets = offsets[np.argsort(np.abs(offsets), kind="stable")]
        self._times = np.arange(0.0, horizon + 1e-9, time_step)
        self._course: float | None = None
        self.plan_route = plan_route
        self.plan_cell = plan_cell
        self.plan_margin = plan_margin
        self.plan_lookahead = plan_lookahead
        self.plan_check = plan_check
        self.plan_static_slack = plan_static_slack
        self._plan: RoutePlan | None = None

    def reset(self) -> None:
        self._course = None
        self._plan = None

    def __call__(self, env_or_world: Any) -> np.ndarray:
        world: World = env_or_world if isinstance(env_or_world, World) else env_or_world.unwrapped.world
        if world.steps == 0:
            self.reset()
        course = self.choose_course(world)
        self._course = course
        return np.asarray([self.heading_command(world, course)], dtype=np.float32)

    def choose_course(self, world: World) -> float:
        """The feasible course (rad) nearest the target bearing, else the one of largest predicted clearance."""
        vehicle, layout = world.vehicle, world.layout
        tx, ty = layout.target
        if self.plan_route:
            if self._plan is None:
                self._plan = RoutePlan(layout, self.plan_cell, self.plan_margin)
            tx, ty = self._plan.lookahead_point(vehicle.x, vehicle.y, self.plan_lookahead)
        goal = math.atan2(ty - vehicle.y, tx - vehicle.x)
        courses = goal + self._offsets
        checked = math.hypot(tx - vehicle.x, ty - vehicle.y)
        if self.plan_route:
            checked = max(checked, self.plan_check)
        clearance = self._predicted_clearance(world, courses, checked)
        cost = np.abs(self._offsets)
        if self._course is not None:
            cost = cost + self.hysteresis * (np.abs(np.angle(np.exp(1j * (courses - self._course)))) > 1e-6)
        feasible = clearance >= self.margin
        if feasible.any():
            return wrap_angle(float(courses[np.flatnonzero(feasible)[np.argmin(cost[feasible])]]))
        return wrap_angle(float(courses[int(np.argmax(clearance))]))

    def _predicted_clearance(self, world: World, courses: np.ndarray, target_distance: float) -> np.ndarray:
        """Per course: the smallest predicted distance outside any unsafe circle or inside the arena edge (m)."""
        vehicle = world.vehicle
        speed = world.model.cruise_speed
        times = self._times[self._times * speed <= target_distance + speed]
        turn = np.angle(np.exp(1j * (courses - vehicle.psi)))[:, None]  # signed heading change, rad
        rate = speed / self.turn_radius
        turn_time = np.abs(turn) / rate
        signed_rate = np.where(turn >= 0.0, rate, -rate)
        t = times[None, :]
        in_turn = np.minimum(t, turn_time)
        heading = vehicle.psi + signed_rate * in_turn
        radius = speed / signed_rate
        arc_x = radius * (np.sin(heading) - math.sin(vehicle.psi))
        arc_y = -radius * (np.cos(heading) - math.cos(vehicle.psi))
        straight = t - in_turn
        cx, cy = world.current_velocity
        x = vehicle.x + arc_x + straight * speed * np.cos(heading) + cx * t
        y = vehicle.y + arc_y + straight * speed * np.sin(heading) + cy * t
        arena = world.layout.arena
        inside = np.minimum.reduce([x - arena.x_min, arena.x_max - x, y - arena.y_min, arena.y_max - y])
        clearance = inside.min(axis=1)
        if world.obstacle_positions:
            positions = np.asarray(world.obstacle_positions)[:, None, None, :]
            velocities = np.asarray(world.obstacle_velocities)[:, None, None, :]
            ox = positions[..., 0] + velocities[..., 0] * t
            oy = positions[..., 1] + velocities[..., 1] * t
            gaps = np.hypot(x - ox, y - oy) - np.asarray(world.unsafe_radii)[:, None, None]
            if self._plan is not None:  # the plan keeps off the static ones; a nearby moving one weighs fully
                gaps = np.where(self._plan.moving[:, None, None], gaps, gaps + self.plan_static_slack)
            clearance = np.minimum(clearance, gaps.min(axis=(0, 2)))
        return clearance

    def heading_command(self, world: World, course: float) -> float:
        """Rudder fraction that turns the vehicle onto ``course`` over ground (PD on heading, crab-corrected)."""
        vehicle = world.vehicle
        cx, cy = world.current_velocity
        speed = max(world.model.cruise_speed, 0.1)
        cross = -cx * math.sin(course) + cy * math.cos(course)
        crab = math.asin(max(-1.0, min(1.0, cross / speed)))
        error = wrap_angle(course - crab - vehicle.psi)
        command = self.heading_gain * error - self.yaw_rate_gain * vehicle.r
        return max(-1.0, min(1.0, command))


def distance_field(free: np.ndarray, goal: tuple[int, int], cell: float) -> np.ndarray:
    """Shortest 8-connected path length (m) from every free cell to ``goal`` (inf where unreachable): a
    wavefront relaxed over the whole grid until it settles."""
    field = np.full(free.shape, np.inf)
    field[goal] = 0.0
    diagonal = cell * math.sqrt(2.0)
    moves = [(di, dj, diagonal if di and dj else cell) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]
    while True:
        padded = np.pad(field, 1, constant_values=np.inf)
        best = field.copy()
        rows, cols = field.shape
        for di, dj, cost in moves:
            np.minimum(best, padded[1 + di : 1 + di + rows, 1 + dj : 1 + dj + cols] + cost, out=best)
        best[~free] = np.inf
        best[goal] = 0.0
        if np.array_equal(best, field):
            return field
        field = best


class RoutePlan:
    """A route from anywhere to the target around the static obstacles, on a grid of ``cell`` metres whose
    free cells lie outside every static unsafe circle by ``margin`` (privileged: it reads the layout)."""

    def __init__(self, layout: Any, cell: float, margin: float) -> None:
        arena = layout.arena
        self.cell = cell
        self.origin = (arena.x_min, arena.y_min)
        xs = np.arange(arena.x_min, arena.x_max + 1e-9, cell)
        ys = np.arange(arena.y_min, arena.y_max + 1e-9, cell)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        self.shape = gx.shape
        free = np.ones(gx.shape, dtype=bool)
        self.moving = np.asarray([o.is_moving for o in layout.obstacles], dtype=bool)
        for obstacle in layout.obstacles:
            if not obstacle.is_moving:
                reach = layout.unsafe_radius(obstacle) + margin
                free &= np.hypot(gx - obstacle.position[0], gy - obstacle.position[1]) > reach
        self.target = layout.target
        goal = self._cell(*layout.target)
        free[goal] = True
        self.field = distance_field(free, goal, cell)

    def _cell(self, x: float, y: float) -> tuple[int, int]:
        """The grid cell nearest (x, y), clamped to the grid."""
        rows, cols = self.shape
        i = min(max(round((x - self.origin[0]) / self.cell), 0), rows - 1)
        j = min(max(round((y - self.origin[1]) / self.cell), 0), cols - 1)
        return int(i), int(j)

    def lookahead_point(self, x: float, y: float, distance: float) -> tuple[float, float]:
        """The point about ``distance`` metres down the planned route from the cell nearest (x, y); the target
        itself once it is that close along the route."""
        i, j = self._cell(x, y)
        field = self.field
        if field[i, j] <= distance:
            return self.target
        if not math.isfinite(field[i, j]):  # inside a margin: start from the nearest reachable cell around
            window = 6
            lo_i, lo_j = max(i - window, 0), max(j - window, 0)
            patch = field[lo_i : i + window + 1, lo_j : j + window + 1]
            if not np.isfinite(patch).any():
                return self._point(i, j)
            k = np.unravel_index(np.argmin(patch), patch.shape)
            i, j = lo_i + int(k[0]), lo_j + int(k[1])
        travelled = 0.0
        rows, cols = field.shape
        while travelled < distance and field[i, j] > 0.0:
            best, step = field[i, j], None
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    ni, nj = i + di, j + dj
                    if (di or dj) and 0 <= ni < rows and 0 <= nj < cols and field[ni, nj] < best:
                        best, step = field[ni, nj], (ni, nj)
            if step is None:
                break
            travelled += self.cell * (math.sqrt(2.0) if step[0] != i and step[1] != j else 1.0)
            i, j = step
        return self._point(i, j)

    def _point(self, i: int, j: int) -> tuple[float, float]:
        return (self.origin[0] + i * self.cell, self.origin[1] + j * self.cell)
