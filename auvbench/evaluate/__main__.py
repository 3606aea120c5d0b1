"""``python -m auvbench.evaluate``: score agents (SB3 zips, ONNX models) on a scenario, or on every one that fits
(SPEC §7).

Examples::

    python -m auvbench.evaluate agent.zip      # every current scenario whose spaces fit: one table row each
    python -m auvbench.evaluate policy.onnx --scenario auvbench/RandomStatic-v1 --out result.json
    python -m auvbench.evaluate agent.zip --scenario auvbench/MultiObstacle-v0 --out result.json \\
        --plots figures/
    python -m auvbench.evaluate runs/seed0/agent.zip runs/seed1/agent.zip \\
        --scenario auvbench/MultiObstacle-v0 --logs 'runs/seed*/monitor.csv' --out entry.json

The terminal shows a short table (scenario, success, mean minimum clearance, detection rate, episodes); the
JSON goes to ``--out`` (or to stdout with ``--json``).

Exit status 0 on success, 1 with a one-line reason on stderr on any failure, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import glob
import sys
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym

from auvbench.cli_args import parse_env_kwarg
from auvbench.evaluate.agents import evaluate_agent_files
from auvbench.evaluate.loading import ALGO_FAMILIES, is_onnx_path, load_agent
from auvbench.evaluate.result import dumps_result, write_result
from auvbench.evaluate.summary import fitting_scenarios, format_table, summary_document, summary_row
from auvbench.extras import require_extra
from auvbench.files import write_atomic
from auvbench.scenarios import Scenario, get


def parse_seeds(text: str) -> list[int]:
    """``"10000:10100"`` (half-open range), ``"1,5,9"``, or a comma list mixing both."""
    seeds: list[int] = []
    for part in text.split(","):
        start, colon, stop = part.strip().partition(":")
        try:
            seeds.extend(range(int(start), int(stop)) if colon else [int(start)])
        except ValueError:
            raise argparse.ArgumentTypeError(f"--seeds: {part!r} is neither an int nor a start:stop range") from None
    if not seeds:
        raise argparse.ArgumentTypeError(f"--seeds: {text!r} selects no seeds")
    return seeds


def positive_int(text: str) -> int:
    """An int >= 1 (``--episodes``)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an int, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def expand_logs(patterns: Sequence[str]) -> list[str]:
    """Every file matching each glob pattern, sorted per pattern; a pattern matching nothing is an error."""
    paths: list[str] = []
    for pattern in patterns:
        matches = sorted(glob.glob(pattern))
        if not matches:
            raise FileNotFoundError(f"--logs: {pattern!r} matches no file")
        paths.extend(matches)
    return paths


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m auvbench.evaluate",
        description="Evaluate agents on an auvbench scenario (or, without --scenario, on every current scenario "
        "whose spaces fit them), print a summary table and write the SPEC §7 metrics as JSON with --out (and "
        "optionally the paper's figures). An agent is a Stable-Baselines3 zip or an ONNX model (*.onnx: one "
        "float32 input [batch, obs_dim], one output [batch, act_dim]; needs the onnx extra). Agent files are "
        "untrusted: a zip's JSON and weights are read, never unpickled, unless --trust is given; an ONNX graph "
        "is checked (operator allow-list, no external data, bounded size) and run by ONNX Runtime.",
    )
    parser.add_argument(
        "agents",
        nargs="+",
        metavar="AGENT",
        help="SB3 agent zips or ONNX models (*.onnx), one per training run; zips and ONNX files may be mixed",
    )
    parser.add_argument(
        "--scenario",
        help="registered scenario id, e.g. auvbench/MultiObstacle-v0 (a bare name means its newest version); "
        "default: every current scenario whose observation and action spaces fit the agents",
    )
    parser.add_argument(
        "--logs",
        nargs="+",
        default=[],
        metavar="PATTERN",
        help="SB3 Monitor CSVs of the runs (recorded with info_keywords=('is_success', 'layout_seed'); the "
        "leaderboard needs the layout seeds on random scenarios); glob patterns accepted; used for "
        "steps_to_convergence and the learning curve",
    )
    parser.add_argument(
        "--out",
        type=Path,
        help="where to write the result JSON (without --scenario: the summary and every scenario's result)",
    )
    parser.add_argument("--json", action="store_true", help="print the JSON to stdout instead of the table")
    parser.add_argument("--plots", type=Path, metavar="DIR", help="write the figures as PNGs into DIR")
    parser.add_argument(
        "--algo",
        choices=sorted(ALGO_FAMILIES),
        help="the agents' algorithm; default: read from each zip (state-dict and data keys); for an ONNX model a "
        "label (checked against the auvbench.algo metadata that python -m auvbench.export writes)",
    )
    parser.add_argument(
        "--episodes",
        type=positive_int,
        help="episodes per agent, on the first held-out test seeds 10000, 10001, ... (default: the scenario's "
        "leaderboard protocol: 1 on a fixed scenario, 100 test seeds on a random v0 one, all 1000 from v1 on; "
        "any other count is marked 'not a leaderboard protocol' in the result)",
    )
    parser.add_argument(
        "--seeds",
        type=parse_seeds,
        help="explicit reset seeds instead of --episodes, e.g. 10000:10100 or 10000,10007 (for local use: "
        "unless they are the canonical seeds the result is marked 'not a leaderboard protocol')",
    )
    parser.add_argument(
        "--trust",
        action="store_true",
        help="load the zips with SB3's own load (UNPICKLES them: only for your own files; ONNX models are always "
        "checked)",
    )
    parser.add_argument(
        "--env-kwarg",
        dest="env_kwargs",
        action="append",
        type=parse_env_kwarg,
        default=[],
        metavar="KEY=VALUE",
        help="keyword argument of the env (repeatable), value as JSON, e.g. observation=oracle, "
        "reward=plain, obstacle_slots=3, 'current=[0.2, 1.57]'",
    )
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return parser


def run(args: argparse.Namespace) -> None:
    """Evaluate, print the summary (or the JSON with --json), write the result and the plots."""
    require_extra("eval", "python -m auvbench.evaluate")
    if any(is_onnx_path(path) for path in args.agents):
        require_extra("onnx", "python -m auvbench.evaluate with an ONNX agent")
    import torch

    # one observation at a time through a small MLP: extra intra-op threads only add synchronisation
    # (22x slower on a busy 2-core machine, same actions)
    torch.set_num_threads(1)
    if args.scenario is None:
        run_every_fitting_scenario(args)
        return
    result = evaluate_agent_files(
        args.agents,
        args.scenario,
        seeds=args.seeds,
        n_episodes=args.episodes,
        env_kwargs=dict(args.env_kwargs),
        algo=args.algo,
        trust=args.trust,
        log_paths=expand_logs(args.logs),
        progress=not args.no_progress,
    )
    if args.out is not None:
        write_result(result, args.out)
    sys.stdout.write(dumps_result(result) if args.json else format_table([summary_row(result)]))
    if args.plots is not None:
        from auvbench.evaluate.plots import save_figures

        save_figures(result, args.plots)
        scenario = get(args.scenario)
        if scenario.randomised:
            save_test_seed_trajectories(args, scenario)


def run_every_fitting_scenario(args: argparse.Namespace) -> None:
    """No ``--scenario``: every current scenario whose spaces fit the agents, one summary row each."""
    for flag, value in (("--logs", args.logs), ("--plots", args.plots)):
        if value:
            raise ValueError(f"{flag} needs --scenario (logs and figures belong to one scenario)")
    env_kwargs = dict(args.env_kwargs)
    results = [
        evaluate_agent_files(
            args.agents,
            scenario,
            seeds=args.seeds,
            n_episodes=args.episodes,
            env_kwargs=env_kwargs,
            algo=args.algo,
            trust=args.trust,
            progress=not args.no_progress,
        )
        for scenario in fitting_scenarios(args.agents, env_kwargs)
    ]
    rows = [summary_row(result) for result in results]
    document = dumps_result(summary_document(rows, results))
    if args.out is not None:
        write_atomic(args.out, document)
    sys.stdout.write(document if args.json else format_table(rows))


def save_test_seed_trajectories(args: argparse.Namespace, scenario: Scenario) -> Path:
    """``test_seed_trajectories.png`` of a random scenario: the agents rolled out again on the first test seeds."""
    from auvbench.evaluate.plots import run_label
    from auvbench.evaluate.test_seed_figure import plot_test_seed_trajectories

    env_kwargs = dict(args.env_kwargs)
    env = gym.make(scenario.gym_id, **env_kwargs)
    spaces = env.observation_space, env.action_space
    env.close()
    policies = [
        (run_label(i, path), load_agent(path, *spaces, algo=args.algo, trust=args.trust).policy)
        for i, path in enumerate(args.agents)
    ]
    return plot_test_seed_trajectories(
        policies, scenario, args.plots / "test_seed_trajectories.png", env_kwargs=env_kwargs
    )


def _one_line(error: BaseException) -> str:
    text = error.args[0] if isinstance(error, KeyError) and error.args else str(error)
    return " ".join(str(text).split()) or type(error).__name__


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        run(args)
    except Exception as error:  # the CLI boundary: any failure becomes one line and a non-zero status
        print(f"auvbench.evaluate: error: {_one_line(error)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
