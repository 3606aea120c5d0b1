"""Scripted controllers with privileged access to the world state, for tests, demos and sanity baselines.

:class:`AvoidanceController` picks, every step, the course closest to the target's bearing whose straight-line
prediction (obstacles extrapolated at their current velocity) keeps a margin outside every unsafe circle, and
holds it with a PD heading loop that corrects for the current's crab angle. It is not a learner; it shows that
a scenario is solvable by this vehicle within its turning radius.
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

    def reset(self) -> None:
        self._course = None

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
        goal = math.atan2(ty - vehicle.y, tx - vehicle.x)
        courses = goal + self._offsets
        clearance = self._predicted_clearance(world, courses, math.hypot(tx - vehicle.x, ty - vehicle.y))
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
