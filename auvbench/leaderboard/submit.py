"""``new``: write a submission file around an evaluator result (SPEC §9), so nobody types sha256 by hand.

The result is referenced by path and sha256 (``result_file``); figures get their sha256 and a ``kind``
from their file name (the evaluator's ``--plots`` names: ``trajectories.png``, ``distances.png``,
``learning_curve.png``, ``steps_to_convergence.png``). The file written is then checked by ``validate``.
"""

from __future__ import annotations

import datetime
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auvbench.evaluate.loading import sha256_file
from auvbench.leaderboard.schema import SUBMISSION_SCHEMA_VERSION

FIGURE_KINDS = {
    "trajectories": "trajectory",
    "distances": "distance",
    "learning_curve": "learning_curve",
    "steps_to_convergence": "convergence",
}
"""Evaluator figure file stem -> the submission's figure ``kind``; any other name is ``other``."""


def repository_path(path: Path, root: Path) -> str:
    """``path`` relative to ``root``, POSIX style; ValueError naming it if it lies outside."""
    try:
        return Path(path).resolve().relative_to(Path(root).resolve()).as_posix()
    except ValueError:
        raise ValueError(f"{path} is not inside the repository root {root}") from None


def file_reference(path: Path, root: Path) -> dict[str, str]:
    """``{"path", "sha256"}`` of a file in the repository."""
    return {"path": repository_path(path, root), "sha256": sha256_file(Path(path))}


def protocol_block(episodes: int | None, timesteps: int | None) -> dict[str, Any]:
    """The paper's protocol for 500 episodes and no timestep budget, else a declared budget."""
    name = "paper-500-episodes" if episodes == 500 and timesteps is None else "budget"
    return {"name": name, "episodes": episodes, "timesteps": timesteps}


def new_submission(
    result: Path,
    root: Path,
    *,
    method: str,
    submitter: str,
    contact: str,
    seeds: Sequence[int],
    episodes: int | None,
    timesteps: int | None,
    figures: Sequence[Path] = (),
    links: Sequence[tuple[str, str]] = (),
    description: str | None = None,
    date: datetime.date | None = None,
) -> dict[str, Any]:
    """The submission document (fields in CONTRIBUTING.md); ``date`` defaults to today (UTC)."""
    data: dict[str, Any] = {
        "schema_version": SUBMISSION_SCHEMA_VERSION,
        "method": {"name": method} if description is None else {"name": method, "description": description},
        "submitter": {"name": submitter, "contact": contact},
        "date": (date or datetime.datetime.now(datetime.timezone.utc).date()).isoformat(),
        "protocol": protocol_block(episodes, timesteps),
        "seeds": list(seeds),
        "result_file": file_reference(result, root),
    }
    if links:
        data["links"] = [{"label": label, "url": url} for label, url in links]
    if figures:
        data["figures"] = [
            {"kind": FIGURE_KINDS.get(Path(figure).stem, "other"), **file_reference(figure, root)}
            for figure in sorted(figures)
        ]
    return data
