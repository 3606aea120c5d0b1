"""The Markdown tables of ``leaderboard/README.md``: one per registered scenario version, then the
retired entries (SPEC §9). Cells come from :mod:`auvbench.leaderboard.cells`.

Submitted text is untrusted: every cell is HTML-escaped and ``|`` and newlines are neutralised, so an entry
cannot break the table or inject markup.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from typing import Any

from auvbench.leaderboard.cells import COLUMNS, Column, printable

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


def render_tables(entries: Sequence[Mapping[str, Any]]) -> str:
    """The generated README part: a section per current task (scenario id and env kwargs), then the
    retired entries."""
    if not entries:
        return EMPTY + "\n"
    current = [entry for entry in entries if not entry["retired"]]
    retired = [entry for entry in entries if entry["retired"]]
    sections = []
    for task in dict.fromkeys(entry["task"] for entry in current):
        rows = [entry for entry in current if entry["task"] == task]
        sections.append(f"### `{escape_cell(task)}`\n\n" + markdown_table(rows, SCENARIO_COLUMNS))
    if retired:
        sections.append(
            "### Retired entries\n\nEvaluated on an older scenario version; not ranked.\n\n"
            + markdown_table(retired, RETIRED_COLUMNS)
        )
    return "\n\n".join(sections) + "\n"
