"""What the leaderboard shows, grouped the way the README table and the page show it (SPEC §9): per track
(:data:`auvbench.leaderboard.tracks.TRACKS`, main track first), one section per scenario version, and in it
one group per task (the scenario alone, then the scenario with env kwargs, each ranked apart); the retired
entries apart.

A main-track scenario has its section even before its first entry (its reference lines are worth showing);
a scenario of the other tracks has one once it has entries. Scenarios come in their registration order
(the paper's tables' order on the paper track), entries in the leaderboard's order (rank within the task).

:func:`scenario_figures` finds the figures a whole scenario shares (its held-out success curves, every
method on one plot), so the page links only files that exist.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvbench.leaderboard.tracks import TRACKS, Track

Entry = Mapping[str, Any]

HELDOUT_CURVES = "docs/figures/reproduction/{scenario}/test_success_curves.png"
"""Per scenario (``RandomStatic-v1``): held-out success along training, mean and 95% band per method
(written by ``python -m baselines.report``)."""


@dataclass(frozen=True)
class TaskGroup:
    """The entries of one task (a scenario id, plus env kwargs if any), in rank order."""

    task: str
    entries: tuple[Entry, ...]

    @property
    def options(self) -> str:
        """The env kwargs part of the task name (``observation=blind``), empty for the scenario alone."""
        return self.task.partition(" ")[2]


@dataclass(frozen=True)
class Section:
    """One scenario version on its track: its reference lines (main track; None where not measured or on
    another track) and its task groups (none before the first entry)."""

    track: Track
    scenario_id: str
    reference_lines: Mapping[str, Any] | None
    groups: tuple[TaskGroup, ...]

    @property
    def entries(self) -> tuple[Entry, ...]:
        """Every entry of the section, group by group."""
        return tuple(entry for group in self.groups for entry in group.entries)

    @property
    def slug(self) -> str:
        """``RandomStatic-v1``: the id without its ``auvbench/`` namespace (ids are ``[A-Za-z0-9_]+-v[0-9]+``)."""
        return self.scenario_id.rpartition("/")[2]


def _groups(entries: Iterable[Entry]) -> tuple[TaskGroup, ...]:
    by_task: dict[str, list[Entry]] = {}
    for entry in entries:
        by_task.setdefault(entry["task"], []).append(entry)
    return tuple(TaskGroup(task, tuple(rows)) for task, rows in by_task.items())


def track_sections(
    entries: Sequence[Entry], scenarios: Sequence[Mapping[str, Any]] = ()
) -> list[tuple[Track, list[Section]]]:
    """Per track that has something to show, its scenario sections in order (see the module docstring)."""
    current = [entry for entry in entries if not entry["retired"]]
    tracks = []
    for track in TRACKS:
        listed = [scenario for scenario in scenarios if scenario["track"] == track.key]
        rows = [entry for entry in current if entry["scenario"]["track"] == track.key]
        with_entries = {entry["scenario"]["id"] for entry in rows}
        ids = [s["id"] for s in listed if track.key == "main" or s["id"] in with_entries]
        ids = list(dict.fromkeys(ids + [entry["scenario"]["id"] for entry in rows]))
        lines = {s["id"]: s["reference_lines"] for s in listed}
        sections = [
            Section(
                track,
                scenario_id,
                lines.get(scenario_id),
                # the scenario alone first, then each env-kwargs task, in the leaderboard's order
                _groups(
                    sorted(
                        (e for e in rows if e["scenario"]["id"] == scenario_id), key=lambda e: e["task"] != scenario_id
                    )
                ),
            )
            for scenario_id in ids
        ]
        if sections:
            tracks.append((track, sections))
    return tracks


def retired_entries(entries: Sequence[Entry]) -> list[Entry]:
    """The entries of scenario versions no longer registered, in the leaderboard's order."""
    return [entry for entry in entries if entry["retired"]]


def scenario_figures(root: Path, scenario_ids: Iterable[str]) -> dict[str, list[dict[str, str]]]:
    """Scenario id -> the ``{path, caption}`` of each committed figure of the whole scenario that exists under
    ``root`` (its held-out success curves); scenarios without one are left out."""
    found = {}
    for scenario_id in scenario_ids:
        path = HELDOUT_CURVES.format(scenario=scenario_id.rpartition("/")[2])
        if (Path(root) / path).is_file():
            found[scenario_id] = [
                {"path": path, "caption": "held-out success along training, every method on this scenario"}
            ]
    return found
