"""``python -m baselines.sweep``: the paper's protocol, methods × scenarios × seeds, resumable (SPEC §8).

    python -m baselines.sweep --algos all --scenarios paper --seeds 0 1 2 --out runs/ --workers 2
    python -m baselines.sweep ... --backend ray --address auto

Each run is ``baselines.train.run``: complete runs are skipped, trained ones only evaluated and
interrupted ones resumed from their latest checkpoint, so re-running a sweep after a crash or a
reboot finishes the work without repeating it. The local backend is a process pool (default: one
worker per core, each on one torch thread); the Ray backend (``pip install "auvbench[ray]"``) sends
each run to a Ray cluster as a one-CPU task, and needs ``--out`` on a file system every node sees.
Progress: a bar of finished episodes over all runs, and one line per finished run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from baselines.algorithms import ALGORITHMS
from baselines.train import LOCKED, PAPER_EPISODES, RunPaths, RunSpec, add_run_options, episodes_logged, is_complete
from baselines.train import run as run_one

SCENARIO_GROUPS: dict[str, list[str]] = {
    "paper": ["auvbench/SingleObstacle-v0", "auvbench/MultiObstacle-v0", "auvbench/DynamicObstacle-v0"],
    "random": ["auvbench/RandomStatic-v0", "auvbench/RandomDynamic-v0"],
    "main": ["auvbench/RandomStatic-v3", "auvbench/RandomDynamic-v3"],
}
SCENARIO_GROUPS["all"] = SCENARIO_GROUPS["paper"] + SCENARIO_GROUPS["random"]
"""Names accepted by ``--scenarios`` besides gym ids: the paper's three (Tables 1–3), the v0 random two, and
the two random scenarios of the reference results on the main track (``all`` is the first two groups)."""

POLL_SECONDS = 1.0


@dataclass(frozen=True)
class Outcome:
    """What happened to one run of a sweep."""

    spec: RunSpec
    message: str
    failed: bool = False


def expand(names: Sequence[str], groups: dict[str, list[str]]) -> list[str]:
    """Replace group names by their members, keep the order, drop repeats."""
    expanded: list[str] = []
    for name in names:
        for item in groups.get(name, [name]):
            if item not in expanded:
                expanded.append(item)
    return expanded


def _pin_torch_thread() -> None:
    """Process-pool initializer: one torch thread per worker, so workers share the cores."""
    import torch

    torch.set_num_threads(1)


def _run_guarded(spec: RunSpec) -> Outcome:
    """Run one spec in a worker; an exception becomes a failed Outcome instead of ending the sweep."""
    try:
        return Outcome(spec, run_one(spec))
    except Exception as error:  # a failed run must not stop the others; its reason is reported
        return Outcome(spec, f"failed: {type(error).__name__}: {error}", failed=True)


class Progress:
    """A tqdm bar of finished episodes over the runs of the sweep, read from their Monitor CSVs."""

    def __init__(self, specs: Sequence[RunSpec], enabled: bool) -> None:
        from tqdm import tqdm

        self.specs = list(specs)
        budgets = [spec.episodes for spec in self.specs]
        total = None if any(b is None for b in budgets) else sum(b for b in budgets if b is not None)
        self.bar = tqdm(total=total, unit="episode", desc="sweep", disable=not enabled, file=sys.stderr)
        self.refresh()

    def refresh(self) -> None:
        done = sum(episodes_logged(RunPaths(spec.run_dir).monitor) for spec in self.specs)
        self.bar.update(done - self.bar.n)

    def report(self, outcome: Outcome) -> None:
        self.refresh()
        self.bar.write(f"{outcome.spec.run_dir}: {outcome.message}", file=sys.stderr)

    def close(self) -> None:
        self.refresh()
        self.bar.close()


def run_local(
    specs: Sequence[RunSpec], workers: int, on_outcome: Callable[[Outcome], None], tick: Callable[[], None]
) -> list[Outcome]:
    """Run ``specs`` on a pool of ``workers`` spawned processes."""
    outcomes: list[Outcome] = []
    context = get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_pin_torch_thread) as pool:
        pending: set[Future[Outcome]] = {pool.submit(_run_guarded, spec) for spec in specs}
        while pending:
            done, pending = wait(pending, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED)
            for future in done:
                outcomes.append(future.result())
                on_outcome(outcomes[-1])
            tick()
    return outcomes


def run_ray(
    specs: Sequence[RunSpec], address: str | None, on_outcome: Callable[[Outcome], None], tick: Callable[[], None]
) -> list[Outcome]:
    """Run ``specs`` as one-CPU Ray tasks on the cluster at ``address`` (None: start a local one)."""
    try:
        import ray
    except ImportError:
        raise SystemExit('--backend ray needs Ray: pip install "auvbench[ray]"') from None
    started_here = not ray.is_initialized()
    if started_here:
        try:
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
        except ConnectionError as error:
            raise SystemExit(
                f"--address {address}: no Ray cluster to join ({error}); start one with "
                "`ray start --head` or leave --address out to start a local one"
            ) from None
    try:
        task = ray.remote(num_cpus=1)(_run_guarded)
        pending: dict[Any, RunSpec] = {task.remote(spec): spec for spec in specs}
        outcomes: list[Outcome] = []
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=POLL_SECONDS)
            for ref in ready:
                spec = pending.pop(ref)
                try:
                    outcomes.append(ray.get(ref))
                except ray.exceptions.RayError as error:  # a lost worker or node: report the run as failed
                    outcomes.append(Outcome(spec, f"failed: {type(error).__name__}: {error}", failed=True))
                on_outcome(outcomes[-1])
            tick()
        return outcomes
    finally:
        if started_here:
            ray.shutdown()


def sweep(
    specs: Sequence[RunSpec],
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
) -> list[Outcome]:
    """Bring every run of ``specs`` to completion; complete ones are reported as skipped without a worker."""
    specs = [replace(spec, out=Path(spec.out).resolve()) for spec in specs]
    bar = Progress(specs, progress)
    outcomes = []
    for spec in specs:
        if is_complete(spec):
            outcomes.append(Outcome(spec, "skipped (complete)"))
            bar.report(outcomes[-1])
    todo = [spec for spec in specs if not is_complete(spec)]
    try:
        if not todo:
            return outcomes
        if backend == "local":
            outcomes += run_local(todo, workers or os.cpu_count() or 1, bar.report, bar.refresh)
        elif backend == "ray":
            outcomes += run_ray(todo, address, bar.report, bar.refresh)
        else:
            raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
        return outcomes
    finally:
        bar.close()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.sweep",
        description="Train and evaluate every (algo, scenario, seed) run, skipping complete runs and "
        "resuming interrupted ones.",
    )
    parser.add_argument(
        "--algos", nargs="+", default=["all"], help=f"methods, or 'all' ({', '.join(sorted(ALGORITHMS))})"
    )
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=["paper"],
        help="gym ids, or groups: paper (the 3 paper scenarios), random, all",
    )
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2], help="seeds (default 0 1 2)")
    parser.add_argument("--backend", choices=["local", "ray"], default="local", help="where runs execute")
    parser.add_argument("--workers", type=int, help="local worker processes (default: number of cores)")
    parser.add_argument("--address", help="Ray cluster address, e.g. auto (default: start a local Ray)")
    add_run_options(parser)
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return parser


def specs_from_args(args: argparse.Namespace) -> list[RunSpec]:
    """Every (scenario, algo, seed) RunSpec the arguments ask for."""
    algos = expand(args.algos, {"all": list(ALGORITHMS)})
    for algo in algos:
        if algo not in ALGORITHMS:
            raise ValueError(f"--algos: unknown method {algo!r}; choose from {sorted(ALGORITHMS)} or all")
    episodes = args.episodes
    if episodes is None and args.timesteps is None:
        episodes = PAPER_EPISODES
    return [
        RunSpec(
            algo=algo,
            scenario=scenario,
            seed=seed,
            out=args.out,
            episodes=episodes,
            timesteps=args.timesteps,
            checkpoint_every=args.checkpoint_every,
            env_kwargs=dict(args.env_kwargs),
            tag=args.tag,
            config_dir=args.config_dir,
            evaluate=not args.no_evaluate,
            heldout_every=args.heldout_every,
            heldout_seeds=args.heldout_seeds,
        )
        for scenario in expand(args.scenarios, SCENARIO_GROUPS)
        for algo in algos
        for seed in args.seeds
    ]


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        specs = specs_from_args(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    outcomes = sweep(specs, args.backend, args.workers, args.address, progress=not args.no_progress)
    failed = [outcome for outcome in outcomes if outcome.failed]
    elsewhere = [outcome for outcome in outcomes if outcome.message == LOCKED]
    done = len(outcomes) - len(failed) - len(elsewhere)
    still = f"{len(elsewhere)} still training in another process (locked), " if elsewhere else ""
    print(f"{done} of {len(outcomes)} runs done, {still}{len(failed)} failed, {time.perf_counter() - start:.0f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
