"""The Markdown tables of ``leaderboard/README.md``: a section per track (:mod:`auvbench.leaderboard.tracks`,
main track first) with a table per registered scenario version and its reference lines, then the retired
entries (SPEC §9). Cells come from :mod:`auvbench.leaderboard.cells`.

Submitted text is untrusted: every cell is HTML-escaped and ``|`` and newlines are neutralised, so an entry
cannot break the table or inject markup.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from typing import Any

from auvbench.leaderboard.cells import COLUMNS, Column, printable
from auvbench.leaderboard.tracks import TRACKS, reference_text

SCENARIO_COLUMNS = tuple(column for column in COLUMNS if column.key != "scenario")
RETIRED_COLUMNS = tuple(column for column in COLUMNS if column.key != "rank")
EMPTY = "No submissions yet: see [CONTRIBUTING.md](../CONTRIBUTING.md) to add the first one."


def escape_cell(text: str) -> str:
    """Markdown-table-safe, HTML-escaped text on one line, without control or format characters."""
    return html.escape(" ".join(printable(text).split()), quote=False).replace("|", "\\|")


def markdown_table(entries: Sequence[Mapping[str, Any]], columns: Sequence[Column]) -> str:
    """A GitHub-flavoured Markdown table, one row per entry in the given order."""
    lines = [
        "| " + " | ".join(column.header for column in columns) + " |",
        "|" + "|".join(" --- " for _ in columns) + "|",
    ]
    lines += ["| " + " | ".join(escape_cell(column.text(entry)) for column in columns) + " |" for entry in entries]
    return "\n".join(lines)


def render_tables(entries: Sequence[Mapping[str, Any]], scenarios: Sequence[Mapping[str, Any]] = ()) -> str:
    """The generated README part: per track, a section per registered scenario version (every main-track
    scenario, with its reference lines, even before its first entry) and per task with entries; then the
    retired entries."""
    current = [entry for entry in entries if not entry["retired"]]
    retired = [entry for entry in entries if entry["retired"]]
    sections = []
    for track in TRACKS:
        listed = [s for s in scenarios if s["track"] == track.key]
        rows_of_track = [entry for entry in current if entry["scenario"]["track"] == track.key]
        if not listed and not rows_of_track:
            continue
        sections.append(f"## {track.title}\n\n{escape_cell(track.reading)}")
        tasks = dict.fromkeys([s["id"] for s in listed if track.key == "main"] + [e["task"] for e in rows_of_track])
        for task in tasks:
            rows = [entry for entry in rows_of_track if entry["task"] == task]
            if not rows and track.key != "main":
                continue
            text = f"### `{escape_cell(task)}`\n\n"
            lines = next((s["reference_lines"] for s in listed if s["id"] == task), None)
            if track.key == "main":
                text += reference_text(lines) + "\n\n"
            text += markdown_table(rows, SCENARIO_COLUMNS) if rows else EMPTY
            sections.append(text)
    if retired:
        sections.append(
            "## Retired entries\n\nEvaluated on a scenario version that is no longer registered; not ranked.\n\n"
            + markdown_table(retired, RETIRED_COLUMNS)
        )
    if not sections:
        return EMPTY + "\n"
    return "\n\n".join(sections) + "\n"
