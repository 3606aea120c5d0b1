"""``leaderboard/index.html``: the page people look at (SPEC §9). One static file, no script, nothing loaded
from a network (its Content-Security-Policy forbids scripts and every other origin).

One section per scenario version, track by track (:mod:`auvbench.leaderboard.sections`: main track first,
then the paper track, then the frozen v0 random scenarios; retired entries last). At the top of each section
the chart of held-out success per ranked entry with its 95% CI and the main track's reference lines
(:mod:`auvbench.leaderboard.chart`); below it one row per entry, in rank order, that opens (``<details>``) to
every number of the entry, its figures (thumbnails of the submitted files, the scenario's held-out curves
where committed) and the commands that re-verify and re-evaluate it. Rows have a few columns and the rest
inside, so the page reads at 1280 px without scrolling sideways and, stacked, on a phone.

Submitted text is untrusted: control and format characters (NUL, bidi overrides) are dropped and the rest
HTML-escaped; links are ``http(s)`` only (schema); figures are referenced by paths relative to
``leaderboard/``.
"""

from __future__ import annotations

import html
import json
import posixpath
import shlex
from collections.abc import Mapping, Sequence
from typing import Any

from auvbench.leaderboard.cells import COLUMNS, DASH, heldout_text, number, printable
from auvbench.leaderboard.chart import legend, point_of, success_chart
from auvbench.leaderboard.sections import Section, TaskGroup, retired_entries, track_sections
from auvbench.leaderboard.tracks import reference_text

PAGE_DIR = "leaderboard"
CSP = "default-src 'none'; img-src 'self' file:; style-src 'unsafe-inline'"
"""Nothing but the page's own styles and its figures; no script at all."""

EMPTY = "No entries yet: CONTRIBUTING.md says how to add the first one."
COLUMN = {column.key: column for column in COLUMNS}
FIGURE_ORDER = ("trajectory", "learning_curve", "convergence", "distance", "other")
FIGURE_LABELS = {
    "trajectory": "trajectories on the test seeds",
    "learning_curve": "training learning curve",
    "convergence": "steps to convergence",
    "distance": "distances to the obstacles",
    "other": "figure",  # its file name is more telling: see figure_label
}


def escape(text: str) -> str:
    """HTML-escaped text (quotes too, for attributes) without control or format characters."""
    return html.escape(printable(text))


def escape_block(text: str) -> str:
    """:func:`escape` line by line: the line breaks of a multi-line command survive."""
    return "\n".join(escape(line) for line in text.split("\n"))


STYLE = """
* { box-sizing: border-box; }
body { font-family: system-ui, sans-serif; margin: 0; color: #1b1f24; line-height: 1.45; background: #fff; }
main { max-width: 68rem; margin: 0 auto; padding: 1rem 1.5rem 3rem; }
h1 { font-size: 1.5rem; margin: 0.4rem 0 0.3rem; }
h2 { font-size: 1.25rem; margin: 2.2rem 0 0.2rem; padding-top: 0.6rem; border-top: 3px solid #1b1f24; }
h3 { font-size: 1.05rem; margin: 1.6rem 0 0.2rem; }
h4 { font-size: 0.95rem; margin: 1rem 0 0.2rem; }
h5 { font-size: 0.85rem; margin: 0.9rem 0 0.3rem; }
p { margin: 0.3rem 0; }
.note { color: #57606a; font-size: 0.9rem; }
code, pre { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; }
a { color: #0969da; }
nav.toc { font-size: 0.9rem; margin: 0.8rem 0; }
nav.toc ul { margin: 0; padding-left: 1.1rem; }
nav.toc li { margin: 0.15rem 0; }
nav.toc .scenarios a { margin-right: 0.7rem; white-space: nowrap; }
details.about { font-size: 0.9rem; margin: 0.5rem 0; }
details.about summary { cursor: pointer; color: #0969da; }
section.scenario { margin-bottom: 1.5rem; }
figure.chart { margin: 0.5rem 0 0.6rem; max-width: 48rem; }
svg.chart { display: block; overflow: hidden; }
svg.chart text, svg.swatch text { font-size: 12px; fill: #1b1f24; }
svg.chart .opt { fill: #57606a; }
svg.chart .val { fill: #1b1f24; font-variant-numeric: tabular-nums; }
svg.chart .name { font-weight: 600; }
svg.chart text.label, svg.chart .ref text { paint-order: stroke; stroke: #fff; stroke-width: 4px;
                                            stroke-linejoin: round; }
svg.chart .tick, svg.chart .none { fill: #57606a; }
svg.chart .none { font-style: italic; }
svg.chart .axis { stroke: #57606a; stroke-width: 1; }
svg.chart .grid { stroke: #eaeef2; stroke-width: 1; }
svg .bar { fill: #b6d4fe; }
svg .dot { fill: #0b5cad; }
svg .ci { stroke: #1b1f24; stroke-width: 1.5; }
svg .ref line { stroke-width: 2; }
svg .ref.blind line { stroke: #cf222e; stroke-dasharray: 5 3; }
svg .ref.privileged line { stroke: #1a7f37; stroke-dasharray: 1 3; stroke-linecap: round; stroke-width: 2.5; }
svg.chart .ref.blind text { fill: #a40e26; }
svg.chart .ref.privileged text { fill: #116329; }
svg.swatch { vertical-align: middle; }
ul.legend { list-style: none; padding: 0; margin: 0.3rem 0 0; font-size: 0.8rem; color: #57606a; }
ul.legend li { margin: 0.1rem 0; }
.empty { font-style: italic; color: #57606a; }
.rows { border-top: 1px solid #d0d7de; margin-top: 0.4rem; }
.head, details.entry > summary {
  display: grid; gap: 0 0.7rem; align-items: baseline; padding: 0.4rem 0.5rem;
  grid-template-columns: 2.6rem minmax(8rem, 1.4fr) minmax(9.5rem, 1.2fr) 4.8rem 6.6rem 6.2rem 4.8rem;
}
.head { font-size: 0.78rem; color: #57606a; border-bottom: 1px solid #d0d7de; background: #f6f8fa; }
.head .num { text-align: right; }
.metrics { display: contents; }
details.entry { border-bottom: 1px solid #d0d7de; }
details.entry > summary { cursor: pointer; list-style: none; font-size: 0.92rem; }
details.entry > summary::-webkit-details-marker { display: none; }
details.entry > summary:hover { background: #f6f8fa; }
details.entry > summary:focus-visible { outline: 2px solid #0969da; outline-offset: -2px; }
summary .rank::before { content: "\\25B8"; display: inline-block; width: 1.1em; color: #57606a; }
details[open] > summary .rank::before { content: "\\25BE"; }
summary .method { font-weight: 600; overflow-wrap: anywhere; }
summary .opt { font-weight: 400; color: #57606a; font-size: 0.82rem; }
summary .num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
summary .k { display: none; }
summary .flag { display: block; font-size: 0.68rem; color: #57606a; white-space: normal; line-height: 1.2; }
tr.retired, details.retired { color: #8c959f; }
.more { padding: 0.4rem 0.8rem 1rem 3.1rem; background: #f6f8fa; border-top: 1px solid #eaeef2; }
dl.facts { display: grid; grid-template-columns: minmax(8rem, max-content) minmax(0, 1fr); gap: 0.15rem 1rem;
           margin: 0.3rem 0 0; font-size: 0.86rem; }
dl.facts dt { color: #57606a; }
dl.facts dd { margin: 0; overflow-wrap: anywhere; }
.figs { display: flex; flex-wrap: wrap; gap: 0.7rem; }
.figs figure { margin: 0; width: 14rem; max-width: 100%; font-size: 0.78rem; color: #57606a; }
.figs img { display: block; width: 100%; height: 9rem; object-fit: contain; border: 1px solid #d0d7de;
            background: #fff; }
pre { white-space: pre-wrap; overflow-wrap: anywhere; background: #fff; border: 1px solid #d0d7de;
      padding: 0.45rem 0.6rem; font-size: 0.78rem; margin: 0.2rem 0 0.5rem; }
.links a { margin-right: 0.6rem; }
@media (max-width: 52rem) {
  main { padding: 0.6rem 0.75rem 2rem; }
  h2 { margin-top: 1.6rem; }
  .head { display: none; }
  details.entry > summary { grid-template-columns: 2.2rem minmax(0, 1fr); gap: 0.1rem 0.4rem; }
  .metrics { display: flex; flex-wrap: wrap; gap: 0.05rem 1rem; grid-column: 2; font-size: 0.85rem; }
  summary .num { text-align: left; }
  summary .k { display: inline; color: #57606a; margin-right: 0.3rem; font-size: 0.78rem; }
  summary .flag { display: inline; margin-left: 0.3rem; }
  .more { padding: 0.4rem 0.6rem 0.8rem; }
  dl.facts { grid-template-columns: minmax(0, 6.5rem) minmax(0, 1fr); gap: 0.25rem 0.6rem; }
  .figs figure { width: 100%; }
  .figs img { height: auto; max-height: 16rem; }
}
"""


def _distance(entry: Mapping[str, Any], randomised: bool) -> str:
    """The ranking distance alone (the per-obstacle means are in the row's details)."""
    metrics = entry["metrics"]
    return number(metrics["mean_min_clearance"] if randomised else metrics["min_distance"])


def _head(randomised: bool) -> str:
    """The labels of a group's rows (wide screens; each cell carries its own label on a phone)."""
    labels = _labels(randomised)
    cells = "".join(f'<span class="{css}" title="{escape(title)}">{escape(text)}</span>' for css, text, title in labels)
    return f'<div class="head" aria-hidden="true">{cells}</div>'


def _labels(randomised: bool) -> list[tuple[str, str, str]]:
    """(css class, label, tooltip) of the row's cells."""
    return [
        ("rank", "Rank", COLUMN["rank"].title),
        ("method", "Method", COLUMN["method"].title),
        (
            "num",
            "Held-out success [95% CI]" if randomised else "Successful runs",
            "Mean over runs of the success rate on the held-out test seeds, stratified-bootstrap 95% CI over runs"
            if randomised
            else COLUMN["success"].title,
        ),
        ("num", "Detected", COLUMN["detected"].title),
        (
            "num",
            "Min. clearance (m)" if randomised else "Min. distance (m)",
            COLUMN["clearance" if randomised else "min_distance"].title,
        ),
        ("num", "Steps to conv.", COLUMN["steps"].title),
        ("num", "Verified", COLUMN["verified"].title),
    ]


def _figure(path: str, label: str) -> str:
    href = escape(posixpath.relpath(path, PAGE_DIR))
    return (
        f'<figure><a href="{href}"><img src="{href}" alt="{escape(label)}" loading="lazy"></a>'
        f"<figcaption>{escape(label)}</figcaption></figure>"
    )


def figure_label(figure: Mapping[str, Any]) -> str:
    """A figure's caption: the submitted one, else what its kind shows (an ``other`` figure: its file name)."""
    if figure.get("caption"):
        return figure["caption"]
    if figure["kind"] == "other":
        return posixpath.splitext(posixpath.basename(figure["path"]))[0].replace("_", " ")
    return FIGURE_LABELS.get(figure["kind"], figure["kind"])


def _figures(entry: Mapping[str, Any], shared: Sequence[Mapping[str, str]]) -> str:
    """The entry's figures, trajectories first (kind ``trajectory``, or a file named so), then the scenario's
    held-out curves, if any."""

    def order(figure: Mapping[str, Any]) -> int:
        if "trajector" in posixpath.basename(figure["path"]):
            return 0
        return FIGURE_ORDER.index(figure["kind"]) if figure["kind"] in FIGURE_ORDER else len(FIGURE_ORDER)

    figures = [_figure(figure["path"], figure_label(figure)) for figure in sorted(entry["figures"], key=order)]
    figures += [_figure(figure["path"], figure["caption"]) for figure in shared]
    if not figures:
        return '<h5>Figures</h5><p class="note">None submitted.</p>'
    return '<h5>Figures</h5><div class="figs">' + "".join(figures) + "</div>"


def evaluate_command(entry: Mapping[str, Any]) -> str:
    """The evaluator's command line that computes the entry's result from its agents and Monitor logs (the
    scenario's canonical protocol is the evaluator's default), one argument or path per line."""
    lines = [f"python -m auvbench.evaluate --scenario {shlex.quote(entry['scenario']['id'])}"]
    for key, value in sorted(entry["evaluation"]["env_kwargs"].items()):
        text = value if isinstance(value, str) else json.dumps(value, sort_keys=True)
        lines.append(f"  --env-kwarg {shlex.quote(f'{key}={text}')}")
    if entry["logs"]:
        lines.append("  --logs")
        lines += [f"    {shlex.quote(log['path'])}" for log in entry["logs"]]
    lines.append("  --out result.json")
    lines += [f"  {shlex.quote(agent['path'])}" for agent in entry["agents"]]
    return " \\\n".join(lines)


def _reproduce(entry: Mapping[str, Any]) -> str:
    verify = f"python -m auvbench.leaderboard verify {shlex.quote(entry['submission']['path'])}"
    return (
        "<h5>Reproduce</h5>"
        '<p class="note">Re-verify: re-evaluates the submitted agents and Monitor logs under the canonical protocol '
        "and compares every number with the claim.</p>"
        f"<pre><code>{escape(verify)}</code></pre>"
        '<p class="note">Re-evaluate: the evaluator run that writes the result from the same files.</p>'
        f"<pre><code>{escape_block(evaluate_command(entry))}</code></pre>"
        '<p class="note">Training: as the method description above says (the training command, when the submission '
        "records one).</p>"
    )


def _facts(entry: Mapping[str, Any]) -> str:
    """Every number and record of the entry, as a definition list."""
    metrics = entry["metrics"]
    runs = metrics["n_runs"]
    low, high = metrics["mean_final_success_ci95"]
    mean = f"{100 * metrics['mean_final_success']:.1f}%"
    if runs > 1:
        mean += f" [{100 * low:.1f}, {100 * high:.1f}], 95% stratified-bootstrap CI over {runs} runs"
    else:
        mean += " (one run: no interval)"
    per_run = ", ".join(
        f"seed {seed}: {100 * score:.1f}%"
        for seed, score in zip(entry["seeds"], metrics["final_success_per_run"], strict=False)
    )
    rows: list[tuple[str, str]] = [
        ("Held-out success", mean),
        ("Per run", per_run),
        ("Successful runs", f"{metrics['success_count']}/{runs}"),
    ]
    rows += [
        (COLUMN[key].header, COLUMN[key].text(entry))
        for key in ("detected", "min_distance", "clearance", "steps", "iqm_success", "iqm_return", "protocol")
    ]
    notes = entry["protocol"].get("notes")
    if notes:
        rows.append(("Protocol notes", notes))
    rows += [
        ("Verified", f"{COLUMN['verified'].text(entry)}: {entry['verification']}"),
        ("Training audit", entry["training_audit"]),
        ("Method", entry["method"].get("description", "") or entry["method"]["name"]),
        ("Submitter", entry["submitter"]["name"]),
        ("Date", entry["date"]),
        ("auvbench", f"{entry['auvbench']['version']} at {entry['auvbench']['commit'][:12]}"),
    ]
    items = "".join(f"<dt>{escape(label)}</dt><dd>{escape(text)}</dd>" for label, text in rows)
    submission = escape(posixpath.relpath(entry["submission"]["path"], PAGE_DIR))
    links = "".join(
        f'<a href="{escape(link["url"])}" rel="noopener noreferrer">{escape(link["label"])}</a>'
        for link in entry["links"]
    )
    items += f'<dt>Files</dt><dd class="links"><a href="{submission}">submission file</a>{links}</dd>'
    return f'<dl class="facts">{items}</dl>'


def _row(entry: Mapping[str, Any], randomised: bool, shared: Sequence[Mapping[str, str]]) -> str:
    """One entry: a summary line of a few cells that opens to everything else."""
    labels = _labels(randomised)
    rank = DASH if entry["rank"] is None else str(entry["rank"])
    name = escape(entry["method"]["name"])
    values = [
        escape(heldout_text(entry)),
        escape(COLUMN["detected"].text(entry)),
        escape(_distance(entry, randomised)),
        escape(COLUMN["steps"].text(entry)),
        "yes" if entry["verified"] else "no",
    ]
    if entry["training_audit"].startswith("unaudited"):
        values[-1] += ' <span class="flag" title="the Monitor logs do not record each training episode\'s layout seed">'
        values[-1] += "training unaudited</span>"
    metrics = "".join(
        f'<span class="{css}"><span class="k">{escape(label)}</span>{value}</span>'
        for (css, label, _), value in zip(labels[2:], values, strict=True)
    )
    css = "entry retired" if entry["retired"] else "entry"
    anchor = escape(posixpath.basename(entry["submission"]["path"]).removesuffix(".json"))
    return (
        f'<details class="{css}" id="entry-{anchor}" data-task="{escape(entry["task"])}" '
        f'data-track="{escape(entry["scenario"]["track"])}">'
        f'<summary><span class="rank">{rank}</span><span class="method">{name}</span>'
        f'<span class="metrics">{metrics}</span></summary>'
        f'<div class="more">{_facts(entry)}{_figures(entry, shared)}{_reproduce(entry)}</div></details>'
    )


def _group(group: TaskGroup, randomised: bool, shared: Sequence[Mapping[str, str]], several: bool) -> str:
    title = ""
    if several or group.options:
        what = "The scenario as registered" if not group.options else f"With {group.options}"
        title = f'<h4>{escape(what)} <span class="note">(ranked apart)</span></h4>'
    rows = "\n".join(_row(entry, randomised, shared) for entry in group.entries)
    return (
        f'<div class="task" data-task="{escape(group.task)}">{title}'
        f'<div class="rows">{_head(randomised)}\n{rows}\n</div></div>'
    )


def _section(section: Section, shared: Sequence[Mapping[str, str]]) -> str:
    """A scenario: its reference lines (main track), its chart with legend, its rows."""
    entries = section.entries
    randomised = entries[0]["scenario"]["randomised"] if entries else section.track.key != "paper"
    ranked = [entry for entry in entries if entry["rank"] is not None]
    points = [point_of(entry) for entry in ranked]
    main = section.track.key == "main"
    lines = section.reference_lines if main else None
    slug = escape(section.slug)
    intro = f'<p class="note">{escape(reference_text(lines))}</p>' if main else ""
    title = f"Held-out success per entry on {section.scenario_id}"
    chart = (
        f'<figure class="chart">{success_chart(points, lines, title, f"chart-{section.slug}")}'
        f"<figcaption>{legend(points, lines, randomised, main, len(entries) - len(ranked))}</figcaption></figure>"
    )
    if entries:
        body = "\n".join(_group(group, randomised, shared, len(section.groups) > 1) for group in section.groups)
    else:
        body = f'<p class="empty">{escape(EMPTY)}</p>'
    count = f"{len(entries)} entr{'y' if len(entries) == 1 else 'ies'}" if entries else "no entries yet"
    return (
        f'<section class="scenario" id="scenario-{slug}" data-scenario="{escape(section.scenario_id)}" '
        f'data-track="{escape(section.track.key)}">'
        f'<h3><code>{escape(section.scenario_id)}</code> <span class="note">{count}</span></h3>'
        f"{intro}{chart}\n{body}\n</section>"
    )


def _retired(entries: Sequence[Mapping[str, Any]]) -> str:
    """The retired entries, a group per task (no chart: they are not ranked)."""
    if not entries:
        return ""
    groups = []
    for task in dict.fromkeys(entry["task"] for entry in entries):
        rows = [entry for entry in entries if entry["task"] == task]
        randomised = rows[0]["scenario"]["randomised"]
        groups.append(
            f'<div class="task" data-task="{escape(task)}"><h3><code>{escape(task)}</code></h3><div class="rows">'
            f"{_head(randomised)}\n" + "\n".join(_row(entry, randomised, ()) for entry in rows) + "\n</div></div>"
        )
    return (
        '<section class="track" id="track-retired" data-track="retired"><h2>Retired entries</h2>'
        '<p class="note">Evaluated on a scenario version that is no longer registered; not ranked, not '
        "re-evaluated.</p>\n" + "\n".join(groups) + "\n</section>"
    )


def _nav(tracks: Sequence[tuple[Any, Sequence[Section]]], retired: bool) -> str:
    items = "".join(
        f'<li><a href="#track-{escape(track.key)}">{escape(track.title)}</a>: <span class="scenarios">'
        + " ".join(f'<a href="#scenario-{escape(s.slug)}">{escape(s.slug)}</a>' for s in sections)
        + "</span></li>"
        for track, sections in tracks
    )
    if retired:
        items += '<li><a href="#track-retired">Retired entries</a></li>'
    return f'<nav class="toc" aria-label="Scenarios"><ul>{items}</ul></nav>'


def render_page(
    leaderboard: Mapping[str, Any], scenario_figures: Mapping[str, Sequence[Mapping[str, str]]] | None = None
) -> str:
    """The whole page as text, deterministic for a given leaderboard document; ``scenario_figures`` (scenario
    id -> ``{path, caption}``, :func:`auvbench.leaderboard.sections.scenario_figures`) adds the committed
    figures a whole scenario shares to each of its rows."""
    shared = scenario_figures or {}
    entries = leaderboard["entries"]
    tracks = track_sections(entries, leaderboard["scenarios"])
    retired = retired_entries(entries)
    parts = []
    for track, sections in tracks:
        body = "\n".join(_section(section, shared.get(section.scenario_id, ())) for section in sections)
        parts.append(
            f'<section class="track" id="track-{escape(track.key)}" data-track="{escape(track.key)}">'
            f'<h2>{escape(track.title)}</h2><p class="note">{escape(track.reading)}</p>\n{body}\n</section>'
        )
    parts.append(_retired(retired))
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
<main>
<h1>auvbench leaderboard</h1>
<p class="note">{len(entries)} entr{"y" if len(entries) == 1 else "ies"}. Generated by
<code>python -m auvbench.leaderboard build</code> from <code>leaderboard/submissions/</code>; do not edit.
One section per scenario: the chart shows each ranked entry's held-out success with its 95% CI; a row opens
to the entry's numbers, figures and the commands that reproduce it.</p>
<details class="about"><summary>How entries are ranked</summary><p>{escape(leaderboard["ranking"])}. Only
verified entries are ranked; retired entries (scenario versions no longer registered) are listed apart.</p>
</details>
{_nav(tracks, bool(retired))}
{"".join(parts)}
</main>
</body>
</html>
"""
