"""The single env's step fused into one function for the default observation (issue 8: a step as cheap as
Pendulum's).

:func:`fused_step` computes exactly what ``World.step``, ``reward.reward_terms``,
``EventTriggeredObservation.observe`` and ``env.step_info`` compute one after the other (SPEC §2-§4,
Eq. 1-16): the same floats in the same order, with one loop over the obstacles, the heading's cos and sin and
the desired heading computed once, and the per-layout constants of :class:`LayoutConstants` computed at reset.
Those functions stay the reference (and serve the other observation types, the sensor noise and the
multi-agent view); ``tests/test_fast_step.py`` checks the fused step against them on every registered id.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from auvbench import perception as pc
from auvbench.observations import UNDETECTED_SLOT
from auvbench.reward import RewardConfig
from auvbench.scenarios import ScenarioSpec
from auvbench.world import StepEvents, World

_PI = math.pi


class LayoutConstants(NamedTuple):
    """What a step of one layout reads that does not change during an episode."""

    obstacles: list[tuple[float, float, float, float, float]]  # radius, collision, unsafe, detection radius, m
    target: tuple[float, float]  # m
    target_radius: float  # m
    bounds: tuple[float, float, float, float]  # arena x_min, x_max, y_min, y_max, m
    spans: tuple[float, float]  # arena extents, m (the header's normalisation)
    target_scale: float  # Eq. 10's denominator sqrt(x_max^2 + y_max^2) - phi_t, m
    sensor_range: float  # rho_max, m
    dt: float  # s
    substeps: int
    all_static: bool
    plain_rudder: bool  # no action delay and no rudder failure: the command is applied as given


def layout_constants(layout: ScenarioSpec) -> LayoutConstants | None:
    """The constants of ``layout``, or None if the fused step does not apply (sensor noise draws random numbers
    in the observation, which the reference path handles)."""
    perturbations = layout.perturbations
    if perturbations.range_noise_std or perturbations.bearing_noise_std:
        return None
    arena = layout.arena
    sensor_range = layout.sensor_range
    return LayoutConstants(
        obstacles=[
            (o.radius, layout.collision_radius(o), layout.unsafe_radius(o), o.radius + sensor_range)
            for o in layout.obstacles
        ],
        target=layout.target,
        target_radius=layout.target_radius,
        bounds=(arena.x_min, arena.x_max, arena.y_min, arena.y_max),
        spans=(arena.x_max - arena.x_min, arena.y_max - arena.y_min),
        target_scale=math.hypot(arena.abs_x_max, arena.abs_y_max) - layout.target_radius,
        sensor_range=sensor_range,
        dt=layout.dt,
        substeps=layout.substeps,
        all_static=all(o.motion is None for o in layout.obstacles),
        plain_rudder=not perturbations.action_delay and perturbations.rudder_failure is None,
    )


def fused_step(
    world: World, command_rad: float, constants: LayoutConstants, config: RewardConfig, slots: int, layout_seed: int
) -> tuple[np.ndarray, float, bool, dict[str, Any]]:
    """Advance ``world`` one step under the rudder command (rad); returns (observation, reward, terminated,
    info) as ``AUVEnv.step`` builds them from the reference functions."""
    # World.step: actuator perturbations, dynamics, scripted obstacle motion, step count.
    command = command_rad if constants.plain_rudder else world.applied_rudder_command(command_rad)
    vehicle = world.vehicle = world.model.step(
        world.vehicle, command, world.current_velocity, constants.dt, constants.substeps
    )
    if not constants.all_static:
        world.move_obstacles(world.scripted_velocities())
    world.steps += 1
    x, y, psi = vehicle[0], vehicle[1], vehicle[2]
    tx, ty = constants.target
    sensor_range = constants.sensor_range
    hypot, atan2 = math.hypot, math.atan2
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    previous_unsafe = world.events.unsafe
    distances: list[float] = []
    unsafe: list[bool] = []
    detected: list[bool] = []
    slot_values: list[tuple[float, float]] = []
    collision = entered = False
    nearest = None
    for j, ((px, py), (radius, collision_radius, unsafe_radius, reach)) in enumerate(
        zip(world.obstacle_positions, constants.obstacles)
    ):
        d = hypot(px - x, py - y)  # World._events
        is_unsafe = d <= unsafe_radius
        distances.append(d)
        unsafe.append(is_unsafe)
        if d <= collision_radius:
            collision = True
        if is_unsafe and not previous_unsafe[j]:
            entered = True
        dx = px - x
        dy = py - y
        x_r = cos_psi * dx + sin_psi * dy  # Eq. 1
        y_r = -sin_psi * dx + cos_psi * dy
        alpha = atan2(y_r, x_r)  # Eq. 3
        is_detected = d <= reach  # Eq. 5 on the true distance (reward, info)
        detected.append(is_detected)
        if is_detected:
            surface = d - radius
            if nearest is None or surface < nearest[0]:
                nearest = (surface, alpha, is_unsafe)
        rho = hypot(x_r, y_r)  # Eq. 2, the measured distance (observation)
        if rho <= reach:
            rho_o = pc.triggered_distance(1.0, rho, radius, sensor_range)  # Eq. 6-9 with E_d = 1
            slot_values.append((rho_o / sensor_range, pc.triggered_bearing(1.0, alpha) / _PI))
    x_min, x_max, y_min, y_max = constants.bounds
    out_of_bounds = not (x_min <= x <= x_max and y_min <= y <= y_max)
    rho_t = hypot(tx - x, ty - y)
    success = rho_t <= constants.target_radius
    world.events = StepEvents(distances, collision, out_of_bounds, success, unsafe, entered)
    world.min_distances = [min(a, b) for a, b in zip(world.min_distances, distances)]
    # reward.reward_terms (Eq. 10-15).
    desired = atan2(ty - y, tx - x)  # Eq. 4
    r_t = -config.k_t * (rho_t / constants.target_scale + abs(pc.wrap_angle(psi - desired)) / _PI)
    r_o = 0.0
    if nearest is not None:
        surface, alpha, is_unsafe = nearest
        k_o = config.k_o1 + (1.0 if is_unsafe else 0.0) * config.effective_k_o2
        r_o = -k_o * ((1.0 - surface / sensor_range) + (1.0 - abs(alpha / _PI)))
    is_success = success and not collision
    charged = entered if config.unsafe_penalty_mode == "once" else True in unsafe
    terms = {  # reward.event_reward (Eq. 15) for the events
        "target": r_t,
        "obstacle": r_o,
        "unsafe": config.unsafe_penalty if charged else 0.0,
        "collision": config.collision_penalty if collision else 0.0,
        "out_of_bounds": config.out_of_bounds_penalty if out_of_bounds else 0.0,
        "success": config.success_bonus if is_success else 0.0,
    }
    # EventTriggeredObservation.observe: header (Eq. 4) and the nearest detected slots, clipped to [-1, 1].
    if len(slot_values) > 1:
        slot_values.sort()
    dx_bar = (tx - x) / constants.spans[0]
    dy_bar = (ty - y) / constants.spans[1]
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
    observation = np.array(values, dtype=np.float32)
    info = {  # env.step_info
        "position": (x, y),
        "heading": psi,
        "speed": hypot(vehicle[3], vehicle[4]),
        "rudder": vehicle[6],
        "obstacle_positions": list(world.obstacle_positions),
        "obstacle_distances": list(distances),
        "detected": detected,
        "in_unsafe_zone": list(unsafe),
        "is_success": is_success,
        "collision": collision,
        "out_of_bounds": out_of_bounds,
        "unsafe": True in unsafe,
        "reward_terms": terms,
        "layout_seed": layout_seed,
    }
    return observation, sum(terms.values()), collision or success or out_of_bounds, info
