"""Small leaderboard repositories built in ``tmp_path``: real files, real sha256, known numbers."""

from __future__ import annotations

import hashlib
import json
import struct
import zlib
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
        "per_agent": [
            {"path": agents[i]["path"], "algo": "sac", "final_success": float(i < success_count), "mean_return": -50.0}
            for i in range(n_runs)
        ],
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
