"""``leaderboard/index.html``: a static page of every entry, sortable by column and filterable by scenario
(SPEC §9).

Rows are rendered here, so the page shows the table even without JavaScript; a small inline vanilla script
adds sorting (click a header; again to reverse) and the scenario filter. The page loads nothing from the
network (its Content-Security-Policy forbids it); each entry's figures are referenced by paths relative
to ``leaderboard/``. Submitted text is untrusted: control and format characters (NUL, bidi overrides) are
dropped and the rest HTML-escaped; links are ``http(s)`` only (schema).
"""

from __future__ import annotations

import base64
import hashlib
import html
import posixpath
from collections.abc import Mapping, Sequence
from typing import Any

from auvbench.leaderboard.cells import COLUMNS, Column, SortKey, printable
from auvbench.leaderboard.tracks import TRACKS, reference_text

PAGE_DIR = "leaderboard"


def escape(text: str) -> str:
    """HTML-escaped text (quotes too, for attributes) without control or format characters."""
    return html.escape(printable(text))

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5rem; color: #1b1f24; }
h1 { font-size: 1.4rem; margin-bottom: 0.3rem; }
p.note { color: #57606a; max-width: 60rem; }
.controls { margin: 1rem 0; display: flex; gap: 1rem; align-items: center; }
table { border-collapse: collapse; font-size: 0.9rem; }
th, td { border: 1px solid #d0d7de; padding: 0.3rem 0.5rem; text-align: left; vertical-align: top; }
th { background: #f6f8fa; cursor: pointer; user-select: none; min-width: 4rem; }
th[aria-sort="ascending"]::after { content: " \\25B2"; }
th[aria-sort="descending"]::after { content: " \\25BC"; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.task { white-space: nowrap; font-size: 0.8rem; }
td.date { white-space: nowrap; }
tr.retired { color: #8c959f; }
td.figures { min-width: 9.5rem; max-width: 9.5rem; }
td.figures img { width: 4.4rem; height: 2.8rem; object-fit: contain; margin: 0 0.2rem 0.2rem 0;
                 border: 1px solid #d0d7de; background: #fff; }
.links a { font-size: 0.8rem; margin-right: 0.4rem; }
"""

SCRIPT = """
(function () {
  "use strict";
  var table = document.getElementById("leaderboard");
  var body = table.tBodies[0];
  var filter = document.getElementById("scenario-filter");
  var shown = document.getElementById("shown-count");
  var headers = Array.prototype.slice.call(table.tHead.rows[0].cells);
  var rows = Array.prototype.slice.call(body.rows);
  rows.forEach(function (row, index) { row.dataset.order = String(index); });

  function key(row, column) {
    var cell = row.cells[column];
    if (!cell.hasAttribute("data-sort")) { return null; }
    var raw = cell.getAttribute("data-sort");
    return cell.getAttribute("data-type") === "num" ? Number(raw) : raw;
  }

  function sortBy(column, direction) {
    rows.sort(function (a, b) {
      var ka = key(a, column), kb = key(b, column);
      if (ka === null || kb === null) {
        if (ka === kb) { return Number(a.dataset.order) - Number(b.dataset.order); }
        return ka === null ? 1 : -1;
      }
      if (ka < kb) { return -direction; }
      if (ka > kb) { return direction; }
      return Number(a.dataset.order) - Number(b.dataset.order);
    });
    rows.forEach(function (row) { body.appendChild(row); });
    headers.forEach(function (th, index) {
      if (index === column) {
        th.setAttribute("aria-sort", direction > 0 ? "ascending" : "descending");
      } else {
        th.removeAttribute("aria-sort");
      }
    });
  }

  headers.forEach(function (th, index) {
    if (!th.hasAttribute("data-sortable")) { return; }
    th.addEventListener("click", function () {
      sortBy(index, th.getAttribute("aria-sort") === "ascending" ? -1 : 1);
    });
  });

  function applyFilter() {
    var count = 0;
    rows.forEach(function (row) {
      var visible = filter.value === "" || row.dataset.task === filter.value;
      row.hidden = !visible;
      if (visible) { count += 1; }
    });
    shown.textContent = String(count);
  }
  filter.addEventListener("change", applyFilter);
  applyFilter();
}());
"""

# Only this exact script may run: a hash, not 'unsafe-inline', so no injected markup could execute.
SCRIPT_HASH = base64.b64encode(hashlib.sha256(SCRIPT.encode("utf-8")).digest()).decode("ascii")
CSP = f"default-src 'none'; img-src 'self' file:; style-src 'unsafe-inline'; script-src 'sha256-{SCRIPT_HASH}'"

EMPTY = '<p class="note">No submissions yet: CONTRIBUTING.md says how to add the first one.</p>\n'

NUMERIC = frozenset(
    {"rank", "success", "detected", "min_distance", "clearance", "steps", "iqm_success", "iqm_return", "verified"}
)
CELL_CLASS = {**dict.fromkeys(NUMERIC, "num"), "scenario": "task", "date": "date"}


def _sort_attributes(column: Column, value: SortKey) -> str:
    if value is None:
        return ""
    kind = "num" if column.key in NUMERIC else "str"
    return f' data-sort="{escape(str(value))}" data-type="{kind}"'


def _method_cell(entry: Mapping[str, Any]) -> str:
    links = "".join(
        f'<a href="{escape(link["url"])}" rel="noopener noreferrer">{escape(link["label"])}</a>'
        for link in entry["links"]
    )
    description = escape(entry["method"].get("description", ""))
    text = f'<span title="{description}">{escape(entry["method"]["name"])}</span>'
    return text + (f'<div class="links">{links}</div>' if links else "")


def _figures_cell(entry: Mapping[str, Any]) -> str:
    images = []
    for figure in entry["figures"]:
        href = escape(posixpath.relpath(figure["path"], PAGE_DIR))
        label = escape(figure.get("caption", figure["kind"].replace("_", " ")))
        images.append(f'<a href="{href}"><img src="{href}" alt="{label}" title="{label}"></a>')
    return "".join(images)


def _cell(column: Column, entry: Mapping[str, Any]) -> str:
    attributes = _sort_attributes(column, column.sort(entry))
    if column.key in CELL_CLASS:
        attributes += f' class="{CELL_CLASS[column.key]}"'
    content = _method_cell(entry) if column.key == "method" else escape(column.text(entry))
    if column.key == "verified":
        attributes += f' title="{escape(entry["verification"])}"'
    return f"<td{attributes}>{content}</td>"


def _row(entry: Mapping[str, Any]) -> str:
    cells = "".join(_cell(column, entry) for column in COLUMNS)
    cells += f'<td class="figures">{_figures_cell(entry)}</td>'
    css = ' class="retired"' if entry["retired"] else ""
    task, track = escape(entry["task"]), escape(entry["scenario"]["track"])
    return f'<tr data-task="{task}" data-track="{track}"{css}>{cells}</tr>'


def _tracks_section(scenarios: Sequence[Mapping[str, Any]]) -> str:
    """Each track, what its numbers show, and the main track's reference lines per scenario."""
    parts = []
    for track in TRACKS:
        listed = [scenario for scenario in scenarios if scenario["track"] == track.key]
        if not listed:
            continue
        items = ""
        if track.key == "main":
            items = "<ul>" + "".join(
                f"<li><code>{escape(scenario['id'])}</code>: {escape(reference_text(scenario['reference_lines']))}</li>"
                for scenario in listed
            ) + "</ul>"
        parts.append(
            f'<section class="track" id="track-{escape(track.key)}"><h2>{escape(track.title)}</h2>'
            f'<p class="note">{escape(track.reading)}</p>{items}</section>'
        )
    return "\n".join(parts)


def render_page(leaderboard: Mapping[str, Any]) -> str:
    """The whole page as text, deterministic for a given leaderboard document."""
    entries = leaderboard["entries"]
    tasks = sorted({entry["task"] for entry in entries})
    options = "".join(f'<option value="{escape(task)}">{escape(task)}</option>' for task in tasks)
    headers = "".join(
        f'<th data-key="{column.key}" data-sortable title="{escape(column.title)}">{escape(column.header)}</th>'
        for column in COLUMNS
    )
    headers += '<th data-key="figures" title="Figures submitted with the entry">Figures</th>'
    rows = "\n".join(_row(entry) for entry in entries)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{CSP}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>auvbench leaderboard</title>
<style>{STYLE}</style>
</head>
<body>
<h1>auvbench leaderboard</h1>
<p class="note">Generated by <code>python -m auvbench.leaderboard build</code> from
<code>leaderboard/submissions/</code>; do not edit. Ranking: {escape(leaderboard["ranking"])}.
Retired entries (scenario versions no longer registered) are greyed and unranked. Click a column header to
sort.</p>
{_tracks_section(leaderboard["scenarios"])}
<div class="controls">
<label for="scenario-filter">Scenario</label>
<select id="scenario-filter"><option value="">all scenarios</option>{options}</select>
<span><span id="shown-count">{len(entries)}</span> of {len(entries)} entries shown</span>
</div>
<table id="leaderboard">
<thead><tr>{headers}</tr></thead>
<tbody>
{rows}
</tbody>
</table>
{EMPTY if not entries else ""}<script>{SCRIPT}</script>
</body>
</html>
"""
