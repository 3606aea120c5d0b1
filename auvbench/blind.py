"""Blind controls: fixed routes that never read an obstacle, and the best of them chosen on training seeds.

A benchmark task tests avoidance only if not looking at the obstacles loses. This module ships the family of
blind routes that a scenario must defeat (SPEC §5: the best of them succeeds on at most 5% of the held-out
layouts of a v1, v2 or v3 random scenario):

* a route is a polyline in the **start-to-target frame** (along: fraction of the start-target distance;
  lateral: metres to starboard of the start-target line), ending at the target;
* it is followed by line-of-sight guidance from the vehicle's own pose (position, heading, yaw rate) only,
  which is what a policy that cannot sense could learn;
* the family (:data:`ROUTES`, 61 routes): straight, single bends to either side, wide boxes out to the
  arena edge, zig-zags and two-level offsets.

``python -m auvbench.blind --scenario auvbench/RandomStatic-v3`` scores every route on training seeds,
picks the best and prints its training and held-out success. The learned-agent control is the observation
``observation="blind"`` (:class:`auvbench.observations.BlindObservation`).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from gymnasium.vector import AutoresetMode

from auvbench.cli_args import registered_scenario
from auvbench.scenarios import TEST_SEEDS, TRAIN_SEEDS, get

LOOKAHEAD = 8.0  # m: a waypoint counts as passed once the vehicle is this close to it or beyond it along track
HEADING_GAIN = 3.0  # rudder fraction per rad of heading error
YAW_RATE_GAIN = 1.5  # rudder fraction per rad/s of yaw rate
BATCH = 1024


@dataclass(frozen=True)
class BlindRoute:
    """A fixed route: ``waypoints`` as (along fraction of the start-target distance, lateral offset in m to
    starboard of the start-target line); the target (1, 0) is always the last point."""

    name: str
    waypoints: tuple[tuple[float, float], ...]

    def points(self) -> tuple[tuple[float, float], ...]:
        return (*self.waypoints, (1.0, 0.0))


def route_family() -> tuple[BlindRoute, ...]:
    """The shipped family of blind routes (61; a test keeps it at 50 or more)."""
    routes = [BlindRoute("straight", ())]
    for along in (0.3, 0.5, 0.7):
        for lateral in (5, 10, 15, 20, 25, 30):
            for side in (1, -1):
                routes.append(BlindRoute(f"bend {along:g} {side * lateral:+d} m", ((along, side * lateral),)))
    for lateral in (10, 20, 30, 40, 50, 60):
        for side in (1, -1):
            offset = side * lateral
            routes.append(BlindRoute(f"box {offset:+d} m", ((0.15, offset), (0.85, offset))))
    for lateral in (10, 20):
        for side in (1, -1):
            a = side * lateral
            routes.append(BlindRoute(f"zigzag {a:+d}/{-a:+d} m", ((0.33, a), (0.66, -a))))
    for first, second in ((-20, 0), (0, -20), (20, 0), (0, 20), (-10, 10), (10, -10), (-20, 20), (20, -20)):
        routes.append(BlindRoute(f"steps {first:+d}/{second:+d} m", ((0.3, first), (0.6, second))))
    return tuple(routes)


ROUTES = route_family()


def _world_points(route: BlindRoute, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The route's points in the world frame for each env: shape (n, points, 2)."""
    delta = target - start
    length = np.hypot(delta[:, 0], delta[:, 1])[:, None]
    along_axis = delta / length
    lateral_axis = np.stack([-along_axis[:, 1], along_axis[:, 0]], axis=1)  # starboard = +y of the frame
    points = np.asarray(route.points())
    return (
        start[:, None, :]
        + points[None, :, 0:1] * length[:, :, None] * along_axis[:, None, :]
        + points[None, :, 1:2] * lateral_axis[:, None, :]
    )


def follow(route: BlindRoute, scenario: str, seeds: Sequence[int], env_kwargs: dict | None = None) -> np.ndarray:
    """Success (bool per seed) of following ``route`` from the vehicle's own pose on each layout seed."""
    return fly(route, scenario, seeds, env_kwargs)["success"]


def fly(
    route: BlindRoute, scenario: str, seeds: Sequence[int], env_kwargs: dict | None = None
) -> dict[str, np.ndarray]:
    """How each episode of following ``route`` ended: ``success`` and ``collision``, bool per layout seed."""
    from auvbench.vector_env import AUVVectorEnv

    seeds = [int(s) for s in seeds]
    resolved = get(scenario)
    outcomes: dict[str, list[np.ndarray]] = {"success": [], "collision": []}
    for first in range(0, len(seeds), BATCH):
        chunk = seeds[first : first + BATCH]
        env = AUVVectorEnv(
            len(chunk), resolved.versioned_name, autoreset_mode=AutoresetMode.DISABLED, **(env_kwargs or {})
        )
        env.reset(seed=chunk)
        start = env.vehicle[:, :2].copy()
        target = env._static["target"].copy()
        points = _world_points(route, start, target)
        along_axis = (target - start) / np.hypot(*(target - start).T)[:, None]
        point_along = np.einsum("npk,nk->np", points - start[:, None, :], along_axis)
        index = np.zeros(len(chunk), dtype=np.int64)
        last = points.shape[1] - 1
        running = np.ones(len(chunk), dtype=bool)
        success = np.zeros(len(chunk), dtype=bool)
        collision = np.zeros(len(chunk), dtype=bool)
        rows = np.arange(len(chunk))
        for _ in range(env.max_episode_steps):
            x, y, psi, r = env.vehicle[:, 0], env.vehicle[:, 1], env.vehicle[:, 2], env.vehicle[:, 5]
            along = (x - start[:, 0]) * along_axis[:, 0] + (y - start[:, 1]) * along_axis[:, 1]
            goal = points[rows, index]
            near = np.hypot(goal[:, 0] - x, goal[:, 1] - y) < LOOKAHEAD
            passed = along >= point_along[rows, index]
            index = np.where((near | passed) & (index < last), index + 1, index)
            goal = points[rows, index]
            desired = np.arctan2(goal[:, 1] - y, goal[:, 0] - x)
            error = np.remainder(desired - psi + math.pi, 2 * math.pi) - math.pi
            action = np.clip(HEADING_GAIN * error - YAW_RATE_GAIN * r, -1.0, 1.0)
            _, _, terminated, truncated, info = env.step(np.where(running, action, 0.0)[:, None])
            finished = running & (terminated | truncated)
            success |= finished & info["is_success"]
            collision |= finished & info["collision"]
            running &= ~finished
            if not running.any():
                break
        env.close()
        outcomes["success"].append(success)
        outcomes["collision"].append(collision)
    return {name: np.concatenate(parts) for name, parts in outcomes.items()}


@dataclass(frozen=True)
class BlindSelection:
    """The best blind route of the family on the training seeds, and its held-out rate."""

    route: BlindRoute
    train_success: float
    test_success: float
    rates: dict[str, float]  # every route's training success


def select_route(
    scenario: str,
    train_seeds: Sequence[int] = TRAIN_SEEDS[:500],
    test_seeds: Sequence[int] = TEST_SEEDS,
    routes: Sequence[BlindRoute] = ROUTES,
) -> BlindSelection:
    """Score every route on ``train_seeds``, keep the best (first in family order on ties), score it on
    ``test_seeds``."""
    rates = {route.name: float(follow(route, scenario, train_seeds).mean()) for route in routes}
    best = max(routes, key=lambda route: rates[route.name])
    test = float(follow(best, scenario, test_seeds).mean())
    return BlindSelection(best, rates[best.name], test, rates)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m auvbench.blind",
        description="Choose the best blind route of the shipped family on training seeds; print its held-out success.",
    )
    parser.add_argument(
        "--scenario", type=registered_scenario, required=True, help="a random scenario id, e.g. RandomStatic-v3"
    )
    parser.add_argument("--train-seeds", type=int, default=500, help="training seeds 0..N-1 to choose on (500)")
    parser.add_argument("--test-seeds", type=int, default=len(TEST_SEEDS), help="held-out seeds to score (1000)")
    parser.add_argument("--all", action="store_true", help="also print every route's training success")
    args = parser.parse_args(argv)
    scenario = args.scenario
    if not scenario.randomised:
        parser.error(f"--scenario: {scenario.gym_id} has one fixed layout; blind routes are scored on random ones")
    if not 1 <= args.train_seeds <= len(TRAIN_SEEDS):
        parser.error(f"--train-seeds must be in [1, {len(TRAIN_SEEDS)}], got {args.train_seeds}")
    if not 1 <= args.test_seeds <= len(TEST_SEEDS):
        parser.error(f"--test-seeds must be in [1, {len(TEST_SEEDS)}], got {args.test_seeds}")
    selection = select_route(scenario.gym_id, TRAIN_SEEDS[: args.train_seeds], TEST_SEEDS[: args.test_seeds])
    if args.all:
        for name, rate in sorted(selection.rates.items(), key=lambda item: -item[1]):
            print(f"{rate:6.3f}  {name}")
    print(
        f"{scenario.gym_id}: best blind route {selection.route.name!r} of {len(ROUTES)}: "
        f"{selection.train_success:.3f} on {args.train_seeds} training seeds, "
        f"{selection.test_success:.3f} on {args.test_seeds} held-out seeds"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
