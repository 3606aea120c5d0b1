"""Do learned agents that clear every wall then reach the target? The measurement behind v2's 3 m target radius.

    python leaderboard/reference/pilot/target_misses.py [agent.zip ...]

Scores each v1 pilot agent (default: the sighted ET-SAC-ERE runs under ``runs/``) on the first 100 held-out
layouts of RandomStatic-v1, batched and deterministic, and counts the episodes whose vehicle got past the last
wall (beyond its obstacles' x plus their radius), how many of those missed the 1 m target circle, and how many
of the misses passed within 2 m and within 3 m of the target centre.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import auvbench  # noqa: F401 - registers the ids
from auvbench.evaluate import evaluate_policy
from auvbench.evaluate.loading import load_agent
from auvbench.scenarios import TEST_SEEDS, get

SCENARIO = "RandomStatic-v1"
PILOT = Path(__file__).resolve().parent
WALL_RADIUS_MIN = 4.9


def past_last_wall(layout, positions: np.ndarray) -> bool:
    wall = [o for o in layout.obstacles if o.radius >= WALL_RADIUS_MIN]
    last = max(o.position[0] + o.radius for o in wall if o.position[0] > max(p.position[0] for p in wall) - 5.0)
    return bool(positions[:, 0].max() > last)


def main(argv: list[str]) -> None:
    agents = [Path(a) for a in argv] or sorted(PILOT.glob(f"runs/{SCENARIO}/et-sac-ere/seed*/agent.zip"))
    scenario = get(SCENARIO)
    with gym.make(scenario.gym_id) as env:
        spaces = env.observation_space, env.action_space
    for path in agents:
        policy = load_agent(path, *spaces).policy
        seeds = list(TEST_SEEDS[:100])
        records = evaluate_policy(policy, scenario, seeds=seeds, progress=False, batched=True).records
        cleared = missed = within_2 = within_3 = 0
        for record in records:
            layout = scenario.layout(record.seed)
            if not past_last_wall(layout, record.positions):
                continue
            cleared += 1
            if record.success:
                continue
            missed += 1
            closest = np.hypot(*(record.positions - np.asarray(layout.target)).T).min()
            within_2 += bool(closest < 2.0)
            within_3 += bool(closest < 3.0)
        here = Path.cwd().resolve()
        shown = path.resolve().relative_to(here) if path.resolve().is_relative_to(here) else path
        print(
            f"{shown}: {sum(r.success for r in records)} of {len(records)} reached the target; {cleared} got past the "
            f"last wall, {missed} of them missed the target, {within_2} of the misses within 2 m of its centre, "
            f"{within_3} within 3 m"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
