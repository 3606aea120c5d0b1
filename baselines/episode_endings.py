"""How the held-out episodes of a run on a barrier scenario (the v1-v3 random ids) ended: at the target, out of
the arena, at the step limit, or in a collision with which obstacle of the layout (the first, second or third
wall, a plug, the mover).

Read from the evaluator's per-episode records in a run's ``result.json`` (each episode's layout seed, outcome
flags and its running minimum centre distance to every obstacle, in the layout's obstacle order) and from the
layout of each seed, drawn again. An episode ends at its first collision (SPEC §4: centre distance at most the
obstacle's radius plus the collision margin), so the obstacle collided with is the one whose minimum distance
came within its collision radius (the deepest, should two). The layout kernel writes the walls first, wall by
wall, then one plug past every wall but the last, then the movers
(:func:`auvbench.scenarios.barrier_layouts.layout_kernel`); a wall's obstacles stand within the kernel's jitter of
one x, the walls a spacing apart.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from auvbench.evaluate.result import FLOAT_DECIMALS
from auvbench.scenarios import ScenarioSpec, get
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig

SUCCESS, OUT_OF_BOUNDS, TIME_OUT, MOVER = "success", "out of bounds", "time-out", "mover"
COLLISION = "collision: "
"""The prefix of the endings that are a collision, before the obstacle's role."""
RECORD_ROUNDING = 10.0**-FLOAT_DECIMALS
"""The evaluator's records round distances to this (m): a collision's distance may read this much beyond the circle."""


def wall(index: int) -> str:
    """The name of the ``index``-th wall from the start (1-based)."""
    return f"wall {index}"


def plug(index: int) -> str:
    """The name of the plug past the ``index``-th wall (1-based)."""
    return f"plug {index}"


def course_order(config: BarrierLayoutConfig) -> list[str]:
    """The obstacles of a layout of ``config`` by role, in the order a route from the start meets them: each
    wall, then the plug past it, and the movers after the first plug (they patrol between the first two walls)."""
    plugs = max(config.n_barriers - 1, 1)
    order = []
    for b in range(1, config.n_barriers + 1):
        order.append(wall(b))
        if b <= plugs:
            order.append(plug(b))
        if b == 1 and config.n_movers:
            order.append(MOVER)
    return order


def ending_names(config: BarrierLayoutConfig) -> tuple[str, ...]:
    """Every ending of an episode on a layout of ``config``, in the order the report's columns take."""
    return (SUCCESS, *(COLLISION + name for name in course_order(config)), OUT_OF_BOUNDS, TIME_OUT)


def obstacle_roles(layout: ScenarioSpec, config: BarrierLayoutConfig) -> list[str]:
    """The role of each obstacle of ``layout`` (drawn from ``config``), in the layout's obstacle order:
    ``wall 1`` ... ``wall n``, ``plug 1`` ... (past wall 1 ...), ``mover``."""
    plugs = max(config.n_barriers - 1, 1)
    n_walls = len(layout.obstacles) - plugs - config.n_movers
    roles, index = [], 1
    wall_break = config.barrier_spacing[0] / 2  # walls stand at least a spacing apart, their obstacles within jitter
    for j, obstacle in enumerate(layout.obstacles[:n_walls]):
        if j and abs(obstacle.position[0] - layout.obstacles[j - 1].position[0]) > wall_break:
            index += 1
        roles.append(wall(index))
    if index != config.n_barriers:
        raise ValueError(f"{layout.name}: found {index} walls in the layout, its config has {config.n_barriers}")
    return roles + [plug(b + 1) for b in range(plugs)] + [MOVER] * config.n_movers


def episode_ending(episode: Mapping[str, Any], layout: ScenarioSpec, roles: Sequence[str]) -> str:
    """How one evaluated episode ended (an entry of :func:`ending_names`)."""
    if episode["success"]:
        return SUCCESS
    if episode["collision"]:
        depth = [  # how far inside its collision circle each obstacle came (m); > 0 for the one hit
            layout.collision_radius(obstacle) - distance
            for distance, obstacle in zip(episode["min_distance"], layout.obstacles)
        ]
        hit = int(np.argmax(depth))
        if depth[hit] < -RECORD_ROUNDING:
            raise ValueError(f"layout seed {episode['seed']}: a collision with no obstacle within its collision radius")
        return COLLISION + roles[hit]
    return OUT_OF_BOUNDS if episode["out_of_bounds"] else TIME_OUT


def ending_shares(
    result: Mapping[str, Any], layouts: dict[int, tuple[ScenarioSpec, list[str]]] | None = None
) -> dict[str, float]:
    """``{ending: share of the run's evaluated episodes}`` over :func:`ending_names` of the result's scenario.
    ``layouts``: a cache of ``seed -> (layout, roles)`` shared across runs of one scenario (filled here)."""
    scenario = get(result["scenario"]["id"])
    config = scenario.random
    if not isinstance(config, BarrierLayoutConfig):
        raise ValueError(f"{result['scenario']['id']} is not a barrier scenario: its episodes have no walls")
    cache = {} if layouts is None else layouts
    names = ending_names(config)
    counts = dict.fromkeys(names, 0)
    episodes = result["per_agent"][0]["episodes"]
    for episode in episodes:
        seed = int(episode["seed"])
        if seed not in cache:
            layout = scenario.layout(seed)
            cache[seed] = (layout, obstacle_roles(layout, config))
        counts[episode_ending(episode, *cache[seed])] += 1
    return {name: count / len(episodes) for name, count in counts.items()}


def mean_shares(shares: Sequence[Mapping[str, float]]) -> dict[str, float]:
    """The mean share of each ending over runs."""
    return {name: float(np.mean([s[name] for s in shares])) for name in shares[0]}


def pass_rates(shares: Mapping[str, float], config: BarrierLayoutConfig) -> dict[str, float]:
    """``{obstacle role: share of the episodes that got past it, of those that reached it}`` along the course
    (:func:`course_order`), from the ending shares of :func:`ending_shares` or :func:`mean_shares`. An episode
    that reached an obstacle did not end at one before it; episodes that left the arena or ran out of steps are
    not placed along the course, so they count as reaching every obstacle (the rates past the first are upper
    bounds). NaN for an obstacle no episode reached."""
    rates, reached = {}, 1.0
    for name in course_order(config):
        ended_here = shares[COLLISION + name]
        rates[name] = 1.0 - ended_here / reached if reached > 0.0 else float("nan")
        reached -= ended_here
    return rates
