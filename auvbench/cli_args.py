"""Command-line argument types shared by auvbench's and the baselines' CLIs."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from auvbench.scenarios import Scenario


def parse_env_kwarg(text: str) -> tuple[str, Any]:
    """``key=value`` of an ``--env-kwarg`` flag; the value is read as JSON (``3``, ``[0.2, 1.57]``), else kept as
    a string."""
    key, equals, value = text.partition("=")
    if not equals or not key.strip():
        raise argparse.ArgumentTypeError(f"--env-kwarg: expected key=value, got {text!r}")
    try:
        return key.strip(), json.loads(value)
    except json.JSONDecodeError:
        return key.strip(), value


def registered_scenario(text: str) -> Scenario:
    """A ``--scenario`` flag: a registered auvbench scenario (gym id or name; a bare name is its newest version),
    else argparse's one-line usage error naming the registered ones."""
    from auvbench.scenarios import get

    try:
        return get(text)
    except KeyError as error:
        raise argparse.ArgumentTypeError(str(error.args[0])) from None


def file_with_suffix(suffix: str) -> Callable[[str], Path]:
    """An ``--out`` flag's type: a path ending in ``suffix`` (``".png"``, any case), else argparse's one-line usage
    error, so a name the picture writer cannot encode is refused before the episode runs."""

    def parse(text: str) -> Path:
        path = Path(text)
        if path.suffix.lower() != suffix:
            raise argparse.ArgumentTypeError(f"{text} must be a {suffix} file")
        return path

    return parse
