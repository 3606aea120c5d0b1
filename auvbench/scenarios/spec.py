"""Scenario specifications: frozen, JSON-serialisable dataclasses validated at construction (SPEC §5); a layout
generator's output alone may skip the checks (:func:`unchecked`), its layouts checked by the tests instead.

Every error names the field and the bad value, e.g. ``obstacle 2: radius must be > 0, got -1.0``.
All radii are measured from the obstacle centre: collision ``phi_o + collision_margin``, unsafe
``phi_o + unsafe_margin``, detection ``phi_o + sensor_range``.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, asdict, dataclass, field, fields
from typing import Any, TypeVar

Point = tuple[float, float]
Spec = TypeVar("Spec")

RUDDER_FAILURE_KINDS = ("stuck", "weakened")


def _finite(owner: str, name: str, value: float) -> float:
    if type(value) is float and value - value == 0.0:  # a finite float (inf - inf and nan - nan are nan)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{owner}: {name} must be a finite number, got {value!r}")
    return float(value)


def _positive(owner: str, name: str, value: float) -> float:
    value = _finite(owner, name, value)
    if value <= 0.0:
        raise ValueError(f"{owner}: {name} must be > 0, got {value!r}")
    return value


def _non_negative(owner: str, name: str, value: float) -> float:
    value = _finite(owner, name, value)
    if value < 0.0:
        raise ValueError(f"{owner}: {name} must be >= 0, got {value!r}")
    return value


def _point(owner: str, name: str, value: Any) -> Point:
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ValueError(f"{owner}: {name} must be an (x, y) pair, got {value!r}")
    return (_finite(owner, f"{name}[0]", value[0]), _finite(owner, f"{name}[1]", value[1]))


def point_segment_distance(p: Point, a: Point, b: Point) -> float:
    """Distance in m from point ``p`` to the segment ``a``-``b``."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length_sq = dx * dx + dy * dy
    t = 0.0 if length_sq == 0.0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length_sq))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


@dataclass(frozen=True)
class Arena:
    """Rectangular arena in the world frame, m. Leaving it ends the episode."""

    x_min: float = -10.0
    x_max: float = 110.0
    y_min: float = -40.0
    y_max: float = 40.0

    def __post_init__(self) -> None:
        for name in ("x_min", "x_max", "y_min", "y_max"):
            object.__setattr__(self, name, _finite("arena", name, getattr(self, name)))
        if self.x_min >= self.x_max:
            raise ValueError(f"arena: x_min must be < x_max, got {self.x_min} >= {self.x_max}")
        if self.y_min >= self.y_max:
            raise ValueError(f"arena: y_min must be < y_max, got {self.y_min} >= {self.y_max}")

    def contains(self, x: float, y: float) -> bool:
        return self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max

    @property
    def abs_x_max(self) -> float:
        """The arena's largest |x| (Eq. 10's x_max)."""
        return max(abs(self.x_min), abs(self.x_max))

    @property
    def abs_y_max(self) -> float:
        """The arena's largest |y| (Eq. 10's y_max)."""
        return max(abs(self.y_min), abs(self.y_max))


@dataclass(frozen=True)
class Motion:
    """Back-and-forth motion at constant ``speed`` (m/s) along the segment ``end_a``-``end_b``.

    The obstacle starts at its ``position`` (which must lie on the segment) moving toward ``toward``.
    """

    end_a: Point
    end_b: Point
    speed: float
    toward: str = "b"

    def __post_init__(self) -> None:
        object.__setattr__(self, "end_a", _point("motion", "end_a", self.end_a))
        object.__setattr__(self, "end_b", _point("motion", "end_b", self.end_b))
        object.__setattr__(self, "speed", _positive("motion", "speed", self.speed))
        if self.toward not in ("a", "b"):
            raise ValueError(f"motion: toward must be 'a' or 'b', got {self.toward!r}")
        if self.length <= 0.0:
            raise ValueError(f"motion: end_a and end_b must differ, got {self.end_a} twice")

    @property
    def length(self) -> float:
        return math.hypot(self.end_b[0] - self.end_a[0], self.end_b[1] - self.end_a[1])


@dataclass(frozen=True)
class Obstacle:
    """A circular obstacle of ``radius`` (m, Eq. 5's phi_o) at ``position``; static unless ``motion`` is set."""

    position: Point
    radius: float
    motion: Motion | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _point("obstacle", "position", self.position))
        object.__setattr__(self, "radius", _positive("obstacle", "radius", self.radius))
        if isinstance(self.motion, dict):
            object.__setattr__(self, "motion", Motion(**self.motion))
        if self.motion is not None:
            off = point_segment_distance(self.position, self.motion.end_a, self.motion.end_b)
            if off > 1e-6:
                raise ValueError(
                    f"obstacle: position {self.position} must lie on its motion segment, is {off:.3f} m off"
                )

    @property
    def is_moving(self) -> bool:
        return self.motion is not None

    def distance_to(self, p: Point) -> float:
        """Smallest centre distance from ``p`` over every position the obstacle can take (m)."""
        if self.motion is None:
            return math.hypot(p[0] - self.position[0], p[1] - self.position[1])
        return point_segment_distance(p, self.motion.end_a, self.motion.end_b)


@dataclass(frozen=True)
class Current:
    """Constant irrotational ocean current: ``speed`` (m/s) toward ``direction`` (rad, world frame, SPEC §2)."""

    speed: float = 0.0
    direction: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", _non_negative("current", "speed", self.speed))
        object.__setattr__(self, "direction", _finite("current", "direction", self.direction))

    def velocity(self) -> Point:
        return (self.speed * math.cos(self.direction), self.speed * math.sin(self.direction))


@dataclass(frozen=True)
class RudderFailure:
    """Actuator fault from control step ``step`` on: "stuck" at the rudder angle of that moment, or "weakened"
    (the rudder angle is multiplied by ``factor``)."""

    step: int
    kind: str = "weakened"
    factor: float = 0.5

    def __post_init__(self) -> None:
        if isinstance(self.step, bool) or not isinstance(self.step, int) or self.step < 0:
            raise ValueError(f"rudder_failure: step must be an int >= 0, got {self.step!r}")
        if self.kind not in RUDDER_FAILURE_KINDS:
            raise ValueError(f"rudder_failure: kind must be one of {RUDDER_FAILURE_KINDS}, got {self.kind!r}")
        factor = _finite("rudder_failure", "factor", self.factor)
        if not 0.0 <= factor <= 1.0:
            raise ValueError(f"rudder_failure: factor must be in [0, 1], got {factor!r}")
        object.__setattr__(self, "factor", factor)


@dataclass(frozen=True)
class Perturbations:
    """The paper's future work (Section 5), used by the hard variants: current, sensor noise (Gaussian standard
    deviations on the measured centre distance, m, and bearing, rad), action delay (control steps), rudder failure."""

    current: Current = field(default_factory=Current)
    range_noise_std: float = 0.0
    bearing_noise_std: float = 0.0
    action_delay: int = 0
    rudder_failure: RudderFailure | None = None

    def __post_init__(self) -> None:
        if isinstance(self.current, dict):
            object.__setattr__(self, "current", Current(**self.current))
        if isinstance(self.rudder_failure, dict):
            object.__setattr__(self, "rudder_failure", RudderFailure(**self.rudder_failure))
        object.__setattr__(
            self, "range_noise_std", _non_negative("perturbations", "range_noise_std", self.range_noise_std)
        )
        object.__setattr__(
            self, "bearing_noise_std", _non_negative("perturbations", "bearing_noise_std", self.bearing_noise_std)
        )
        delay = self.action_delay
        if isinstance(delay, bool) or not isinstance(delay, int) or delay < 0:
            raise ValueError(f"perturbations: action_delay must be an int >= 0 (steps), got {delay!r}")


@dataclass(frozen=True)
class ScenarioSpec:
    """One concrete layout: what a single episode runs in (SPEC §4-5). Units: m, s, rad."""

    name: str
    obstacles: tuple[Obstacle, ...]
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y (m), heading (rad)
    target: Point = (95.0, 0.0)
    target_radius: float = 1.0  # phi_t, m
    arena: Arena = field(default_factory=Arena)
    sensor_range: float = 4.5  # rho_max beyond the obstacle surface, m (detection circle 6 m for phi_o = 1.5)
    collision_margin: float = 0.5  # collision circle = phi_o + 0.5 m
    unsafe_margin: float = 2.5  # unsafe circle = phi_o + 2.5 m (Eq. 12's rho_e)
    max_episode_steps: int = 300
    dt: float = 0.5  # control step, s
    substeps: int = 5  # RK4 substeps per control step
    perturbations: Perturbations = field(default_factory=Perturbations)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"scenario: name must be a non-empty string, got {self.name!r}")
        owner = f"scenario {self.name}"
        obstacles = []
        for i, obstacle in enumerate(self.obstacles, start=1):
            try:
                obstacles.append(Obstacle(**obstacle) if isinstance(obstacle, dict) else obstacle)
            except (TypeError, ValueError) as error:
                raise type(error)(f"{owner}: obstacle {i}: {error}") from error
        object.__setattr__(self, "obstacles", tuple(obstacles))
        if isinstance(self.arena, dict):
            object.__setattr__(self, "arena", Arena(**self.arena))
        if isinstance(self.perturbations, dict):
            object.__setattr__(self, "perturbations", Perturbations(**self.perturbations))
        if not isinstance(self.start, (tuple, list)) or len(self.start) != 3:
            raise ValueError(f"{owner}: start must be (x, y, heading), got {self.start!r}")
        object.__setattr__(self, "start", tuple(_finite(owner, f"start[{i}]", v) for i, v in enumerate(self.start)))
        object.__setattr__(self, "target", _point(owner, "target", self.target))
        for name in ("target_radius", "sensor_range", "dt"):
            object.__setattr__(self, name, _positive(owner, name, getattr(self, name)))
        object.__setattr__(self, "collision_margin", _non_negative(owner, "collision_margin", self.collision_margin))
        object.__setattr__(self, "unsafe_margin", _non_negative(owner, "unsafe_margin", self.unsafe_margin))
        if self.unsafe_margin < self.collision_margin:
            raise ValueError(
                f"{owner}: unsafe_margin must be >= collision_margin, "
                f"got {self.unsafe_margin} < {self.collision_margin}"
            )
        for name in ("max_episode_steps", "substeps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{owner}: {name} must be an int >= 1, got {value!r}")
        self._check_geometry(owner)

    def _check_geometry(self, owner: str) -> None:
        start_xy = (self.start[0], self.start[1])
        for label, point in (("start", start_xy), ("target", self.target)):
            if not self.arena.contains(*point):
                raise ValueError(f"{owner}: {label} {point} is outside the arena")
        for i, obstacle in enumerate(self.obstacles, start=1):
            if not isinstance(obstacle, Obstacle):
                raise ValueError(f"{owner}: obstacle {i} must be an Obstacle, got {type(obstacle).__name__}")
            collision = obstacle.radius + self.collision_margin
            d_start = obstacle.distance_to(start_xy)
            if d_start <= collision:
                raise ValueError(
                    f"{owner}: obstacle {i}: start {start_xy} lies in its collision zone "
                    f"(distance {d_start:.2f} m <= {collision:.2f} m)"
                )
            d_target = obstacle.distance_to(self.target)
            if d_target <= collision + self.target_radius:
                raise ValueError(
                    f"{owner}: obstacle {i}: target {self.target} lies inside the obstacle's collision zone "
                    f"(distance {d_target:.2f} m <= {collision + self.target_radius:.2f} m)"
                )

    def collision_radius(self, obstacle: Obstacle) -> float:
        return obstacle.radius + self.collision_margin

    def unsafe_radius(self, obstacle: Obstacle) -> float:
        return obstacle.radius + self.unsafe_margin

    def detection_radius(self, obstacle: Obstacle) -> float:
        return obstacle.radius + self.sensor_range

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; ``ScenarioSpec.from_dict(spec.to_dict()) == spec``."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ScenarioSpec:
        data = dict(data)
        data["obstacles"] = tuple(
            Obstacle(
                position=tuple(o["position"]),
                radius=o["radius"],
                motion=None
                if o.get("motion") is None
                else Motion(
                    end_a=tuple(o["motion"]["end_a"]),
                    end_b=tuple(o["motion"]["end_b"]),
                    speed=o["motion"]["speed"],
                    toward=o["motion"].get("toward", "b"),
                ),
            )
            for o in data.get("obstacles", ())
        )
        for key in ("start", "target"):
            if key in data:
                data[key] = tuple(data[key])
        return cls(**data)


def unchecked(cls: type[Spec], **values: Any) -> Spec:
    """An instance of the frozen dataclass ``cls`` holding ``values`` as given (fields left out take their
    defaults), without ``__post_init__``'s conversions and checks. Only for a generator's output in the types
    the checks would give (Python floats, tuples), whose layouts the tests validate seed by seed
    (:func:`auvbench.scenarios.barrier_layouts.spec_from_arrays`): a reset then pays for no checks."""
    names, required, plain, factories = _field_defaults(cls)
    if not names.issuperset(values):
        raise TypeError(f"unchecked {cls.__name__}: no field named {', '.join(sorted(set(values) - names))}")
    if not required.issubset(values):
        missing = sorted(required - set(values))
        raise TypeError(f"unchecked {cls.__name__}: field {missing[0]} has no default and was not given")
    instance = object.__new__(cls)
    state = instance.__dict__  # a frozen dataclass forbids setattr, not its __dict__
    state.update(plain)
    for name, factory in factories:
        if name not in values:
            state[name] = factory()
    state.update(values)
    return instance


def unchecked_obstacle(position: Point, radius: float, motion: Motion | None) -> Obstacle:
    """``unchecked(Obstacle, position=..., radius=..., motion=...)`` without the keyword handling: a layout holds
    8-26 obstacles and is built at every reset, and this is about 0.6 µs less an obstacle."""
    obstacle = object.__new__(Obstacle)
    state = obstacle.__dict__
    state["position"] = position
    state["radius"] = radius
    state["motion"] = motion
    return obstacle


_FIELD_DEFAULTS: dict[type, tuple[frozenset[str], frozenset[str], dict[str, Any], tuple[tuple[str, Any], ...]]] = {}


def _field_defaults(
    cls: type,
) -> tuple[frozenset[str], frozenset[str], dict[str, Any], tuple[tuple[str, Any], ...]]:
    """The fields of the dataclass ``cls``, looked up once: ``(names, required names, {name: plain default},
    ((name, default factory), ...))``."""
    if cls not in _FIELD_DEFAULTS:
        all_fields = fields(cls)
        _FIELD_DEFAULTS[cls] = (
            frozenset(f.name for f in all_fields),
            frozenset(f.name for f in all_fields if f.default is MISSING and f.default_factory is MISSING),
            {f.name: f.default for f in all_fields if f.default is not MISSING},
            tuple((f.name, f.default_factory) for f in all_fields if f.default_factory is not MISSING),
        )
    return _FIELD_DEFAULTS[cls]
