"""The single env's step for the default observation: the dynamics, then the step kernel shared with the batched
env on a batch of one (docs/speed.md: a step as cheap as Pendulum's).

:func:`fused_step` advances the vehicle with the model's bound kernel (``World.step``'s actuator and dynamics
part) and the scripted obstacles, then runs :func:`auvbench.vector_kernels.post_step` on the one row of
:class:`LayoutStep` for the events, reward terms and event-triggered observation (SPEC §2-§4, Eq. 1-16),
and builds ``AUVEnv.step``'s info from its arrays. The batched env runs the same kernel over its rows, so the
step's events, reward and observation are written once (besides the reference modules ``world.py``,
``reward.py`` and ``observations.py``, which stay the spec and serve the oracle and sonar observations and the
multi-agent view). ``tests/test_fast_step.py`` checks this step against the reference byte for byte on every
registered id.
"""

from __future__ import annotations

from collections.abc import Callable
from math import hypot
from struct import Struct
from typing import Any, NamedTuple

import numpy as np

from auvbench.accel import bound_kernel, direct_entry, vector_kernel_functions
from auvbench.dynamics import VehicleModel, VehicleState
from auvbench.reward import TERM_NAMES, RewardConfig, coefficient_vector, total_reward
from auvbench.scenarios import Motion, ScenarioSpec
from auvbench.vector_kernels import StepArrays
from auvbench.world import END_TOLERANCE, StepEvents, World

_STATE = Struct("7d")  # a VehicleState written into the kernel's (1, 7) array in one call


class LayoutStep(NamedTuple):
    """One layout's step: the dynamics' constants and :func:`auvbench.vector_kernels.post_step`'s arguments
    for a batch of one, with the arrays the step writes (views of those arguments)."""

    reward: RewardConfig  # the source of the reward coefficients in arguments
    kernel: Callable[..., tuple]  # the model's step kernel for dt and substeps (auvbench.accel.bound_kernel)
    plain_rudder: bool  # no action delay and no rudder failure: the command is applied as given
    motions: list[tuple[float, float, float, float, float, float] | None]  # per obstacle: end a, unit, length, speed
    moving: list[int]  # indices of the moving obstacles
    dt: float  # control step, s
    range_noise_std: float  # m, on the measured distance (observation only)
    bearing_noise_std: float  # rad, on the measured bearing (observation only)
    post_step: Callable[..., None]  # auvbench.vector_kernels.post_step for these arguments (accel.direct_entry)
    arguments: StepArrays  # post_step's
    vehicle: np.ndarray  # (1, 7) in
    positions: np.ndarray  # (1, K, 2) in
    noise: np.ndarray  # (K, 2) in: range and bearing noise scaled by their std
    in_unsafe: np.ndarray  # (K,) state
    target_distance: np.ndarray  # (1,) state
    min_distances: np.ndarray  # (K,) state
    distances: np.ndarray  # (K,) out
    detected: np.ndarray  # (K,) out
    flags: np.ndarray  # (4,) out: collision, out of bounds, inside the target circle, entered an unsafe zone
    terms: np.ndarray  # (7,) out, reward.TERM_NAMES
    observation: np.ndarray  # (4 + 2 slots,) float32 out


def layout_step(
    layout: ScenarioSpec,
    model: VehicleModel,
    reward: RewardConfig,
    slots: int,
    world: World,
    previous: LayoutStep | None = None,
) -> LayoutStep:
    """The step of ``layout`` for a model, a reward and ``slots`` observation slots, its state taken from
    ``world`` (just reset). ``previous``: this env's step of an earlier layout, whose entry point (its argument
    types are always these), one-row arrays and, for the same reward, coefficients are taken over."""
    obstacles = layout.obstacles
    k = len(obstacles)
    # SPEC §4's circles: radius phi_o, collision radius phi_o + margin, unsafe radius (layout.collision_radius and
    # unsafe_radius: the same float additions, done by numpy on the row).
    radius = np.array([o.radius for o in obstacles], dtype=np.float64).reshape(1, k)
    arena = layout.arena
    perturbations = layout.perturbations
    sensor_range = layout.sensor_range
    # The state arrays are filled from the world by reset_state below; the arrays of one row are taken over
    # from the previous layout's step and written in place (cheaper than new ones).
    shared = previous.arguments if previous is not None else _row_arrays(slots)
    same_reward = previous is not None and previous.reward is reward
    shared.target[0] = layout.target
    shared.target_radius[0] = layout.target_radius
    shared.arena[0] = (arena.x_min, arena.x_max, arena.y_min, arena.y_max)
    shared.target_scale[0] = hypot(arena.abs_x_max, arena.abs_y_max) - layout.target_radius
    shared.spans[0] = (arena.x_max - arena.x_min, arena.y_max - arena.y_min)
    shared.scale[0] = shared.sensor_range[0] = sensor_range
    shared.range_noisy[0] = perturbations.range_noise_std > 0.0
    shared.bearing_noisy[0] = perturbations.bearing_noise_std > 0.0
    positions = np.zeros((1, k, 2))
    noise = np.zeros((1, k, 2))
    in_unsafe = np.zeros((1, k), dtype=bool)
    min_distances = np.zeros((1, k))
    distances = np.zeros((1, k))
    detected = np.zeros((1, k), dtype=bool)
    mask = np.empty((1, k), dtype=bool)
    mask.fill(True)  # np.ones costs about 1.5 µs more
    arguments = shared._replace(
        positions=positions,
        mask=mask,
        radius=radius,
        collision_radius=radius + layout.collision_margin,
        unsafe_radius=radius + layout.unsafe_margin,
        noise=noise,
        coefficients=previous.arguments.coefficients if same_reward else np.asarray(coefficient_vector(reward)),
        charge_once=reward.unsafe_penalty_mode == "once",
        in_unsafe=in_unsafe,
        min_distances=min_distances,
        distances=distances,
        detected=detected,
        keys=np.empty((1, k, 2)),
    )
    vehicle, target_distance, flags = arguments.vehicle, arguments.target_distance, arguments.flags
    terms, observations = arguments.terms, arguments.observations
    motions = [None if o.motion is None else _motion_constants(o.motion) for o in obstacles]
    step = LayoutStep(
        reward=reward,
        kernel=bound_kernel(model, layout.dt, layout.substeps),
        plain_rudder=not perturbations.action_delay and perturbations.rudder_failure is None,
        motions=motions,
        moving=[j for j, motion in enumerate(motions) if motion is not None],
        dt=layout.dt,
        range_noise_std=perturbations.range_noise_std,
        bearing_noise_std=perturbations.bearing_noise_std,
        post_step=previous.post_step if previous is not None else direct_entry(exact_post_step(), arguments),
        arguments=arguments,
        vehicle=vehicle,
        positions=positions,
        noise=noise[0],
        in_unsafe=in_unsafe[0],
        target_distance=target_distance,
        min_distances=min_distances[0],
        distances=distances[0],
        detected=detected[0],
        flags=flags[0],
        terms=terms[:, 0],
        observation=observations[0],
    )
    reset_state(step, world)
    return step


def _row_arrays(slots: int) -> StepArrays:
    """:class:`StepArrays` for a batch of one, with the arrays that do not depend on the number of obstacles
    (the others, and the reward coefficients, are placeholders replaced per layout)."""
    no_obstacles = np.zeros((1, 0))
    return StepArrays(
        rows=np.zeros(1, dtype=np.int64),
        vehicle=np.zeros((1, 7)),
        positions=np.zeros((1, 0, 2)),
        mask=np.zeros((1, 0), dtype=bool),
        radius=no_obstacles,
        collision_radius=no_obstacles,
        unsafe_radius=no_obstacles,
        target=np.zeros((1, 2)),
        target_radius=np.zeros(1),
        arena=np.zeros((1, 4)),
        target_scale=np.zeros(1),
        spans=np.zeros((1, 2)),
        scale=np.zeros(1),
        sensor_range=np.zeros(1),
        noise=np.zeros((1, 0, 2)),
        range_noisy=np.zeros(1, dtype=bool),
        bearing_noisy=np.zeros(1, dtype=bool),
        coefficients=np.zeros(0),
        charge_once=False,
        oracle=False,
        in_unsafe=np.zeros((1, 0), dtype=bool),
        target_distance=np.zeros(1),
        min_distances=no_obstacles,
        distances=no_obstacles,
        detected=np.zeros((1, 0), dtype=bool),
        flags=np.zeros((1, 4), dtype=bool),
        terms=np.zeros((len(TERM_NAMES), 1)),
        rewards=np.zeros(1),  # Eq. 16 is summed from the terms, as reward.total_reward does
        observations=np.zeros((1, 4 + 2 * slots), dtype=np.float32),
        keys=np.empty((1, 0, 2)),
    )


def exact_post_step() -> Callable[..., None]:
    """The step kernel compiled with CPython's hypot (:func:`auvbench.accel.vector_kernel_functions`)."""
    return vector_kernel_functions(exact=True)["post_step"]


def reset_state(step: LayoutStep, world: World) -> None:
    """The step's state arrays from ``world`` (just reset): for a new layout, and for another episode on the
    same one."""
    _STATE.pack_into(step.vehicle, 0, *world.vehicle)
    if world.obstacle_positions:
        step.positions[0] = world.obstacle_positions
    step.in_unsafe[:] = world.events.unsafe
    step.target_distance[0] = world.events.target_distance
    step.min_distances[:] = world.min_distances


def _motion_constants(motion: Motion) -> tuple[float, float, float, float, float, float]:
    """``(ax, ay, ux, uy, length, speed)`` of a scripted motion, as ``world.scripted_obstacle_velocity`` derives
    them every call."""
    ax, ay = motion.end_a
    length = motion.length
    return (ax, ay, (motion.end_b[0] - ax) / length, (motion.end_b[1] - ay) / length, length, motion.speed)


def _move_obstacles(world: World, motions: list, moving: list[int], dt: float) -> None:
    """``World.move_obstacles(World.scripted_velocities())`` with ``world.scripted_obstacle_velocity`` inlined, for
    the obstacles in ``moving``; a static obstacle stays where it is with velocity zero, which is what the
    reference's ``p + 0 * dt`` gives after its first step (before it, ``+ 0.0`` turns a -0.0 coordinate into 0.0)."""
    positions = world.obstacle_positions
    positions = [(px + 0.0, py + 0.0) for px, py in positions] if world.steps == 0 else list(positions)
    velocities = list(world.obstacle_velocities)
    for j in moving:
        px, py = positions[j]
        vx, vy = velocities[j]
        ax, ay, ux, uy, length, speed = motions[j]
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
        positions[j] = (px + vx * dt, py + vy * dt)
        velocities[j] = (vx, vy)
    world.obstacle_positions = positions
    world.obstacle_velocities = velocities


def _draw_noise(step: LayoutStep, rng: np.random.Generator) -> None:
    """The step's sensor noise: the same normals, in the same order, as ``observations.measured_obstacles``' one
    standard_normal() per noisy quantity (range, then bearing, obstacle by obstacle), drawn in one call."""
    range_std, bearing_std = step.range_noise_std, step.bearing_noise_std
    normals = rng.standard_normal((len(step.noise), bool(range_std) + bool(bearing_std)))
    if range_std:
        step.noise[:, 0] = range_std * normals[:, 0]
    if bearing_std:
        step.noise[:, 1] = bearing_std * normals[:, -1]


def reset_observation(step: LayoutStep, rng: np.random.Generator) -> np.ndarray:
    """The first observation of an episode (``EventTriggeredObservation.observe`` of the world just reset, the
    same floats and noise draws), from the step kernel run on the state :func:`reset_state` wrote, without a
    step. It leaves that state as it was: its unsafe flags, running minima and target distance are already the
    reset's (``World``'s events at reset), which the kernel computes again from the same positions."""
    if step.range_noise_std or step.bearing_noise_std:
        _draw_noise(step, rng)
    step.post_step(*step.arguments)
    return step.observation.copy()


def fused_step(
    world: World, command_rad: float, step: LayoutStep, layout_seed: int, rng: np.random.Generator
) -> tuple[np.ndarray, float, bool, dict[str, Any]]:
    """Advance ``world`` one step under the rudder command (rad); returns (observation, reward, terminated,
    info) as ``AUVEnv.step`` builds them from the reference functions. ``rng`` draws the sensor noise (per
    obstacle: range, then bearing), as ``observations.measured_obstacles``, all in one call."""
    c = step
    # World.step: actuator perturbations, dynamics (VehicleModel.step through the bound kernel), obstacle motion.
    command = command_rad if c.plain_rudder else world.applied_rudder_command(command_rad)
    current_x, current_y = world.current_velocity
    vehicle = world.vehicle = VehicleState._make(c.kernel(*world.vehicle, command, current_x, current_y))
    _STATE.pack_into(c.vehicle, 0, *vehicle)
    if c.moving:
        _move_obstacles(world, c.motions, c.moving, c.dt)
        positions = world.obstacle_positions
        for j in c.moving:
            c.positions[0, j] = positions[j]
    world.steps += 1
    if c.range_noise_std or c.bearing_noise_std:
        _draw_noise(c, rng)
    # Events (World._events), reward terms (reward.reward_terms) and the observation, in the shared kernel.
    c.post_step(*c.arguments)
    distances = c.distances.tolist()
    unsafe = c.in_unsafe.tolist()
    collision, out_of_bounds, success, entered = c.flags.tolist()
    rho_t = c.target_distance.item()
    world.events = StepEvents(
        distances, collision, out_of_bounds, success, unsafe, entered, rho_t, world.events.target_distance - rho_t
    )
    world.min_distances = c.min_distances.tolist()
    terms = dict(zip(TERM_NAMES, c.terms.tolist()))
    info = {  # env.step_info: plain Python values (numpy arrays would cost about 2 µs a step)
        "position": (vehicle[0], vehicle[1]),
        "heading": vehicle[2],
        "speed": hypot(vehicle[3], vehicle[4]),
        "rudder": vehicle[6],
        "obstacle_positions": list(world.obstacle_positions),
        "obstacle_distances": list(distances),
        "detected": c.detected.tolist(),
        "in_unsafe_zone": list(unsafe),
        "is_success": success and not collision,
        "collision": collision,
        "out_of_bounds": out_of_bounds,
        "unsafe": True in unsafe,
        "reward_terms": terms,
        "layout_seed": layout_seed,
    }
    return c.observation.copy(), total_reward(terms), collision or success or out_of_bounds, info
