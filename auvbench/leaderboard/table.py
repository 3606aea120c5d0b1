"""The Markdown tables of ``leaderboard/README.md``: a section per track (:mod:`auvbench.leaderboard.tracks`,
main track first) with a table per task of each scenario (:mod:`auvbench.leaderboard.sections`) and the main
track's reference lines, then the retired entries (SPEC §9). Cells come from :mod:`auvbench.leaderboard.cells`.

Submitted text is untrusted: every cell is HTML-escaped and ``|`` and newlines are neutralised, so an entry
cannot break the table or inject markup.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from typing import Any

from auvbench.leaderboard.cells import COLUMNS, Column, printable
from auvbench.leaderboard.sections import TaskGroup, retired_entries, track_sections
from auvbench.leaderboard.tracks import reference_text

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
    """The generated README part: per track, a table per task of each scenario section
    (:func:`auvbench.leaderboard.sections.track_sections`: every main-track scenario, with its reference lines,
    even before its first entry); then the retired entries."""
    parts = []
    for track, sections in track_sections(entries, scenarios):
        parts.append(f"## {track.title}\n\n{escape_cell(track.reading)}")
        for section in sections:
            for group in section.groups or (TaskGroup(section.scenario_id, ()),):
                text = f"### `{escape_cell(group.task)}`\n\n"
                if track.key == "main":
                    text += reference_text(section.reference_lines, group.options) + "\n\n"
                text += markdown_table(group.entries, SCENARIO_COLUMNS) if group.entries else EMPTY
                parts.append(text)
    retired = retired_entries(entries)
    if retired:
        parts.append(
            "## Retired entries\n\nEvaluated on a scenario version that is no longer registered; not ranked.\n\n"
            + markdown_table(retired, RETIRED_COLUMNS)
        )
    if not parts:
        return EMPTY + "\n"
    return "\n\n".join(parts) + "\n"
