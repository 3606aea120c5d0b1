"""``python -m baselines.report``: ``docs/reproduction.md`` generated from the committed reference results.

    python -m baselines.reference results    # first: the evaluator results of the complete runs
    python -m baselines.report               # then: docs/reproduction.md and docs/figures/reproduction/

Reads only files: ``leaderboard/reference/results/<Scenario>/<method>.json`` (written by
``baselines.reference``) and each complete run's ``training.json``. For every scenario it writes our
table beside the paper's (Tables 1-3), the figures of ``auvbench.evaluate.plots`` (trajectories,
distances, learning curves with 95% bands, steps to convergence), the IQM of final success and of
return with their stratified-bootstrap 95% CIs, the ET-SAC-ERE ablation (plain reward, oracle
observation), the CPU time spent and the runs still missing. The statement of what reproduces is
computed from the numbers by :func:`findings`; nothing in the report is typed by hand.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvbench.extras import NotACheckoutError, require_checkout
from auvbench.leaderboard.build import mean_final_success
from baselines.reference import DISPLAY_NAMES, RESULTS
from baselines.reference_plan import (
    ABLATED_METHOD,
    ABLATIONS,
    DEFAULT_OUT,
    EPISODES,
    METHODS,
    PAPER_SCENARIOS,
    RANDOM_SCENARIOS,
    is_run_complete,
    plan,
)

REPORT = Path("docs/reproduction.md")
FIGURES = Path("docs/figures/reproduction")
RESUME_COMMAND = "setsid nohup bash leaderboard/reference/run_reference.sh > leaderboard/reference/sweep.log 2>&1 &"
ABLATION_LABELS = {"plain": "plain reward", "oracle": "oracle observation"}


@dataclass(frozen=True)
class PaperTable:
    """What the paper reports for one scenario: successes of 3 runs and mean minimum distances."""

    table: str
    successes: Mapping[str, int]
    """method -> successful runs of 3"""
    mean_min_distance: Mapping[str, tuple[float, ...]]
    """method -> mean over the 3 runs of the minimum distance to each obstacle (m), obstacle 1 first"""


PAPER_RUNS = 3
PAPER: dict[str, PaperTable] = {
    "auvbench/SingleObstacle-v0": PaperTable(
        "Table 1",
        {"et-ppo": 1, "et-sac": 2, "et-sac-per": 2, "et-sac-ere": 3},
        {"et-ppo": (2.1888,), "et-sac": (4.2695,), "et-sac-per": (4.3755,), "et-sac-ere": (5.2183,)},
    ),
    "auvbench/MultiObstacle-v0": PaperTable(
        "Table 2",
        {"et-ppo": 1, "et-sac": 0, "et-sac-per": 0, "et-sac-ere": 3},
        {
            "et-ppo": (4.1864, 10.0536, 6.6959),
            "et-sac": (5.1062, 6.6736, 25.0357),
            "et-sac-per": (5.4066, 6.3497, 13.0302),
            "et-sac-ere": (5.0187, 4.1996, 5.9966),
        },
    ),
    "auvbench/DynamicObstacle-v0": PaperTable(
        "Table 3",
        {"et-ppo": 0, "et-sac": 0, "et-sac-per": 0, "et-sac-ere": 3},
        {
            "et-ppo": (6.8074, 9.1914, 14.9097),
            "et-sac": (4.7588, 7.6167, 11.2197),
            "et-sac-per": (5.4661, 6.4675, 19.9554),
            "et-sac-ere": (5.0234, 3.9317, 5.2736),
        },
    ),
}
"""The paper's Tables 1-3 (Liu, Ma & Juan 2024, ../shared/paper/): "the mean of the minimum" distance to each
obstacle and "the number of successful experiments" of 3, per method. The paper gives no coordinates for the
obstacles of Tables 2 and 3; SPEC §5 numbers ours the same way (obstacles 1 and 3 move in Table 3, as in the
paper's text), so obstacle k is compared with obstacle k."""


def label(method: str) -> str:
    """Display name of a method folder: ``ET-SAC-ERE`` or ``ET-SAC-ERE (plain reward)``."""
    if method in DISPLAY_NAMES:
        return DISPLAY_NAMES[method]
    tag = method.removeprefix(ABLATED_METHOD + "-")
    return f"{DISPLAY_NAMES[ABLATED_METHOD]} ({ABLATION_LABELS.get(tag, tag)})"


def method_folders() -> list[str]:
    """The four methods, then the ablations."""
    return [*METHODS, *(f"{ABLATED_METHOD}-{tag}" for tag in ABLATIONS)]


def load_results(root: Path) -> dict[str, dict[str, dict[str, Any]]]:
    """scenario id -> method folder -> the evaluator result, for every result file present."""
    results: dict[str, dict[str, dict[str, Any]]] = {}
    for scenario in (*PAPER_SCENARIOS, *RANDOM_SCENARIOS):
        for method in method_folders():
            path = root / RESULTS / scenario.split("/")[-1] / f"{method}.json"
            if path.is_file():
                results.setdefault(scenario, {})[method] = json.loads(path.read_text(encoding="utf-8"))
    return results


def training_records(root: Path, out: Path = DEFAULT_OUT) -> list[dict[str, Any]]:
    """``training.json`` of every complete planned run, with its algo, method, scenario and seed."""
    records = []
    for run in plan():
        folder = root / run.run_dir(out)
        if is_run_complete(folder):
            record = json.loads((folder / "training.json").read_text(encoding="utf-8"))
            records.append({"algo": run.algo, "method": run.method, "scenario": run.scenario, "seed": run.seed,
                            **record})  # fmt: skip
    return records


def missing_runs(root: Path, out: Path = DEFAULT_OUT) -> list[str]:
    """Run folders of the plan without ``result.json``, in plan (priority) order."""
    return [run.run_dir(out).as_posix() for run in plan() if not is_run_complete(root / run.run_dir(out))]


def group_missing(missing: Sequence[str]) -> list[str]:
    """``<Scenario>/<method>: seeds a b`` lines, one per method folder, in first-missing order."""
    groups: dict[str, list[str]] = {}
    for folder in missing:
        path = Path(folder)
        groups.setdefault(f"{path.parent.parent.name}/{path.parent.name}", []).append(path.name.removeprefix("seed"))
    return [f"{key}: seed{'s' if len(seeds) > 1 else ''} {' '.join(seeds)}" for key, seeds in groups.items()]


def _fmt(value: float | None, digits: int = 2) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _interval(block: Mapping[str, Any], digits: int = 2) -> str:
    low, high = block["ci95"]
    return f"{block['value']:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _distances(values: Sequence[float] | None, digits: int = 2) -> str:
    return "–" if values is None else " / ".join(f"{v:.{digits}f}" for v in values)


def _steps(value: float | None) -> str:
    return "never (median run)" if value is None else f"{value:,.0f}"


def _seeds(result: Mapping[str, Any]) -> str:
    """Number of runs, with their training episodes when they are not the protocol's."""
    episodes = sorted({log["episodes"] for log in result["logs"]})
    note = "" if episodes == [EPISODES] else f" ({'/'.join(map(str, episodes))} episodes)"
    return f"{result['metrics']['n_runs']}{note}"


def trigger_rate(result: Mapping[str, Any]) -> float:
    """Mean over runs of the fraction of evaluation steps with an obstacle detected (E_d = 1)."""
    rates = [agent["mean_trigger_rate"] for agent in result["per_agent"]]
    return sum(rates) / len(rates)


def blind_successes(result: Mapping[str, Any]) -> tuple[int, int]:
    """(successful runs whose evaluation never detected an obstacle, successful runs)."""
    successful = [agent for agent in result["per_agent"] if agent["final_success"] == 1.0]
    return sum(agent["mean_trigger_rate"] == 0.0 for agent in successful), len(successful)


def compare_successes(ours: int, runs: int, paper: int, paper_runs: int = PAPER_RUNS) -> str:
    """One verdict on a success count: ``matches``, ``differs``, or, with fewer runs than the paper,
    ``consistent so far`` / ``already more`` / ``already fewer``."""
    if runs == paper_runs:
        return "matches" if ours == paper else ("more than the paper" if ours > paper else "fewer than the paper")
    if ours > paper:
        return "already more than the paper"
    if runs - ours > paper_runs - paper:
        return "already fewer than the paper"
    return f"consistent so far ({runs} of {paper_runs} runs)"


def findings(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[str]:
    """Plain statements of what reproduces and what does not, computed from the numbers."""
    lines = []
    for scenario, paper in PAPER.items():
        found = {m: r for m, r in results.get(scenario, {}).items() if m in METHODS}
        name = scenario.split("/")[-1]
        if not found:
            lines.append(f"{name} ({paper.table}): no complete run yet, nothing to compare.")
            continue
        parts = []
        for method, result in found.items():
            ours, runs = result["metrics"]["success_count"], result["metrics"]["n_runs"]
            verdict = compare_successes(ours, runs, paper.successes[method])
            parts.append(f"{label(method)} {ours}/{runs} vs {paper.successes[method]}/3: {verdict}")
        lines.append(f"{name} ({paper.table}) success counts: " + "; ".join(parts) + ".")
        blind = [blind_successes(r) for r in found.values()]
        never, total = sum(b[0] for b in blind), sum(b[1] for b in blind)
        if never:
            lines.append(
                f"{name}: {never} of the {total} successful runs never detect an obstacle in evaluation (trigger "
                "rate 0): they pass outside every detection circle, consistent with a detour learned for this "
                "fixed layout rather than a reaction to the event-triggered observation."
            )
        rates = {m: r["metrics"]["success_count"] / r["metrics"]["n_runs"] for m, r in found.items()}
        if ABLATED_METHOD in rates and len(rates) > 1:
            best = max(rates.values())
            others = max(v for m, v in rates.items() if m != ABLATED_METHOD)
            if rates[ABLATED_METHOD] > others:
                claim = "reproduces: ET-SAC-ERE has the highest success rate"
            elif rates[ABLATED_METHOD] == best:
                claim = "partly reproduces: ET-SAC-ERE ties for the highest success rate"
            else:
                claim = "does not reproduce: another method has a higher success rate than ET-SAC-ERE"
            partial = any(r["metrics"]["n_runs"] < PAPER_RUNS for r in found.values())
            lines.append(
                f"{name}: the paper's claim that ET-SAC-ERE is the best method {claim}"
                + (" (so far, with fewer runs than the paper's 3)." if partial else ".")
            )
        lines += distance_findings(name, paper, found)
        if scenario == "auvbench/SingleObstacle-v0":
            lines += convergence_findings(name, found)
    return lines


def convergence_findings(name: str, found: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The paper's Figure 7 claim on SingleObstacle: ET-SAC-ERE converges about 10,000 steps before ET-SAC."""
    if "et-sac" not in found or "et-sac-ere" not in found:
        return []
    ere = found["et-sac-ere"]["metrics"]["median_steps_to_convergence"]
    sac = found["et-sac"]["metrics"]["median_steps_to_convergence"]
    if ere is None or sac is None:
        verdict = "cannot be checked: a median run never converged"
    elif ere < sac:
        verdict = f"reproduces: ET-SAC-ERE's median is {sac - ere:,.0f} steps earlier"
    else:
        verdict = f"does not reproduce: ET-SAC-ERE's median is {ere - sac:,.0f} steps later"
    return [
        f"{name}: the paper's Figure 7 has ET-SAC-ERE converge about 10,000 steps before ET-SAC; median steps to "
        f"convergence, ours: ET-SAC-ERE {_steps(ere)}, ET-SAC {_steps(sac)}; the claim {verdict}."
    ]


def distance_findings(name: str, paper: PaperTable, found: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Our mean minimum distances beside the paper's, per obstacle, and the methods' order by the closest one."""
    ours = {m: r["metrics"]["mean_min_distance"] for m, r in found.items() if r["metrics"]["mean_min_distance"]}
    compared = [m for m in METHODS if m in ours and len(ours[m]) == len(paper.mean_min_distance[m])]
    if not compared:
        return []
    lines = []
    if len(compared) > 1:
        paper_order = sorted(compared, key=lambda m: min(paper.mean_min_distance[m]))
        our_order = sorted(compared, key=lambda m: min(ours[m]))
        same = "the same as" if paper_order == our_order else "not the same as"
        lines.append(
            f"{name}: ordering by the closest obstacle's mean minimum distance, ours "
            + " < ".join(label(m) for m in our_order)
            + f", is {same} the paper's ("
            + " < ".join(label(m) for m in paper_order)
            + ")."
        )
    parts = []
    for m in compared:
        larger, n = sum(o > p for o, p in zip(ours[m], paper.mean_min_distance[m])), len(ours[m])
        verdict = "larger" if larger == n else "smaller" if larger == 0 else f"larger for {larger} of {n} obstacles"
        parts.append(f"{label(m)} {_distances(ours[m])} vs {_distances(paper.mean_min_distance[m])} m ({verdict})")
    per = " per obstacle" if len(paper.mean_min_distance[compared[0]]) > 1 else ""
    lines.append(f"{name}: mean minimum distance{per}, ours vs the paper's: " + "; ".join(parts) + ".")
    return lines


def controller_success_rate(scenario: str, seeds: Sequence[int]) -> float:
    """Success rate of the privileged scripted ``AvoidanceController`` (it reads the true world) on ``seeds``."""
    import gymnasium as gym

    from auvbench.controllers import AvoidanceController
    from auvbench.evaluate.rollout import run_episode

    successes = 0
    with gym.make(scenario) as env:
        for seed in seeds:
            controller = AvoidanceController()
            successes += run_episode(env, lambda _obs, c=controller: c(env.unwrapped), seed).success
    return successes / len(seeds)


def random_findings(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[str]:
    """The random scenarios: each method's test-seed success rate beside the scripted controller's."""
    lines = []
    for scenario in RANDOM_SCENARIOS:
        found = {m: r for m, r in results.get(scenario, {}).items() if m in METHODS}
        if not found:
            continue
        first = next(iter(found.values()))
        seeds = first["evaluation"]["seeds"]
        rates = {m: mean_final_success(r["per_agent"]) for m, r in found.items()}
        best = max(rates, key=rates.get)
        lines.append(
            f"{scenario.split('/')[-1]} (not in the paper): mean success rate over runs on the {len(seeds)} held-out "
            "test seeds, "
            + "; ".join(f"{label(m)} {rate:.2f} ({found[m]['metrics']['n_runs']} runs)" for m, rate in rates.items())
            + f". Best: {label(best)}. The privileged scripted controller (auvbench.controllers.AvoidanceController, "
            f"which reads the true world) reaches {controller_success_rate(scenario, seeds):.2f} on the same seeds."
        )
    return lines


def ablation_findings(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[str]:
    """How the ablations compare with ET-SAC-ERE on the same scenario, in success rate."""
    lines = []
    for scenario in PAPER_SCENARIOS:
        found = results.get(scenario, {})
        if ABLATED_METHOD not in found:
            continue
        base = found[ABLATED_METHOD]["metrics"]
        for tag in ABLATIONS:
            method = f"{ABLATED_METHOD}-{tag}"
            if method not in found:
                continue
            other = found[method]["metrics"]
            a, b = base["success_count"] / base["n_runs"], other["success_count"] / other["n_runs"]
            verb = "higher than" if b > a else ("lower than" if b < a else "equal to")
            lines.append(
                f"{scenario.split('/')[-1]}: {label(method)} succeeds in {other['success_count']}/{other['n_runs']} "
                f"runs, a success rate {verb} ET-SAC-ERE's {base['success_count']}/{base['n_runs']}."
            )
    return lines


@dataclass(frozen=True)
class Figures:
    """The figures of one scenario, paths relative to the repository root."""

    methods: list[Path]
    """comparison of the four methods, then each method's trajectories and distances"""
    ablation: list[Path]
    """ET-SAC-ERE beside its ablations, then each ablation's trajectories and distances"""


def make_figures(root: Path, results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> dict[str, Figures]:
    """The report's figures per scenario.

    The comparisons across methods (learning curves with 95% bands, steps to convergence, the ablation's
    learning curves) are drawn here with ``auvbench.evaluate.plots`` into ``docs/figures/reproduction/``;
    each method's trajectories and distances are the evaluator's own figures of its result
    (``leaderboard/reference/figures/``, written by ``baselines.reference``), linked rather than copied.
    """
    from auvbench.evaluate.plots import plot_learning_curves, plot_steps_to_convergence
    from baselines.reference import FIGURES as ENTRY_FIGURES

    def entry_figures(name: str, methods: Sequence[str]) -> list[Path]:
        kinds = ("trajectories", "distances", "test_seed_trajectories")
        paths = [root / ENTRY_FIGURES / name / m / f"{kind}.png" for m in methods for kind in kinds]
        return [p for p in paths if p.is_file()]

    figures: dict[str, Figures] = {}
    for scenario, by_method in results.items():
        name = scenario.split("/")[-1]
        folder = root / FIGURES / name
        for old in folder.glob("*.png"):
            old.unlink()
        methods = [m for m in METHODS if m in by_method]
        ablations = [m for m in method_folders() if m in by_method and m not in METHODS]
        compared: list[Path] = []
        if methods:
            labelled = {label(m): by_method[m] for m in methods}
            compared.append(plot_learning_curves(labelled, folder / "learning_curves.png"))
            compared.append(plot_steps_to_convergence(labelled, folder / "steps_to_convergence.png"))
        ablated: list[Path] = []
        if ablations and ABLATED_METHOD in by_method:
            labelled = {label(m): by_method[m] for m in (ABLATED_METHOD, *ablations)}
            ablated.append(plot_learning_curves(labelled, folder / "ablation_learning_curves.png"))
        figures[scenario] = Figures(
            methods=[p.relative_to(root) for p in compared + entry_figures(name, methods)],
            ablation=[p.relative_to(root) for p in ablated + entry_figures(name, ablations)],
        )
    return figures


def _figure_links(paths: Sequence[Path]) -> list[str]:
    """Markdown images linked relative to docs/; the evaluator's per-method figures are captioned with the method."""
    links = []
    for path in paths:
        per_method = path.parts[:3] == ("leaderboard", "reference", "figures")
        caption = f"{path.stem}, {label(path.parent.name)}" if per_method else path.stem.replace("_", " ")
        links.append(f"![{caption}]({Path(os.path.relpath(path, REPORT.parent)).as_posix()})")
    return links


def scenario_table(scenario: str, by_method: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Our numbers for the four methods beside the paper's (successes; distances where transcribed)."""
    paper = PAPER.get(scenario)
    head = "| method | runs | successes (ours) |"
    rule = "|---|---|---|"
    if paper is not None:
        head += f" successes (paper {paper.table}) | verdict |"
        rule += "---|---|"
    head += " mean min distance per obstacle, m (ours) |"
    rule += "---|"
    if paper is not None:
        head += f" mean min distance per obstacle, m (paper {paper.table}) |"
        rule += "---|"
    head += (
        " mean min clearance, m | trigger rate | IQM final success [95% CI] | IQM return [95% CI] |"
        " median steps to convergence |"
    )
    rule += "---|---|---|---|---|"
    rows = [head, rule]
    for method in METHODS:
        result = by_method.get(method)
        if result is None:
            continue
        m = result["metrics"]
        row = f"| {label(method)} | {_seeds(result)} | {m['success_count']} |"
        if paper is not None:
            verdict = compare_successes(m["success_count"], m["n_runs"], paper.successes[method])
            row += f" {paper.successes[method]} of {PAPER_RUNS} | {verdict} |"
        row += f" {_distances(m['mean_min_distance'])} |"
        if paper is not None:
            row += f" {_distances(paper.mean_min_distance[method], 4)} |"
        row += (
            f" {_fmt(m['mean_min_clearance'])} | {_fmt(trigger_rate(result))} | {_interval(m['iqm_final_success'])} | "
            f"{_interval(m['iqm_return'], 1)} | {_steps(m['median_steps_to_convergence'])} |"
        )
        rows.append(row)
    return rows


def ablation_table(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[str]:
    """ET-SAC-ERE beside its plain-reward and oracle-observation variants on the paper scenarios."""
    rows = [
        "| scenario | variant | runs | successes | mean min distance per obstacle, m | IQM final success [95% CI] | "
        "IQM return [95% CI] | median steps to convergence |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for scenario in PAPER_SCENARIOS:
        for method in (ABLATED_METHOD, *(f"{ABLATED_METHOD}-{tag}" for tag in ABLATIONS)):
            result = results.get(scenario, {}).get(method)
            if result is None:
                continue
            m = result["metrics"]
            rows.append(
                f"| {scenario.split('/')[-1]} | {label(method)} | {_seeds(result)} | {m['success_count']} | "
                f"{_distances(m['mean_min_distance'])} | {_interval(m['iqm_final_success'])} | "
                f"{_interval(m['iqm_return'], 1)} | {_steps(m['median_steps_to_convergence'])} |"
            )
    return rows if len(rows) > 2 else ["No ablation run is complete yet."]


def aggregate_iqm(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[str]:
    """Per method, the IQM of final success over the runs × paper-scenarios matrix, with a stratified
    bootstrap CI (``auvbench.metrics.iqm_with_ci``); only where every paper scenario has the same runs."""
    import numpy as np

    from auvbench.metrics import iqm_with_ci

    rows = ["| method | runs per scenario | IQM final success over the 3 paper scenarios [95% CI] |", "|---|---|---|"]
    for method in method_folders():
        columns = [
            [agent["final_success"] for agent in results[s][method]["per_agent"]]
            for s in PAPER_SCENARIOS
            if method in results.get(s, {})
        ]
        if len(columns) != len(PAPER_SCENARIOS) or len({len(c) for c in columns}) != 1:
            continue
        value, (low, high) = iqm_with_ci(np.array(columns, float).T)
        rows.append(f"| {label(method)} | {len(columns[0])} | {value:.2f} [{low:.2f}, {high:.2f}] |")
    return rows if len(rows) > 2 else ["Needs every paper scenario with the same number of complete runs: not yet."]


def compute_section(records: Sequence[Mapping[str, Any]]) -> list[str]:
    """CPU time spent and measured training throughput per algorithm, from ``training.json``."""
    if not records:
        return ["No run is complete yet."]
    hours = sum(r["wall_time_s"] for r in records) / 3600
    resumed = sum(r["resumed_from_episode"] is not None for r in records)
    lines = [
        f"Training of the {len(records)} complete runs took **{hours:.1f} CPU hours** (sum of the runs' "
        "`training.json` wall times; every run trains on one torch thread, so this is core-hours; the machine's "
        "2 cores were shared with other work, so it overstates what the runs need on an idle machine)."
    ]
    if resumed:
        lines.append(
            f"{resumed} runs were resumed from a checkpoint; their wall time counts only the part after the resume."
        )
    lines += [
        "",
        "| algorithm | runs | training steps/s (mean over runs) | steps per run (mean) |",
        "|---|---|---|---|",
    ]
    for algo in METHODS:
        mine = [r for r in records if r["algo"] == algo and r.get("steps_per_second")]
        if mine:
            speed = sum(r["steps_per_second"] for r in mine) / len(mine)
            steps = sum(r["timesteps"] for r in mine) / len(mine)
            lines.append(f"| {DISPLAY_NAMES[algo]} | {len(mine)} | {speed:.0f} | {steps:,.0f} |")
    return lines


HEADLINE_START = "<!-- reference-table:start (generated by python -m baselines.report) -->"
HEADLINE_END = "<!-- reference-table:end -->"
README = Path("README.md")


def headline_table(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> str:
    """Successes per method and scenario, ours with the paper's in brackets; on the random scenarios the mean over
    runs of the final policy's success rate on the held-out test seeds."""
    names = [s.split("/")[-1] for s in (*PAPER_SCENARIOS, *RANDOM_SCENARIOS)]
    rows = [
        "| method | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for method in METHODS:
        cells = []
        for scenario in PAPER_SCENARIOS:
            result = results.get(scenario, {}).get(method)
            paper = f"{PAPER[scenario].successes[method]}/{PAPER_RUNS}"
            ours = "–" if result is None else f"{result['metrics']['success_count']}/{result['metrics']['n_runs']}"
            cells.append(f"{ours} ({paper})")
        for scenario in RANDOM_SCENARIOS:
            result = results.get(scenario, {}).get(method)
            if result is None:
                cells.append("–")
                continue
            cells.append(f"{mean_final_success(result['per_agent']):.2f} ({len(result['per_agent'])} runs)")
        rows.append(f"| {label(method)} | " + " | ".join(cells) + " |")
    note = (
        "Successful runs of the final deterministic policy, ours (the paper's Tables 1-3 in brackets); on the "
        "random scenarios, the mean over runs of the success rate on the 100 held-out test seeds. "
        "Generated by `python -m baselines.report` from the committed runs; details in docs/reproduction.md."
    )
    return "\n".join([note, "", *rows])


def replace_between_markers(text: str, block: str, start: str = HEADLINE_START, end: str = HEADLINE_END) -> str:
    """``text`` with the lines between the ``start`` and ``end`` marker lines replaced by ``block``."""
    head, tail = text.index(start), text.index(end)
    return text[: text.index("\n", head) + 1] + block + "\n" + text[tail:]


def render(
    results: Mapping[str, Mapping[str, Mapping[str, Any]]],
    figures: Mapping[str, Figures],
    records: Sequence[Mapping[str, Any]],
    missing: Sequence[str],
    total_runs: int,
) -> str:
    """The Markdown of docs/reproduction.md."""
    out = [
        "# Reproduction of Liu, Ma & Juan 2024 (Tables 1-3)",
        "",
        "<!-- generated by `python -m baselines.report` from leaderboard/reference/; do not edit -->",
        "",
        "The four reference baselines (ET-PPO, ET-SAC, ET-SAC-PER, ET-SAC-ERE; SPEC §8) trained with the paper's "
        f"protocol ({EPISODES} episodes of at most 300 steps, seeds 0, 1, 2) on the three paper scenarios, the "
        "same methods on RandomStatic-v0 and RandomDynamic-v0 with the same 500-episode budget (scored on the "
        "first 100 held-out test seeds, 10000-10099), and an ablation the paper never ran. A run's *success* is "
        "the paper's: its final deterministic policy reaches the target without collision (on the random "
        "scenarios the success rate over the test seeds; a run counts as successful only if it succeeds on "
        "all of them). Every number below is read from `leaderboard/reference/results/`, which "
        "`python -m baselines.reference results` computes with `python -m auvbench.evaluate` from the "
        "committed runs in `leaderboard/reference/runs/` (agent, Monitor log, config, training record).",
        "",
        "Reproduce: `bash leaderboard/reference/run_reference.sh` (training, resumable), then "
        "`python -m baselines.reference submissions` and `python -m baselines.report`. One entry alone: "
        "`python -m auvbench.evaluate leaderboard/reference/runs/<Scenario>/<method>/seed*/agent.zip "
        "--scenario auvbench/<Scenario> --logs 'leaderboard/reference/runs/<Scenario>/<method>/seed*/monitor.csv'`.",
        "",
        "## Status",
        "",
        f"{total_runs - len(missing)} of {total_runs} planned runs are complete.",
    ]
    if missing:
        out += [
            f"Still missing ({len(missing)}; the sweep resumes them, each from its last checkpoint, with "
            f"`{RESUME_COMMAND}`). Tables with fewer than 3 runs are partial, and their verdicts say so:",
            "",
            "<details><summary>missing runs (under leaderboard/reference/runs/), in training order</summary>",
            "",
            *[f"- {line}" for line in group_missing(missing)],
            "",
            "</details>",
        ]
    out += ["", "## Successes at a glance", "", HEADLINE_START, headline_table(results), HEADLINE_END]
    out += ["", "## What reproduces and what does not", ""]
    out += [f"- {line}" for line in findings(results) + random_findings(results) + ablation_findings(results)]
    out += [
        "",
        "Where the numbers differ from the paper, the likely reasons are ours to list, not yet tested: the "
        "vehicle dynamics (Fossen's REMUS 100 reduced to 3 DOF, docs/dynamics.md; the paper does not give its "
        "model), our reading of the signs lost in the paper's equations (docs/SPEC.md), the hyperparameters "
        "(the paper gives none; ours are SB3's defaults with 64x64 networks, baselines/configs/), the obstacle "
        "layouts of Tables 2 and 3 (the paper gives no coordinates) and the seeds: with 3 runs per method a "
        "success count moves by one run with one seed, which the IQM intervals below make visible. The "
        "benchmark was not changed to make any method win.",
    ]
    for scenario in (*PAPER_SCENARIOS, *RANDOM_SCENARIOS):
        name = scenario.split("/")[-1]
        paper = PAPER.get(scenario)
        title = f"## {name}" + (f" (paper {paper.table})" if paper else " (not in the paper)")
        out += ["", title, ""]
        by_method = results.get(scenario, {})
        if not any(m in METHODS for m in by_method):
            out.append("No complete run yet.")
            continue
        out += scenario_table(scenario, by_method)
        out += ["", *_figure_links(figures[scenario].methods if scenario in figures else []), ""]
    out += ["", "## IQM over the paper scenarios", ""]
    out += aggregate_iqm(results)
    out += [
        "",
        "## Ablation: ET-SAC-ERE without the event-triggered reward, and with every obstacle visible",
        "",
        '`reward="plain"` drops the event-triggered gain from the reward; `observation="oracle"` shows every '
        "obstacle at all times instead of the event-triggered detection (privileged, so not on the leaderboard). "
        "Same hyperparameters, protocol and seeds as ET-SAC-ERE.",
        "",
        *ablation_table(results),
        "",
    ]
    for scenario in PAPER_SCENARIOS:
        out += _figure_links(figures[scenario].ablation if scenario in figures else [])
    out += ["", "## Compute", "", *compute_section(records), ""]
    return "\n".join(out).replace("\n\n\n", "\n\n")


def write_report(root: Path, out: Path = DEFAULT_OUT) -> Path:
    """Regenerate docs/reproduction.md and its figures from the files under ``root``, and the table of successes
    between the reference-table markers of the README."""
    from auvbench.files import write_atomic

    results = load_results(root)
    figures = make_figures(root, results)
    text = render(results, figures, training_records(root, out), missing_runs(root, out), len(plan()))
    write_atomic(root / REPORT, text)
    readme = root / README
    if readme.is_file() and HEADLINE_START in (old := readme.read_text(encoding="utf-8")):
        write_atomic(readme, replace_between_markers(old, headline_table(results)))
    return root / REPORT


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.report", description=__doc__.split("\n")[0])
    parser.add_argument("--root", type=Path, default=Path("."), help="repository root (default: .)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"runs folder under the root ({DEFAULT_OUT})")
    args = parser.parse_args(argv)
    try:
        root = require_checkout(args.root, "python -m baselines.report")
    except NotACheckoutError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    print(f"wrote {write_report(root, args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
