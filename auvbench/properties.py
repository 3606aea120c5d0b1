"""The task properties a random scenario of v1 or later must have, measured on its held-out layouts (SPEC §5).

For a scenario and a set of test seeds (default: all 1,000):

* ``blind_route``: the best route of the shipped blind family (:mod:`auvbench.blind`), chosen on training
  seeds, and its held-out success; must be <= 5%;
* ``controller``: success of the privileged scripted controller
  (``AvoidanceController(plan_route=True)``); must be >= 90%;
* ``straight``: share of layouts on which going straight at the target (line-of-sight guidance to the
  target from the vehicle's own pose) collides; must be 1;
* ``detection``: share of the controller's successful episodes in which an obstacle entered a detection
  circle; must be >= 95% (avoidance is exercised, not skirted).

``python -m auvbench.properties --out docs/scenario_properties.json`` measures every main-track scenario and
writes the file the README's scenario table is generated from.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from auvbench.blind import ROUTES, fly, select_route
from auvbench.controllers import AvoidanceController
from auvbench.files import write_atomic
from auvbench.scenarios import TEST_SEEDS, TRAIN_SEEDS, get
from auvbench.scenarios.registry import MAIN_TRACK

LIMITS = {"blind_route": 0.05, "controller": 0.90, "straight_collides": 1.0, "detection": 0.95}
"""The bounds of SPEC §5: blind at most, controller, straight collisions and detection at least."""


def controller_episodes(scenario: str, seeds: Sequence[int]) -> dict[str, np.ndarray]:
    """Per seed: whether the privileged controller succeeded, and whether any obstacle was detected."""
    env = gym.make(get(scenario).gym_id)
    success, detected = [], []
    for seed in seeds:
        controller = AvoidanceController(plan_route=True)
        env.reset(seed=int(seed))
        seen = False
        while True:
            _, _, terminated, truncated, info = env.step(controller(env))
            seen = seen or any(info["detected"])
            if terminated or truncated:
                break
        success.append(bool(info["is_success"]))
        detected.append(seen)
    env.close()
    return {"success": np.asarray(success), "detected": np.asarray(detected)}


def straight_collisions(scenario: str, seeds: Sequence[int]) -> np.ndarray:
    """Per seed: whether line-of-sight guidance straight at the target (the family's ``straight`` route)
    ends in a collision."""
    straight = next(route for route in ROUTES if route.name == "straight")
    return fly(straight, scenario, seeds)["collision"]


def measure(
    scenario: str, test_seeds: Sequence[int] = TEST_SEEDS, train_seeds: Sequence[int] = TRAIN_SEEDS[:500]
) -> dict[str, Any]:
    """Every property of ``scenario`` on ``test_seeds`` (the blind route chosen on ``train_seeds``)."""
    started = time.perf_counter()
    selection = select_route(scenario, train_seeds, test_seeds)
    episodes = controller_episodes(scenario, test_seeds)
    successes = episodes["success"]
    return {
        "scenario": get(scenario).gym_id,
        "test_seeds": [int(test_seeds[0]), int(test_seeds[-1])],
        "n_test_seeds": len(test_seeds),
        "n_train_seeds": len(train_seeds),
        "blind_route": {
            "name": selection.route.name,
            "train_success": selection.train_success,
            "test_success": selection.test_success,
            "family_size": len(ROUTES),
        },
        "controller": float(successes.mean()),
        "straight_collides": float(straight_collisions(scenario, test_seeds).mean()),
        "detection": float(episodes["detected"][successes].mean()) if successes.any() else 0.0,
        "seconds": round(time.perf_counter() - started, 1),
    }


def meets_limits(measured: dict[str, Any]) -> dict[str, bool]:
    """Which of the SPEC §5 bounds a measurement meets."""
    return {
        "blind_route": measured["blind_route"]["test_success"] <= LIMITS["blind_route"],
        "controller": measured["controller"] >= LIMITS["controller"],
        "straight_collides": measured["straight_collides"] >= LIMITS["straight_collides"],
        "detection": measured["detection"] >= LIMITS["detection"],
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m auvbench.properties",
        description="Measure the main-track task properties (blind route, privileged controller, straight line, "
        "detection) on held-out seeds.",
    )
    parser.add_argument("--scenario", action="append", help="scenario id (repeatable; default: the main track)")
    parser.add_argument("--test-seeds", type=int, default=len(TEST_SEEDS), help="held-out seeds 10000.. (1000)")
    parser.add_argument(
        "--out",
        type=Path,
        help="write the measurements to this JSON file (the other scenarios it holds are kept)",
    )
    args = parser.parse_args(argv)
    if not 1 <= args.test_seeds <= len(TEST_SEEDS):
        parser.error(f"--test-seeds must be in [1, {len(TEST_SEEDS)}], got {args.test_seeds}")
    results = {}
    for scenario in args.scenario or MAIN_TRACK:
        measured = measure(scenario, TEST_SEEDS[: args.test_seeds])
        results[get(scenario).versioned_name] = measured
        print(json.dumps({**measured, "meets": meets_limits(measured)}))
    if args.out is not None:
        kept = json.loads(args.out.read_text(encoding="utf-8")) if args.out.is_file() else {}
        write_atomic(args.out, json.dumps(dict(sorted({**kept, **results}.items())), indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
