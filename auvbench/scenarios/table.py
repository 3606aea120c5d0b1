"""The README's scenario table, generated from the registry: ``python -m auvbench.scenarios.table``.

A test checks that README.md holds exactly this output, so the table cannot drift from the code. The main
track's measured columns (best blind route, privileged controller, detection rate, all on the 1,000 held-out
seeds) come from ``docs/scenario_properties.json``, written by ``python -m auvbench.properties``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auvbench.scenarios.registry import get, names

PROPERTIES_FILE = Path(__file__).resolve().parents[2] / "docs" / "scenario_properties.json"
TRACKS = {
    "main": "main",
    "paper": "paper",
    "v2-random": "v2 (frozen)",
    "v1-random": "v1 (frozen)",
    "v0-random": "v0 (frozen)",
}


def _properties() -> dict[str, Any]:
    return json.loads(PROPERTIES_FILE.read_text()) if PROPERTIES_FILE.is_file() else {}


def scenario_table() -> str:
    """A Markdown table of every registered scenario."""
    properties = _properties()
    lines = [
        "| id | track | obstacles | moving | sensor range (m) | slots | target radius (m) | perturbations | best blind "
        "route | privileged controller | detected | description |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for versioned_name in names():
        scenario = get(versioned_name)
        if scenario.random is None:
            layout = scenario.layout(0)
            count = str(len(layout.obstacles))
            moving = str(sum(o.is_moving for o in layout.obstacles))
            sensor_range = f"{layout.sensor_range:g}"
            target_radius = f"{layout.target_radius:g}"
            perturbed = "none"
        else:
            config = scenario.random
            count = f"{config.n_obstacles[0]}-{config.n_obstacles[1]}"
            if scenario.version == 0:
                moving = "none" if config.moving_probability == 0 else f"each with p = {config.moving_probability:g}"
            else:
                moving = str(config.n_movers)
            sensor_range = f"{config.sensor_range:g}"
            target_radius = f"{scenario.layout(0).target_radius:g}"
            perturbed = "yes" if config.action_delay or config.range_noise_std or config.current_speed[1] else "none"
        measured = properties.get(versioned_name)
        if measured is None:
            blind = controller = detected = "-"
        else:
            blind = f"{measured['blind_route']['test_success']:.1%}"
            controller = f"{measured['controller']:.1%}"
            detected = f"{measured['detection']:.1%}"
        lines.append(
            f"| `{scenario.gym_id}` | {TRACKS[scenario.track]} | {count} | {moving} | {sensor_range} "
            f"| {scenario.observation_slots} | {target_radius} | {perturbed} "
            f"| {blind} | {controller} | {detected} | {scenario.description} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the table (no options; ``--help`` describes the command)."""
    parser = argparse.ArgumentParser(prog="python -m auvbench.scenarios.table", description=__doc__.splitlines()[0])
    parser.parse_args(argv)
    print(scenario_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
