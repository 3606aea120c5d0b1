"""The world: one vehicle, its obstacles and one control step of physics and events (SPEC §2, §4).

The world knows nothing of observations or rewards; the env composes those from the world's state.
Obstacles move by the velocity they are given each step (``position += velocity * dt``); the scripted
back-and-forth motion of the scenarios is :func:`scripted_obstacle_velocity`, the same function the
multi-agent view hands to its scripted obstacle agents.
"""

from __future__ import annotations

import math
import operator
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

from auvbench.dynamics import VehicleModel, VehicleState
from auvbench.scenarios.spec import Motion, Obstacle, ScenarioSpec

END_TOLERANCE = 1e-9  # m: an obstacle this close to a segment end counts as at the end


def scripted_obstacle_velocity(
    motion: Motion, position: tuple[float, float], velocity: tuple[float, float], dt: float
) -> tuple[float, float]:
    """Velocity (m/s) that moves an obstacle one step of its scripted back-and-forth motion.

    The obstacle goes on in the direction of its last ``velocity`` and turns back at a segment end. A step
    that would pass an end stops exactly at it (the next step leaves it): the motion is then a function of
    position and last velocity alone, which is all an obstacle agent observes.
    """
    ax, ay = motion.end_a
    length = motion.length
    ux, uy = (motion.end_b[0] - ax) / length, (motion.end_b[1] - ay) / length
    along = (position[0] - ax) * ux + (position[1] - ay) * uy
    if along >= length - END_TOLERANCE:
        direction = -1.0
    elif along <= END_TOLERANCE:
        direction = 1.0
    else:
        direction = 1.0 if velocity[0] * ux + velocity[1] * uy > 0.0 else -1.0
    travelled = min(max(along + direction * motion.speed * dt, 0.0), length)
    return ((ax + travelled * ux - position[0]) / dt, (ay + travelled * uy - position[1]) / dt)


def initial_obstacle_velocity(obstacle: Obstacle) -> tuple[float, float]:
    """Velocity of an obstacle at reset: toward its ``motion.toward`` end at its speed, zero if static."""
    motion = obstacle.motion
    if motion is None:
        return (0.0, 0.0)
    ax, ay = motion.end_a
    bx, by = motion.end_b
    sign = 1.0 if motion.toward == "b" else -1.0
    scale = sign * motion.speed / motion.length
    return ((bx - ax) * scale, (by - ay) * scale)


@dataclass
class StepEvents:
    """What happened in the last control step (SPEC §4)."""

    distances: list[float]  # centre distance to each obstacle, m
    collision: bool
    out_of_bounds: bool
    success: bool
    unsafe: list[bool]  # E_r per obstacle (Eq. 12)
    entered_unsafe: bool  # an unsafe zone was entered this step
    target_distance: float  # rho_t after the step: distance from the target's centre, m
    approach: float  # rho_t before the step less rho_t after it, m (0 at reset)


class World:
    """State of one episode: the vehicle, the obstacles, the actuator perturbations and the running minima."""

    def __init__(self, layout: ScenarioSpec, model: VehicleModel, *, detect_events: bool = True) -> None:
        """The world at the start of an episode. ``detect_events=False`` leaves ``events`` and ``min_distances``
        to the caller, which sets them before anything reads them: the single env's fused step detects the
        reset's events with its step kernel (:func:`auvbench.fast_step.start_episode`), the same floats."""
        self.layout = layout
        self.model = model
        self.current_velocity = layout.perturbations.current.velocity()
        x, y, psi = layout.start
        self.vehicle: VehicleState = model.initial_state(x, y, psi, current_xy=self.current_velocity)
        self.obstacle_positions: list[tuple[float, float]] = [o.position for o in layout.obstacles]
        self.obstacle_velocities: list[tuple[float, float]] = [
            (0.0, 0.0) if o.motion is None else initial_obstacle_velocity(o) for o in layout.obstacles
        ]  # the static obstacles' zero without a call: a random layout has up to 26, built at every reset
        self.steps = 0
        self._pending_commands: deque[float] = deque([0.0] * layout.perturbations.action_delay)
        self._stuck_command: float | None = None
        self.events: StepEvents
        self.min_distances: list[float]  # running minimum distance from each obstacle's centre, m
        if detect_events:
            self.events = self._events(previous_unsafe=[False] * len(layout.obstacles), previous_target_distance=None)
            self.min_distances = list(self.events.distances)

    # Read by the reference step and the privileged controller (the fused step has them in its arrays): built on
    # first use, not at every reset.
    @cached_property
    def collision_radii(self) -> list[float]:
        """Each obstacle's collision radius, m (SPEC §4)."""
        return [self.layout.collision_radius(o) for o in self.layout.obstacles]

    @cached_property
    def unsafe_radii(self) -> list[float]:
        """Each obstacle's unsafe-zone radius, m (Eq. 12)."""
        return [self.layout.unsafe_radius(o) for o in self.layout.obstacles]

    @cached_property
    def _all_static(self) -> bool:
        return all(o.motion is None for o in self.layout.obstacles)

    def scripted_velocities(self) -> list[tuple[float, float]]:
        """The scenario's own obstacle velocities for the next step (static obstacles: zero)."""
        dt = self.layout.dt
        return [
            (0.0, 0.0) if o.motion is None else scripted_obstacle_velocity(o.motion, p, v, dt)
            for o, p, v in zip(self.layout.obstacles, self.obstacle_positions, self.obstacle_velocities)
        ]

    def applied_rudder_command(self, command: float) -> float:
        """Rudder command in rad after the action delay and the rudder failure of the perturbations."""
        perturbations = self.layout.perturbations
        if perturbations.action_delay:
            self._pending_commands.append(command)
            command = self._pending_commands.popleft()
        failure = perturbations.rudder_failure
        if failure is not None and self.steps >= failure.step:
            if failure.kind == "stuck":
                if self._stuck_command is None:
                    self._stuck_command = self.vehicle.delta
                return self._stuck_command
            command *= failure.factor
        return command

    def step(
        self, rudder_command: float, obstacle_velocities: Sequence[tuple[float, float]] | None = None
    ) -> StepEvents:
        """Advance one control step of ``dt`` s: rudder ``command`` in rad, obstacles by their velocities in m/s
        (the scenario's scripted ones when ``None``). The three parts are public for the multi-agent view, which
        moves every vehicle before any world places the others as obstacles."""
        self.advance_vehicle(rudder_command)
        if obstacle_velocities is not None or not self._all_static:
            # Static obstacles keep their positions and zero velocities: skipping the update saves time, not floats.
            self.move_obstacles(self.scripted_velocities() if obstacle_velocities is None else obstacle_velocities)
        return self.update_events()

    def advance_vehicle(self, rudder_command: float) -> None:
        """First part of a step: ``dt`` s of vehicle dynamics under the rudder command (rad)."""
        layout = self.layout
        command = self.applied_rudder_command(rudder_command)
        self.vehicle = self.model.step(self.vehicle, command, self.current_velocity, layout.dt, layout.substeps)

    def move_obstacles(
        self,
        velocities: Sequence[tuple[float, float]],
        placed: dict[int, tuple[float, float]] | None = None,
    ) -> None:
        """Second part: every obstacle moves by its velocity (m/s) over ``dt``; obstacles indexed in ``placed`` are
        put at the given positions instead (the other vehicles of the multi-agent view, which have their own
        dynamics)."""
        dt = self.layout.dt
        velocities = list(velocities)
        self.obstacle_positions = [
            (p[0] + v[0] * dt, p[1] + v[1] * dt) for p, v in zip(self.obstacle_positions, velocities)
        ]
        if placed:
            for index, position in placed.items():
                self.obstacle_positions[index] = position
        self.obstacle_velocities = [(float(v[0]), float(v[1])) for v in velocities]

    def update_events(self) -> StepEvents:
        """Last part: count the step, detect its events (SPEC §4) and update the running minima."""
        self.steps += 1
        self.events = self._events(self.events.unsafe, self.events.target_distance)
        self.min_distances = [min(a, b) for a, b in zip(self.min_distances, self.events.distances)]
        return self.events

    def _events(self, previous_unsafe: list[bool], previous_target_distance: float | None) -> StepEvents:
        # The step's hot path: locals and positional arguments (the fields in StepEvents' order) save lookups.
        vehicle, layout, hypot = self.vehicle, self.layout, math.hypot
        x, y = vehicle[0], vehicle[1]
        distances = [hypot(px - x, py - y) for px, py in self.obstacle_positions]
        unsafe = list(map(operator.le, distances, self.unsafe_radii))
        tx, ty = layout.target
        rho_t = hypot(tx - x, ty - y)
        return StepEvents(
            distances,
            any(map(operator.le, distances, self.collision_radii)),  # collision
            not layout.arena.contains(x, y),  # out_of_bounds
            rho_t <= layout.target_radius,  # success
            unsafe,
            any(map(operator.gt, unsafe, previous_unsafe)),  # entered_unsafe: now and not before
            rho_t,
            0.0 if previous_target_distance is None else previous_target_distance - rho_t,
        )

    @property
    def min_clearances(self) -> list[float]:
        """Running minimum distance from each obstacle's surface, m."""
        return [d - o.radius for d, o in zip(self.min_distances, self.layout.obstacles)]
