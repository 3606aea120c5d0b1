"""Observation types, chosen by name (SPEC §3): ``et`` (the paper's, default), ``blind``, ``oracle`` and ``sonar``.

``blind`` is the control for learned agents: the ``et`` observation with every obstacle field zeroed, so it
is exactly what a policy that cannot sense can learn (the vehicle/target header is kept; the reward is not
changed). A task measures avoidance only if agents trained on ``et`` beat their ``blind`` twins.

Every type starts with the paper's vehicle/target header (Eq. 4): ``[psi/pi, oh/pi, dx/x_span, dy/y_span]``,
where ``x_span``, ``y_span`` are the arena's extents (interpretation of the paper's "normalised" distances:
linear, so that the header stays exact, rather than tanh). All values lie in [-1, 1] (clipped).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from gymnasium import spaces

from auvbench import perception as pc
from auvbench.world import World

OBSERVATION_MODES = ("et", "blind", "oracle", "sonar")
HEADER_SIZE = 4
UNDETECTED_SLOT = (1.0, 1.0)  # Eq. 6-9 with E_d = 0: rho_max / rho_max and pi / pi


def _clip(value: float) -> float:
    return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value


def header(world: World) -> list[float]:
    """``[c_bar, oh_bar, dx_bar, dy_bar]``: heading (Eq. 4's c), desired heading oh (Eq. 4), target offset."""
    vehicle, layout = world.vehicle, world.layout
    tx, ty = layout.target
    arena = layout.arena
    oh = pc.desired_heading(vehicle.x, vehicle.y, tx, ty)
    return [
        vehicle.psi / math.pi,
        oh / math.pi,
        _clip((tx - vehicle.x) / (arena.x_max - arena.x_min)),
        _clip((ty - vehicle.y) / (arena.y_max - arena.y_min)),
    ]


def measured_obstacles(world: World, rng: np.random.Generator) -> list[tuple[float, float]]:
    """Centre distance rho (Eq. 2) and bearing alpha (Eq. 3) of every obstacle, with the sensor noise."""
    x, y, psi = world.vehicle[:3]
    perturbations = world.layout.perturbations
    range_std, bearing_std = perturbations.range_noise_std, perturbations.bearing_noise_std
    # Eq. 1-3 inlined (this is the step's hot path): the same floats as pc.relative_position, relative_distance
    # and relative_bearing, with cos psi and sin psi computed once for every obstacle.
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    hypot, atan2 = math.hypot, math.atan2
    measured = []
    for px, py in world.obstacle_positions:
        dx = px - x
        dy = py - y
        x_r = cos_psi * dx + sin_psi * dy
        y_r = -sin_psi * dx + cos_psi * dy
        rho, alpha = hypot(x_r, y_r), atan2(y_r, x_r)
        if range_std:
            rho = max(0.0, rho + range_std * float(rng.standard_normal()))
        if bearing_std:
            alpha = pc.wrap_angle(alpha + bearing_std * float(rng.standard_normal()))
        measured.append((rho, alpha))
    return measured


class ObservationType(Protocol):
    """An observation type: its space, and the observation of a world."""

    def space(self) -> spaces.Box: ...

    def observe(self, world: World, rng: np.random.Generator) -> np.ndarray: ...


def _box(size: int) -> spaces.Box:
    return spaces.Box(low=-1.0, high=1.0, shape=(size,), dtype=np.float32)


class EventTriggeredObservation:
    """The paper's state S (Eq. 4-9) with ``slots`` obstacle slots: the nearest detected obstacles by surface
    distance, sorted; empty slots read as undetected (Eq. 6-7 with E_d = 0). ``slots=1`` is the paper's."""

    def __init__(self, slots: int = 1) -> None:
        self.slots = slots

    def space(self) -> spaces.Box:
        return _box(HEADER_SIZE + 2 * self.slots)

    def observe(self, world: World, rng: np.random.Generator) -> np.ndarray:
        sensor_range = world.layout.sensor_range
        detected = []
        for (rho, alpha), obstacle in zip(measured_obstacles(world, rng), world.layout.obstacles):
            radius = obstacle.radius
            if rho <= radius + sensor_range:  # pc.detection_flag (Eq. 5) inlined: E_d = 1
                e_d = 1.0
                rho_o = pc.triggered_distance(e_d, rho, radius, sensor_range)
                alpha_o = pc.triggered_bearing(e_d, alpha)
                detected.append((pc.normalised_distance(rho_o, sensor_range), pc.normalised_bearing(alpha_o)))
        if len(detected) > 1:
            detected.sort()
        return _assemble(header(world), detected, self.slots)


class BlindObservation(EventTriggeredObservation):
    """The ``et`` observation with every obstacle field (Eq. 6-9's slots) zeroed: the blind control."""

    blind = True

    def observe(self, world: World, rng: np.random.Generator) -> np.ndarray:
        return blind_out(super().observe(world, rng))


def blind_out(observations: np.ndarray) -> np.ndarray:
    """Zero the obstacle fields of ``et`` observations (one, or a batch along the first axis), in place."""
    observations[..., HEADER_SIZE:] = 0.0
    return observations


class OracleObservation:
    """Every obstacle always visible (no E_d): surface distance normalised by the arena diagonal, bearing by pi,
    the ``slots`` nearest first; slots beyond the obstacle count read as undetected."""

    def __init__(self, slots: int) -> None:
        self.slots = slots

    def space(self) -> spaces.Box:
        return _box(HEADER_SIZE + 2 * self.slots)

    def observe(self, world: World, rng: np.random.Generator) -> np.ndarray:
        arena = world.layout.arena
        diagonal = math.hypot(arena.x_max - arena.x_min, arena.y_max - arena.y_min)
        slots = [
            ((rho - obstacle.radius) / diagonal, pc.normalised_bearing(alpha))
            for (rho, alpha), obstacle in zip(measured_obstacles(world, rng), world.layout.obstacles)
        ]
        return _assemble(header(world), sorted(slots), self.slots)


class SonarObservation:
    """``rays`` range-finder beams spread evenly over 360 degrees from dead ahead, each reading the distance to
    the first obstacle surface along it divided by the sensor range (1 = nothing within range)."""

    def __init__(self, rays: int = 16) -> None:
        self.rays = rays
        self._angles = [2.0 * math.pi * k / rays for k in range(rays)]

    def space(self) -> spaces.Box:
        return _box(HEADER_SIZE + self.rays)

    def observe(self, world: World, rng: np.random.Generator) -> np.ndarray:
        layout = world.layout
        sensor_range = layout.sensor_range
        vehicle = world.vehicle
        range_std = layout.perturbations.range_noise_std
        readings = []
        for angle in self._angles:
            heading = vehicle.psi + angle
            cx, cy = math.cos(heading), math.sin(heading)
            hit = sensor_range
            for (px, py), obstacle in zip(world.obstacle_positions, layout.obstacles):
                hit = min(hit, _ray_circle_distance(vehicle.x, vehicle.y, cx, cy, px, py, obstacle.radius, hit))
            if range_std:
                hit = min(sensor_range, max(0.0, hit + range_std * float(rng.standard_normal())))
            readings.append(hit / sensor_range)
        return np.asarray(header(world) + readings, dtype=np.float32)


def _ray_circle_distance(
    x: float, y: float, cx: float, cy: float, px: float, py: float, radius: float, limit: float
) -> float:
    """Distance along the unit ray (cx, cy) from (x, y) to the circle at (px, py), or ``limit`` if none nearer."""
    ox, oy = px - x, py - y
    along = ox * cx + oy * cy
    perpendicular_sq = ox * ox + oy * oy - along * along
    if perpendicular_sq > radius * radius:
        return limit
    half_chord = math.sqrt(radius * radius - perpendicular_sq)
    entry = along - half_chord
    if entry < 0.0:
        return 0.0 if along + half_chord >= 0.0 else limit
    return min(entry, limit)


def _assemble(head: list[float], slots: list[tuple[float, float]], count: int) -> np.ndarray:
    """The header then ``count`` slots (clipped; missing ones undetected) as a float32 observation."""
    for rho_bar, alpha_bar in slots[:count]:
        head.append(_clip(rho_bar))
        head.append(_clip(alpha_bar))
    head.extend(UNDETECTED_SLOT * (count - len(slots)))
    return np.array(head, dtype=np.float32)


DEFAULT_SONAR_RAYS = 16
"""Beams of the sonar observation when ``sonar_rays`` is not given."""


def make_observation(
    mode: str, *, obstacle_slots: int | None, max_obstacles: int, sonar_rays: int | None, default_slots: int = 1
) -> ObservationType:
    """The observation type named ``mode``; ``obstacle_slots`` defaults to ``default_slots`` (et, blind: the
    scenario's, 1 in the paper) or every obstacle (oracle), ``sonar_rays`` to :data:`DEFAULT_SONAR_RAYS`. Each
    of the two belongs to its modes: given to another, it is refused rather than silently ignored."""
    if mode not in OBSERVATION_MODES:
        raise ValueError(f"observation must be one of {OBSERVATION_MODES}, got {mode!r}")
    if mode != "sonar" and sonar_rays is not None:
        raise ValueError(f"sonar_rays sets the beams of observation='sonar' only, got observation={mode!r}")
    if mode == "sonar" and obstacle_slots is not None:
        raise ValueError("obstacle_slots sets the slots of the et, blind and oracle observations, not of 'sonar'")
    sonar_rays = DEFAULT_SONAR_RAYS if sonar_rays is None else sonar_rays
    if obstacle_slots is not None and (
        isinstance(obstacle_slots, bool) or not isinstance(obstacle_slots, int) or obstacle_slots < 1
    ):
        raise ValueError(f"obstacle_slots must be an int >= 1, got {obstacle_slots!r}")
    if mode == "et":
        return EventTriggeredObservation(obstacle_slots or default_slots)
    if mode == "blind":
        return BlindObservation(obstacle_slots or default_slots)
    if mode == "oracle":
        return OracleObservation(obstacle_slots or max(1, max_obstacles))
    if isinstance(sonar_rays, bool) or not isinstance(sonar_rays, int) or sonar_rays < 1:
        raise ValueError(f"sonar_rays must be an int >= 1, got {sonar_rays!r}")
    return SonarObservation(sonar_rays)
