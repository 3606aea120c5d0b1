"""The paper's figures, drawn from result documents (SPEC §7; needs the ``plot`` extra: matplotlib).

One PNG per figure:

* ``trajectories.png``: the runs' paths over the scenario map with the target, the obstacles and their
  collision (red), unsafe (blue) and detection (green) circles (paper Figures 4, 8, 14);
* ``distances.png``: the centre distance to each obstacle over time with the unsafe and collision radii
  (Figures 6, 10-12, 16-18);
* ``learning_curve.png``: mean reward per step over episodes with its 95% band (Figures 5, 9, 15);
* ``steps_to_convergence.png``: steps to convergence per method, median bar and one dot per run
  (Figures 7, 13, 19).

The first two need the trajectories of a fixed scenario, the last two the runs' Monitor logs; figures
without their data are skipped. A random scenario's trajectories are drawn by ``test_seed_figure``, which rolls
the agents out again on the first test seeds. The functions taking ``results`` compare methods: a mapping from a
method label to its result document. Only the object-oriented matplotlib API is used (no pyplot), so
drawing changes no global backend state.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

COLLISION_COLOR = "tab:red"
UNSAFE_COLOR = "tab:blue"
DETECTION_COLOR = "tab:green"
RUN_COLORS = (
    "tab:orange",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:olive",
    "tab:cyan",
    "black",
    "tab:gray",
)
"""Run colours, chosen apart from the red, blue and green of the zone circles."""
DPI = 120


def _run_color(i: int) -> str:
    return RUN_COLORS[i % len(RUN_COLORS)]


def _figure(**kwargs: Any) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise ImportError("the plots need matplotlib: pip install 'auvbench[plot]'") from None
    return Figure(layout="constrained", **kwargs)


def _save(figure: Any, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    temp = path.with_name(f".{path.name}.tmp.png")
    figure.savefig(temp, dpi=DPI)
    temp.replace(path)
    return path


def method_label(result: Mapping[str, Any]) -> str:
    """A method's label: its agents' algorithm names (an ONNX agent that names none: its format)."""
    algos = sorted({str(a["algo"] if a["algo"] is not None else a.get("format") or "agent") for a in result["agents"]})
    return "+".join(algos) or "agent"


def episode_outcome(success: bool, collision: bool, out_of_bounds: bool) -> str:
    """How an episode ended, as the trajectory legends name it."""
    if success:
        return "success"
    if collision:
        return "collision"
    return "out of bounds" if out_of_bounds else "time out"


def run_label(index: int, agent_path: str | Path) -> str:
    """``run i: <folder>`` for ``<folder>/agent.zip``, else ``run i: <file name without .zip>`` (i from 1)."""
    path = Path(agent_path)
    return f"run {index + 1}: {path.parent.name or path.name.removesuffix('.zip')}"


def _run_labels(result: Mapping[str, Any]) -> list[str]:
    return [run_label(i, agent["path"]) for i, agent in enumerate(result["agents"])]


def _circle(ax: Any, centre: Any, radius: float, **kwargs: Any) -> None:
    from matplotlib.patches import Circle

    ax.add_patch(Circle(tuple(centre), radius, **kwargs))


def plot_trajectories(result: Mapping[str, Any], path: str | Path) -> Path:
    """The runs' first-episode paths over the map of a fixed scenario (Figures 4, 8, 14)."""
    layout = result["scenario"]["layout"]
    figure = _figure(figsize=(9, 6.5))
    ax = figure.add_subplot()
    arena = layout["arena"]
    ax.set_xlim(arena["x_min"], arena["x_max"])
    ax.set_ylim(arena["y_min"], arena["y_max"])
    ax.set_aspect("equal")
    first = result["per_agent"][0]["episodes"][0]["trajectory"]
    for j, obstacle in enumerate(layout["obstacles"]):
        centre, radius = first["obstacle_positions"][0][j], obstacle["radius"]
        if obstacle.get("motion"):
            xs, ys = zip(*(row[j] for row in first["obstacle_positions"]), strict=True)
            ax.plot(xs, ys, color="0.5", linestyle=":", linewidth=1)
        _circle(ax, centre, radius, color=COLLISION_COLOR, alpha=0.8)
        _circle(ax, centre, radius + layout["collision_margin"], fill=False, color=COLLISION_COLOR)
        _circle(ax, centre, radius + layout["unsafe_margin"], fill=False, color=UNSAFE_COLOR)
        _circle(ax, centre, radius + layout["sensor_range"], fill=False, color=DETECTION_COLOR)
        ax.annotate(f"obstacle {j + 1}", centre, textcoords="offset points", xytext=(0, -22), ha="center", fontsize=8)
    _circle(ax, layout["target"], layout["target_radius"], color="black")
    ax.annotate("target", layout["target"], textcoords="offset points", xytext=(0, 8), ha="center", fontsize=8)
    ax.plot(*layout["start"][:2], marker="o", color="black", markersize=4)
    ax.annotate("start", layout["start"][:2], textcoords="offset points", xytext=(0, 8), ha="center", fontsize=8)
    for i, (label, agent) in enumerate(zip(_run_labels(result), result["per_agent"], strict=True)):
        episode = agent["episodes"][0]
        xs, ys = zip(*episode["trajectory"]["positions"], strict=True)
        outcome = episode_outcome(episode["success"], episode["collision"], episode["out_of_bounds"])
        ax.plot(xs, ys, linewidth=1.5, color=_run_color(i), label=f"{label} ({outcome})")
    handles, labels = ax.get_legend_handles_labels()
    from matplotlib.lines import Line2D

    for color, name in (
        (COLLISION_COLOR, "collision circle"),
        (UNSAFE_COLOR, "unsafe circle"),
        (DETECTION_COLOR, "detection circle"),
    ):
        handles.append(Line2D([], [], color=color))
        labels.append(name)
    ax.legend(handles, labels, loc="upper left", fontsize=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{result['scenario']['id']}: trajectories of {method_label(result)}")
    return _save(figure, Path(path))


def plot_distances(result: Mapping[str, Any], path: str | Path) -> Path:
    """Centre distance to each obstacle over time, with the zone radii (Figures 6, 10-12, 16-18)."""
    layout = result["scenario"]["layout"]
    obstacles = layout["obstacles"]
    figure = _figure(figsize=(8, 2.6 * max(1, len(obstacles))))
    axes = figure.subplots(max(1, len(obstacles)), 1, sharex=True, squeeze=False)[:, 0]
    labels = _run_labels(result)
    for j, (ax, obstacle) in enumerate(zip(axes, obstacles, strict=False)):
        for i, (label, agent) in enumerate(zip(labels, result["per_agent"], strict=True)):
            distances = [row[j] for row in agent["episodes"][0]["trajectory"]["obstacle_distances"]]
            times = [t * layout["dt"] for t in range(len(distances))]
            ax.plot(times, distances, color=_run_color(i), label=label)
        ax.axhline(
            obstacle["radius"] + layout["sensor_range"],
            color=DETECTION_COLOR,
            linestyle=":",
            label="detection radius",
        )
        ax.axhline(
            obstacle["radius"] + layout["unsafe_margin"],
            color=UNSAFE_COLOR,
            linestyle="--",
            label="unsafe radius",
        )
        ax.axhline(
            obstacle["radius"] + layout["collision_margin"],
            color=COLLISION_COLOR,
            linestyle="--",
            label="collision radius",
        )
        ax.set_ylabel(f"distance to\nobstacle {j + 1} (m)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"{result['scenario']['id']}: distance to the obstacles, {method_label(result)}")
    return _save(figure, Path(path))


def plot_learning_curves(results: Mapping[str, Mapping[str, Any]], path: str | Path) -> Path:
    """Mean reward per step over training episodes with its 95% band, per method (Figures 5, 9, 15)."""
    figure = _figure(figsize=(8, 4.5))
    ax = figure.add_subplot()
    for label, result in results.items():
        curve = result["metrics"]["learning_curve"]
        line = ax.plot(curve["episodes"], curve["mean"], linewidth=1.5, label=f"{label} ({len(result['logs'])} runs)")[
            0
        ]
        if curve["ci95_low"] is not None:
            ax.fill_between(
                curve["episodes"],
                curve["ci95_low"],
                curve["ci95_high"],
                color=line.get_color(),
                alpha=0.25,
                linewidth=0,
            )
    ax.set_xlabel("episode")
    ax.set_ylabel("reward per step")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    scenario = next(iter(results.values()))["scenario"]["id"]
    ax.set_title(f"{scenario}: learning curve (mean, 95% band)")
    return _save(figure, Path(path))


def plot_steps_to_convergence(results: Mapping[str, Mapping[str, Any]], path: str | Path) -> Path:
    """Median steps to convergence per method, with one dot per run; never-converged runs on top (Figures 7,
    13, 19)."""
    figure = _figure(figsize=(max(5.5, 1.6 * len(results) + 2), 4.5))
    ax = figure.add_subplot()
    every = [log["steps_to_convergence"] for r in results.values() for log in r["logs"]]
    top = max([s for s in every if s is not None] or [1]) * 1.15
    for i, result in enumerate(results.values()):
        steps = [log["steps_to_convergence"] for log in result["logs"]]
        median = result["metrics"]["median_steps_to_convergence"]
        if median is None:
            ax.annotate(
                "median: never",
                (i, 0),
                textcoords="offset points",
                xytext=(0, 6),
                ha="center",
                fontsize=8,
                color=COLLISION_COLOR,
            )
        else:
            ax.bar(i, median, width=0.6, color="tab:blue", alpha=0.6)
        converged = [s for s in steps if s is not None]
        ax.plot([i] * len(converged), converged, "o", color="black", markersize=5)
        never = len(steps) - len(converged)
        if never:
            ax.plot([i] * never, [top] * never, "x", color=COLLISION_COLOR, markersize=8)
            ax.annotate(
                f"{never} never",
                (i, top),
                textcoords="offset points",
                xytext=(0, 8),
                ha="center",
                fontsize=8,
                color=COLLISION_COLOR,
            )
    ax.set_xticks(range(len(results)), list(results))
    ax.set_ylim(0, top * 1.15)
    ax.set_ylabel("training steps to convergence")
    ax.grid(axis="y", alpha=0.3)
    scenario = next(iter(results.values()))["scenario"]["id"]
    ax.set_title(f"{scenario}\nsteps to convergence (bar: median, dots: runs)", fontsize=10)
    return _save(figure, Path(path))


def save_figures(result: Mapping[str, Any], out_dir: str | Path) -> list[Path]:
    """Every figure that ``result`` has the data for, as PNGs in ``out_dir``; returns their paths."""
    out = Path(out_dir)
    written = []
    if result["scenario"]["layout"] is not None:
        written.append(plot_trajectories(result, out / "trajectories.png"))
        if result["scenario"]["layout"]["obstacles"]:
            written.append(plot_distances(result, out / "distances.png"))
    if result["logs"]:
        methods = {method_label(result): result}
        written.append(plot_learning_curves(methods, out / "learning_curve.png"))
        written.append(plot_steps_to_convergence(methods, out / "steps_to_convergence.png"))
    return written
