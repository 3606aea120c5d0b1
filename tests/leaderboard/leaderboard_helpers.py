"""Small leaderboard repositories built in ``tmp_path``: real files, real sha256, known numbers."""

from __future__ import annotations

import copy
import hashlib
import json
import struct
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from auvbench.leaderboard.build import TABLE_END, TABLE_START
from auvbench.leaderboard.validate import Registered

REGISTRY = {"SingleObstacle": Registered(0, randomised=False), "RandomStatic": Registered(0, randomised=True)}
README_TEXT = f"# Leaderboard\n\nIntro kept as is.\n\n{TABLE_START}\nold table\n{TABLE_END}\n\nFooter kept too.\n"


def write_file(root: Path, rel: str, content: bytes) -> dict[str, str]:
    """Write ``content`` at ``root/rel``; its ``{path, sha256}`` reference."""
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(content)
    return {"path": rel, "sha256": hashlib.sha256(content).hexdigest()}


def tiny_png(shade: int) -> bytes:
    """A real 24x16 RGB PNG of one colour (``shade`` picks it), so pages can show a figure."""
    row = b"\x00" + bytes([(40 * shade) % 256, 120, 200]) * 24
    chunks = [
        (b"IHDR", struct.pack(">IIBBBBB", 24, 16, 8, 2, 0, 0, 0)),
        (b"IDAT", zlib.compress(row * 16)),
        (b"IEND", b""),
    ]
    body = b"".join(
        struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data)) for kind, data in chunks
    )
    return b"\x89PNG\r\n\x1a\n" + body


def per_agent_record(path: str, success: bool) -> dict[str, Any]:
    """The evaluator's per-agent summary of one 120-step evaluation episode (numbers made up, consistent)."""
    episode = {
        "seed": 10_000,
        "success": success,
        "collision": not success,
        "out_of_bounds": False,
        "min_distance": [4.5],
        "min_clearance": [3.0],
        "unsafe_steps": 0,
        "path_length": 96.0,
        "episode_length": 120,
        "episode_return": -50.0,
        "reward_per_step": -50.0 / 120,
        "trigger_rate": 0.1,
        "trajectory": None,
    }
    return {
        "path": path,
        "algo": "sac",
        "final_success": float(success),
        "mean_return": -50.0,
        "mean_reward_per_step": -50.0 / 120,
        "collision_rate": float(not success),
        "out_of_bounds_rate": 0.0,
        "min_distance": [4.5],
        "mean_min_clearance": 3.0,
        "mean_unsafe_steps": 0.0,
        "mean_path_length": 96.0,
        "mean_episode_length": 120.0,
        "mean_trigger_rate": 0.1,
        "episodes": [episode],
    }


def result_block(root: Path, folder: str, n_runs: int = 3, success_count: int = 2) -> dict[str, Any]:
    """An evaluator result block whose agents and Monitor logs exist under ``root/folder``."""
    agents = [
        {**write_file(root, f"{folder}/seed{i}/agent.zip", f"agent {folder} {i}".encode()), "algo": "sac"}
        for i in range(n_runs)
    ]
    logs = [
        {
            **write_file(root, f"{folder}/seed{i}/monitor.csv", f"monitor {folder} {i}".encode()),
            "episodes": 500,
            "total_steps": 60_000 + i,
            "steps_to_convergence": 1000 * (i + 1),
        }
        for i in range(n_runs)
    ]
    return {
        "schema_version": 1,
        "scenario": {
            "id": "auvbench/SingleObstacle-v0",
            "name": "SingleObstacle",
            "version": 0,
            "randomised": False,
            "layout": {"target": [95.0, 0.0]},
        },
        "auvbench": {"version": "0.1.0", "commit": "0123456789abcdef0123456789abcdef01234567"},
        "evaluation": {"seeds": [10_000], "episodes_per_agent": 1, "deterministic": True, "env_kwargs": {}},
        "agents": agents,
        "logs": logs,
        "per_agent": [per_agent_record(agents[i]["path"], i < success_count) for i in range(n_runs)],
        "metrics": {
            "n_runs": n_runs,
            "success_count": success_count,
            "mean_min_distance": [4.5],
            "mean_min_clearance": 3.0,
            "median_steps_to_convergence": 2000.0,
            "iqm_final_success": {"value": success_count / n_runs, "ci95": [0.0, 1.0]},
            "iqm_return": {"value": -50.0, "ci95": [-60.0, -40.0]},
            "learning_curve": {
                "episodes": [1, 2],
                "mean": [-1.0, -0.5],
                "ci95_low": [-1.2, -0.7],
                "ci95_high": [-0.8, -0.3],
            },
        },
    }


def submission(root: Path, name: str, **metrics: Any) -> dict[str, Any]:
    """A valid submission dict for method ``name``; ``metrics`` override the result's metrics."""
    folder = f"leaderboard/submissions/{name.lower()}"
    result = result_block(root, folder)
    result["metrics"].update(metrics)
    figure = write_file(root, f"{folder}/learning_curve.png", tiny_png(len(name)))
    return {
        "schema_version": 1,
        "method": {"name": name, "description": f"{name}, trained with the event-triggered reward"},
        "submitter": {"name": "Ada Lovelace", "contact": "ada@example.org"},
        "date": "2026-12-01",
        "links": [{"label": "code", "url": "https://example.org/code"}],
        "protocol": {"name": "paper-500-episodes", "episodes": 500, "timesteps": None},
        "seeds": [0, 1, 2],
        "result": result,
        "figures": [{**figure, "kind": "learning_curve", "caption": "learning curve"}],
    }


def save(root: Path, name: str, data: Any) -> Path:
    """Write a submission file ``leaderboard/submissions/<name>.json``."""
    path = root / "leaderboard" / "submissions" / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2), encoding="utf-8")
    return path


# (name, success_count, mean_min_distance, median steps) -> expected rank, worked out by hand:
# more successes first; then the larger distance to the closest obstacle; then fewer steps; null last.
RANKING_CASE = [
    ("Alpha", 2, [4.0, 5.0], 3000.0, 4),
    ("Bravo", 3, [2.5], 9000.0, 1),
    ("Charlie", 2, [4.5], 5000.0, 2),
    ("Delta", 2, [4.0], 1000.0, 3),
    ("Echo", 2, [6.0, 4.0], 3000.0, 4),
    ("Foxtrot", 2, [4.0], None, 6),
]


def make_ranking_case(make_submission) -> None:
    """Write the submissions of :data:`RANKING_CASE`."""
    for name, successes, distance, steps, _ in RANKING_CASE:
        make_submission(
            name,
            success_count=successes,
            mean_min_distance=distance,
            median_steps_to_convergence=steps,
        )


def reproduces(result: Mapping[str, Any], root: Path) -> dict[str, Any]:
    """An evaluator whose re-evaluation gives every claimed number: each entry verifies (and so is ranked)."""
    return copy.deepcopy(dict(result))
