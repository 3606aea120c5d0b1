"""The single env's step fused into one function for the default observation (docs/speed.md: a step as cheap as
Pendulum's).

:func:`fused_step` computes exactly what ``World.step``, ``reward.reward_terms``,
``EventTriggeredObservation.observe`` and ``env.step_info`` compute one after the other (SPEC §2-§4,
Eq. 1-16): the same floats in the same order, with one loop over the obstacles, the heading's cos and sin and
the desired heading computed once, and the per-layout constants of :class:`LayoutConstants` computed at reset.
Those functions stay the reference (and serve the other observation types and the multi-agent view);
``tests/test_fast_step.py`` checks the fused step against them on every registered id.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from itertools import compress
from operator import gt, le
from typing import Any, NamedTuple

import numpy as np

from auvbench import perception as pc
from auvbench.accel import bound_kernel
from auvbench.dynamics import VehicleModel, VehicleState
from auvbench.observations import UNDETECTED_SLOT
from auvbench.reward import (
    RewardConfig,
    coefficient_vector,
    obstacle_gain,
    obstacle_reward,
    progress_reward,
    target_reward,
)
from auvbench.scenarios import Motion, ScenarioSpec
from auvbench.world import END_TOLERANCE, StepEvents, World

_PI = math.pi


class LayoutConstants(NamedTuple):
    """What a step of one layout reads that does not change during an episode."""

    obstacles: tuple[list[float], ...]  # per obstacle: radius, collision, unsafe and detection radius (reach), and
    # the reach plus perception.REACH_MARGIN, m
    target: tuple[float, float]  # m
    target_radius: float  # m
    bounds: tuple[float, float, float, float]  # arena x_min, x_max, y_min, y_max, m
    spans: tuple[float, float]  # arena extents, m (the header's normalisation)
    target_scale: float  # Eq. 10's denominator sqrt(x_max^2 + y_max^2) - phi_t, m
    sensor_range: float  # rho_max, m
    dt: float  # control step, s
    motions: list[tuple[float, float, float, float, float, float] | None]  # per obstacle: end a, unit, length, speed
    all_static: bool
    plain_rudder: bool  # no action delay and no rudder failure: the command is applied as given
    range_noise_std: float  # m, on the measured distance (observation only)
    bearing_noise_std: float  # rad, on the measured bearing (observation only)
    kernel: Callable[..., tuple]  # the model's step kernel for dt and substeps (auvbench.accel.bound_kernel)


def layout_constants(layout: ScenarioSpec, model: VehicleModel) -> LayoutConstants:
    """The constants of ``layout`` for a model."""
    perturbations = layout.perturbations
    arena = layout.arena
    sensor_range = layout.sensor_range
    reaches = [o.radius + sensor_range for o in layout.obstacles]
    return LayoutConstants(
        obstacles=(
            [o.radius for o in layout.obstacles],
            [layout.collision_radius(o) for o in layout.obstacles],
            [layout.unsafe_radius(o) for o in layout.obstacles],
            reaches,
            [reach + pc.REACH_MARGIN for reach in reaches],
        ),
        target=layout.target,
        target_radius=layout.target_radius,
        bounds=(arena.x_min, arena.x_max, arena.y_min, arena.y_max),
        spans=(arena.x_max - arena.x_min, arena.y_max - arena.y_min),
        target_scale=math.hypot(arena.abs_x_max, arena.abs_y_max) - layout.target_radius,
        sensor_range=sensor_range,
        dt=layout.dt,
        motions=[_motion_constants(o.motion) for o in layout.obstacles],
        all_static=all(o.motion is None for o in layout.obstacles),
        plain_rudder=not perturbations.action_delay and perturbations.rudder_failure is None,
        range_noise_std=perturbations.range_noise_std,
        bearing_noise_std=perturbations.bearing_noise_std,
        kernel=bound_kernel(model, layout.dt, layout.substeps),
    )


def _motion_constants(motion: Motion | None) -> tuple[float, float, float, float, float, float] | None:
    """``(ax, ay, ux, uy, length, speed)`` of a scripted motion, as ``world.scripted_obstacle_velocity`` derives
    them every call."""
    if motion is None:
        return None
    ax, ay = motion.end_a
    length = motion.length
    return (ax, ay, (motion.end_b[0] - ax) / length, (motion.end_b[1] - ay) / length, length, motion.speed)


def _move_obstacles(world: World, motions: list, dt: float) -> None:
    """``World.move_obstacles(World.scripted_velocities())`` with ``world.scripted_obstacle_velocity`` inlined."""
    positions, velocities = [], []
    for (px, py), (vx, vy), motion in zip(world.obstacle_positions, world.obstacle_velocities, motions):
        if motion is None:
            vx = vy = 0.0
        else:
            ax, ay, ux, uy, length, speed = motion
            along = (px - ax) * ux + (py - ay) * uy
            if along >= length - END_TOLERANCE:
                direction = -1.0
            elif along <= END_TOLERANCE:
                direction = 1.0
            else:
                direction = 1.0 if vx * ux + vy * uy > 0.0 else -1.0
            travelled = min(max(along + direction * speed * dt, 0.0), length)
            vx = (ax + travelled * ux - px) / dt
            vy = (ay + travelled * uy - py) / dt
        positions.append((px + vx * dt, py + vy * dt))
        velocities.append((vx, vy))
    world.obstacle_positions = positions
    world.obstacle_velocities = velocities


def reward_constants(config: RewardConfig) -> tuple[float | bool, ...]:
    """``reward.coefficient_vector(config)`` (k_t, k_o1, effective k_o2, unsafe, collision, out-of-bounds
    penalties, success bonus, k_p), then whether the unsafe penalty is charged once per entry."""
    return (*coefficient_vector(config), config.unsafe_penalty_mode == "once")


def fused_step(
    world: World,
    command_rad: float,
    constants: LayoutConstants,
    rewards: tuple,
    slots: int,
    layout_seed: int,
    rng: np.random.Generator,
) -> tuple[np.ndarray, float, bool, dict[str, Any]]:
    """Advance ``world`` one step under the rudder command (rad); returns (observation, reward, terminated,
    info) as ``AUVEnv.step`` builds them from the reference functions. ``rewards`` is :func:`reward_constants`;
    ``rng`` draws the sensor noise (per obstacle: range, then bearing), as ``observations.measured_obstacles``,
    all in one call."""
    (
        (radii, collision_radii, unsafe_radii, reaches, reach_margins), (tx, ty), target_radius,
        (x_min, x_max, y_min, y_max), (x_span, y_span), target_scale,
        sensor_range, dt, motions, all_static, plain_rudder, range_std, bearing_std, kernel,
    ) = constants  # fmt: skip
    # World.step: actuator perturbations, dynamics (VehicleModel.step through the bound kernel), obstacle motion.
    command = command_rad if plain_rudder else world.applied_rudder_command(command_rad)
    current_x, current_y = world.current_velocity
    vehicle = world.vehicle = VehicleState._make(kernel(*world.vehicle, command, current_x, current_y))
    if not all_static:
        _move_obstacles(world, motions, dt)
    world.steps += 1
    x, y, psi = vehicle[0], vehicle[1], vehicle[2]
    hypot, atan2 = math.hypot, math.atan2
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    positions = world.obstacle_positions
    # World._events and World.update_events, obstacle by obstacle in C-level passes (a Python loop body per
    # obstacle costs about 0.6 µs; the main-track layouts have about 20 obstacles): the same floats, in order.
    distances = [hypot(px - x, py - y) for px, py in positions]
    minima = list(map(min, world.min_distances, distances))  # min(minimum, d): d only when d < minimum
    unsafe = list(map(le, distances, unsafe_radii))
    detected = list(map(le, distances, reaches))  # Eq. 5 on the true distance (reward, info)
    collision = any(map(le, distances, collision_radii))
    entered = any(map(gt, unsafe, world.events.unsafe))  # in the unsafe circle now and not at the last step
    slot_values: list[tuple[float, float]] = []
    nearest = None
    # The sensor noise of every obstacle in one draw: the same normals, in the same order, as one
    # standard_normal() per noisy quantity (range, then bearing, obstacle by obstacle).
    noisy = bool(range_std) + bool(bearing_std)
    if noisy:
        normals = iter(rng.standard_normal(noisy * len(positions)).tolist())
        candidates = range(len(positions))
    else:  # without noise, an obstacle beyond its reach (and the rounding margin) fills no slot: skipped
        candidates = compress(range(len(positions)), map(le, distances, reach_margins))
    for j in candidates:
        px, py = positions[j]
        radius, reach = radii[j], reaches[j]
        dx = px - x
        dy = py - y
        x_r = cos_psi * dx + sin_psi * dy  # Eq. 1
        y_r = -sin_psi * dx + cos_psi * dy
        alpha = atan2(y_r, x_r)  # Eq. 3
        if detected[j]:
            surface = distances[j] - radius
            if nearest is None or surface < nearest[0]:
                nearest = (surface, alpha, unsafe[j])
        rho = hypot(x_r, y_r)  # Eq. 2, the measured distance (observation)
        if range_std:
            rho = max(0.0, rho + range_std * next(normals))
        if bearing_std:
            alpha = pc.wrap_angle(alpha + bearing_std * next(normals))
        if rho <= reach:
            rho_o = pc.triggered_distance(1.0, rho, radius, sensor_range)  # Eq. 6-9 with E_d = 1
            slot_values.append((rho_o / sensor_range, pc.triggered_bearing(1.0, alpha) / _PI))
    out_of_bounds = not (x_min <= x <= x_max and y_min <= y <= y_max)
    rho_t = hypot(tx - x, ty - y)
    success = rho_t <= target_radius
    approach = world.events.target_distance - rho_t
    world.events = StepEvents(distances, collision, out_of_bounds, success, unsafe, entered, rho_t, approach)
    world.min_distances = minima
    # reward.reward_terms (Eq. 10-15).
    k_t, k_o1, k_o2, unsafe_penalty, collision_penalty, out_of_bounds_penalty, success_bonus, k_p, charge_once = rewards
    desired = atan2(ty - y, tx - x)  # Eq. 4
    r_t = target_reward(k_t, rho_t / target_scale, psi, desired)
    r_o = 0.0
    if nearest is not None:
        surface, alpha, is_unsafe = nearest
        k_o = obstacle_gain(k_o1, k_o2, 1.0 if is_unsafe else 0.0)
        r_o = obstacle_reward(k_o, pc.normalised_distance(surface, sensor_range), pc.normalised_bearing(alpha))
    is_success = success and not collision
    inside = True in unsafe
    terms = {  # reward.event_reward (Eq. 15) for the events
        "target": r_t,
        "obstacle": r_o,
        "unsafe": unsafe_penalty if (entered if charge_once else inside) else 0.0,
        "collision": collision_penalty if collision else 0.0,
        "out_of_bounds": out_of_bounds_penalty if out_of_bounds else 0.0,
        "success": success_bonus if is_success else 0.0,
        "progress": progress_reward(k_p, approach),
    }
    # EventTriggeredObservation.observe: header (Eq. 4) and the nearest detected slots, clipped to [-1, 1].
    if len(slot_values) > 1:
        slot_values.sort()
    dx_bar = (tx - x) / x_span
    dy_bar = (ty - y) / y_span
    values = [
        psi / _PI,
        desired / _PI,
        -1.0 if dx_bar < -1.0 else 1.0 if dx_bar > 1.0 else dx_bar,
        -1.0 if dy_bar < -1.0 else 1.0 if dy_bar > 1.0 else dy_bar,
    ]
    for rho_bar, alpha_bar in slot_values[:slots]:
        values.append(-1.0 if rho_bar < -1.0 else 1.0 if rho_bar > 1.0 else rho_bar)
        values.append(-1.0 if alpha_bar < -1.0 else 1.0 if alpha_bar > 1.0 else alpha_bar)
    values.extend(UNDETECTED_SLOT * (slots - len(slot_values)))
    info = {  # env.step_info: plain Python values (numpy arrays would cost about 2 µs a step, a fifth of it)
        "position": (x, y),
        "heading": psi,
        "speed": hypot(vehicle[3], vehicle[4]),
        "rudder": vehicle[6],
        "obstacle_positions": list(positions),
        "obstacle_distances": list(distances),
        "detected": detected,
        "in_unsafe_zone": list(unsafe),
        "is_success": is_success,
        "collision": collision,
        "out_of_bounds": out_of_bounds,
        "unsafe": inside,
        "reward_terms": terms,
        "layout_seed": layout_seed,
    }
    return np.array(values, dtype=np.float32), sum(terms.values()), collision or success or out_of_bounds, info
