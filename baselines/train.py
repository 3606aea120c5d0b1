"""``python -m baselines.train``: one training run of one method on one scenario and seed (SPEC §8).

    python -m baselines.train --algo et-sac-ere --scenario auvbench/SingleObstacle-v0 --seed 0 --out runs/

The run folder ``<out>/<scenario name>/<algo>/seed<seed>/`` receives

- ``config.yml``: the resolved hyperparameters, budget, env kwargs and library versions;
- ``monitor.csv``: SB3's Monitor log, with ``is_success`` and each episode's ``layout_seed`` for auvbench
  scenarios (the seed lets the leaderboard check that no training episode used a held-out test layout);
- ``checkpoints/``: the latest checkpoint (model, replay buffer, episode count), see ``baselines.checkpoint``;
- ``agent.zip``: the final agent without optimizer state, loadable with stock ``SAC``/``PPO``;
- ``training.json``: episodes, timesteps and wall time of the training;
- ``result.json``: the verdict of ``python -m auvbench.evaluate`` (auvbench scenarios only).

Running the same command again skips a complete run, evaluates a trained one and resumes an
interrupted one from its latest checkpoint; a run another process is training (it holds ``<run>/.lock``,
see ``baselines.run_lock``) is skipped. Default budget: the paper's 500 episodes, each cut by the
env's TimeLimit (300 steps for the paper scenarios). Seeding is deterministic (Python, numpy, torch,
action space, env) and torch runs on one thread so that parallel runs share the cores.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import platform
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import set_random_seed

from auvbench.cli_args import parse_env_kwarg
from auvbench.files import write_atomic
from baselines.algorithms import ALGORITHMS, EVALUATOR_ALGOS, get_algorithm
from baselines.callbacks import TrainingProtocol
from baselines.checkpoint import latest_checkpoint, load_checkpoint, save_final_agent
from baselines.config import CONFIG_DIR, load_hyperparameters, n_envs_of, split_hyperparameters
from baselines.heldout import DEFAULT_SEEDS, HeldOutCurve, truncate_curve
from baselines.run_lock import RunLockedError, run_lock

PAPER_EPISODES = 500
"""Episodes per run in the paper's protocol (SPEC §8)."""


@dataclass(frozen=True)
class RunSpec:
    """One training run."""

    algo: str
    """method: et-ppo, et-sac, et-sac-per or et-sac-ere"""
    scenario: str
    """registered gym id, e.g. auvbench/SingleObstacle-v0 (any registered id works, e.g. Pendulum-v1)"""
    seed: int
    """seed of Python, numpy, torch, the action space and the env"""
    out: Path = Path("runs")
    """root folder of the runs"""
    episodes: int | None = PAPER_EPISODES
    """episode budget (None: timesteps only)"""
    timesteps: int | None = None
    """timestep budget (None: episodes × the env's max episode steps)"""
    checkpoint_every: int = 50
    """episodes between checkpoints"""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    """keyword arguments of the env (ablations: observation, reward, ...), recorded in config.yml"""
    tag: str | None = None
    """suffix of the method folder (``<algo>-<tag>``) that keeps ablation runs apart"""
    config_dir: Path = CONFIG_DIR
    """folder of the <algo>.yml hyperparameter files"""
    evaluate: bool = True
    """run auvbench's evaluator after training"""
    heldout_every: int | None = None
    """env steps between held-out evaluations of a random scenario (``heldout.csv``; None: no curve)"""
    heldout_seeds: int = DEFAULT_SEEDS
    """held-out test seeds per evaluation of the curve"""

    def __post_init__(self) -> None:
        get_algorithm(self.algo)
        if self.episodes is None and self.timesteps is None:
            raise ValueError("RunSpec: give episodes, timesteps or both, got neither")
        if self.episodes is not None and self.episodes < 1:
            raise ValueError(f"RunSpec: episodes must be >= 1, got {self.episodes}")
        if self.timesteps is not None and self.timesteps < 1:
            raise ValueError(f"RunSpec: timesteps must be >= 1, got {self.timesteps}")
        if self.checkpoint_every < 1:
            raise ValueError(f"RunSpec: checkpoint_every must be >= 1, got {self.checkpoint_every}")
        if self.heldout_every is not None and self.heldout_every < 1:
            raise ValueError(f"RunSpec: heldout_every must be >= 1 env step, got {self.heldout_every}")
        if not 1 <= self.heldout_seeds <= 1000:
            raise ValueError(f"RunSpec: heldout_seeds must be in [1, 1000] (the test seeds), got {self.heldout_seeds}")

    @property
    def run_dir(self) -> Path:
        """``<out>/<scenario name>/<algo>[-<tag>]/seed<seed>``."""
        method = self.algo if self.tag is None else f"{self.algo}-{self.tag}"
        return Path(self.out) / self.scenario.split("/")[-1] / method / f"seed{self.seed}"


@dataclass(frozen=True)
class RunPaths:
    """The files of one run folder."""

    root: Path

    @property
    def config(self) -> Path:
        return self.root / "config.yml"

    @property
    def monitor(self) -> Path:
        return self.root / "monitor.csv"

    @property
    def checkpoints(self) -> Path:
        return self.root / "checkpoints"

    @property
    def agent(self) -> Path:
        return self.root / "agent.zip"

    @property
    def training(self) -> Path:
        return self.root / "training.json"

    @property
    def result(self) -> Path:
        return self.root / "result.json"

    @property
    def heldout(self) -> Path:
        return self.root / "heldout.csv"


def is_auvbench(scenario: str) -> bool:
    """Whether ``scenario`` is one of auvbench's ids (which carry ``is_success`` and can be evaluated)."""
    return scenario.startswith("auvbench/")


def evaluator_available() -> bool:
    """Whether ``auvbench.evaluate``'s command line can be imported here."""
    try:
        return importlib.util.find_spec("auvbench.evaluate.__main__") is not None
    except ModuleNotFoundError:
        return False


def is_trained(paths: RunPaths) -> bool:
    """``agent.zip`` and ``training.json`` both written: a run killed between the two (the agent is saved first)
    trains again, resuming from its last checkpoint, rather than being evaluated without its training record."""
    return paths.agent.is_file() and paths.training.is_file()


def is_complete(spec: RunSpec) -> bool:
    """Trained (:func:`is_trained`) and, where the evaluator scores the scenario, evaluated (``result.json``);
    a run on a scenario it does not score (e.g. Pendulum-v1) is complete once trained."""
    paths = RunPaths(spec.run_dir)
    return is_trained(paths) and (paths.result.is_file() or not (spec.evaluate and is_auvbench(spec.scenario)))


def episodes_logged(monitor: Path) -> int:
    """Rows (finished episodes) of an SB3 Monitor CSV; 0 if it does not exist yet."""
    if not monitor.is_file():
        return 0
    with monitor.open(encoding="utf-8") as stream:
        return max(sum(1 for _ in stream) - 2, 0)


def truncate_monitor(monitor: Path, episodes: int) -> None:
    """Keep the header and the first ``episodes`` rows: the episodes a checkpoint knows about."""
    lines = monitor.read_text(encoding="utf-8").splitlines(keepends=True)
    if len(lines) < 2 + episodes:
        raise ValueError(f"{monitor}: has {len(lines) - 2} episodes, the checkpoint needs {episodes}")
    write_atomic(monitor, "".join(lines[: 2 + episodes]))


def make_env(spec: RunSpec, monitor: Path | None, append: bool = False, n_envs: int = 1) -> Any:
    """The training env, wrapped in SB3's Monitor writing ``monitor`` (appending when resuming); with ``n_envs``
    > 1 ``auvbench.sb3.make_vec_env``, whose episode records go to the same one CSV (SB3 seeds it from the run's
    seed as it seeds one env: sub-env i gets seed + i)."""
    if is_auvbench(spec.scenario):
        importlib.import_module("auvbench")
    if n_envs > 1:
        if not is_auvbench(spec.scenario):
            raise ValueError(f"n_envs = {n_envs} needs an auvbench scenario (auvbench.sb3), got {spec.scenario}")
        from auvbench.sb3 import make_vec_env

        file = None if monitor is None else str(monitor)
        return make_vec_env(spec.scenario, n_envs, monitor_file=file, override_existing=not append, **spec.env_kwargs)
    env = gym.make(spec.scenario, **spec.env_kwargs)
    if monitor is None:
        return env
    keywords = ("is_success", "layout_seed") if is_auvbench(spec.scenario) else ()
    return Monitor(env, str(monitor), info_keywords=keywords, override_existing=not append)


def resolve_budget(spec: RunSpec, max_episode_steps: int | None) -> tuple[int | None, int]:
    """(episode budget, timestep cap): the cap defaults to episodes × the env's max episode steps."""
    if spec.timesteps is not None:
        return spec.episodes, spec.timesteps
    if max_episode_steps is None:
        raise ValueError(f"{spec.scenario} has no TimeLimit: give --timesteps")
    assert spec.episodes is not None
    return spec.episodes, spec.episodes * max_episode_steps


def _yaml_ready(value: Any) -> Any:
    if isinstance(value, dict):
        return {key: _yaml_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_yaml_ready(item) for item in value]
    return value


def resolved_config(spec: RunSpec, hyperparameters: dict[str, Any], max_episode_steps: int | None) -> dict[str, Any]:
    """What ``config.yml`` records: everything that determines the run."""
    episodes, timesteps = resolve_budget(spec, max_episode_steps)
    return {
        "algo": spec.algo,
        "algorithm_class": get_algorithm(spec.algo).__name__,
        "scenario": spec.scenario,
        "seed": spec.seed,
        "episodes": episodes,
        "timesteps": timesteps,
        "max_episode_steps": max_episode_steps,
        "checkpoint_every": spec.checkpoint_every,
        "env_kwargs": _yaml_ready(spec.env_kwargs),
        "hyperparameters": _yaml_ready(hyperparameters),
        "torch_threads": 1,
    }


def _versions() -> dict[str, str]:
    versions = {
        "python": platform.python_version(),
        "stable_baselines3": stable_baselines3.__version__,
        "torch": str(torch.__version__),
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
    }
    if importlib.util.find_spec("auvbench") is not None:
        versions["auvbench"] = importlib.import_module("auvbench").__version__
    return versions


def write_config(paths: RunPaths, config: dict[str, Any], resuming: bool) -> None:
    """Write ``config.yml``; a resumed run must match the recorded one key by key."""
    if resuming and paths.config.is_file():
        recorded = yaml.safe_load(paths.config.read_text(encoding="utf-8"))
        changed = sorted(key for key in config if recorded.get(key) != config[key])
        if changed:
            raise ValueError(
                f"{paths.config}: the run was started with other settings ({', '.join(changed)}); "
                "use another --out or delete the run folder"
            )
        return
    document = dict(config, versions=_versions())
    write_atomic(paths.config, yaml.safe_dump(document, sort_keys=False))


def resume_seed(seed: int, episodes_done: int) -> int:
    """Seed of a run resumed after ``episodes_done`` episodes: deterministic, distinct from the start's."""
    return int(np.random.SeedSequence([seed, episodes_done]).generate_state(1)[0])


def train(spec: RunSpec, on_episode: Callable[[int], None] | None = None) -> dict[str, Any]:
    """Train (or resume) the run and save ``agent.zip`` and ``training.json``; returns training.json's content."""
    torch.set_num_threads(1)
    paths = RunPaths(spec.run_dir)
    paths.root.mkdir(parents=True, exist_ok=True)
    cls = get_algorithm(spec.algo)
    hyperparameters = load_hyperparameters(spec.algo, spec.scenario, spec.config_dir)
    policy, _, kwargs = split_hyperparameters(hyperparameters)
    n_envs = n_envs_of(hyperparameters)

    probe = make_env(spec, None)
    max_episode_steps = probe.spec.max_episode_steps if probe.spec is not None else None
    probe.close()
    episodes, timesteps = resolve_budget(spec, max_episode_steps)

    checkpoint = latest_checkpoint(paths.checkpoints)
    write_config(paths, resolved_config(spec, hyperparameters, max_episode_steps), resuming=checkpoint is not None)
    if checkpoint is not None:
        truncate_monitor(paths.monitor, checkpoint.episodes_done)
        env = make_env(spec, paths.monitor, append=True, n_envs=n_envs)
        model = load_checkpoint(cls, checkpoint, env)
        model.set_random_seed(resume_seed(spec.seed, checkpoint.episodes_done))
        episodes_done = checkpoint.episodes_done
        truncate_curve(paths.heldout, model.num_timesteps)
    else:
        shutil.rmtree(paths.checkpoints, ignore_errors=True)
        paths.heldout.unlink(missing_ok=True)
        set_random_seed(spec.seed)
        env = make_env(spec, paths.monitor, n_envs=n_envs)
        model = cls(policy, env, seed=spec.seed, device="cpu", verbose=0, **kwargs)
        episodes_done = 0

    protocol = TrainingProtocol(
        episodes, timesteps, paths.checkpoints, spec.checkpoint_every, episodes_done, on_episode
    )
    callbacks: list[BaseCallback] = [protocol]
    if spec.heldout_every is not None:
        callbacks.append(
            HeldOutCurve(
                paths.heldout, spec.scenario, spec.env_kwargs, spec.heldout_every, spec.heldout_seeds, episodes_done
            )
        )
    start_steps, start = model.num_timesteps, time.perf_counter()
    remaining = timesteps - model.num_timesteps
    if remaining > 0 and (episodes is None or episodes_done < episodes):
        model.learn(remaining, callback=CallbackList(callbacks), reset_num_timesteps=checkpoint is None)
    elapsed = time.perf_counter() - start
    env.close()
    if model.num_timesteps > timesteps:
        # PPO collects whole rollouts (n_steps x n_envs) before it checks the budget, so it can overshoot
        print(
            f"{spec.run_dir}: trained {model.num_timesteps} timesteps for a budget of {timesteps}: "
            f"{cls.__name__} stops only after a whole rollout",
            file=sys.stderr,
        )
    save_final_agent(model, paths.agent)
    summary = {
        "episodes": protocol.episodes_done,
        "timesteps": int(model.num_timesteps),
        "resumed_from_episode": None if checkpoint is None else checkpoint.episodes_done,
        "wall_time_s": round(elapsed, 3),
        "steps_per_second": round((model.num_timesteps - start_steps) / elapsed, 2) if elapsed > 0 else None,
    }
    write_atomic(paths.training, json.dumps(summary, indent=2) + "\n")
    return summary


def shown_path(path: Path) -> str:
    """``path`` relative to the working directory when it lies inside it (as ``result.json`` records it), else
    as it is: a committed run then names its files without the machine's absolute prefix."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def evaluate(spec: RunSpec) -> bool:
    """Write ``result.json`` with ``python -m auvbench.evaluate``; False when not applicable or unavailable."""
    if not (spec.evaluate and is_auvbench(spec.scenario)) or not evaluator_available():
        return False
    from auvbench.evaluate.__main__ import main as evaluate_main

    paths = RunPaths(spec.run_dir)
    argv = [shown_path(paths.agent), "--scenario", spec.scenario, "--logs", shown_path(paths.monitor)]
    argv += ["--out", str(paths.result), "--algo", EVALUATOR_ALGOS[spec.algo], "--no-progress"]
    for key, value in spec.env_kwargs.items():
        argv += ["--env-kwarg", f"{key}={json.dumps(value)}"]
    status = evaluate_main(argv)
    if status != 0:
        raise RuntimeError(f"python -m auvbench.evaluate {' '.join(argv)} failed with exit status {status}")
    return True


LOCKED = "skipped (another process is training it)"
"""What :func:`run` returns for a run whose lock another process holds: not done, still training there."""


def run(spec: RunSpec, on_episode: Callable[[int], None] | None = None) -> str:
    """Bring a run to completion: skip, evaluate only, resume or train. Returns what it did."""
    if is_complete(spec):
        return "skipped (complete)"
    try:
        with run_lock(spec.run_dir):
            return _run_locked(spec, on_episode)
    except RunLockedError:
        return LOCKED


def _run_locked(spec: RunSpec, on_episode: Callable[[int], None] | None) -> str:
    """``run`` while holding the run folder's lock."""
    if is_complete(spec):
        return "skipped (complete)"
    paths = RunPaths(spec.run_dir)
    did = "trained before" if is_trained(paths) else "trained"
    if not is_trained(paths):
        summary = train(spec, on_episode)
        if summary["resumed_from_episode"] is not None:
            did = f"resumed from episode {summary['resumed_from_episode']}"
    if evaluate(spec):
        return f"{did}, result.json written"
    if spec.evaluate and is_auvbench(spec.scenario):
        return f"{did}; not evaluated: auvbench.evaluate is not importable"
    return did


def add_run_options(parser: argparse.ArgumentParser) -> None:
    """The options ``baselines.train`` and ``baselines.sweep`` share: output, budget, env kwargs, config, evaluation."""
    parser.add_argument("--out", type=Path, default=Path("runs"), help="root folder of the runs (default runs/)")
    parser.add_argument(
        "--episodes", type=int, help=f"episode budget per run (default {PAPER_EPISODES}, or none with --timesteps)"
    )
    parser.add_argument(
        "--timesteps",
        type=int,
        help="timestep budget per run (default episodes × max episode steps); PPO finishes its last rollout of "
        "n_steps, so it may train more (4096 for 3000 with n_steps=2048): training.json records the steps trained",
    )
    parser.add_argument("--checkpoint-every", type=int, default=50, help="episodes between checkpoints")
    parser.add_argument(
        "--env-kwarg",
        dest="env_kwargs",
        action="append",
        type=parse_env_kwarg,
        default=[],
        metavar="KEY=VALUE",
        help="env keyword argument (repeatable), VALUE as JSON, e.g. reward=plain",
    )
    parser.add_argument("--tag", help="suffix of the method folder, for ablation runs (<algo>-<tag>)")
    parser.add_argument("--config-dir", type=Path, default=CONFIG_DIR, help="folder of the <algo>.yml files")
    parser.add_argument("--no-evaluate", action="store_true", help="skip auvbench.evaluate after training")
    parser.add_argument(
        "--heldout-every",
        type=int,
        metavar="STEPS",
        help="score the deterministic policy on held-out test seeds every STEPS env steps into heldout.csv "
        "(random scenarios; default: no curve)",
    )
    parser.add_argument(
        "--heldout-seeds",
        type=int,
        default=DEFAULT_SEEDS,
        help=f"held-out test seeds per evaluation of the curve (default {DEFAULT_SEEDS}, from 10000 on)",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.train",
        description="Train one baseline run (SPEC §8) into <out>/<scenario>/<algo>/seed<k>/, resuming it "
        "from its latest checkpoint if it was interrupted, then evaluate it with auvbench.evaluate.",
    )
    parser.add_argument("--algo", required=True, choices=sorted(ALGORITHMS), help="the method")
    parser.add_argument("--scenario", required=True, help="gym id, e.g. auvbench/SingleObstacle-v0")
    parser.add_argument("--seed", type=int, required=True, help="seed of numpy, torch and the env")
    add_run_options(parser)
    parser.add_argument("--progress", action="store_true", help="show a progress bar of episodes")
    return parser


def spec_from_args(args: argparse.Namespace) -> RunSpec:
    """The RunSpec of parsed command-line arguments (episodes default to the paper's unless only
    --timesteps is given)."""
    episodes = args.episodes
    if episodes is None and args.timesteps is None:
        episodes = PAPER_EPISODES
    return RunSpec(
        algo=args.algo,
        scenario=args.scenario,
        seed=args.seed,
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


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        spec = spec_from_args(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    bar = None
    if args.progress:
        from tqdm import tqdm

        bar = tqdm(total=spec.episodes, unit="episode", desc=str(spec.run_dir))
    on_episode = None if bar is None else (lambda n: bar.update(n - bar.n))
    outcome = run(spec, on_episode)
    if bar is not None:
        bar.close()
    print(f"{spec.run_dir}: {outcome}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
