"""Barrier layouts: the v1 random scenarios, where a route has to be found by sensing (SPEC §5).

Why this family exists: in the v0 random layouts the start (0, 0), the heading 0 and the target (95, 0) never
change and the obstacles stay near the x axis, so one wide detour that never looks at an obstacle reaches the
target on over 90% of the held-out layouts. Here the start, its heading and the target are random, and the
channel is crossed by ``n_barriers`` walls of obstacles whose collision circles overlap, each with **one gap**
at a random place across the channel. A route that does not see the gaps crosses every wall at a place fixed in
the start-to-target frame and gets through each with a probability of about gap width / gap range, so three
walls stop nearly every blind route, while a vehicle that senses a wall can turn along it to the gap. Plugs past
the first walls (one on the start-target line, one on the path line-of-sight guidance from the turned start
flies) make going straight at the target collide even where the gaps happen to line up. The dynamic variant adds
an obstacle patrolling across the channel between the first two walls, timed to cross the gap-to-gap line about
when the vehicle gets there. The measured properties (blind routes, the privileged controller, detection) are
in ``docs/scenario_properties.json`` (:mod:`auvbench.properties`).

A layout is a pure function of its seed, drawn in microseconds:

* :func:`uniforms` turns ``(seed, draw index)`` into uniform floats with SplitMix64 (Steele, Lea & Flood,
  OOPSLA 2014), a counter-based mix written here elementwise over uint64 (:func:`splitmix_uniform`: numpy
  arrays, or scalars inside the compiled kernel). numpy's own generators cost about 11 µs just to seed, more
  than the whole layout; this is the one piece written by hand.
* :func:`layout_kernel` builds the walls from those floats with a fixed number of draws and no rejection, so
  the same code (compiled by numba when it is there, else plain Python) gives the same floats.
* :func:`generate` wraps the kernel's arrays in a :class:`~auvbench.scenarios.spec.ScenarioSpec` (unchecked
  for the registered families, whose layouts the tests validate on a sample of 1,572 seeds of every version);
  the batched env reads the arrays directly (:func:`draw_arrays`).

Seeds 0-9,999 are for training, 10,000-10,999 the held-out test set (as for v0).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields
from functools import cached_property

import numpy as np

from auvbench.perception import wrap_angle
from auvbench.scenarios.spec import (
    Arena,
    Current,
    Motion,
    Obstacle,
    Perturbations,
    RudderFailure,
    ScenarioSpec,
    Spec,
    unchecked,
    unchecked_obstacle,
)

COLLISION_MARGIN = 0.5  # m, ScenarioSpec's default: collision circle = radius + 0.5 m
DRAWS_PER_LAYOUT = 128  # uniforms reserved per seed; the kernel uses a fixed slot for every quantity

# Output columns of one obstacle row of the kernel.
OBSTACLE_COLUMNS = ("x", "y", "radius", "moving", "end_a_x", "end_a_y", "end_b_x", "end_b_y", "speed", "toward_b")
# Output entries of the kernel's scalar row.
SCALAR_COLUMNS = (
    "start_x", "start_y", "start_heading", "target_x", "target_y", "current_speed", "current_direction",
    "failure_step", "count",
)  # fmt: skip

# Fixed draw slots (indices into the 128 uniforms of a seed).
_U_START_Y, _U_HEADING, _U_TARGET_X, _U_TARGET_Y, _U_FIRST_X, _U_SPACING = 0, 1, 2, 3, 4, 5
_U_CURRENT_SPEED, _U_CURRENT_DIRECTION, _U_FAILURE = 6, 7, 8
_U_PLUGS = 124  # per plug: distance past its wall, radius
_U_BARRIERS = 10  # per barrier: gap centre, gap width
_U_MOVERS = 16  # per mover: radius, speed, half length, crossing offset, direction, x offset
_U_WALLS = 40  # per barrier, per wall obstacle: radius, x jitter
_MAX_BARRIERS = 3
_MAX_MOVERS = 4
_MAX_PER_BARRIER = 14


@dataclass(frozen=True)
class BarrierLayoutConfig:
    """Distribution of barrier layouts. Distances in m, speeds in m/s, angles in rad; ranges are (low, high).

    The channel runs along x; walls stand across it at x positions, one gap each. ``gap_width`` is the free
    width between the two collision circles that flank the gap.
    """

    arena: tuple[float, float, float, float] = (-10.0, 200.0, -32.0, 32.0)  # x_min, x_max, y_min, y_max
    start_x: float = 0.0
    start_y: tuple[float, float] = (-20.0, 20.0)
    start_heading: tuple[float, float] = (-math.pi / 4, math.pi / 4)
    target_x: tuple[float, float] = (178.0, 188.0)
    target_y: tuple[float, float] = (-20.0, 20.0)
    target_radius: float = 1.0  # phi_t: success within this distance of the target centre (the paper's 1 m)
    n_barriers: int = 3
    first_barrier_x: tuple[float, float] = (44.0, 50.0)
    barrier_spacing: tuple[float, float] = (44.0, 48.0)
    gap_centre: tuple[float, float] = (-24.0, 24.0)
    gap_shift: float = 24.0  # a gap lies within this far across of the previous gap (the start, for the first)
    gap_width: tuple[float, float] = (10.0, 13.0)
    plug_radius: tuple[float, float] = (3.0, 4.0)  # the obstacles on the start-target line past each wall but the last
    plug_distance: tuple[float, float] = (14.0, 18.0)  # their distance along x past their wall (clear of it)
    radius: tuple[float, float] = (5.0, 7.0)  # wall obstacles
    jitter: float = 1.5  # wall obstacles' centres stray up to this far along x from the wall line
    overlap: float = 1.0  # adjacent collision circles of a wall overlap by this much: no route slips between
    n_movers: int = 0  # obstacles patrolling across the channel between consecutive walls
    mover_radius: tuple[float, float] = (1.5, 2.5)
    mover_speed: tuple[float, float] = (0.3, 0.5)
    mover_half_length: tuple[float, float] = (15.0, 25.0)
    mover_miss: float = 8.0  # its crossing point lies up to this far across from the gap-to-gap line
    sensor_range: float = 25.0
    current_speed: tuple[float, float] = (0.0, 0.0)
    range_noise_std: float = 0.0
    bearing_noise_std: float = 0.0
    action_delay: int = 0
    rudder_failure_steps: tuple[int, int] | None = None
    rudder_failure_factor: float = 0.5
    cruise_speed: float = 1.5  # m/s, for timing the movers' crossings
    max_episode_steps: int = 400  # three walls make the route about 200 m: 270 steps at cruise speed

    def __post_init__(self) -> None:
        if not 1 <= self.n_barriers <= _MAX_BARRIERS:
            raise ValueError(f"n_barriers must be in [1, {_MAX_BARRIERS}], got {self.n_barriers}")
        if not 0 <= self.n_movers <= _MAX_MOVERS:
            raise ValueError(f"n_movers must be in [0, {_MAX_MOVERS}], got {self.n_movers}")
        if 2 * (self.radius[0] + COLLISION_MARGIN) - self.overlap <= 2 * self.jitter:
            raise ValueError("radius, overlap and jitter leave no room: 2 (radius_min + 0.5) - overlap <= 2 jitter")

    # The interface the env, the batched env and the multi-agent view read of any random family.
    @cached_property
    def n_obstacles(self) -> tuple[int, int]:
        """Fewest and most obstacles a layout can hold (the batched env pads to the most)."""
        per_barrier = max_wall_obstacles(self)
        plugs = max(self.n_barriers - 1, 1)
        return (2 * self.n_barriers + plugs + self.n_movers, self.n_barriers * per_barrier + plugs + self.n_movers)

    @property
    def moving_probability(self) -> float:
        return 1.0 if self.n_movers else 0.0

    @property
    def speed(self) -> tuple[float, float]:
        return self.mover_speed

    def parameters(self) -> np.ndarray:
        """The config as the kernel's float vector (field order of :data:`_PARAMETER_NAMES`)."""
        return np.asarray([v for name in _PARAMETER_NAMES for v in _flat(getattr(self, name))], dtype=np.float64)

    @cached_property
    def arena_spec(self) -> Arena:
        """The :class:`~auvbench.scenarios.spec.Arena` of ``arena``, built (and checked) once: every layout of
        this config shares it."""
        x_min, x_max, y_min, y_max = self.arena
        return Arena(x_min=x_min, x_max=x_max, y_min=y_min, y_max=y_max)

    @cached_property
    def kernel_parameters(self) -> np.ndarray:
        """:meth:`parameters`, computed once and read-only: what every kernel call of this config reads."""
        parameters = self.parameters()
        parameters.flags.writeable = False
        return parameters


def _flat(value: float | tuple[float, ...] | None) -> tuple[float, ...]:
    """A field's floats in the parameter vector: a range gives two, a scalar one, an absent range (-1, -1)."""
    if value is None:
        return (-1.0, -1.0)
    return value if isinstance(value, tuple) else (value,)


_PARAMETER_NAMES = tuple(f.name for f in fields(BarrierLayoutConfig))


def _parameter_offsets() -> dict[str, int]:
    """Where each config field starts in :meth:`BarrierLayoutConfig.parameters`."""
    offsets, offset = {}, 0
    defaults = BarrierLayoutConfig()
    for name in _PARAMETER_NAMES:
        offsets[name] = offset
        offset += len(_flat(getattr(defaults, name)))
    return offsets


_AT = _parameter_offsets()
# The kernel reads the config vector by these names (module constants, so numba folds them).
P_ARENA, P_START_X, P_START_Y, P_HEADING = _AT["arena"], _AT["start_x"], _AT["start_y"], _AT["start_heading"]
P_TARGET_X, P_TARGET_Y, P_BARRIERS = _AT["target_x"], _AT["target_y"], _AT["n_barriers"]
P_FIRST_X, P_SPACING = _AT["first_barrier_x"], _AT["barrier_spacing"]
P_GAP, P_SHIFT = _AT["gap_centre"], _AT["gap_shift"]
P_WIDTH, P_PLUG_RADIUS, P_PLUG_DISTANCE = _AT["gap_width"], _AT["plug_radius"], _AT["plug_distance"]
P_RADIUS, P_JITTER, P_OVERLAP, P_MOVERS = _AT["radius"], _AT["jitter"], _AT["overlap"], _AT["n_movers"]
P_MOVER_RADIUS, P_MOVER_SPEED, P_MOVER_HALF = _AT["mover_radius"], _AT["mover_speed"], _AT["mover_half_length"]
P_MOVER_MISS = _AT["mover_miss"]
P_CURRENT, P_FAILURE, P_CRUISE = _AT["current_speed"], _AT["rudder_failure_steps"], _AT["cruise_speed"]


def max_wall_obstacles(config: BarrierLayoutConfig) -> int:
    """Most obstacles one wall can take: its two halves span at most the channel less the narrowest gap; each
    obstacle advances at least ``sqrt(s^2 - (2 jitter)^2)``, ``s = 2 (radius_min + 0.5) - overlap``, plus the
    one at each end that reaches past the arena edge."""
    height = config.arena[3] - config.arena[2]
    step = 2 * (config.radius[0] + COLLISION_MARGIN) - config.overlap
    advance = math.sqrt(step * step - (2 * config.jitter) ** 2)
    count = math.ceil((height - config.gap_width[0]) / advance) + 2
    if count > _MAX_PER_BARRIER:
        raise ValueError(f"a wall could need {count} obstacles, more than {_MAX_PER_BARRIER}")
    return count


_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX_1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX_2 = np.uint64(0x94D049BB133111EB)
_ONE, _DRAWS = np.uint64(1), np.uint64(DRAWS_PER_LAYOUT)
_SHIFT_11, _SHIFT_27, _SHIFT_30, _SHIFT_31 = np.uint64(11), np.uint64(27), np.uint64(30), np.uint64(31)


def splitmix_uniform(counter: np.ndarray | np.uint64) -> np.ndarray | float:
    """SplitMix64's output for ``counter`` (uint64, wrapping) as a uniform float in [0, 1): its 53 high bits
    times 2^-53. Elementwise, so one definition serves numpy over arrays (:func:`uniforms`) and the compiled
    kernel over scalars (:func:`layout_batch`)."""
    z = (counter + _ONE) * _GOLDEN
    z = (z ^ (z >> _SHIFT_30)) * _MIX_1
    z = (z ^ (z >> _SHIFT_27)) * _MIX_2
    z = z ^ (z >> _SHIFT_31)
    return np.float64(z >> _SHIFT_11) * (1.0 / 9007199254740992.0)


def uniforms(seeds: np.ndarray | int, count: int = DRAWS_PER_LAYOUT) -> np.ndarray:
    """``count`` uniform floats in [0, 1) per seed, shape ``(len(seeds), count)``: SplitMix64 of the counter
    ``seed * count + i`` (53 high bits), so draw ``i`` of a seed never depends on the other draws."""
    seed_array = np.atleast_1d(np.asarray(seeds, dtype=np.uint64))
    counter = seed_array[:, None] * np.uint64(count) + np.arange(count, dtype=np.uint64)[None, :]
    with np.errstate(over="ignore"):
        return splitmix_uniform(counter)


def _draw(p: np.ndarray, at: int, u: float) -> float:
    """The uniform ``u`` mapped onto the range that starts at ``p[at]``."""
    return p[at] + (p[at + 1] - p[at]) * u


STRAIGHT_TURN_RATE = 1.5 / 17.0  # rad/s: cruise speed over the REMUS 100's full-rudder turning radius
STRAIGHT_DT = 0.5  # s


def straight_path_y(
    x: float,
    y: float,
    heading: float,
    target_x: float,
    target_y: float,
    at_x: float,
    speed: float,
    current_speed: float,
    current_direction: float,
) -> float:
    """Where (y) a vehicle steering straight at the target crosses ``at_x``: a unicycle at ``speed`` whose
    turn rate, at most the full-rudder rate, follows ``3 x heading error``, drifting with the current. An
    approximation of line-of-sight guidance of the REMUS 100 (within a few metres: the plugs are that wide)."""
    drift_x = current_speed * math.cos(current_direction)
    drift_y = current_speed * math.sin(current_direction)
    for _ in range(2000):
        if x >= at_x:
            break
        error = wrap_angle(math.atan2(target_y - y, target_x - x) - heading)
        heading += STRAIGHT_DT * STRAIGHT_TURN_RATE * max(-1.0, min(1.0, 3.0 * error))
        x += STRAIGHT_DT * (speed * math.cos(heading) + drift_x)
        y += STRAIGHT_DT * (speed * math.sin(heading) + drift_y)
    return y


def layout_kernel(p: np.ndarray, u: np.ndarray, obstacles: np.ndarray, scalars: np.ndarray) -> None:
    """One layout from its uniforms ``u`` and the config vector ``p``, into ``obstacles`` (rows of
    :data:`OBSTACLE_COLUMNS`) and ``scalars`` (:data:`SCALAR_COLUMNS`). Plain loops over floats, so numba
    compiles it unchanged (:func:`auvbench.accel.compiled_layout_batch`)."""
    y_min, y_max = p[P_ARENA + 2], p[P_ARENA + 3]
    start_x = p[P_START_X]
    start_y = _draw(p, P_START_Y, u[_U_START_Y])
    heading = _draw(p, P_HEADING, u[_U_HEADING])
    target_x = _draw(p, P_TARGET_X, u[_U_TARGET_X])
    target_y = _draw(p, P_TARGET_Y, u[_U_TARGET_Y])
    n_barriers = int(p[P_BARRIERS])
    first_x = _draw(p, P_FIRST_X, u[_U_FIRST_X])
    spacing = _draw(p, P_SPACING, u[_U_SPACING])
    gap_low, gap_high, gap_shift = p[P_GAP], p[P_GAP + 1], p[P_SHIFT]
    jitter, overlap = p[P_JITTER], p[P_OVERLAP]
    n_movers = int(p[P_MOVERS])
    count = 0
    gaps = np.empty(n_barriers)
    barrier_xs = np.empty(n_barriers)
    for b in range(n_barriers):
        bx = first_x + b * spacing
        gap = (start_y if b == 0 else gaps[b - 1]) + gap_shift * (2.0 * u[_U_BARRIERS + 2 * b] - 1.0)
        if gap > gap_high:  # reflected into the gap range
            gap = 2.0 * gap_high - gap
        elif gap < gap_low:
            gap = 2.0 * gap_low - gap
        width = _draw(p, P_WIDTH, u[_U_BARRIERS + 2 * b + 1])
        gaps[b] = gap
        barrier_xs[b] = bx
        slot = _U_WALLS + 2 * _MAX_PER_BARRIER * b
        for direction in (-1.0, 1.0):
            edge = gap + direction * 0.5 * width
            previous_x = bx
            previous_y = edge
            previous_reach = 0.0
            while True:
                radius = _draw(p, P_RADIUS, u[slot])
                x = bx + jitter * (2.0 * u[slot + 1] - 1.0)
                slot += 2
                reach = radius + COLLISION_MARGIN
                if previous_reach == 0.0:
                    y = edge + direction * reach
                else:
                    s = previous_reach + reach - overlap
                    dx = x - previous_x
                    y = previous_y + direction * math.sqrt(s * s - dx * dx)
                obstacles[count, 0] = x
                obstacles[count, 1] = y
                obstacles[count, 2] = radius
                for column in range(3, 10):
                    obstacles[count, column] = 0.0
                count += 1
                previous_x, previous_y, previous_reach = x, y, reach
                if (direction < 0.0 and y - reach <= y_min) or (direction > 0.0 and y + reach >= y_max):
                    break
    # The plugs: obstacles past every wall but the last, so that a vehicle going straight at the target
    # collides even where the gaps happen to lie on its path. The first stands on the start-target line; the
    # last on the path that line-of-sight guidance from the turned start flies (:func:`straight_path_y`).
    current_speed = _draw(p, P_CURRENT, u[_U_CURRENT_SPEED])
    current_direction = -math.pi + 2.0 * math.pi * u[_U_CURRENT_DIRECTION]
    plugs = max(n_barriers - 1, 1)
    for b in range(plugs):
        plug_x = barrier_xs[b] + _draw(p, P_PLUG_DISTANCE, u[_U_PLUGS + 2 * b])
        obstacles[count, 0] = plug_x
        if b == plugs - 1:
            obstacles[count, 1] = straight_path_y(
                start_x, start_y, heading, target_x, target_y, plug_x, p[P_CRUISE], current_speed, current_direction
            )
        else:
            obstacles[count, 1] = start_y + (plug_x - start_x) / (target_x - start_x) * (target_y - start_y)
        obstacles[count, 2] = _draw(p, P_PLUG_RADIUS, u[_U_PLUGS + 2 * b + 1])
        for column in range(3, 10):
            obstacles[count, column] = 0.0
        count += 1
    for m in range(n_movers):
        base = _U_MOVERS + 6 * m
        b = m % (n_barriers - 1) if n_barriers > 1 else 0
        if n_barriers > 1:
            x0, x1, g0, g1 = barrier_xs[b], barrier_xs[b + 1], gaps[b], gaps[b + 1]
        else:
            x0, x1, g0, g1 = barrier_xs[0], target_x, gaps[0], target_y
        radius = _draw(p, P_MOVER_RADIUS, u[base])
        speed = _draw(p, P_MOVER_SPEED, u[base + 1])
        half = _draw(p, P_MOVER_HALF, u[base + 2])
        fraction = 0.55 + 0.1 * u[base + 5]
        x = x0 + fraction * (x1 - x0)
        crossing_y = g0 + fraction * (g1 - g0) + p[P_MOVER_MISS] * (2.0 * u[base + 3] - 1.0)
        toward_b = 1.0 if u[base + 4] < 0.5 else 0.0
        low_y = max(y_min + radius, crossing_y - half)
        high_y = min(y_max - radius, crossing_y + half)
        # Start where it reaches the crossing point when a cruise-speed vehicle reaches this x.
        arrival = (x - start_x) / p[P_CRUISE]
        travel = speed * arrival
        period = 2.0 * (high_y - low_y)
        # position along the there-and-back cycle that ends at crossing_y after `travel` metres
        heading_up = toward_b == 1.0
        along = (crossing_y - low_y) if heading_up else (high_y - low_y) + (high_y - crossing_y)
        phase = (along - travel) % period
        if phase <= high_y - low_y:
            y, toward_b = low_y + phase, 1.0
        else:
            y, toward_b = high_y - (phase - (high_y - low_y)), 0.0
        obstacles[count, 0] = x
        obstacles[count, 1] = y
        obstacles[count, 2] = radius
        obstacles[count, 3] = 1.0
        obstacles[count, 4] = x
        obstacles[count, 5] = low_y
        obstacles[count, 6] = x
        obstacles[count, 7] = high_y
        obstacles[count, 8] = speed
        obstacles[count, 9] = toward_b
        count += 1
    scalars[0] = start_x
    scalars[1] = start_y
    scalars[2] = heading
    scalars[3] = target_x
    scalars[4] = target_y
    scalars[5] = current_speed
    scalars[6] = current_direction
    failure = p[P_FAILURE]
    scalars[7] = -1.0 if failure < 0.0 else math.floor(failure + (p[P_FAILURE + 1] - failure + 1.0) * u[_U_FAILURE])
    scalars[8] = count


prange = range
"""The loop over seeds of :func:`layout_batch`: ``range``, or ``numba.prange`` where
:func:`auvbench.accel.compiled_layout_batch` compiles it for threads (each layout is drawn alone: the same floats)."""


def layout_batch(p: np.ndarray, seeds: np.ndarray, obstacles: np.ndarray, scalars: np.ndarray) -> None:
    """:func:`layout_kernel` for the layout of every seed of ``seeds`` (int64, >= 0) into the rows of
    ``obstacles`` and ``scalars``, each from the :func:`uniforms` of its seed."""
    for i in prange(seeds.shape[0]):
        u = np.empty(DRAWS_PER_LAYOUT)
        counter = np.uint64(seeds[i]) * _DRAWS
        for k in range(DRAWS_PER_LAYOUT):
            u[k] = splitmix_uniform(counter + np.uint64(k))
        layout_kernel(p, u, obstacles[i], scalars[i])


def draw_arrays(
    config: BarrierLayoutConfig, seeds: np.ndarray | list[int], parallel: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's ``(obstacles, scalars)`` for every seed: shapes ``(n, max obstacles, 10)`` and ``(n, 9)``;
    ``parallel``: the seeds spread over numba's threads (the same floats; each layout is drawn alone)."""
    seed_array = np.asarray(seeds, dtype=np.int64).reshape(-1)
    if (seed_array < 0).any():
        raise ValueError(f"layout seeds must be >= 0, got {seed_array[seed_array < 0][0]}")
    return _kernel_arrays(config, seed_array, parallel)


class _CompiledLayoutBatch(dict):
    """``{parallel: compiled layout_batch}``, filled on first use: ``import auvbench`` does not import
    :mod:`auvbench.accel` (nor numba), and a reset then pays no import statement."""

    def __missing__(self, parallel: bool) -> Callable[..., None]:
        from auvbench.accel import compiled_layout_batch  # numba, where it is there, compiles the same function

        self[parallel] = compiled_layout_batch(parallel)
        return self[parallel]


_LAYOUT_BATCH = _CompiledLayoutBatch()


def _kernel_arrays(
    config: BarrierLayoutConfig, seed_array: np.ndarray, parallel: bool
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`draw_arrays` for seeds already checked (int64, >= 0)."""
    obstacles = np.zeros((len(seed_array), config.n_obstacles[1], len(OBSTACLE_COLUMNS)))
    scalars = np.zeros((len(seed_array), len(SCALAR_COLUMNS)))
    _LAYOUT_BATCH[parallel](config.kernel_parameters, seed_array, obstacles, scalars)
    return obstacles, scalars


def spec_from_arrays(
    config: BarrierLayoutConfig, name: str, obstacles: np.ndarray, scalars: np.ndarray, check: bool = True
) -> ScenarioSpec:
    """The :class:`ScenarioSpec` of one layout's kernel arrays, validated unless ``check`` is False (then built
    with :func:`~auvbench.scenarios.spec.unchecked`: the same spec, compared in the tests, where every layout of
    a sample of seeds across the training and test sets passes the checks)."""
    make = _checked if check else unchecked
    make_obstacle = Obstacle if check else unchecked_obstacle
    rows = obstacles[: int(scalars[8])]
    moving = rows[:, 3].tolist()
    items = []
    # Python floats, as float() of each entry gives; a static obstacle reads 3 of the 10 columns (a reset builds
    # up to 26, and converting the unread columns took about a third of the spec's time).
    for j, (x, y, radius) in enumerate(rows[:, :3].tolist()):
        motion = None
        if moving[j]:
            ax, ay, bx, by, speed, toward_b = rows[j, 4:].tolist()
            toward = "b" if toward_b else "a"
            motion = make(Motion, end_a=(ax, ay), end_b=(bx, by), speed=speed, toward=toward)
        items.append(make_obstacle((x, y), radius, motion))
    failure = None
    if scalars[7] >= 0:
        failure = RudderFailure(step=int(scalars[7]), kind="weakened", factor=config.rudder_failure_factor)
    current = make(Current, speed=float(scalars[5]), direction=float(scalars[6]))
    return make(
        ScenarioSpec,
        name=name,
        obstacles=tuple(items),
        start=(float(scalars[0]), float(scalars[1]), float(scalars[2])),
        target=(float(scalars[3]), float(scalars[4])),
        target_radius=config.target_radius,
        arena=config.arena_spec,
        sensor_range=config.sensor_range,
        collision_margin=COLLISION_MARGIN,
        max_episode_steps=config.max_episode_steps,
        perturbations=make(
            Perturbations,
            current=current,
            range_noise_std=config.range_noise_std,
            bearing_noise_std=config.bearing_noise_std,
            action_delay=config.action_delay,
            rudder_failure=failure,
        ),
    )


def _checked(cls: type[Spec], **values: object) -> Spec:
    return cls(**values)


def generate(config: BarrierLayoutConfig, name: str, seed: int, check: bool = True) -> ScenarioSpec:
    """The layout of ``seed`` (deterministic: the same seed gives the same layout); ``check``: see
    :func:`spec_from_arrays` (the registry passes False for the families the tests check)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"layout seed must be an int >= 0, got {seed!r}")
    obstacles, scalars = _kernel_arrays(config, np.array([seed], dtype=np.int64), parallel=False)
    return spec_from_arrays(config, name, obstacles[0], scalars[0], check=check)
