"""``python -m baselines.main_report``: ``docs/main_track.md``, the reference results on the main track (v3).

    python -m baselines.main_report                # docs/main_track.md and docs/figures/reproduction/<Scenario>-v3/

Reads only the committed files of the main stage of the reference plan (:mod:`baselines.reference_plan`): per
run ``result.json`` (the evaluator's score of the final deterministic policy on all 1,000 held-out test seeds,
the canonical protocol), ``heldout.csv`` (the held-out learning curve, :mod:`baselines.heldout`) and
``training.json``. Every number and every verdict is computed here from those files, with rliable's
definitions (:mod:`auvbench.statistics`): per method the mean final success over runs with a stratified-bootstrap
95% CI, the probability of improvement of every pair with its CI, performance profiles, exact permutation tests
for the orderings the headline states, steps to threshold (first held-out evaluation at 0.5 and at 0.8
success) beside steps to convergence, and where the held-out episodes end (:mod:`baselines.episode_endings`).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auvbench.extras import NotACheckoutError, require_checkout
from auvbench.scenarios import get
from auvbench.statistics import mean_with_ci, performance_profile, permutation_test, probability_of_improvement
from baselines.episode_endings import COLLISION, course_order, ending_names, ending_shares, mean_shares, pass_rates
from baselines.heldout import THRESHOLDS, read_curve, steps_to_threshold
from baselines.reference import DISPLAY_NAMES
from baselines.reference_plan import (
    ABLATED_METHOD,
    DEFAULT_OUT,
    HELDOUT_EVERY,
    MAIN_SCENARIOS,
    MAIN_SEEDS,
    MAIN_TIMESTEPS,
    TWINS,
    PlannedRun,
    is_run_complete,
    plan,
)

REPORT = Path("docs/main_track.md")
FIGURES = Path("docs/figures/reproduction")
SIGNIFICANCE = 0.05
"""One-sided level at which an ordering is called significant (exact permutation test over runs)."""
BLIND_METHOD = f"{ABLATED_METHOD}-{next(iter(TWINS))}"
"""Folder name of the blind twin."""
ENDINGS_TEXT = (
    "Where the held-out episodes end (share of the 1,000, mean over runs): at the target, in a collision with the "
    "obstacle named (walls, the plug past a wall, the mover, in the order a route meets them), out of the arena, "
    "or at the step limit (`baselines/episode_endings.py`). An episode ends at its first collision, so a collision "
    "column counts the episodes that got no farther than that obstacle."
)
CURVE_TEXT = (
    "Held-out success along training (the current deterministic policy on the first 100 test seeds, mean over "
    "runs; the figure below has every evaluation, with its 95% band):"
)
PASS_RATE_TEXT = (
    "Of the episodes that reached each obstacle, the share that got past it (from the table above; episodes that "
    "left the arena or ran out of steps are not placed along the course and count as reaching every obstacle, so "
    "the rates past the first obstacle are upper bounds). An episode succeeds only if it gets past every "
    "obstacle, so success falls with the product of these rates: a method that gets past each wall far more "
    "often than its blind twin can still rarely get past all of them."
)


@dataclass(frozen=True)
class MainRun:
    """One complete main-track run, as read from its files."""

    scenario: str
    method: str
    seed: int
    final_success: float
    """success rate of the final deterministic policy on the held-out test seeds (the result's protocol)"""
    test_episodes: int
    curve: list[dict[str, float]]
    """``heldout.csv`` rows"""
    steps_to_convergence: float | None
    timesteps: int
    wall_time_s: float
    endings: dict[str, float]
    """share of the held-out episodes by how they ended (:func:`baselines.episode_endings.ending_shares`)"""


def label(method: str) -> str:
    """Display name: ``ET-SAC-ERE``, and ``ET-SAC-ERE (blind)`` for the twin."""
    if method == BLIND_METHOD:
        return f"{DISPLAY_NAMES[ABLATED_METHOD]} (blind)"
    return DISPLAY_NAMES.get(method, method)


def main_stage() -> list[PlannedRun]:
    return [r for r in plan() if r.stage == "main"]


def methods() -> list[str]:
    """The main stage's method folders, in plan order."""
    return list(dict.fromkeys(r.method for r in main_stage()))


def load_runs(root: Path, out: Path = DEFAULT_OUT) -> list[MainRun]:
    """Every complete main-track run under ``root / out``."""
    runs = []
    layouts: dict[str, dict] = {scenario: {} for scenario in MAIN_SCENARIOS}  # seed -> (layout, roles), drawn once
    for planned in main_stage():
        folder = root / planned.run_dir(out)
        if not is_run_complete(folder):
            continue
        result = json.loads((folder / "result.json").read_text(encoding="utf-8"))
        training = json.loads((folder / "training.json").read_text(encoding="utf-8"))
        agent = result["per_agent"][0]
        runs.append(
            MainRun(
                scenario=planned.scenario,
                method=planned.method,
                seed=planned.seed,
                final_success=float(agent["final_success"]),
                test_episodes=len(result["evaluation"]["seeds"]),
                curve=read_curve(folder / "heldout.csv"),
                steps_to_convergence=result["metrics"].get("median_steps_to_convergence"),
                timesteps=int(training["timesteps"]),
                wall_time_s=float(training["wall_time_s"]),
                endings=ending_shares(result, layouts[planned.scenario]),
            )
        )
    return runs


def scores(runs: Sequence[MainRun], method: str, scenario: str) -> np.ndarray:
    """Final held-out success of each complete run of ``method`` on ``scenario``, seed order."""
    return np.array([r.final_success for r in runs if r.method == method and r.scenario == scenario])


def score_matrix(runs: Sequence[MainRun], method: str) -> np.ndarray | None:
    """(runs, scenarios) matrix of a method over the main scenarios, on the seeds complete on every one of them;
    None when no seed is."""
    complete = [
        seed
        for seed in MAIN_SEEDS
        if all(any(r.method == method and r.scenario == s and r.seed == seed for r in runs) for s in MAIN_SCENARIOS)
    ]
    if not complete:
        return None
    by_key = {(r.scenario, r.seed): r.final_success for r in runs if r.method == method}
    return np.array([[by_key[(s, seed)] for s in MAIN_SCENARIOS] for seed in complete])


def _interval(values: np.ndarray) -> str:
    if values.size == 0:
        return "—"
    interval = mean_with_ci(values)
    return f"{interval.value:.2f} [{interval.low:.2f}, {interval.high:.2f}]"


def _median_steps(values: Sequence[int | None]) -> str:
    """Median over runs, a run that never got there ranking last; with how many got there."""
    reached = sum(v is not None for v in values)
    if not values:
        return "—"
    median = float(np.median([np.inf if v is None else v for v in values]))
    shown = "never" if np.isinf(median) else f"{median / 1000:.0f}k"
    return f"{shown} ({reached} of {len(values)})"


def method_table(runs: Sequence[MainRun], scenario: str) -> list[str]:
    """Per method: runs, mean final success with CI, per-run scores, steps to the thresholds and to convergence."""
    head = "| method | runs | held-out success, mean [95% CI] | per run | "
    head += " | ".join(f"steps to {t:.1f} (median)" for t in THRESHOLDS) + " | steps to convergence (median) |"
    rows = [head, "|---|---|---|---|" + "---|" * len(THRESHOLDS) + "---|"]
    for method in methods():
        mine = [r for r in runs if r.method == method and r.scenario == scenario]
        if not mine:
            rows.append(f"| {label(method)} | 0 | — | — |" + " — |" * len(THRESHOLDS) + " — |")
            continue
        values = np.array([r.final_success for r in mine])
        per_run = ", ".join(f"{v:.2f}" for v in values)
        thresholds = " | ".join(_median_steps([steps_to_threshold(r.curve, t) for r in mine]) for t in THRESHOLDS)
        convergence = _median_steps(
            [None if r.steps_to_convergence is None else int(r.steps_to_convergence) for r in mine]
        )
        rows.append(
            f"| {label(method)} | {len(mine)} | {_interval(values)} | {per_run} | {thresholds} | {convergence} |"
        )
    return rows


def endings_table(runs: Sequence[MainRun], scenario: str) -> list[str]:
    """Per method: the mean share over runs of the held-out episodes by how they ended, the collisions by the
    obstacle hit, in the order a route meets them."""
    names = ending_names(get(scenario).random)
    rows = ["| method | runs | " + " | ".join(n.removeprefix(COLLISION) for n in names) + " |"]
    rows.append("|---|---|" + "---|" * len(names))
    for method in methods():
        mine = [r.endings for r in runs if r.method == method and r.scenario == scenario]
        if mine:
            shares = mean_shares(mine)
            rows.append(f"| {label(method)} | {len(mine)} | " + " | ".join(f"{shares[n]:.2f}" for n in names) + " |")
    return rows


def pass_rate_table(runs: Sequence[MainRun], scenario: str) -> list[str]:
    """Per method: of the held-out episodes that reached each obstacle of the course, the share that got past it
    (:func:`baselines.episode_endings.pass_rates` of the mean ending shares over runs)."""
    config = get(scenario).random
    names = course_order(config)
    rows = ["| method | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for method in methods():
        mine = [r.endings for r in runs if r.method == method and r.scenario == scenario]
        if mine:
            rates = pass_rates(mean_shares(mine), config)
            rows.append(f"| {label(method)} | " + " | ".join(f"{rates[n]:.2f}" for n in names) + " |")
    return rows


def improvement_matrix(runs: Sequence[MainRun], scenario: str | None = None) -> list[str]:
    """P(row > column) with its CI for every pair of methods with runs (on one scenario, or over both)."""
    present = []
    for method in methods():
        values = score_matrix(runs, method) if scenario is None else scores(runs, method, scenario)
        if values is not None and len(values):
            present.append((method, values))
    if len(present) < 2:
        return ["Fewer than two methods have complete runs yet."]
    rows = ["| P(row > column) | " + " | ".join(label(m) for m, _ in present) + " |"]
    rows.append("|---|" + "---|" * len(present))
    for method, values in present:
        cells = []
        for other, other_values in present:
            if other == method:
                cells.append("—")
                continue
            p = probability_of_improvement(values, other_values)
            cells.append(f"{p.value:.2f} [{p.low:.2f}, {p.high:.2f}]")
        rows.append(f"| {label(method)} | " + " | ".join(cells) + " |")
    return rows


def ordering(runs: Sequence[MainRun], better: str, worse: str, scenario: str) -> str:
    """One sentence: mean difference, P(better > worse) with CI, the exact permutation p, and the verdict."""
    a, b = scores(runs, better, scenario), scores(runs, worse, scenario)
    if a.size == 0 or b.size == 0:
        return f"{label(better)} against {label(worse)}: not enough complete runs yet."
    p_value = permutation_test(a, b)
    improvement = probability_of_improvement(a, b)
    verdict = "significant" if p_value < SIGNIFICANCE else "not significant"
    return (
        f"{label(better)} {a.mean():.2f} against {label(worse)} {b.mean():.2f} ({a.size} and {b.size} runs): "
        f"P(improvement) {improvement.value:.2f} [{improvement.low:.2f}, {improvement.high:.2f}], exact "
        f"permutation p = {p_value:.4f} one-sided: {verdict} at {SIGNIFICANCE}."
    )


def best_method(runs: Sequence[MainRun], scenario: str) -> str | None:
    """The sighted method with the highest mean final success on ``scenario`` (None without runs)."""
    means = {
        m: scores(runs, m, scenario).mean() for m in methods() if m != BLIND_METHOD and scores(runs, m, scenario).size
    }
    return max(means, key=lambda m: means[m]) if means else None


def headline(runs: Sequence[MainRun]) -> list[str]:
    """The two questions: does sensing matter, and which method is best, each scenario, with numbers."""
    lines = []
    for scenario in MAIN_SCENARIOS:
        name = scenario.split("/")[-1]
        lines.append(f"- **{name}, does sensing matter?** " + ordering(runs, ABLATED_METHOD, BLIND_METHOD, scenario))
        best = best_method(runs, scenario)
        if best is None:
            lines.append(f"- **{name}, which method is best?** No complete run yet.")
            continue
        others = [m for m in methods() if m not in (best, BLIND_METHOD) and scores(runs, m, scenario).size]
        comparisons = " ".join(ordering(runs, best, other, scenario) for other in others)
        values = scores(runs, best, scenario)
        top = f"{label(best)} ({values.mean():.2f} over {values.size} run{'s' if values.size > 1 else ''})"
        lines.append(f"- **{name}, which method is best?** Highest mean: {top}. {comparisons}".rstrip())
    return lines


CURVE_COLUMNS = (30_000, 60_000, 90_000, 120_000, 150_000)
"""The env steps at which the report's table gives the held-out curve (its figure has every evaluation)."""


def curve_table(runs: Sequence[MainRun], scenario: str) -> list[str]:
    """Per method: mean held-out success (first 100 test seeds) over runs at the :data:`CURVE_COLUMNS` steps,
    read from each run's evaluation at that step (``heldout.csv``)."""
    rows = ["| method | runs | " + " | ".join(f"{t // 1000}k" for t in CURVE_COLUMNS) + " |"]
    rows.append("|---|---|" + "---|" * len(CURVE_COLUMNS))
    for method in methods():
        curves = [r.curve for r in runs if r.method == method and r.scenario == scenario and r.curve]
        if not curves:
            continue
        cells = []
        for steps in CURVE_COLUMNS:
            values = [row["success"] for c in curves for row in c if int(row["timesteps"]) == steps]
            cells.append(f"{np.mean(values):.2f}" if len(values) == len(curves) else "—")
        rows.append(f"| {label(method)} | {len(curves)} | " + " | ".join(cells) + " |")
    return rows


def plot_curves(runs: Sequence[MainRun], scenario: str, path: Path) -> Path | None:
    """Held-out success against env steps: per method the mean over runs and a 95% stratified-bootstrap band."""
    from auvbench.evaluate.plots import _figure, _save

    figure = _figure(figsize=(7, 4))
    axes = figure.add_subplot()
    drawn = False
    for method in methods():
        curves = [r.curve for r in runs if r.method == method and r.scenario == scenario and r.curve]
        if not curves:
            continue
        length = min(len(c) for c in curves)
        steps = np.array([row["timesteps"] for row in curves[0][:length]])
        values = np.array([[row["success"] for row in c[:length]] for c in curves])
        intervals = [mean_with_ci(values[:, k], reps=2000) for k in range(length)]
        axes.plot(steps, [i.value for i in intervals], label=f"{label(method)} ({len(curves)} runs)")
        axes.fill_between(steps, [i.low for i in intervals], [i.high for i in intervals], alpha=0.2)
        drawn = True
    if not drawn:
        return None
    axes.set(xlabel="env steps", ylabel="held-out success (100 test seeds)", ylim=(-0.02, 1.02))
    axes.set_title(f"{scenario.split('/')[-1]}: held-out success during training")
    axes.legend(fontsize=8)
    return _save(figure, path)


def plot_profiles(runs: Sequence[MainRun], scenario: str, path: Path) -> Path | None:
    """Performance profiles: the share of runs whose final held-out success exceeds tau, with 95% bands."""
    from auvbench.evaluate.plots import _figure, _save

    figure = _figure(figsize=(7, 4))
    axes = figure.add_subplot()
    drawn = False
    for method in methods():
        values = scores(runs, method, scenario)
        if values.size == 0:
            continue
        profile = performance_profile(values, reps=2000)
        axes.step(profile.taus, profile.share, where="post", label=f"{label(method)} ({values.size} runs)")
        axes.fill_between(profile.taus, profile.low, profile.high, step="post", alpha=0.15)
        drawn = True
    if not drawn:
        return None
    axes.set(xlabel="tau (final held-out success)", ylabel="share of runs above tau", ylim=(-0.02, 1.02))
    axes.set_title(f"{scenario.split('/')[-1]}: performance profiles")
    axes.legend(fontsize=8)
    return _save(figure, path)


def compute_hours(runs: Sequence[MainRun]) -> float:
    return sum(r.wall_time_s for r in runs) / 3600


def render(runs: Sequence[MainRun], figures: Mapping[str, list[Path]], report_dir: Path) -> str:
    """The Markdown of docs/main_track.md."""
    total = len(main_stage())
    names = " and ".join(s.split("/")[-1] for s in MAIN_SCENARIOS)
    out = [
        "# Reference results on the main track (v3 random scenarios)",
        "",
        "<!-- generated by `python -m baselines.main_report` from leaderboard/reference/runs/; do not edit -->",
        "",
        f'ET-PPO, ET-SAC, ET-SAC-PER and ET-SAC-ERE, and the blind twin of ET-SAC-ERE (`observation="blind"`: '
        f"the same observation with every obstacle field zeroed), on {names}: "
        f"{len(MAIN_SEEDS)} training seeds each, {MAIN_TIMESTEPS:,} env steps per run for every method, training "
        "layouts from seeds 0-9,999. A run's score is the success rate of its final deterministic policy on all "
        "1,000 held-out test seeds (10000-10999, the leaderboard's protocol); during training the policy is "
        f"scored on the first 100 of them every {HELDOUT_EVERY:,} env steps. Uncertainty is over training runs "
        "(rliable's definitions, `auvbench.statistics`): stratified-bootstrap 95% CIs, probability of "
        f"improvement, exact one-sided permutation tests at {SIGNIFICANCE}.",
        "",
        "Reproduce: `python -m baselines.reference_plan run` (resumable; the main stage after the paper's), then "
        "`python -m baselines.main_report`.",
        "",
        "The first six main-stage runs were trained on v2 before v3 replaced it as the main track (v2 proved barely "
        "learnable: docs/scenarios.md, \"Why v3\"); they stay committed under "
        "`leaderboard/reference/runs/RandomStatic-v2/` and `RandomDynamic-v2/`, outside this report.",
        "",
        "## Status",
        "",
        status_line(len(runs), total, compute_hours(runs)),
        "",
        "## Headline",
        "",
        *headline(runs),
    ]
    for scenario in MAIN_SCENARIOS:
        name = scenario.split("/")[-1]
        out += ["", f"## {name}", "", *method_table(runs, scenario), "", "Probability of improvement:", ""]
        out += improvement_matrix(runs, scenario)
        out += ["", CURVE_TEXT, "", *curve_table(runs, scenario)]
        out += ["", ENDINGS_TEXT, "", *endings_table(runs, scenario), "", PASS_RATE_TEXT, ""]
        out += pass_rate_table(runs, scenario)
        links = [f"![{p.stem}]({p.relative_to(report_dir).as_posix()})" for p in figures.get(scenario, [])]
        out += ["", *links]
    out += ["", "## Both scenarios together", "", *improvement_matrix(runs), ""]
    return "\n".join(out).replace("\n\n\n", "\n\n")


def status_line(complete: int, planned: int, cpu_hours: float) -> str:
    """The report's status: how many of the planned main-track runs are complete, and their training's CPU hours."""
    if complete == planned:
        return f"All {planned} planned main-track runs are complete ({cpu_hours:.1f} CPU hours of training)."
    hours = f"{cpu_hours:.1f} CPU hours of training so far"
    return f"{complete} of {planned} planned main-track runs are complete ({hours})."


def write_report(root: Path, out: Path = DEFAULT_OUT) -> Path:
    """Regenerate docs/main_track.md and its figures from the files under ``root``."""
    from auvbench.files import write_atomic

    runs = load_runs(root, out)
    figures: dict[str, list[Path]] = {}
    for scenario in MAIN_SCENARIOS:
        folder = root / FIGURES / scenario.split("/")[-1]
        made = [
            plot_curves(runs, scenario, folder / "test_success_curves.png"),
            plot_profiles(runs, scenario, folder / "performance_profiles.png"),
        ]
        figures[scenario] = [p for p in made if p is not None]
    path = root / REPORT
    write_atomic(path, render(runs, figures, path.parent) + "\n")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.main_report", description=__doc__.split("\n")[0])
    parser.add_argument("--root", type=Path, default=Path("."), help="the repository root (default .)")
    args = parser.parse_args(argv)
    try:
        require_checkout(args.root, "python -m baselines.main_report")
    except NotACheckoutError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    print(write_report(args.root))
    return 0


if __name__ == "__main__":
    sys.exit(main())
