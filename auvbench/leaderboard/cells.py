"""The leaderboard's columns: one definition of each cell's text and sort key, shared by the README table
and the web page so the two cannot disagree.

Cell text is plain (unescaped); each renderer escapes it for its own format. Sort keys are numbers or
strings; ``None`` sorts last whatever the direction.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

Entry = Mapping[str, Any]
SortKey = float | str | None
DASH = "—"


@dataclass(frozen=True)
class Column:
    """A leaderboard column: ``key`` (an identifier), ``header``, ``text(entry)``, ``sort(entry)``, and
    ``title``, the header's tooltip saying what the number is and which direction is better."""

    key: str
    header: str
    text: Callable[[Entry], str]
    sort: Callable[[Entry], SortKey]
    title: str


def printable(text: str) -> str:
    """``text`` without control and format characters (NUL, U+202E RIGHT-TO-LEFT OVERRIDE and the other bidi
    controls, zero-width characters): submitted text cannot hide or reorder what the page shows. Line breaks
    and tabs become spaces."""
    return "".join(
        " " if char in "\t\n\r" else char for char in text if char in "\t\n\r" or unicodedata.category(char)[0] != "C"
    )


def number(value: float | None, digits: int = 2) -> str:
    """``value`` with ``digits`` decimals, or a dash for null."""
    return DASH if value is None else f"{value:.{digits}f}"


def interval(block: Mapping[str, Any], digits: int = 2) -> str:
    """``value [low, high]``: an IQM with its 95% bootstrap confidence interval."""
    low, high = block["ci95"]
    return f"{block['value']:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def success_text(entry: Entry) -> str:
    """``2/3`` successful runs, or on a random scenario the mean test-seed success rate, ``87% of seeds``."""
    metrics = entry["metrics"]
    if entry["scenario"]["randomised"]:
        return f"{100 * metrics['mean_final_success']:.0f}% of seeds"
    return f"{metrics['success_count']}/{metrics['n_runs']}"


def heldout_text(entry: Entry) -> str:
    """Held-out success with its 95% CI over runs: ``82.3% [66.1, 90.4]`` on a random scenario (the mean test-seed
    success rate), ``2/3 runs`` on a fixed one; no interval for a single run."""
    metrics = entry["metrics"]
    if not entry["scenario"]["randomised"]:
        return f"{metrics['success_count']}/{metrics['n_runs']} runs"
    text = f"{100 * metrics['mean_final_success']:.1f}%"
    if metrics["n_runs"] > 1:
        low, high = metrics["mean_final_success_ci95"]
        text += f" [{100 * low:.1f}, {100 * high:.1f}]"
    return text


def min_distance_text(entry: Entry) -> str:
    """The ranking distance, followed by the per-obstacle means when there are several obstacles."""
    metrics = entry["metrics"]
    per_obstacle = metrics["mean_min_distance"]
    text = number(metrics["min_distance"])
    if isinstance(per_obstacle, list) and len(per_obstacle) > 1:
        text += " (" + ", ".join(number(value) for value in per_obstacle) + ")"
    return text


def protocol_text(entry: Entry) -> str:
    """``paper (500 episodes)`` or ``budget: ...`` with the declared episodes and/or timesteps."""
    protocol = entry["protocol"]
    if protocol["name"] == "paper-500-episodes":
        return "paper (500 episodes)"
    parts = []
    if protocol["episodes"] is not None:
        parts.append(f"{protocol['episodes']} episodes")
    if protocol["timesteps"] is not None:
        parts.append(f"{protocol['timesteps']} steps")
    return "budget: " + ", ".join(parts)


def verified_text(entry: Entry) -> str:
    """``yes`` or ``no``, and ``(training unaudited)`` when the Monitor logs lack the layout seeds."""
    text = "yes" if entry["verified"] else "no"
    return text + " (training unaudited)" if entry["training_audit"].startswith("unaudited") else text


def _steps(entry: Entry) -> float | None:
    return entry["metrics"]["median_steps_to_convergence"]


COLUMNS: tuple[Column, ...] = (
    Column(
        "rank",
        "Rank",
        lambda e: DASH if e["rank"] is None else str(e["rank"]),
        lambda e: e["rank"],
        "Rank within the task: success count (success rate on random scenarios; more is better), then "
        "minimum distance (larger is better; clearance on random scenarios), then steps to convergence "
        "(fewer is better)",
    ),
    Column(
        "method",
        "Method",
        lambda e: e["method"]["name"],
        lambda e: e["method"]["name"].lower(),
        "Method name as submitted",
    ),
    Column(
        "scenario",
        "Scenario",
        lambda e: e["task"],
        lambda e: e["task"],
        "Registered scenario id and version, and the env kwargs the entry was evaluated with, if any",
    ),
    Column(
        "success",
        "Success",
        success_text,
        lambda e: e["metrics"]["mean_final_success"] if e["scenario"]["randomised"] else e["metrics"]["success_count"],
        "Runs whose final deterministic policy succeeds, of the runs submitted; on random scenarios the mean "
        "over runs of the success rate on the test seeds (more is better)",
    ),
    Column(
        "detected",
        "Detected",
        lambda e: f"{100 * e['metrics']['detection_rate']:.0f}%",
        lambda e: e["metrics"]["detection_rate"],
        "Share of the test episodes in which an obstacle entered a detection circle: a success that never "
        "detected anything was a memorised route, not avoidance",
    ),
    Column(
        "min_distance",
        "Min. distance (m)",
        min_distance_text,
        lambda e: e["metrics"]["min_distance"],
        "Mean over runs of the minimum centre distance to the closest obstacle, m (larger is safer, "
        "better); per-obstacle means in parentheses; a dash on random scenarios",
    ),
    Column(
        "clearance",
        "Min. clearance (m)",
        lambda e: number(e["metrics"]["mean_min_clearance"]),
        lambda e: e["metrics"]["mean_min_clearance"],
        "Mean minimum distance to the closest obstacle surface, m (larger is safer; ranks random "
        "scenarios in place of the minimum distance)",
    ),
    Column(
        "steps",
        "Steps to convergence",
        lambda e: number(_steps(e), 0),
        _steps,
        "Median over runs of the training steps before the success rate settles (fewer is better; "
        "a dash: never converged)",
    ),
    Column(
        "iqm_success",
        "IQM final success [95% CI]",
        lambda e: interval(e["metrics"]["iqm_final_success"]),
        lambda e: e["metrics"]["iqm_final_success"]["value"],
        "Interquartile mean of final success over runs, stratified bootstrap 95% CI",
    ),
    Column(
        "iqm_return",
        "IQM return [95% CI]",
        lambda e: interval(e["metrics"]["iqm_return"]),
        lambda e: e["metrics"]["iqm_return"]["value"],
        "Interquartile mean of the evaluation return over runs, stratified bootstrap 95% CI",
    ),
    Column("protocol", "Protocol", protocol_text, protocol_text, "Training protocol: the paper's or a budget"),
    Column(
        "verified",
        "Verified",
        verified_text,
        lambda e: int(e["verified"]),
        "CI re-evaluated the submitted agents and logs and got the claimed numbers; 'training unaudited': the "
        "Monitor logs do not record each training episode's layout seed",
    ),
    Column(
        "submitter",
        "Submitter",
        lambda e: e["submitter"]["name"],
        lambda e: e["submitter"]["name"].lower(),
        "Who submitted the entry",
    ),
    Column("date", "Date", lambda e: e["date"], lambda e: e["date"], "Submission date"),
)
