"""``python -m baselines.reference``: the reference runs as evaluator results and leaderboard submissions.

    python -m baselines.reference results       # one evaluator result per method and scenario (+ figures)
    python -m baselines.reference submissions   # results, then leaderboard/submissions/reference-*.json,
                                                # validate them, verify the new or changed ones, and
                                                # python -m auvbench.leaderboard build (verifies every entry)

Input: the complete runs (``result.json`` present) of ``baselines.reference_plan`` under
``leaderboard/reference/runs/``. For every method × scenario with at least ``--min-seeds`` complete
seeds, the evaluator CLI (``python -m auvbench.evaluate``, safe loading only) scores the runs' committed
``agent.zip`` files together with their Monitor logs into

- ``leaderboard/reference/results/<Scenario>/<method>.json`` (the result of the method on the scenario),
- ``leaderboard/reference/figures/<Scenario>/<method>/*.png`` (the evaluator's figures),

all paths relative to the repository root. A result whose agents and logs are unchanged is kept, so a
re-run only evaluates what is new. The four methods and the blind twin (not the ablations, whose ``oracle``
observation is privileged and whose ``plain`` reward only the paper track studies) then get one submission each,
``leaderboard/submissions/reference-<method>-<Scenario>.json``; a run's budget (the paper's 500 episodes, or the
main track's env steps) comes from its ``config.yml``.
Every command runs from the repository root (``--root``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvbench.extras import NotACheckoutError, require_checkout
from baselines.reference_plan import DEFAULT_OUT, METHODS, TWINS, PlannedRun, is_run_complete, plan

RESULTS = Path("leaderboard/reference/results")
FIGURES = Path("leaderboard/reference/figures")
SUBMISSIONS = Path("leaderboard/submissions")
DISPLAY_NAMES = {
    "et-ppo": "ET-PPO",
    "et-sac": "ET-SAC",
    "et-sac-per": "ET-SAC-PER",
    "et-sac-ere": "ET-SAC-ERE",
    "et-sac-ere-blind": "ET-SAC-ERE (blind)",
}
"""Method folder -> the name shown on the leaderboard (the paper's; the blind twin's says so)."""
EVALUATOR_ALGOS = {"et-ppo": "ppo", "et-sac": "sac", "et-sac-per": "sac-per", "et-sac-ere": "sac-ere"}
"""Method -> ``python -m auvbench.evaluate --algo`` (the same table as ``baselines.algorithms``, which
imports SB3; this module stays light)."""
SUBMITTER = {"name": "auvbench reference baselines", "contact": "auvbench issue tracker (reference baselines)"}


@dataclass(frozen=True)
class Entry:
    """The complete runs of one method on one scenario."""

    scenario: str
    """gym id, e.g. auvbench/SingleObstacle-v0"""
    method: str
    """method folder: ``et-sac-ere`` or ``et-sac-ere-plain``"""
    algo: str
    env_kwargs: dict[str, Any]
    seeds: tuple[int, ...]
    planned_seeds: tuple[int, ...]
    run_dirs: tuple[Path, ...]
    """run folders relative to the repository root, aligned with ``seeds``"""
    episodes: int | None = None
    """training episodes per run, from the runs' ``config.yml`` (the same in every run)"""
    timesteps: int | None = None
    """training env steps per run where that is the budget (the main track's), from the runs' ``config.yml``"""
    heldout_every: int | None = None
    """env steps between two held-out evaluations during training (the main track), from the plan"""

    @property
    def scenario_name(self) -> str:
        """``SingleObstacle-v0``."""
        return self.scenario.split("/")[-1]

    @property
    def is_ablation(self) -> bool:
        return self.method != self.algo

    @property
    def is_submitted(self) -> bool:
        """The four methods and the blind twin go on the leaderboard; the paper-track ablations do not."""
        return self.algo in METHODS and (not self.is_ablation or self.method.removeprefix(f"{self.algo}-") in TWINS)

    @property
    def result_path(self) -> Path:
        return RESULTS / self.scenario_name / f"{self.method}.json"

    @property
    def figure_dir(self) -> Path:
        return FIGURES / self.scenario_name / self.method

    @property
    def submission_path(self) -> Path:
        return SUBMISSIONS / f"reference-{self.method}-{self.scenario_name}.json"


def collect(root: Path, out: Path = DEFAULT_OUT, min_seeds: int = 1) -> list[Entry]:
    """Every method × scenario of the plan with at least ``min_seeds`` complete runs, in plan order."""
    groups: dict[tuple[str, str], list[PlannedRun]] = {}
    for run in plan():
        groups.setdefault((run.scenario, run.method), []).append(run)
    entries = []
    for (scenario, method), runs in groups.items():
        runs = sorted(runs, key=lambda r: r.seed)
        done = [r for r in runs if is_run_complete(root / r.run_dir(out))]
        if len(done) < max(min_seeds, 1):
            continue
        run_dirs = tuple(r.run_dir(out) for r in done)
        episodes = training_budget(root, run_dirs, "episodes")
        entries.append(
            Entry(
                scenario=scenario,
                method=method,
                algo=runs[0].algo,
                env_kwargs=runs[0].env_kwargs,
                seeds=tuple(r.seed for r in done),
                planned_seeds=tuple(r.seed for r in runs),
                run_dirs=run_dirs,
                episodes=episodes,
                # an episode budget also records its step cap (episodes x max steps); only a step budget is one
                timesteps=training_budget(root, run_dirs, "timesteps") if episodes is None else None,
                heldout_every=runs[0].heldout_every,
            )
        )
    return entries


def training_budget(root: Path, run_dirs: Sequence[Path], key: str) -> int | None:
    """The budget (``episodes`` or ``timesteps``) the runs' ``config.yml`` files record; ValueError if they
    disagree."""
    import yaml

    budgets = {yaml.safe_load((root / d / "config.yml").read_text(encoding="utf-8")).get(key) for d in run_dirs}
    if len(budgets) != 1:
        raise ValueError(f"{run_dirs[0].parent}: runs with different {key} budgets {sorted(budgets, key=str)}")
    return budgets.pop()


def _sha256(path: Path) -> str:
    from auvbench.evaluate.loading import sha256_file

    return sha256_file(path)


def is_up_to_date(entry: Entry, root: Path) -> bool:
    """The entry's result exists and was computed from exactly its current agents and logs."""
    path = root / entry.result_path
    if not path.is_file():
        return False
    result = json.loads(path.read_text(encoding="utf-8"))
    agents = [(a["path"], a["sha256"]) for a in result["agents"]]
    logs = [(log["path"], log["sha256"]) for log in result["logs"]]
    want_agents = [((d / "agent.zip").as_posix(), _sha256(root / d / "agent.zip")) for d in entry.run_dirs]
    want_logs = [((d / "monitor.csv").as_posix(), _sha256(root / d / "monitor.csv")) for d in entry.run_dirs]
    return agents == want_agents and logs == want_logs and result["evaluation"]["env_kwargs"] == entry.env_kwargs


def evaluator_argv(entry: Entry) -> list[str]:
    """The ``python -m auvbench.evaluate`` command (run from the repository root) of an entry."""
    argv = [sys.executable, "-m", "auvbench.evaluate"]
    argv += [(d / "agent.zip").as_posix() for d in entry.run_dirs]
    argv += ["--scenario", entry.scenario, "--logs", *[(d / "monitor.csv").as_posix() for d in entry.run_dirs]]
    argv += ["--algo", EVALUATOR_ALGOS[entry.algo], "--out", entry.result_path.as_posix()]
    argv += ["--plots", entry.figure_dir.as_posix(), "--no-progress"]
    for key, value in sorted(entry.env_kwargs.items()):
        argv += ["--env-kwarg", f"{key}={json.dumps(value)}"]
    return argv


def evaluate_entry(entry: Entry, root: Path, force: bool = False) -> bool:
    """Write the entry's result and figures through the evaluator CLI; False if they were up to date."""
    if not force and is_up_to_date(entry, root):
        return False
    for old in (root / entry.figure_dir).glob("*.png"):
        old.unlink()
    completed = subprocess.run(evaluator_argv(entry), cwd=root, capture_output=True, text=True, check=False)
    if completed.returncode != 0:
        raise RuntimeError(f"{' '.join(evaluator_argv(entry))}: {completed.stderr.strip()}")
    return True


def description(entry: Entry) -> str:
    """The submission's method description (at most 500 characters): what was trained and how to reproduce it."""
    seeds = " ".join(map(str, entry.seeds))
    missing = [s for s in entry.planned_seeds if s not in entry.seeds]
    reproduce = f"python -m baselines.train --algo {entry.algo} --scenario {entry.scenario} --seed <k>"
    folder = entry.run_dirs[0].parent.as_posix()
    if entry.timesteps is None:  # the paper track's wording, kept so its committed submissions stay as they are
        partial = f" Partial: seeds {' '.join(map(str, missing))} not complete yet." if missing else ""
        return (
            f"Reference baseline {DISPLAY_NAMES[entry.method]} (SPEC 8), hyperparameters baselines/configs/"
            f"{entry.algo}.yml, {entry.episodes} training episodes per run, seeds {seeds}.{partial} Reproduce a "
            f"run: {reproduce} --out leaderboard/reference/runs; runs and logs in {folder}/."
        )
    partial = f" ({' '.join(map(str, missing))} not complete yet)" if missing else ""
    reproduce += f" --timesteps {entry.timesteps}"
    if entry.heldout_every is not None:
        reproduce += f" --heldout-every {entry.heldout_every}"
    tag = entry.method.removeprefix(f"{entry.algo}-") if entry.is_ablation else None
    if tag is not None:
        reproduce += f" --tag {tag}"
    for key, value in sorted(entry.env_kwargs.items()):
        reproduce += f" --env-kwarg '{key}={json.dumps(value)}'"
    return (
        f"Reference baseline {DISPLAY_NAMES[entry.method]} (SPEC 8), baselines/configs/{entry.algo}.yml, "
        f"{entry.timesteps:,} env steps per run, seeds {seeds}{partial}. Reproduce: {reproduce} --out "
        f"leaderboard/reference/runs; runs in {folder}/."
    )


def submission_document(entry: Entry, root: Path, date: datetime.date | None = None) -> dict[str, Any]:
    """The submission of an entry around its result (``auvbench.leaderboard.submit.new_submission``)."""
    from auvbench.leaderboard.submit import new_submission

    figures = sorted((root / entry.figure_dir).glob("*.png"))
    return new_submission(
        root / entry.result_path,
        root,
        method=DISPLAY_NAMES[entry.method],
        submitter=SUBMITTER["name"],
        contact=SUBMITTER["contact"],
        seeds=list(entry.seeds),
        episodes=entry.episodes,
        timesteps=entry.timesteps,
        figures=figures,
        description=description(entry),
        date=date,
    )


def write_submission(entry: Entry, root: Path) -> bool:
    """Write the entry's submission file; an existing one that differs only in its date is kept (False)."""
    from auvbench.files import write_atomic
    from auvbench.leaderboard.build import dump_json

    path = root / entry.submission_path
    document = submission_document(entry, root)
    if path.is_file():
        existing = json.loads(path.read_text(encoding="utf-8"))
        if dict(existing, date=document["date"]) == document:
            return False
    write_atomic(path, dump_json(document))
    return True


def leaderboard_cli(root: Path, *args: str) -> int:
    """Run ``python -m auvbench.leaderboard ARGS --root ROOT``, its output passed through."""
    argv = [sys.executable, "-m", "auvbench.leaderboard", *args, "--root", str(root)]
    return subprocess.run(argv, cwd=root, check=False).returncode


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.reference", description=__doc__.split("\n")[0])
    parser.add_argument("command", choices=["results", "submissions"], help="what to (re)generate")
    parser.add_argument("--root", type=Path, default=Path("."), help="repository root (default: .)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"runs folder under the root ({DEFAULT_OUT})")
    parser.add_argument("--min-seeds", type=int, default=1, help="complete seeds an entry needs (default 1)")
    parser.add_argument("--force", action="store_true", help="re-evaluate even up-to-date results")
    parser.add_argument("--no-verify", action="store_true", help="skip verify, and build without re-evaluation")
    parser.add_argument("--no-build", action="store_true", help="stop after writing the submissions")
    args = parser.parse_args(argv)
    try:
        root = require_checkout(args.root, "python -m baselines.reference")
    except NotACheckoutError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    entries = collect(root, args.out, args.min_seeds)
    for entry in entries:
        did = "evaluated" if evaluate_entry(entry, root, args.force) else "up to date"
        print(f"{entry.result_path} ({len(entry.seeds)} runs): {did}", flush=True)
    if args.command == "results":
        return 0
    submitted = [e for e in entries if e.is_submitted]
    written = []
    for entry in submitted:
        changed = write_submission(entry, root)
        written += [entry.submission_path.as_posix()] if changed else []
        print(f"{entry.submission_path}: {'written' if changed else 'unchanged'}", flush=True)
    files = [e.submission_path.as_posix() for e in submitted]
    if not files:
        print("no complete runs yet: no submission written")
        return 0
    status = leaderboard_cli(root, "validate", *files)
    # A new or changed submission is verified before the build writes anything; `build` then re-evaluates every
    # entry, so verifying the unchanged ones here as well would only pay for their re-evaluation twice.
    to_verify = files if args.no_build else written
    if status == 0 and not args.no_verify and to_verify:
        status = leaderboard_cli(root, "verify", *to_verify)
    if status == 0 and not args.no_build:
        status = leaderboard_cli(root, "build", *(["--no-verify"] if args.no_verify else []))
    return status


if __name__ == "__main__":
    sys.exit(main())
