"""Command-line argument types shared by auvbench's and the baselines' CLIs."""

from __future__ import annotations

import argparse
import json
from typing import Any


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
