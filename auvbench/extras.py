"""The optional extras and what each command needs: a missing one is named in one line with its install command.

``pip install auvbench`` installs the environments only; the tools that need more call :func:`require_extra`
before importing anything from an extra, so a user reads ``pip install "auvbench[eval]"`` instead of
``No module named 'torch'``. Tools that only make sense in a clone of the repository (they read or write its
``leaderboard/`` and ``docs/``) call :func:`require_checkout`.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

EXTRA_MODULES: dict[str, tuple[str, ...]] = {
    "train": ("stable_baselines3", "torch", "pandas", "tqdm", "yaml"),
    "plot": ("matplotlib",),
    "video": ("PIL",),
    "eval": ("stable_baselines3", "torch", "pandas", "tqdm", "scipy", "jsonschema", "matplotlib"),
    "onnx": ("onnx", "onnxruntime"),
    "ray": ("ray",),
    "peers": ("rl_zoo3", "supersuit", "torchrl"),
}
"""Extra -> the import names of its packages (``pyproject.toml``'s ``[project.optional-dependencies]``; a test
keeps them in step)."""

CHECKOUT_MARKERS = ("leaderboard/reference",)
"""Paths at the root of an auvbench checkout that the checkout-only tools read (the reference runs)."""


class MissingExtraError(ImportError):
    """A command needs packages of an extra that is not installed; the message says what to install."""


class NotACheckoutError(RuntimeError):
    """A checkout-only command was run outside a clone of the repository."""


def missing_modules(extra: str) -> list[str]:
    """The import names of ``extra``'s packages that are not installed."""
    if extra not in EXTRA_MODULES:
        raise ValueError(f"unknown extra {extra!r}; known: {sorted(EXTRA_MODULES)}")
    return [name for name in EXTRA_MODULES[extra] if importlib.util.find_spec(name) is None]


def missing_extra_message(tool: str, extra: str, missing: list[str]) -> str:
    """``"<tool> needs torch, yaml (not installed): pip install "auvbench[train]""``."""
    return f'{tool} needs {", ".join(missing)} (not installed): pip install "auvbench[{extra}]"'


def require_extra(extra: str, tool: str, *, exit_on_missing: bool = False) -> None:
    """Check that every package of ``extra`` is importable, before ``tool`` imports any of them.

    Raises :class:`MissingExtraError` naming the missing modules and the ``pip install`` line; with
    ``exit_on_missing`` (a command run as ``__main__``) prints that line to stderr and exits with status 1.
    """
    missing = missing_modules(extra)
    if not missing:
        return
    message = missing_extra_message(tool, extra, missing)
    if exit_on_missing:
        print(f"error: {message}", file=sys.stderr)
        raise SystemExit(1)
    raise MissingExtraError(message)


def is_checkout(root: str | Path) -> bool:
    """Whether ``root`` is the root of an auvbench checkout (``CHECKOUT_MARKERS`` all exist)."""
    root = Path(root)
    return all((root / marker).exists() for marker in CHECKOUT_MARKERS)


def require_checkout(root: str | Path, tool: str) -> Path:
    """``root`` resolved, or :class:`NotACheckoutError` saying that ``tool`` runs from a repository checkout."""
    resolved = Path(root).resolve()
    if not is_checkout(resolved):
        raise NotACheckoutError(
            f"{tool} works in a checkout of the auvbench repository and {resolved} is not one (no "
            f"{', '.join(m for m in CHECKOUT_MARKERS if not (resolved / m).exists())}): run it from the "
            "repository root (git clone, then cd into it) or give --root"
        )
    return resolved
