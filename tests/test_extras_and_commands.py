"""A newcomer's commands: ``--help`` everywhere, a missing extra named in one line, checkout-only tools say so."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from auvbench.extras import (
    EXTRA_MODULES,
    MissingExtraError,
    NotACheckoutError,
    missing_extra_message,
    require_checkout,
    require_extra,
)

REPO = Path(__file__).resolve().parents[1]
INTERNAL = {"auvbench.leaderboard.sandbox": "the sandbox's child process, started by the leaderboard, not by a user"}
"""Modules with a ``__main__`` block that are not commands, and why."""
COMMANDS = sorted(
    name
    for folder in ("auvbench", "baselines", "benchmarks")
    for path in (REPO / folder).rglob("*.py")
    if 'if __name__ == "__main__":' in path.read_text()
    and (name := ".".join(path.relative_to(REPO).with_suffix("").parts).removesuffix(".__main__")) not in INTERNAL
)
"""Every module of the checkout that runs as ``python -m`` (a user's command)."""


def run_python(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=300, env=env)


def test_the_commands_are_found() -> None:
    assert {"auvbench.evaluate", "auvbench.dynamics.behaviour", "baselines.train", "baselines.report"} <= set(COMMANDS)


@pytest.mark.parametrize("module", COMMANDS)
def test_every_command_answers_help(module: str) -> None:
    done = run_python("-m", module, "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage:"), done.stdout[:200]


def test_extra_modules_match_pyproject() -> None:
    tomllib = pytest.importorskip("tomllib")
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    import_names = {"stable-baselines3": "stable_baselines3", "pyyaml": "yaml", "pillow": "PIL", "rl-zoo3": "rl_zoo3"}
    for extra, modules in EXTRA_MODULES.items():
        declared = {re.split(r"[\[<>=]", requirement)[0].lower() for requirement in extras[extra]}
        assert set(modules) == {import_names.get(name, name) for name in declared}, extra


def test_require_extra_names_the_install_line(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "yaml", None)  # find_spec reports a module set to None as missing
    with pytest.raises(MissingExtraError) as error:
        require_extra("train", "python -m baselines.train")
    assert str(error.value) == 'python -m baselines.train needs yaml (not installed): pip install "auvbench[train]"'
    require_extra("plot", "a plot")  # present: nothing happens
    assert missing_extra_message("x", "eval", ["torch", "scipy"]) == (
        'x needs torch, scipy (not installed): pip install "auvbench[eval]"'
    )
    with pytest.raises(ValueError, match="unknown extra 'nope'"):
        require_extra("nope", "x")


def test_evaluate_without_torch_says_which_extra(tmp_path) -> None:
    code = "import sys; sys.modules['torch'] = None; from auvbench.evaluate.__main__ import main; sys.exit(main(['a']))"
    done = run_python("-c", code, cwd=tmp_path)
    assert done.returncode == 1
    assert done.stderr.splitlines() == [
        "auvbench.evaluate: error: python -m auvbench.evaluate needs torch (not installed): "
        'pip install "auvbench[eval]"'
    ]


def test_baselines_without_yaml_exit_with_one_line(tmp_path) -> None:
    """``python -m baselines.train`` with the eval extra only (no pyyaml): one line, status 1, no traceback."""
    code = "import runpy, sys; sys.modules['yaml'] = None; sys.argv = ['-m', '--help']; "
    code += "runpy._run_module_as_main('baselines.train')"
    done = run_python("-c", code, cwd=REPO)
    assert done.returncode == 1
    assert done.stderr.splitlines() == [
        'error: python -m baselines needs yaml (not installed): pip install "auvbench[train]"'
    ]


def test_importing_baselines_without_the_extra_raises_import_error(monkeypatch) -> None:
    code = "import sys; sys.modules['yaml'] = None; import baselines"
    done = run_python("-c", code, cwd=REPO)
    assert done.returncode == 1 and "MissingExtraError: python -m baselines needs yaml" in done.stderr


@pytest.mark.parametrize("module", ["baselines.report", "baselines.reference results"])
def test_checkout_only_tools_refuse_outside_a_checkout(module: str, tmp_path) -> None:
    done = run_python("-m", *module.split(), cwd=tmp_path)
    assert done.returncode == 1
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"error: python -m {module.split()[0]} works in a checkout of the auvbench repository")
    assert not (tmp_path / "docs").exists()


def test_require_checkout(tmp_path) -> None:
    assert require_checkout(REPO, "t") == REPO
    with pytest.raises(NotACheckoutError, match="no leaderboard/reference"):
        require_checkout(tmp_path, "t")
