"""The chart at the top of each scenario section of ``leaderboard/index.html``: held-out success per method
with its 95% CI, and the scenario's reference lines (SPEC §9).

Pure inline SVG, no script and nothing loaded: one point per ranked entry, the mean over runs of its
final success on the held-out test seeds (``metrics.mean_final_success``), a bar from 0 to it and a whisker
for its stratified-bootstrap 95% CI over runs (``metrics.mean_final_success_ci95``); a single run has no
interval and gets no whisker. The main track's reference lines are vertical: the best blind route's success
and the privileged controller's, on the scenario's held-out layouts (``docs/scenario_properties.json``).

Horizontal positions are percentages of the chart's width and text has a fixed size, so the same chart fits a
phone and a wide screen without scaling its labels. Submitted text is escaped, without control or format
characters.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from auvbench.leaderboard.cells import printable

TOP_WITH_LINES = 36  # px: two rows of reference-line labels above the plot
TOP_WITHOUT_LINES = 8
ROW = 36  # px per point: its label, then its bar
AXIS = 24  # px: the axis and its tick labels
BAR = 10  # px: bar height
MAX_LABEL = 40  # characters of a method name shown in the chart (the row below shows it whole)
TICKS = (0.0, 0.25, 0.5, 0.75, 1.0)


def _escape(text: str) -> str:
    return html.escape(printable(text))


def x(value: float) -> str:
    """The horizontal position of a success rate in [0, 1], in percent of the chart's width (1% margins)."""
    return f"{1 + 98 * min(max(value, 0.0), 1.0):.2f}%"


def percent(value: float) -> str:
    """``82.3%``."""
    return f"{100 * value:.1f}%"


@dataclass(frozen=True)
class Point:
    """One entry on the chart: its method, the env kwargs of its task (empty for the scenario alone), the mean
    held-out success over its runs, the 95% CI (None: one run, no interval), its number of runs and, on a fixed
    scenario (one test episode per run), how many runs succeeded."""

    method: str
    options: str
    value: float
    interval: tuple[float, float] | None
    n_runs: int
    successes: int | None = None


def point_of(entry: Mapping[str, Any]) -> Point:
    """The chart point of a leaderboard entry."""
    metrics = entry["metrics"]
    low, high = metrics["mean_final_success_ci95"]
    interval = (low, high) if metrics["n_runs"] > 1 else None
    return Point(
        entry["method"]["name"],
        entry["task"].partition(" ")[2],
        metrics["mean_final_success"],
        interval,
        metrics["n_runs"],
        None if entry["scenario"]["randomised"] else metrics["success_count"],
    )


def _label(point: Point, show_runs: bool) -> str:
    name = point.method if len(point.method) <= MAX_LABEL else point.method[: MAX_LABEL - 1] + "…"
    text = f'<tspan class="name">{_escape(name)}</tspan>'
    if point.options:
        text += f'<tspan class="opt"> {_escape(point.options)}</tspan>'
    value = percent(point.value)
    if point.interval is not None and point.interval[0] < point.interval[1]:
        value += f" [{100 * point.interval[0]:.1f}, {100 * point.interval[1]:.1f}]"
    if point.successes is not None:
        value += f" · {point.successes}/{point.n_runs} runs"
    elif show_runs:
        value += f" · {point.n_runs} run" + ("s" if point.n_runs != 1 else "")
    return text + f'<tspan class="val"> {value}</tspan>'


def _point(point: Point, top: int, show_runs: bool) -> str:
    centre = top + 25
    parts = [
        f'<text class="label" x="{x(0)}" y="{top + 13}">{_label(point, show_runs)}</text>',
        f'<rect class="bar" x="{x(0)}" y="{centre - BAR // 2}" width="{98 * point.value:.2f}%" height="{BAR}"/>',
    ]
    if point.interval is not None:
        low, high = point.interval
        parts.append(f'<line class="ci" x1="{x(low)}" x2="{x(high)}" y1="{centre}" y2="{centre}"/>')
        parts += [
            f'<line class="ci" x1="{x(end)}" x2="{x(end)}" y1="{centre - 5}" y2="{centre + 5}"/>' for end in (low, high)
        ]
    parts.append(f'<circle class="dot" cx="{x(point.value)}" cy="{centre}" r="4.5"/>')
    interval = "" if point.interval is None else f' data-low="{point.interval[0]}" data-high="{point.interval[1]}"'
    return (
        f'<g class="point" data-method="{_escape(point.method)}" data-value="{point.value}"{interval}>'
        + "".join(parts)
        + "</g>"
    )


def _reference_line(kind: str, label: str, rate: float, row: int, bottom: int, top: int) -> str:
    anchor, dx = ("start", 4) if rate < 0.5 else ("end", -4)
    return (
        f'<g class="ref {kind}" data-rate="{rate}">'
        f'<line x1="{x(rate)}" x2="{x(rate)}" y1="{top - 6}" y2="{bottom}"/>'
        f'<text x="{x(rate)}" dx="{dx}" y="{12 + 15 * row}" text-anchor="{anchor}">{label} {percent(rate)}</text></g>'
    )


def success_chart(points: Sequence[Point], reference_lines: Mapping[str, Any] | None, title: str, chart_id: str) -> str:
    """The SVG: ``points`` top to bottom (an empty band saying so when there are none), the reference lines
    when given, an axis from 0 to 100%. ``chart_id`` makes the ids of its title and description unique."""
    top = TOP_WITH_LINES if reference_lines is not None else TOP_WITHOUT_LINES
    bottom = top + ROW * max(len(points), 1)
    height = bottom + AXIS
    show_runs = len({point.n_runs for point in points}) > 1
    grid = "".join(
        f'<line class="grid" x1="{x(tick)}" x2="{x(tick)}" y1="{top - 6}" y2="{bottom}"/>'
        f'<text class="tick" x="{x(tick)}" y="{bottom + 16}" '
        f'text-anchor="{"start" if tick == 0 else "end" if tick == 1 else "middle"}">{100 * tick:.0f}%</text>'
        for tick in TICKS
    )
    body = "".join(_point(point, top + ROW * index, show_runs) for index, point in enumerate(points))
    if not points:
        body = f'<text class="none" x="50%" y="{top + 22}" text-anchor="middle">No ranked entries yet</text>'
    lines = ""
    description = "Held-out success per entry, 0 to 100%"
    if reference_lines is not None:
        blind, privileged = reference_lines["blind_route"], reference_lines["privileged_controller"]
        lines = _reference_line("blind", "blind route", blind, 0, bottom, top) + _reference_line(
            "privileged", "privileged controller", privileged, 1, bottom, top
        )
        description += (
            f"; reference lines: best blind route {percent(blind)}, privileged controller {percent(privileged)}"
        )
    return (
        f'<svg class="chart" width="100%" height="{height}" role="img" '
        f'aria-labelledby="{chart_id}-title {chart_id}-desc" xmlns="http://www.w3.org/2000/svg">'
        f'<title id="{chart_id}-title">{_escape(title)}</title><desc id="{chart_id}-desc">{_escape(description)}</desc>'
        f'<line class="axis" x1="{x(0)}" x2="{x(1)}" y1="{bottom}" y2="{bottom}"/>{grid}{lines}{body}</svg>'
    )


SWATCH_POINT = (
    '<svg class="swatch" width="28" height="12" aria-hidden="true"><line class="ci" x1="3" x2="25" y1="6" y2="6"/>'
    '<line class="ci" x1="3" x2="3" y1="2" y2="10"/><line class="ci" x1="25" x2="25" y1="2" y2="10"/>'
    '<circle class="dot" cx="14" cy="6" r="4"/></svg>'
)
SWATCH_BLIND = (
    '<svg class="swatch" width="28" height="12" aria-hidden="true"><g class="ref blind">'
    '<line x1="0" x2="28" y1="6" y2="6"/></g></svg>'
)
SWATCH_PRIVILEGED = (
    '<svg class="swatch" width="28" height="12" aria-hidden="true"><g class="ref privileged">'
    '<line x1="0" x2="28" y1="6" y2="6"/></g></svg>'
)


def legend(
    points: Sequence[Point],
    reference_lines: Mapping[str, Any] | None,
    randomised: bool,
    main_track: bool,
    uncharted: int = 0,
) -> str:
    """What the chart shows, as HTML list items: the point and its whisker, the reference lines, and what is
    left out (a run without interval, unverified entries)."""
    what = (
        "mean over runs of each run's success rate on the held-out test seeds"
        if randomised
        else "share of runs whose final policy succeeds on the test episode"
    )
    items = [f"<li>{SWATCH_POINT} {what}; whisker: 95% stratified-bootstrap CI over runs</li>"] if points else []
    if any(point.interval is None for point in points):
        items.append("<li>no whisker: a single run, no interval over runs</li>")
    if reference_lines is not None:
        route = _escape(str(reference_lines.get("blind_route_name", "")))
        items.append(
            f"<li>{SWATCH_BLIND} best blind route{f' ({route})' if route else ''}, chosen on training seeds, "
            f"never reads an obstacle</li>"
        )
        items.append(
            f"<li>{SWATCH_PRIVILEGED} privileged scripted controller (knows every obstacle); both on "
            f"{reference_lines['n_test_seeds']} held-out layouts</li>"
        )
    elif main_track:
        items.append("<li>reference lines not measured for this scenario</li>")
    if uncharted:
        items.append(f"<li>{uncharted} unranked (unverified) entr{'y' if uncharted == 1 else 'ies'} not charted</li>")
    return '<ul class="legend">' + "".join(items) + "</ul>"
