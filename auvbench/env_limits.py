"""Upper bounds on :class:`~auvbench.env.AUVEnv` keyword arguments (SPEC §9: evaluation is bounded).

Env kwargs reach ``gymnasium.make`` from the command line and from a leaderboard submission's
``evaluation.env_kwargs``, so each one that sizes an array, a buffer or a physical quantity has a limit
well above any meaningful task and far below what could exhaust memory or break the physics. The
dataclasses of :mod:`auvbench.scenarios` check the lower bounds and the types; this module the ranges.
Every refusal is one ValueError naming the argument, the limit and the value.
"""

from __future__ import annotations

import math
from typing import Any

MAX_OBSTACLE_SLOTS = 16
"""Obstacle slots of the et/oracle observation (the scenarios' defaults are 1 to 10)."""
MAX_SONAR_RAYS = 360
"""Beams of the sonar observation (one per degree)."""
MAX_ACTION_DELAY = 20
"""Action delay in control steps (10 s at dt = 0.5 s)."""
MAX_CURRENT_SPEED = 3.0
"""Ocean current speed, m/s (twice the vehicle's cruise speed)."""
MAX_SENSOR_RANGE = 100.0
"""Sensor range beyond the obstacle surface, m (the arenas are about 100 m long)."""
MAX_RANGE_NOISE_STD = 5.0
"""Standard deviation of the measured obstacle distance, m."""
MAX_BEARING_NOISE_STD = math.pi / 4
"""Standard deviation of the measured obstacle bearing, rad (45 degrees)."""


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(value)


def _at_most(name: str, value: Any, limit: float, unit: str = "") -> None:
    number = _number(name, value)
    if number > limit:
        raise ValueError(f"{name} must be at most {limit:g}{unit}, got {value!r}")


def _pair(name: str, value: Any) -> tuple[Any, Any]:
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ValueError(f"{name} must be a pair of numbers, got {value!r}")
    return value[0], value[1]


def check_env_kwargs(
    *,
    obstacle_slots: Any = None,
    sonar_rays: Any = None,
    sensor_range: Any = None,
    current: Any = None,
    sensor_noise: Any = None,
    action_delay: Any = None,
) -> None:
    """Refuse any kwarg above its limit (module constants); None means "the scenario's value"."""
    if obstacle_slots is not None:
        _at_most("obstacle_slots", obstacle_slots, MAX_OBSTACLE_SLOTS)
    if sonar_rays is not None:
        _at_most("sonar_rays", sonar_rays, MAX_SONAR_RAYS)
    if action_delay is not None:
        _at_most("action_delay", action_delay, MAX_ACTION_DELAY, " steps")
    if sensor_range is not None:
        _at_most("sensor_range", sensor_range, MAX_SENSOR_RANGE, " m")
    if current is not None:
        speed, direction = _pair("current", current)
        _at_most("current speed", speed, MAX_CURRENT_SPEED, " m/s")
        _number("current direction", direction)
    if sensor_noise is not None:
        range_std, bearing_std = _pair("sensor_noise", sensor_noise)
        _at_most("sensor_noise range std", range_std, MAX_RANGE_NOISE_STD, " m")
        _at_most("sensor_noise bearing std", bearing_std, MAX_BEARING_NOISE_STD, " rad")
