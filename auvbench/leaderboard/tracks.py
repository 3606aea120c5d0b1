"""The leaderboard's tracks and each scenario's reference lines (SPEC §5, §9).

Every registered scenario version belongs to one track (``Scenario.track``):

* ``main``: the newest random scenarios (v3), where a route that never reads an obstacle fails. Each shows two
  reference lines measured on its 1,000 held-out layouts by ``python -m auvbench.properties``
  (``docs/scenario_properties.json``): the best blind route's success and the privileged controller's.
* ``paper``: the paper's fixed layouts, the reproduction track: a memorised route solves them.
* ``v2-random``: v3's walls closer together and the paper's reward without the progress term, frozen: too
  little room to turn between walls, and a reward that paid for crashing early.
* ``v1-random``: v2's layouts with a shorter sensor range, fewer slots and a 1 m target, frozen: their default
  observation cannot show a wall's gap in time.
* ``v0-random``: the first random scenarios, frozen: a fixed detour solves most of their layouts.

The README table and the page show the tracks in this order, with what their numbers can and cannot show.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvbench import scenarios

PROPERTIES = "docs/scenario_properties.json"


@dataclass(frozen=True)
class Track:
    key: str
    title: str
    reading: str  # what the track's numbers show


TRACKS = (
    Track(
        "main",
        "Main track: the v3 random scenarios",
        "Random start, heading and target; three walls with one gap each at a random place. A route that never "
        "reads an obstacle fails here, so success measures avoidance. Reference lines: the best of the blind "
        "routes (chosen on training seeds) and the privileged scripted controller, on the 1,000 held-out layouts.",
    ),
    Track(
        "paper",
        "Paper reproduction track",
        "The paper's fixed layouts (Tables 1-3). A memorised route solves them: these numbers reproduce the paper; "
        "they do not rank avoidance.",
    ),
    Track(
        "v2-random",
        "v2 random scenarios (frozen)",
        "The main track's walls 10-18 m closer together, without the progress term. A gap up to 24 m across from "
        "the last took all the room between two walls to reach at full rudder, and the reward paid more for "
        "crashing at the first wall than for passing it and crashing at the next: ET-SAC-ERE reached 0.09-0.10 "
        "held-out success in 150k steps. Kept registered, with the reference runs trained on them.",
    ),
    Track(
        "v1-random",
        "v1 random scenarios (frozen)",
        "v2's layouts seen with a 25 m sensor and 4 obstacle slots, and a 1 m target. From 20 m before "
        "a wall the default observation shows the gap's two flanking obstacles on only 41-60% of the walls, so a "
        "reactive policy cannot tell where to turn; v2 fixes the observation. Kept registered, without entries.",
    ),
    Track(
        "v0-random",
        "v0 random scenarios (frozen)",
        "Kept with their entries. A fixed detour that never reads an obstacle reaches the target on over 90% of "
        "their held-out layouts: success here does not show avoidance.",
    ),
)


def reference_lines(root: Path) -> dict[str, dict[str, Any]]:
    """Versioned scenario name -> ``{"blind_route", "privileged_controller"}`` success rates, from
    ``docs/scenario_properties.json`` under ``root`` (empty where the file is absent)."""
    path = Path(root) / PROPERTIES
    if not path.is_file():
        return {}
    measured = json.loads(path.read_text(encoding="utf-8"))
    return {
        name: {
            "blind_route": result["blind_route"]["test_success"],
            "blind_route_name": result["blind_route"]["name"],
            "privileged_controller": result["controller"],
            "n_test_seeds": result["n_test_seeds"],
            "source": f"{PROPERTIES} (python -m auvbench.properties)",
        }
        for name, result in sorted(measured.items())
    }


def reference_text(lines: Mapping[str, Any] | None, options: str = "") -> str:
    """The reference lines of a main-track scenario, in one sentence; ``options``, the env kwargs of a task
    on it (``observation=blind``), are said to be absent from the measurement."""
    if lines is None:
        return "Reference lines not measured (`python -m auvbench.properties --out docs/scenario_properties.json`)."
    measured = f" (measured without {options})" if options else ""
    return (
        f"Reference lines on {lines['n_test_seeds']} held-out layouts{measured}: best blind route "
        f"{100 * lines['blind_route']:.1f}%, privileged controller {100 * lines['privileged_controller']:.1f}%."
    )


def scenario_tracks(root: Path) -> list[dict[str, Any]]:
    """One record per registered scenario version: its gym id, track and (main track) reference lines."""
    lines = reference_lines(root)
    records = []
    for name in scenarios.names():
        scenario = scenarios.get(name)
        records.append({"id": scenario.gym_id, "track": scenario.track, "reference_lines": lines.get(name)})
    return records


def track_of(scenario_id: str, randomised: bool) -> str:
    """The track of an ``auvbench/<Name>-v<version>`` id: its registered track; an id this installation does
    not register (a newer version) goes by its kind: random layouts to the main track, fixed ones to the paper's."""
    try:
        return scenarios.get(scenario_id).track
    except KeyError:
        return "main" if randomised else "paper"
