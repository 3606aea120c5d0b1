"""Fixtures of the leaderboard tests: a repository root in ``tmp_path`` and a submission factory."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from leaderboard_helpers import README_TEXT, save, submission

from auvbench.leaderboard.build import README


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    """A repository root with the leaderboard README (markers in place) and no submissions."""
    (tmp_path / README).parent.mkdir(parents=True)
    (tmp_path / README).write_text(README_TEXT, encoding="utf-8")
    return tmp_path


@pytest.fixture
def make_submission(repo: Path) -> Callable[..., tuple[Path, dict[str, Any]]]:
    """Factory: ``make_submission(name, edit=None, **metrics)`` writes a submission, returns (path, data).

    ``edit(data)`` may change the submission dict before it is written.
    """

    def make(name: str = "ET-SAC", edit: Callable[[dict[str, Any]], None] | None = None, **metrics: Any):
        data = submission(repo, name, **metrics)
        if edit is not None:
            edit(data)
        return save(repo, name.lower(), data), copy.deepcopy(data)

    return make
