"""Checkpoints that let an interrupted run resume where it stopped, and the small final agent zip.

A checkpoint is a folder ``checkpoints/ep<episodes>/`` holding the full SB3 model (``model.zip``, with
optimizer state), the replay buffer of off-policy methods (``replay_buffer.pkl``) and ``state.json``
(episodes and timesteps done). ``checkpoints/latest.json`` names the newest complete folder and is
replaced atomically after the folder is written, so a kill at any moment leaves the previous
checkpoint usable. These files are written by the run itself and read back only by it: SB3 unpickles
them on resume, which is why they are never loaded from anyone else.
"""

from __future__ import annotations

import json
import os
import shutil
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.save_util import recursive_getattr

from auvbench.files import write_atomic

LATEST = "latest.json"

FINAL_AGENT_EXCLUDE = (
    "ep_info_buffer",
    "ep_success_buffer",
    "_last_obs",
    "_last_episode_starts",
    "_last_original_obs",
)
"""Run-time state left out of the final ``agent.zip``: evaluation needs none of it."""


@dataclass(frozen=True)
class CheckpointState:
    """Where a checkpoint stands: finished episodes and environment steps."""

    episodes_done: int
    num_timesteps: int
    folder: Path


def save_checkpoint(model: BaseAlgorithm, checkpoints: Path, episodes_done: int) -> CheckpointState:
    """Write checkpoint ``ep<episodes_done>`` (model, replay buffer, state), point ``latest.json`` at it,
    then delete the older checkpoint folders."""
    name = f"ep{episodes_done:06d}"
    folder = checkpoints / name
    staging = checkpoints / f".{name}.partial"
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    model.save(staging / "model.zip")
    if isinstance(model, OffPolicyAlgorithm):
        model.save_replay_buffer(staging / "replay_buffer.pkl")
    state = {"episodes_done": episodes_done, "num_timesteps": int(model.num_timesteps)}
    (staging / "state.json").write_text(json.dumps(state, indent=2) + "\n", encoding="utf-8")
    shutil.rmtree(folder, ignore_errors=True)
    os.replace(staging, folder)
    write_atomic(checkpoints / LATEST, json.dumps({"folder": name}) + "\n")
    for old in checkpoints.iterdir():
        if old.is_dir() and old.name != name:
            shutil.rmtree(old, ignore_errors=True)
    return CheckpointState(episodes_done, state["num_timesteps"], folder)


def latest_checkpoint(checkpoints: Path) -> CheckpointState | None:
    """The checkpoint ``latest.json`` points at, or None when there is none."""
    pointer = checkpoints / LATEST
    if not pointer.is_file():
        return None
    folder = checkpoints / json.loads(pointer.read_text(encoding="utf-8"))["folder"]
    state: dict[str, Any] = json.loads((folder / "state.json").read_text(encoding="utf-8"))
    return CheckpointState(int(state["episodes_done"]), int(state["num_timesteps"]), folder)


def load_checkpoint(cls: type[BaseAlgorithm], checkpoint: CheckpointState, env: Any) -> BaseAlgorithm:
    """Rebuild the model of ``checkpoint`` (and its replay buffer) on ``env``."""
    model = cls.load(checkpoint.folder / "model.zip", env=env, device="cpu")
    buffer = checkpoint.folder / "replay_buffer.pkl"
    if isinstance(model, OffPolicyAlgorithm):
        model.load_replay_buffer(buffer)
    return model


@contextmanager
def _without_optimizer_state(model: BaseAlgorithm) -> Iterator[None]:
    """Empty every optimizer's per-parameter state (Adam's moments) for the duration of the block.

    The optimizers' hyperparameters stay, so SB3's ``load`` still finds every object it expects.
    """
    optimizers = []
    for name in model._get_torch_save_params()[0]:
        attr = recursive_getattr(model, name)
        if isinstance(attr, th.optim.Optimizer):
            optimizers.append((attr, attr.state))
            attr.state = defaultdict(dict)
    try:
        yield
    finally:
        for optimizer, state in optimizers:
            optimizer.state = state


def save_final_agent(model: BaseAlgorithm, path: Path) -> None:
    """Save ``model`` to ``path`` atomically without optimizer moments or run-time buffers.

    The zip still loads with the stock SB3 class (``SAC.load`` / ``PPO.load``); training it further
    restarts Adam's moment estimates.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial.zip")
    with _without_optimizer_state(model):
        model.save(tmp, exclude=list(FINAL_AGENT_EXCLUDE))
    os.replace(tmp, path)
