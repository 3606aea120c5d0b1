"""The README's scenario table, generated from the registry: ``python -m auvbench.scenarios.table``.

A test checks that README.md holds exactly this output, so the table cannot drift from the code.
"""

from __future__ import annotations

from auvbench.scenarios.registry import get, names


def scenario_table() -> str:
    """A Markdown table of every registered scenario."""
    lines = [
        "| id | obstacles | moving | sensor range (m) | perturbations | description |",
        "|---|---|---|---|---|---|",
    ]
    for versioned_name in names():
        scenario = get(versioned_name)
        if scenario.random is None:
            layout = scenario.layout(0)
            count = str(len(layout.obstacles))
            moving = str(sum(o.is_moving for o in layout.obstacles))
            sensor_range = f"{layout.sensor_range:g}"
            perturbed = "none"
        else:
            config = scenario.random
            count = f"{config.n_obstacles[0]}-{config.n_obstacles[1]}"
            moving = "none" if config.moving_probability == 0 else f"each with p = {config.moving_probability:g}"
            sensor_range = f"{config.sensor_range:g}"
            perturbed = "yes" if config.action_delay or config.range_noise_std or config.current_speed[1] else "none"
        lines.append(
            f"| `{scenario.gym_id}` | {count} | {moving} | {sensor_range} | {perturbed} | {scenario.description} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(scenario_table())
