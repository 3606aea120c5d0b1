"""Reward of the event-triggered framework (paper Section 3.2.2, Eq. 10-16), with SPEC §3's signs.

The paper's extracted text lost every minus sign; SPEC §3 fixes the interpretation used here. Each
equation is one function; :class:`RewardConfig` holds the coefficients and the named interpretations.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, Any

from auvbench.perception import (
    desired_heading,
    normalised_bearing,
    normalised_distance,
    relative_bearing,
    relative_position,
    wrap_angle,
)

if TYPE_CHECKING:
    from auvbench.world import World

REWARD_MODES = ("et", "plain")
UNSAFE_PENALTY_MODES = ("once", "per_step")
MAX_REWARD_COEFFICIENT = 1e6
"""Largest size of a reward coefficient (the defaults are at most 100): a larger one only risks an infinite
return (1e308 gave -inf, found only when the evaluator wrote its result)."""


@dataclass(frozen=True)
class RewardConfig:
    """Coefficients of Eq. 11-15 (paper values as defaults) and the named interpretations.

    ``mode="plain"`` switches the event trigger of Eq. 14 off (``k_o2 = 0``): the ablation the paper never ran.
    ``k_p`` weighs the progress term, which is not in the paper (0 for every paper scenario): see
    :func:`progress_reward`. ``unsafe_penalty_mode``: "once" charges ``unsafe_penalty`` on each entry into an
    unsafe zone (interpretation of Eq. 15's ``1 < rho < 3`` event), "per_step" on every step spent inside one.
    """

    mode: str = "et"
    k_t: float = 0.5  # Eq. 11 target coefficient
    k_o1: float = 0.05  # Eq. 14 conventional obstacle coefficient
    k_o2: float = 0.35  # Eq. 14 event-triggered obstacle coefficient
    unsafe_penalty: float = -5.0  # Eq. 15, entering an unsafe zone
    collision_penalty: float = -20.0  # Eq. 15, collision
    out_of_bounds_penalty: float = -20.0  # leaving the arena (interpretation: same as a collision)
    success_bonus: float = 15.0  # Eq. 15, reaching the target
    unsafe_penalty_mode: str = "once"
    k_p: float = 0.0  # progress coefficient per metre of approach to the target (not in the paper)

    def __post_init__(self) -> None:
        if self.mode not in REWARD_MODES:
            raise ValueError(f"reward mode must be one of {REWARD_MODES}, got {self.mode!r}")
        if self.unsafe_penalty_mode not in UNSAFE_PENALTY_MODES:
            raise ValueError(
                f"unsafe_penalty_mode must be one of {UNSAFE_PENALTY_MODES}, got {self.unsafe_penalty_mode!r}"
            )
        coefficients = [f.name for f in fields(self) if f.type == "float"]  # the annotations are strings here
        for name in coefficients:  # floats, as the compiled steps compute them (an int -3 becomes -3.0)
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"reward coefficient {name} must be a number, got {value!r}")
            if not (math.isfinite(value) and abs(value) <= MAX_REWARD_COEFFICIENT):
                raise ValueError(
                    f"reward coefficient {name} must be finite and at most {MAX_REWARD_COEFFICIENT:g} in size, "
                    f"got {value!r}"
                )
            object.__setattr__(self, name, float(value))
        for name in ("k_t", "k_o1", "k_o2", "k_p"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"reward coefficient {name} must be finite and >= 0, got {value!r}")

    @property
    def effective_k_o2(self) -> float:
        """``k_o2`` as applied: zero in the plain mode."""
        return self.k_o2 if self.mode == "et" else 0.0

    @classmethod
    def from_any(cls, value: RewardConfig | dict[str, Any] | str | None) -> RewardConfig:
        """Build from a config, a dict of fields (unknown keys rejected by name) or a mode name."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            return cls(mode=value)
        if isinstance(value, dict):
            known = {f.name for f in fields(cls)}
            unknown = sorted(set(value) - known)
            if unknown:
                raise ValueError(f"unknown reward field(s) {unknown}; valid fields are {sorted(known)}")
            return cls(**value)
        raise TypeError(f"reward must be a RewardConfig, dict or mode name, got {type(value).__name__}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def normalised_target_distance(rho_t: float, x_max: float, y_max: float, target_radius: float) -> float:
    """Eq. 10: ``rho_bar_t = rho_t / (sqrt(x_max^2 + y_max^2) - phi_t)``."""
    return rho_t / (math.hypot(x_max, y_max) - target_radius)


def target_reward(k_t: float, rho_bar_t: float, heading: float, desired: float) -> float:
    """Eq. 11: ``r_t = -k_t (rho_bar_t + |wrap(psi - oh)| / pi)``."""
    return -k_t * (rho_bar_t + abs(wrap_angle(heading - desired)) / math.pi)


def obstacle_gain(k_o1: float, k_o2: float, e_r: float) -> float:
    """Eq. 14: ``k_o = k_o1 + E_r k_o2``."""
    return k_o1 + e_r * k_o2


def obstacle_reward(k_o: float, rho_bar_o: float, alpha_bar_o: float) -> float:
    """Eq. 13: ``r_o = -k_o ((1 - rho_bar_o) + (1 - |alpha_bar_o|))``; applied only when an obstacle is detected."""
    return -k_o * ((1.0 - rho_bar_o) + (1.0 - abs(alpha_bar_o)))


def progress_reward(k_p: float, approach: float) -> float:
    """Not in the paper: ``r_p = k_p (rho_t(before) - rho_t(after))``, the step's approach to the target in m.

    Potential-based shaping (Ng, Harada & Russell, ICML 1999) with the potential ``-k_p rho_t`` and a discount of
    1: it sums to ``k_p`` times the distance gained over the episode, so an episode that gets farther along before
    it ends always earns more. Eq. 11 alone pays a constant cost per step, so on a long route crashing at the first
    wall returns more than passing it and crashing at the second; the random scenarios from v3 on set ``k_p``.
    """
    return k_p * approach


def event_reward(
    config: RewardConfig,
    *,
    entered_unsafe: bool,
    inside_unsafe: bool,
    collision: bool,
    out_of_bounds: bool,
    success: bool,
) -> dict[str, float]:
    """Eq. 15: the event terms ``r_e`` by name (unsafe, collision, out_of_bounds, success)."""
    charged = entered_unsafe if config.unsafe_penalty_mode == "once" else inside_unsafe
    return {
        "unsafe": config.unsafe_penalty if charged else 0.0,
        "collision": config.collision_penalty if collision else 0.0,
        "out_of_bounds": config.out_of_bounds_penalty if out_of_bounds else 0.0,
        "success": config.success_bonus if success else 0.0,
    }


TERM_NAMES = ("target", "obstacle", "unsafe", "collision", "out_of_bounds", "success", "progress")
"""The names of the reward terms, in the order of :func:`reward_terms` (the ``reset`` info gives each as 0.0, so
every info carries the same keys). ``progress`` comes last: with ``k_p = 0`` it adds 0.0 to Eq. 16's sum, which
leaves every earlier reward's float unchanged."""


def _named_terms_function(names: tuple[str, ...]) -> Callable[[Sequence[float]], dict[str, float]]:
    """``values -> {names[0]: values[0], names[1]: values[1], ...}``, generated from ``names`` as one dict display
    (as ``collections.namedtuple`` generates its methods): faster than ``dict(zip(names, values))``, which the single
    env's step built at every step (about 0.05x of row 1 of docs/speed.md). The batched env builds its terms with
    it too."""
    display = ", ".join(f"{name!r}: values[{index}]" for index, name in enumerate(names))
    return eval(f"lambda values: {{{display}}}")  # a display of this module's constant names: no outside input


named_terms = _named_terms_function(TERM_NAMES)
"""The terms ``values`` (in :data:`TERM_NAMES`' order) as the dict :func:`reward_terms` returns."""


COEFFICIENT_NAMES = (
    "k_t",
    "k_o1",
    "effective_k_o2",
    "unsafe_penalty",
    "collision_penalty",
    "out_of_bounds_penalty",
    "success_bonus",
    "k_p",
)
"""The :class:`RewardConfig` values the compiled steps read, in the order of :func:`coefficient_vector` (the fused
single-env step and the batched env's kernel take them as one vector, so this is the one place that orders them)."""


def coefficient_vector(config: RewardConfig) -> tuple[float, ...]:
    """``config``'s values named by :data:`COEFFICIENT_NAMES`, in that order."""
    return tuple(getattr(config, name) for name in COEFFICIENT_NAMES)


def total_reward(terms: dict[str, float]) -> float:
    """Eq. 16: ``r_total = r_t + r_o + r_e`` (the sum of every named term)."""
    return sum(terms.values())


def reward_terms(config: RewardConfig, world: World) -> dict[str, float]:
    """Every named term of Eq. 11, 13 and 15 (and the progress term) for the world's state after a step.

    The obstacle term uses the nearest detected obstacle by surface distance (the paper's single slot) with the
    true geometry; sensor noise only affects what the agent observes.
    """
    layout = world.layout
    x, y, psi = world.vehicle[:3]
    events = world.events
    tx, ty = layout.target
    arena = layout.arena
    rho_t = math.hypot(tx - x, ty - y)
    rho_bar_t = normalised_target_distance(rho_t, arena.abs_x_max, arena.abs_y_max, layout.target_radius)
    r_t = target_reward(config.k_t, rho_bar_t, psi, desired_heading(x, y, tx, ty))
    r_o = 0.0
    sensor_range = layout.sensor_range
    nearest = None
    for index, (rho, obstacle) in enumerate(zip(events.distances, layout.obstacles)):
        radius = obstacle.radius
        if rho <= radius + sensor_range:  # detection_flag (Eq. 5) inlined: this loop is the step's hot path
            surface = rho - radius
            if nearest is None or surface < nearest[0]:
                nearest = (surface, index)
    if nearest is not None:
        surface, index = nearest
        px, py = world.obstacle_positions[index]
        alpha = relative_bearing(*relative_position(px, py, x, y, psi))
        k_o = obstacle_gain(config.k_o1, config.effective_k_o2, 1.0 if events.unsafe[index] else 0.0)
        r_o = obstacle_reward(k_o, normalised_distance(surface, sensor_range), normalised_bearing(alpha))
    return {
        "target": r_t,
        "obstacle": r_o,
        **event_reward(
            config,
            entered_unsafe=events.entered_unsafe,
            inside_unsafe=True in events.unsafe,
            collision=events.collision,
            out_of_bounds=events.out_of_bounds,
            success=events.success and not events.collision,
        ),
        "progress": progress_reward(config.k_p, events.approach),
    }
