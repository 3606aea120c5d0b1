"""Can the default observation show a wall's gap in time? The measurement behind v2's sensor range and slots.

    python leaderboard/reference/pilot/gap_visibility.py            # the table docs/scenarios.md quotes

For each of the first 200 held-out layouts of RandomStatic-v1 (v2 has the same layouts) and each of its three
walls, the vehicle is placed 20 m before the wall at the lateral place of the previous gap (of the start, for
the first wall). The gap counts as visible when both obstacles flanking it are detected (within the sensor range
of their surface, Eq. 5) and among the ``slots`` nearest detected obstacles by surface distance, which is what
the ``et`` observation's slots hold (Eq. 6-9). Printed: per sensor range and slot count, the share of layouts
whose gap is visible at wall 1, 2 and 3.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from auvbench.scenarios import TEST_SEEDS, get
from auvbench.scenarios.spec import Obstacle, ScenarioSpec

DISTANCE_BEFORE_WALL = 20.0  # m
RANGES = (25.0, 30.0, 35.0, 40.0, 60.0)
SLOTS = (4, 6, 8, 10)
WALL_RADIUS_MIN = 4.9  # wall obstacles have radius 5-7 m; plugs 3-4 m, movers 1.5-2.5 m


def walls(spec: ScenarioSpec) -> list[tuple[float, Obstacle, Obstacle]]:
    """Per wall, in x order: its mean x and the two obstacles flanking its gap (the widest free space)."""
    groups: list[list[Obstacle]] = []
    for obstacle in sorted((o for o in spec.obstacles if o.radius >= WALL_RADIUS_MIN), key=lambda o: o.position[0]):
        for group in groups:
            if abs(group[0].position[0] - obstacle.position[0]) < 5.0:
                group.append(obstacle)
                break
        else:
            groups.append([obstacle])
    found = []
    for group in groups:
        across = sorted(group, key=lambda o: o.position[1])
        free = [(b.position[1] - a.position[1] - a.radius - b.radius, a, b) for a, b in itertools.pairwise(across)]
        _, low, high = max(free, key=lambda item: item[0])
        found.append((float(np.mean([o.position[0] for o in group])), low, high))
    return found


def gap_visible(
    spec: ScenarioSpec, x: float, y: float, flanks: tuple[Obstacle, Obstacle], sensor: float, slots: int
) -> bool:
    detected = sorted(
        (math.hypot(o.position[0] - x, o.position[1] - y) - o.radius, i)
        for i, o in enumerate(spec.obstacles)
        if math.hypot(o.position[0] - x, o.position[1] - y) <= o.radius + sensor
    )
    nearest = {i for _, i in detected[:slots]}
    return all(spec.obstacles.index(o) in nearest for o in flanks)


def main() -> None:
    scenario = get("RandomStatic-v1")
    layouts = [scenario.layout(seed) for seed in TEST_SEEDS[:200]]
    print("| sensor range (m) | slots | wall 1 | wall 2 | wall 3 |")
    print("|---|---|---|---|---|")
    for sensor in RANGES:
        for slots in SLOTS:
            visible = np.zeros(3)
            for spec in layouts:
                y = spec.start[1]
                for k, (x, low, high) in enumerate(walls(spec)):
                    visible[k] += gap_visible(spec, x - DISTANCE_BEFORE_WALL, y, (low, high), sensor, slots)
                    y = (low.position[1] + high.position[1]) / 2.0
            shares = " | ".join(f"{100 * v / len(layouts):.0f}%" for v in visible)
            print(f"| {sensor:g} | {slots} | {shares} |")


if __name__ == "__main__":
    main()
