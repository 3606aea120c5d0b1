"""The single env's step for the default observation: the dynamics, then the step kernel shared with the batched
env on a batch of one (docs/speed.md: a step as cheap as Pendulum's).

:func:`fused_step` advances the vehicle with the model's bound kernel (``World.step``'s actuator and dynamics
part) and the scripted obstacles, then runs :func:`auvbench.vector_kernels.post_step` on the one row of
:class:`LayoutStep` for the events, reward terms and event-triggered observation (SPEC §2-§4, Eq. 1-16), and
builds ``AUVEnv.step``'s info from its arrays. :func:`start_episode` runs the same kernel at a reset, for the
reset's events and first observation. The batched env runs the same kernel over its rows, so the step's events,
reward and observation are written once
(besides the reference modules ``world.py``, ``reward.py`` and ``observations.py``, which stay the spec and serve
the oracle and sonar observations and the multi-agent view). ``tests/test_fast_step.py`` checks this step and its
resets against the reference byte for byte on every registered id.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from itertools import chain
from math import hypot
from struct import Struct
from typing import Any, NamedTuple

import numpy as np

from auvbench.accel import bound_kernel, direct_entry, vector_kernel_functions
from auvbench.dynamics import VehicleModel, VehicleState
from auvbench.reward import COEFFICIENT_NAMES, TERM_NAMES, RewardConfig, coefficient_vector, named_terms, total_reward
from auvbench.scenarios import Motion, ScenarioSpec
from auvbench.vector_kernels import StepArrays
from auvbench.world import END_TOLERANCE, StepEvents, World

_STATE = Struct("7d")  # a VehicleState written into the kernel's (1, 7) array in one call
_new_tuple = tuple.__new__
_FLOATS = (0.0,) * 10  # the bound kernel's arguments: the 7 state fields, the command and the current


class LayoutStep(NamedTuple):
    """One layout's step: the dynamics' constants and :func:`auvbench.vector_kernels.post_step`'s arguments
    for a batch of one, with the arrays the step writes (views of those arguments)."""

    reward: RewardConfig  # the source of the reward coefficients in arguments
    shared: tuple  # the layout's arena, target radius, sensor range and noise std, as written into arguments
    kernel: Callable[..., tuple]  # the model's step kernel for dt and substeps (auvbench.accel.bound_kernel)
    plain_rudder: bool  # no action delay and no rudder failure: the command is applied as given
    motions: list[tuple[float, float, float, float, float, float] | None]  # per obstacle: end a, unit, length, speed
    moving: list[int]  # indices of the moving obstacles
    dt: float  # control step, s
    substeps: int  # RK4 substeps of a control step
    range_noise_std: float  # m, on the measured distance (observation only)
    bearing_noise_std: float  # rad, on the measured bearing (observation only)
    post_step: Callable[..., None]  # auvbench.vector_kernels.post_step for these arguments (accel.direct_entry)
    arguments: StepArrays  # post_step's, allocated once per env (layout_step's previous) and written per layout
    vehicle: np.ndarray  # (1, 7) in
    positions: np.ndarray  # (1, K, 2) in, K >= k: the env's max_obstacles columns
    by_count: dict[int, tuple]  # per obstacle count k: the views below and position_struct (kept across layouts)
    position_struct: Struct  # writes the layout's k positions (2 k floats) into positions
    noise: np.ndarray  # (k, 2) in: range and bearing noise scaled by their std
    in_unsafe: np.ndarray  # (k,) state
    target_distance: np.ndarray  # (1,) state
    min_distances: np.ndarray  # (k,) state
    distances: np.ndarray  # (k,) out
    detected: np.ndarray  # (k,) out
    flags: np.ndarray  # (5,) out: collision, out of bounds, inside the target circle, entered / inside an unsafe zone
    terms: np.ndarray  # (7,) out, reward.TERM_NAMES
    observation: np.ndarray  # (4 + 2 slots,) float32 out


def layout_step(
    layout: ScenarioSpec,
    model: VehicleModel,
    reward: RewardConfig,
    slots: int,
    max_obstacles: int,
    previous: LayoutStep | None = None,
) -> LayoutStep:
    """The step of ``layout`` for a model, a reward and ``slots`` observation slots, in arrays of
    ``max_obstacles`` obstacle columns (the layout's own first, marked in the kernel's mask). ``previous``: this
    env's step of an earlier layout, whose entry point (its argument types are always these) and arrays are taken
    over and written in place (cheaper than new ones), with its reward coefficients for the same reward. A layout
    with more obstacles than the arrays hold (a family whose layouts exceed its declared ``n_obstacles``) gets
    new arrays of its own size. The state arrays are written by :func:`start_episode` or :func:`load_state`."""
    obstacles = layout.obstacles
    k = len(obstacles)
    entry = previous.post_step if previous is not None else None
    if previous is not None and k > previous.positions.shape[1]:
        previous = None
    arguments = _row_arrays(slots, max(k, max_obstacles)) if previous is None else previous.arguments
    arena = layout.arena
    perturbations = layout.perturbations
    arguments.target[0] = layout.target
    # What a random family's layouts share (an arena object among them) is written only when it changes.
    shared = (arena, layout.target_radius, layout.sensor_range, perturbations.range_noise_std,
              perturbations.bearing_noise_std)  # fmt: skip
    if previous is None or previous.shared != shared:
        arguments.target_radius[0] = layout.target_radius
        arguments.arena[0] = (arena.x_min, arena.x_max, arena.y_min, arena.y_max)
        arguments.target_scale[0] = hypot(arena.abs_x_max, arena.abs_y_max) - layout.target_radius
        arguments.spans[0] = (arena.x_max - arena.x_min, arena.y_max - arena.y_min)
        arguments.scale[0] = arguments.sensor_range[0] = layout.sensor_range
        arguments.range_noisy[0] = perturbations.range_noise_std > 0.0
        arguments.bearing_noisy[0] = perturbations.bearing_noise_std > 0.0
    # SPEC §4's circles: radius phi_o, collision radius phi_o + margin, unsafe radius (layout.collision_radius and
    # unsafe_radius: the same float additions, done by numpy on the row; the padded columns are never read).
    radius = arguments.radius
    if previous is None or len(previous.distances) != k:
        arguments.mask[0, :k] = True
        arguments.mask[0, k:] = False
    by_count = previous.by_count if previous is not None else {}
    if k not in by_count:  # views of the first k obstacle columns, and the writer of k positions
        by_count[k] = (
            arguments.noise[0, :k], arguments.in_unsafe[0, :k], arguments.min_distances[0, :k],
            arguments.distances[0, :k], arguments.detected[0, :k], _doubles(2 * k),
        )  # fmt: skip
    noise, in_unsafe, min_distances, distances, detected, position_struct = by_count[k]
    _doubles(k).pack_into(radius, 0, *[o.radius for o in obstacles])
    np.add(radius, layout.collision_margin, out=arguments.collision_radius)
    np.add(radius, layout.unsafe_margin, out=arguments.unsafe_radius)
    if previous is None or previous.reward is not reward:
        arguments.coefficients[:] = coefficient_vector(reward)
        arguments = arguments._replace(charge_once=reward.unsafe_penalty_mode == "once")
    motions = [None if o.motion is None else _motion_constants(o.motion) for o in obstacles]
    same_timing = previous is not None and previous.dt == layout.dt and previous.substeps == layout.substeps
    return LayoutStep(
        reward=reward,
        shared=shared,
        kernel=previous.kernel if same_timing else _dynamics_entry(model, layout.dt, layout.substeps),
        plain_rudder=not perturbations.action_delay and perturbations.rudder_failure is None,
        motions=motions,
        moving=[j for j, motion in enumerate(motions) if motion is not None],
        dt=layout.dt,
        substeps=layout.substeps,
        range_noise_std=perturbations.range_noise_std,
        bearing_noise_std=perturbations.bearing_noise_std,
        post_step=entry if entry is not None else direct_entry(exact_post_step(), arguments),
        arguments=arguments,
        vehicle=arguments.vehicle,
        positions=arguments.positions,
        by_count=by_count,
        position_struct=position_struct,
        noise=noise,
        in_unsafe=in_unsafe,
        target_distance=arguments.target_distance,
        min_distances=min_distances,
        distances=distances,
        detected=detected,
        flags=previous.flags if previous is not None else arguments.flags[0],
        terms=previous.terms if previous is not None else arguments.terms[:, 0],
        observation=previous.observation if previous is not None else arguments.observations[0],
    )


def _dynamics_entry(model: VehicleModel, dt: float, substeps: int) -> Callable[..., tuple]:
    """The model's bound step kernel (:func:`auvbench.accel.bound_kernel`) through its compiled entry point (numba's
    per-call type dispatch skipped: about 0.1 µs a step), for the 10 floats ``World.step`` passes."""
    return direct_entry(bound_kernel(model, dt, substeps), _FLOATS)


@cache
def _doubles(n: int) -> Struct:
    """``n`` float64 in native order: a list of Python floats written into an array's first ``n`` in one call
    (about half the time of numpy's conversion of a list of 17 position pairs)."""
    return Struct(f"{n}d")


def _row_arrays(slots: int, max_obstacles: int) -> StepArrays:
    """:class:`StepArrays` for a batch of one with ``max_obstacles`` obstacle columns (the reward coefficients and
    ``charge_once`` are set by :func:`layout_step`)."""
    k = max_obstacles
    return StepArrays(
        rows=np.zeros(1, dtype=np.int64),
        vehicle=np.zeros((1, 7)),
        positions=np.zeros((1, k, 2)),
        mask=np.zeros((1, k), dtype=bool),
        radius=np.ones((1, k)),  # the padded columns' (never read)
        collision_radius=np.zeros((1, k)),
        unsafe_radius=np.zeros((1, k)),
        target=np.zeros((1, 2)),
        target_radius=np.zeros(1),
        arena=np.zeros((1, 4)),
        target_scale=np.zeros(1),
        spans=np.zeros((1, 2)),
        scale=np.zeros(1),
        sensor_range=np.zeros(1),
        noise=np.zeros((1, k, 2)),
        range_noisy=np.zeros(1, dtype=bool),
        bearing_noisy=np.zeros(1, dtype=bool),
        coefficients=np.zeros(len(COEFFICIENT_NAMES)),
        charge_once=False,
        oracle=False,
        in_unsafe=np.zeros((1, k), dtype=bool),
        target_distance=np.zeros(1),
        min_distances=np.zeros((1, k)),
        distances=np.zeros((1, k)),
        detected=np.zeros((1, k), dtype=bool),
        flags=np.zeros((1, 5), dtype=bool),
        terms=np.zeros((len(TERM_NAMES), 1)),
        rewards=np.zeros(1),  # Eq. 16 is summed from the terms, as reward.total_reward does
        observations=np.zeros((1, 4 + 2 * slots), dtype=np.float32),
        keys=np.empty((1, k, 2)),
    )


def exact_post_step() -> Callable[..., None]:
    """The step kernel compiled with CPython's hypot (:func:`auvbench.accel.vector_kernel_functions`)."""
    return vector_kernel_functions(exact=True)["post_step"]


def _write_positions(step: LayoutStep, world: World) -> None:
    """The vehicle's state and the obstacles' positions from ``world`` into the kernel's arrays."""
    _STATE.pack_into(step.vehicle, 0, *world.vehicle)
    step.position_struct.pack_into(step.positions, 0, *chain.from_iterable(world.obstacle_positions))


def load_state(step: LayoutStep, world: World) -> None:
    """The step's state arrays from ``world`` at any point of an episode (a new env, an unpickled one)."""
    _write_positions(step, world)
    step.in_unsafe[:] = world.events.unsafe
    step.target_distance[0] = world.events.target_distance
    step.min_distances[:] = world.min_distances


def start_episode(step: LayoutStep, world: KernelWorld, rng: np.random.Generator) -> np.ndarray:
    """An episode's start on ``world``, built with ``detect_events=False``: its events and running minima at reset
    (``World._events`` with no unsafe zone entered before and no approach: the same floats) and its first
    observation (``EventTriggeredObservation.observe``: the same floats and noise draws), from the step kernel run
    on the reset state without a step. Returns the observation."""
    _write_positions(step, world)
    step.in_unsafe[:] = False
    step.min_distances[:] = np.inf  # the kernel's running minimum then starts at the reset's distances
    if step.range_noise_std or step.bearing_noise_std:
        _draw_noise(step, rng)
    step.post_step(*step.arguments)  # its reward terms are not paid: an episode's first step pays the first
    world.defer(step, 0.0)  # no approach at reset, where there is no previous target distance
    return step.observation.copy()


class KernelWorld(World):
    """The fused env's :class:`World`. After a run of the step kernel its ``events`` and ``min_distances`` (SPEC §4,
    as ``World._events`` and ``World.update_events`` give them) are read from the kernel's arrays when first asked
    for, not built at every step: nothing in a step reads them, and the step's info is built from the arrays
    (docs/speed.md: with ``reward.named_terms``, row 1 fell from 1.04-1.06x to 0.91-0.92x Pendulum's time). Read
    later, they are what the arrays held after that run: the env settles a world (:meth:`settle`) before the
    arrays serve another episode, and a pickled world takes its values along."""

    _source: LayoutStep | None = None  # the arrays of the kernel run whose events and minima are not yet built
    _approach = 0.0  # that run's approach (rho_t before it less rho_t after it, m)

    def defer(self, step: LayoutStep, approach: float) -> None:
        """The kernel has just run on ``step``'s arrays: this world's events and minima are theirs now."""
        self._source = step
        self._approach = approach

    def settle(self) -> None:
        """Build the deferred events and minima from the arrays now (before the arrays change)."""
        step = self._source
        if step is None:
            return
        self._source = None
        collision, out_of_bounds, success, entered, _ = step.flags.tolist()
        distances, unsafe = step.distances.tolist(), step.in_unsafe.tolist()
        target_distance = step.target_distance.item()
        self._settled_events = StepEvents(
            distances, collision, out_of_bounds, success, unsafe, entered, target_distance, self._approach
        )
        self._settled_minima = step.min_distances.tolist()

    @property
    def events(self) -> StepEvents:  # type: ignore[override]
        self.settle()
        return self._settled_events

    @events.setter
    def events(self, value: StepEvents) -> None:
        self.settle()
        self._settled_events = value

    @property
    def min_distances(self) -> list[float]:  # type: ignore[override]
        self.settle()
        return self._settled_minima

    @min_distances.setter
    def min_distances(self, value: list[float]) -> None:
        self.settle()
        self._settled_minima = value

    def __getstate__(self) -> dict[str, Any]:
        self.settle()
        return self.__dict__.copy()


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


def fused_step(
    world: KernelWorld, command_rad: float, step: LayoutStep, layout_seed: int, rng: np.random.Generator
) -> tuple[np.ndarray, float, bool, dict[str, Any]]:
    """Advance ``world`` one step under the rudder command (rad); returns (observation, reward, terminated,
    info) as ``AUVEnv.step`` builds them from the reference functions. ``rng`` draws the sensor noise (per
    obstacle: range, then bearing), as ``observations.measured_obstacles``, all in one call."""
    c = step
    # World.step: actuator perturbations, dynamics (VehicleModel.step through the bound kernel), obstacle motion.
    command = command_rad if c.plain_rudder else world.applied_rudder_command(command_rad)
    current_x, current_y = world.current_velocity
    # tuple.__new__ is VehicleState._make without its length check (the kernel returns the 7 fields): 0.1 µs less.
    vehicle = world.vehicle = _new_tuple(VehicleState, c.kernel(*world.vehicle, command, current_x, current_y))
    _STATE.pack_into(c.vehicle, 0, *vehicle)
    if c.moving:
        _move_obstacles(world, c.motions, c.moving, c.dt)
        positions = world.obstacle_positions
        for j in c.moving:
            c.positions[0, j] = positions[j]
    world.steps += 1
    if c.range_noise_std or c.bearing_noise_std:
        _draw_noise(c, rng)
    # Events (World._events), reward terms (reward.reward_terms) and the observation, in the shared kernel; the
    # kernel's arrays hold the episode's state (rho_t and E_r of the last step, the running minima).
    previous_target_distance = c.target_distance.item()
    c.post_step(*c.arguments)
    world.defer(c, previous_target_distance - c.target_distance.item())
    collision, out_of_bounds, success, _, inside = c.flags.tolist()
    terms = named_terms(c.terms.tolist())
    info = {  # env.step_info: plain Python values (numpy arrays would cost about 2 µs a step)
        "position": (vehicle[0], vehicle[1]),
        "heading": vehicle[2],
        "speed": hypot(vehicle[3], vehicle[4]),
        "rudder": vehicle[6],
        "obstacle_positions": list(world.obstacle_positions),
        "obstacle_distances": c.distances.tolist(),
        "detected": c.detected.tolist(),
        "in_unsafe_zone": c.in_unsafe.tolist(),
        "is_success": success and not collision,
        "collision": collision,
        "out_of_bounds": out_of_bounds,
        "unsafe": inside,
        "reward_terms": terms,
        "layout_seed": layout_seed,
    }
    return c.observation.copy(), total_reward(terms), collision or success or out_of_bounds, info
