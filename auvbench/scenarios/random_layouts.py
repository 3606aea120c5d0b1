"""Random layouts drawn from a layout seed, each checked solvable (SPEC §5).

A layout is a pure function of its seed: ``generate(config, seed)`` always returns the same
:class:`ScenarioSpec`. Seeds 0-9,999 are for training, 10,000-10,999 the held-out test set.

A layout is kept only if it is a real avoidance task and solvable, as SPEC §5 checks the paper's scenarios:
the straight-line, cruise-speed transit collides (:func:`straight_line_collides`), and a corridor outside the
static unsafe circles joins start and target (:func:`corridor_exists`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from auvbench.scenarios.spec import (
    Arena,
    Current,
    Motion,
    Obstacle,
    Perturbations,
    RudderFailure,
    ScenarioSpec,
)

TRAIN_SEEDS = range(0, 10_000)
TEST_SEEDS = range(10_000, 11_000)
MAX_LAYOUT_SEED = 2**63 - 1
"""The largest layout seed: the batched env and the layout kernel hold layout seeds as int64."""


def checked_layout_seed(value: Any, field: str = "layout_seed") -> int:
    """``value`` as a layout seed, an int (numpy's too; not a bool) from 0 to :data:`MAX_LAYOUT_SEED`; anything
    else is a one-line ``ValueError`` naming ``field``, the limit and the value."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{field} must be an int from 0 to 2**63 - 1, got {value!r}")
    if not 0 <= value <= MAX_LAYOUT_SEED:
        raise ValueError(f"{field} must be from 0 to 2**63 - 1, got {value}")
    return int(value)


CORRIDOR_CELL = 1.0  # m, grid resolution of the corridor search
CORRIDOR_CLEARANCE = 2.5  # m kept beyond every static unsafe circle by the corridor
START_CLEARANCE = 10.0  # m beyond the unsafe circle: the vehicle cannot stop, so nothing may wait at its start
MAX_ATTEMPTS = 200


@dataclass(frozen=True)
class RandomLayoutConfig:
    """Distribution of random layouts. Distances in m, speeds in m/s."""

    n_obstacles: tuple[int, int] = (1, 6)  # inclusive range
    radius: tuple[float, float] = (1.0, 3.0)
    region_x: tuple[float, float] = (15.0, 85.0)  # obstacle centres are drawn in this box
    region_y: tuple[float, float] = (-15.0, 15.0)
    moving_probability: float = 0.0  # chance that an obstacle moves; at least one moves when > 0
    speed: tuple[float, float] = (0.2, 0.8)
    segment_half_length: tuple[float, float] = (5.0, 20.0)
    sensor_range: float = 25.0  # a 6 m sonar cannot react in time at this vehicle's turning radius
    current_speed: tuple[float, float] = (0.0, 0.0)
    range_noise_std: float = 0.0
    bearing_noise_std: float = 0.0
    action_delay: int = 0
    rudder_failure_steps: tuple[int, int] | None = None  # a weakened rudder from a step drawn in this range
    rudder_failure_factor: float = 0.5


def generate(config: RandomLayoutConfig, name: str, seed: int) -> ScenarioSpec:
    """Draw the solvable layout of ``seed`` (deterministic: the same seed gives the same layout)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"layout seed must be an int >= 0, got {seed!r}")
    return _generate_cached(config, name, int(seed))


@lru_cache(maxsize=len(TRAIN_SEEDS) + len(TEST_SEEDS))
def _generate_cached(config: RandomLayoutConfig, name: str, seed: int) -> ScenarioSpec:
    """Layouts are pure functions of their seed, so each is drawn once per process (the search costs ~10 ms)."""
    rng = np.random.default_rng(seed)
    for _ in range(MAX_ATTEMPTS):
        spec = _draw(config, name, rng)
        if spec is not None and straight_line_collides(spec) and corridor_exists(spec):
            return spec
    raise RuntimeError(f"no solvable layout found for seed {seed} in {MAX_ATTEMPTS} attempts")


def _draw(config: RandomLayoutConfig, name: str, rng: np.random.Generator) -> ScenarioSpec | None:
    base = ScenarioSpec(name=name, obstacles=(), sensor_range=config.sensor_range)
    start = (base.start[0], base.start[1])
    count = int(rng.integers(config.n_obstacles[0], config.n_obstacles[1] + 1))
    moving = rng.random(count) < config.moving_probability
    if config.moving_probability > 0.0 and not moving.any():
        moving[int(rng.integers(count))] = True
    obstacles: list[Obstacle] = []
    for is_moving in moving:
        radius = float(rng.uniform(*config.radius))
        centre = (float(rng.uniform(*config.region_x)), float(rng.uniform(*config.region_y)))
        motion = None
        position = centre
        if is_moving:
            angle = float(rng.uniform(-math.pi, math.pi))
            half = float(rng.uniform(*config.segment_half_length))
            dx, dy = half * math.cos(angle), half * math.sin(angle)
            end_a, end_b = (centre[0] - dx, centre[1] - dy), (centre[0] + dx, centre[1] + dy)
            phase = float(rng.uniform(0.0, 1.0))
            position = (end_a[0] + phase * 2 * dx, end_a[1] + phase * 2 * dy)
            motion = Motion(
                end_a=end_a,
                end_b=end_b,
                speed=float(rng.uniform(*config.speed)),
                toward="b" if rng.random() < 0.5 else "a",
            )
        obstacle = Obstacle(position=position, radius=radius, motion=motion)
        unsafe = radius + base.unsafe_margin
        if obstacle.distance_to(start) <= unsafe + START_CLEARANCE:
            return None
        if obstacle.distance_to(base.target) <= unsafe + base.target_radius:
            return None
        if motion is not None and not all(base.arena.contains(*p) for p in (motion.end_a, motion.end_b)):
            return None
        obstacles.append(obstacle)
    return ScenarioSpec(
        name=name,
        obstacles=tuple(obstacles),
        sensor_range=config.sensor_range,
        perturbations=_draw_perturbations(config, rng),
    )


def _draw_perturbations(config: RandomLayoutConfig, rng: np.random.Generator) -> Perturbations:
    current = Current(speed=float(rng.uniform(*config.current_speed)), direction=float(rng.uniform(-math.pi, math.pi)))
    failure = None
    if config.rudder_failure_steps is not None:
        step = int(rng.integers(config.rudder_failure_steps[0], config.rudder_failure_steps[1] + 1))
        failure = RudderFailure(step=step, kind="weakened", factor=config.rudder_failure_factor)
    return Perturbations(
        current=current,
        range_noise_std=config.range_noise_std,
        bearing_noise_std=config.bearing_noise_std,
        action_delay=config.action_delay,
        rudder_failure=failure,
    )


def straight_line_collides(spec: ScenarioSpec, cruise_speed: float = 1.5) -> bool:
    """Whether holding the start heading at ``cruise_speed`` (m/s, with the current's drift) hits an obstacle's
    collision circle before passing the target, the obstacles following their scripted motion."""
    from auvbench.world import initial_obstacle_velocity, scripted_obstacle_velocity  # the world imports specs

    x, y, heading = spec.start
    current_x, current_y = spec.perturbations.current.velocity()
    vx = cruise_speed * math.cos(heading) + current_x
    vy = cruise_speed * math.sin(heading) + current_y
    positions = [o.position for o in spec.obstacles]
    velocities = [initial_obstacle_velocity(o) for o in spec.obstacles]
    radii = [spec.collision_radius(o) for o in spec.obstacles]
    for _ in range(spec.max_episode_steps):
        if x > spec.target[0]:
            return False
        for obstacle_index, obstacle in enumerate(spec.obstacles):
            if obstacle.motion is not None:
                velocity = scripted_obstacle_velocity(
                    obstacle.motion, positions[obstacle_index], velocities[obstacle_index], spec.dt
                )
                velocities[obstacle_index] = velocity
                px, py = positions[obstacle_index]
                positions[obstacle_index] = (px + velocity[0] * spec.dt, py + velocity[1] * spec.dt)
        x, y = x + vx * spec.dt, y + vy * spec.dt
        if any(math.hypot(p[0] - x, p[1] - y) <= r for p, r in zip(positions, radii)):
            return True
    return False


def corridor_exists(spec: ScenarioSpec) -> bool:
    """Whether a 4-connected grid path joins start and target outside every static unsafe circle.

    Each static circle is inflated by ``CORRIDOR_CLEARANCE``; moving obstacles are left out (they pass).
    """
    arena: Arena = spec.arena
    xs = np.arange(arena.x_min, arena.x_max + 1e-9, CORRIDOR_CELL)
    ys = np.arange(arena.y_min, arena.y_max + 1e-9, CORRIDOR_CELL)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    blocked = np.zeros(gx.shape, dtype=bool)
    for obstacle in spec.obstacles:
        if obstacle.is_moving:
            continue
        reach = spec.unsafe_radius(obstacle) + CORRIDOR_CLEARANCE
        blocked |= np.hypot(gx - obstacle.position[0], gy - obstacle.position[1]) <= reach

    def cell(p: tuple[float, float]) -> tuple[int, int]:
        return round((p[0] - arena.x_min) / CORRIDOR_CELL), round((p[1] - arena.y_min) / CORRIDOR_CELL)

    start, goal = cell((spec.start[0], spec.start[1])), cell(spec.target)
    if blocked[start] or blocked[goal]:
        return False
    seen = blocked.copy()
    seen[start] = True
    queue = deque([start])
    while queue:
        i, j = queue.popleft()
        if (i, j) == goal:
            return True
        for ni, nj in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= ni < seen.shape[0] and 0 <= nj < seen.shape[1] and not seen[ni, nj]:
                seen[ni, nj] = True
                queue.append((ni, nj))
    return False
