"""The reference runs (docs/reproduction.md), in priority order, and the resumable driver that trains them.

    python -m baselines.reference_plan run --out leaderboard/reference/runs --workers 2
    python -m baselines.reference_plan status --out leaderboard/reference/runs
    python -m baselines.reference_plan commands        # the equivalent ``python -m baselines.sweep`` calls

The plan (178 runs: the first three stages SPEC §8's protocol, 500 episodes of at most 300 steps; the main
track one budget in env steps):

1. ``paper``: ET-PPO, ET-SAC, ET-SAC-PER and ET-SAC-ERE on the three paper scenarios, seed 0 of all
   twelve method × scenario pairs first, then seed 1, then seed 2 (36 runs);
2. ``ablation``: ET-SAC-ERE with ``reward="plain"`` (tag ``plain``) and with ``observation="oracle"``
   (tag ``oracle``) on the three paper scenarios, seeds 0, 1, 2 (18 runs);
3. ``random``: the four methods on RandomStatic-v0 and RandomDynamic-v0 with the same 500-episode
   budget (training layouts from the env's training seeds; the evaluator scores them on the first
   100 held-out test seeds), seeds 0, 1, 2 (24 runs);
4. ``main``: the main track, RandomStatic-v3 and RandomDynamic-v3: the four methods and the blind twin of
   ET-SAC-ERE (``observation="blind"``, tag ``blind``), seeds 0-9, one budget of ``MAIN_TIMESTEPS`` env steps
   for every method (chosen from the learnability pilot's held-out curve, capped so the stage fits in about
   12 hours on 2 workers), each run scored on 100 held-out test seeds every ``HELDOUT_EVERY`` env steps
   (``heldout.csv``, :mod:`baselines.heldout`); seed 0 of all ten method × scenario pairs first (100 runs).

All runs go to one process pool in that order, so no core idles between the stages; every run is
``baselines.train.run`` through ``baselines.sweep.sweep``: complete runs are skipped, interrupted ones
resume from their latest checkpoint.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

PAPER_SCENARIOS = ("auvbench/SingleObstacle-v0", "auvbench/MultiObstacle-v0", "auvbench/DynamicObstacle-v0")
RANDOM_SCENARIOS = ("auvbench/RandomStatic-v0", "auvbench/RandomDynamic-v0")
METHODS = ("et-ppo", "et-sac", "et-sac-per", "et-sac-ere")
SEEDS = (0, 1, 2)
EPISODES = 500
"""Episode budget of every reference run (the paper's protocol; the random scenarios use it too)."""
ABLATIONS: dict[str, dict[str, Any]] = {"plain": {"reward": "plain"}, "oracle": {"observation": "oracle"}}
"""Ablation tag -> env kwargs; both ablate ET-SAC-ERE."""
ABLATED_METHOD = "et-sac-ere"
MAIN_SCENARIOS = ("auvbench/RandomStatic-v3", "auvbench/RandomDynamic-v3")
MAIN_SEEDS = tuple(range(10))
MAIN_TIMESTEPS = 150_000
"""Env steps per main-track run, every method the same (docs/reproduction.md says how it was chosen)."""
HELDOUT_EVERY = 10_000
"""Env steps between two held-out evaluations of a main-track run."""
TWINS: dict[str, dict[str, Any]] = {"blind": {"observation": "blind"}}
"""Control tag -> env kwargs: the blind twin of ET-SAC-ERE (no obstacle field in its observation)."""
TAGS = {**ABLATIONS, **TWINS}
DEFAULT_OUT = Path("leaderboard/reference/runs")


@dataclass(frozen=True)
class PlannedRun:
    """One reference run: what to train, and which stage of the plan it belongs to."""

    stage: str
    algo: str
    scenario: str
    seed: int
    tag: str | None = None
    episodes: int | None = EPISODES
    timesteps: int | None = None
    heldout_every: int | None = None

    @property
    def env_kwargs(self) -> dict[str, Any]:
        return dict(TAGS[self.tag]) if self.tag else {}

    @property
    def method(self) -> str:
        """Folder name of the method: ``<algo>`` or ``<algo>-<tag>``."""
        return self.algo if self.tag is None else f"{self.algo}-{self.tag}"

    def run_dir(self, out: Path) -> Path:
        """``<out>/<scenario name>/<method>/seed<seed>``, the layout of ``baselines.train``."""
        return Path(out) / self.scenario.split("/")[-1] / self.method / f"seed{self.seed}"


def plan() -> list[PlannedRun]:
    """Every reference run, highest priority first."""
    runs = [PlannedRun("paper", a, s, seed) for seed in SEEDS for s in PAPER_SCENARIOS for a in METHODS]
    runs += [
        PlannedRun("ablation", ABLATED_METHOD, s, seed, tag)
        for seed in SEEDS
        for tag in ABLATIONS
        for s in PAPER_SCENARIOS
    ]
    runs += [PlannedRun("random", a, s, seed) for seed in SEEDS for s in RANDOM_SCENARIOS for a in METHODS]
    main = [(a, None) for a in METHODS] + [(ABLATED_METHOD, tag) for tag in TWINS]
    runs += [
        PlannedRun("main", a, s, seed, tag, episodes=None, timesteps=MAIN_TIMESTEPS, heldout_every=HELDOUT_EVERY)
        for seed in MAIN_SEEDS
        for s in MAIN_SCENARIOS
        for a, tag in main
    ]
    return runs


def is_run_complete(run_dir: Path) -> bool:
    """A run is complete once the evaluator wrote its ``result.json`` beside the training's ``training.json``
    (a run killed after saving its agent and before its training record trains again: ``baselines.train``)."""
    return (Path(run_dir) / "result.json").is_file() and (Path(run_dir) / "training.json").is_file()


def sweep_commands(out: Path = DEFAULT_OUT, workers: int = 2) -> list[str]:
    """The ``python -m baselines.sweep`` calls that train the same runs (stage by stage, seed by seed)."""
    paper, random = " ".join(PAPER_SCENARIOS), " ".join(RANDOM_SCENARIOS)
    common = f"--out {out} --workers {workers} --episodes {EPISODES}"
    lines = [f"python -m baselines.sweep --algos all --scenarios {paper} --seeds {seed} {common}" for seed in SEEDS]
    for tag, kwargs in ABLATIONS.items():
        flags = " ".join(f"--env-kwarg {key}='{json.dumps(value)}'" for key, value in kwargs.items())
        lines.append(
            f"python -m baselines.sweep --algos {ABLATED_METHOD} --scenarios {paper} --seeds 0 1 2 {common} "
            f"{flags} --tag {tag}"
        )
    lines.append(f"python -m baselines.sweep --algos all --scenarios {random} --seeds 0 1 2 {common}")
    main = (
        f"--scenarios {' '.join(MAIN_SCENARIOS)} --out {out} --workers {workers} --timesteps {MAIN_TIMESTEPS} "
        f"--heldout-every {HELDOUT_EVERY}"
    )
    for seed in MAIN_SEEDS:
        lines.append(f"python -m baselines.sweep --algos all {main} --seeds {seed}")
        for tag, kwargs in TWINS.items():
            flags = " ".join(f"--env-kwarg {key}='{json.dumps(value)}'" for key, value in kwargs.items())
            twin = f"--algos {ABLATED_METHOD} {main} --seeds {seed} {flags} --tag {tag}"
            lines.append(f"python -m baselines.sweep {twin}")
    return lines


def run_plan(out: Path, workers: int, runs: Sequence[PlannedRun] | None = None) -> int:
    """Train every planned run that is not complete (one pool, plan order); 0 if none failed."""
    from baselines.sweep import sweep
    from baselines.train import RunSpec

    specs = [
        RunSpec(
            algo=r.algo,
            scenario=r.scenario,
            seed=r.seed,
            out=out,
            episodes=r.episodes,
            timesteps=r.timesteps,
            env_kwargs=r.env_kwargs,
            tag=r.tag,
            heldout_every=r.heldout_every,
        )
        for r in (plan() if runs is None else runs)
    ]
    outcomes = sweep(specs, "local", workers, progress=False)
    failed = [o for o in outcomes if o.failed]
    print(f"{len(outcomes) - len(failed)} of {len(outcomes)} runs done, {len(failed)} failed", flush=True)
    return 1 if failed else 0


def steps_logged(monitor: Path) -> int:
    """Env steps of the finished episodes of an SB3 Monitor CSV (the sum of its ``l`` column); 0 if none yet."""
    from auvbench.metrics import read_monitor_csv

    if not monitor.is_file():
        return 0
    try:
        return int(read_monitor_csv(monitor).lengths.sum())
    except ValueError:  # no episode finished yet
        return 0


def status(out: Path) -> list[dict[str, Any]]:
    """Per planned run: complete or not, episodes and env steps logged so far."""
    from baselines.train import episodes_logged

    rows = []
    for r in plan():
        folder = r.run_dir(out)
        rows.append(
            {
                "stage": r.stage,
                "run": str(folder),
                "complete": is_run_complete(folder),
                "episodes": episodes_logged(folder / "monitor.csv"),
                "timesteps": steps_logged(folder / "monitor.csv"),
                "budget": f"{r.timesteps} steps" if r.timesteps else f"{r.episodes} episodes",
            }
        )
    return rows


def _speeds(out: Path) -> tuple[dict[str, float], dict[str, float]]:
    """Per algorithm, from the complete runs' ``training.json``: mean env steps per second, mean episode length."""
    speed: dict[str, list[float]] = {}
    length: dict[str, list[float]] = {}
    for r in plan():
        record = Path(r.run_dir(out)) / "training.json"
        if is_run_complete(r.run_dir(out)) and record.is_file():
            data = json.loads(record.read_text(encoding="utf-8"))
            if data.get("steps_per_second"):
                speed.setdefault(r.algo, []).append(data["steps_per_second"])
                length.setdefault(r.algo, []).append(data["timesteps"] / data["episodes"])
    return (
        {algo: sum(v) / len(v) for algo, v in speed.items()},
        {algo: sum(v) / len(v) for algo, v in length.items()},
    )


def _steps_left(r: PlannedRun, out: Path, per_episode: float, whole: bool) -> float:
    from baselines.train import episodes_logged

    monitor = Path(r.run_dir(out)) / "monitor.csv"
    if r.timesteps is not None:
        return r.timesteps - (0 if whole else min(steps_logged(monitor), r.timesteps))
    episodes = r.episodes or EPISODES
    return (episodes - (0 if whole else episodes_logged(monitor))) * per_episode


def cpu_hours(out: Path, stage: str | None = None, left_only: bool = True) -> float | None:
    """CPU hours of the planned runs (of ``stage``, or all): what is left of the incomplete ones, or with
    ``left_only=False`` the whole of every run; at each algorithm's mean speed over the complete runs (any
    stage, one worker each). None before every algorithm needed has a complete run."""
    speed, length = _speeds(out)
    seconds = 0.0
    for r in plan():
        if (stage is not None and r.stage != stage) or (left_only and is_run_complete(r.run_dir(out))):
            continue
        if r.algo not in speed:
            return None
        seconds += _steps_left(r, out, length[r.algo], whole=not left_only) / speed[r.algo]
    return seconds / 3600


def estimate_hours(out: Path, workers: int = 2) -> float | None:
    """Wall-clock hours left for the incomplete runs on ``workers`` workers (:func:`cpu_hours` / workers)."""
    hours = cpu_hours(out)
    return None if hours is None else hours / workers


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.reference_plan", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("run", "status", "commands"):
        command = sub.add_parser(name)
        command.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"root of the runs (default {DEFAULT_OUT})")
        command.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    args = parser.parse_args(argv)
    if args.command == "run":
        return run_plan(args.out, args.workers)
    if args.command == "commands":
        print("\n".join(sweep_commands(args.out, args.workers)))
        return 0
    rows = status(args.out)
    for row in rows:
        state = "complete" if row["complete"] else f"{row['episodes']:>4} episodes, {row['timesteps']:>7} steps"
        print(f"{row['stage']:<9} {row['run']}: {state} (budget {row['budget']})")
    done = sum(row["complete"] for row in rows)
    print(f"{done} of {len(rows)} runs complete")
    for stage in dict.fromkeys(row["stage"] for row in rows):
        whole = cpu_hours(args.out, stage, left_only=False)
        if whole is not None:
            wall = f"{whole / args.workers:.1f} h on {args.workers} workers"
            print(f"stage {stage}: about {whole:.1f} CPU hours in all ({wall})")
    hours = estimate_hours(args.out, args.workers)
    if hours is not None:
        print(f"about {hours:.1f} h left with {args.workers} workers at the complete runs' speeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
