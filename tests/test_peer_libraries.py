"""The README's "Use with other libraries" snippets, run as a user would (each in a fresh process and folder).

SB3, SubprocVecEnv with the ``auvbench:`` id form, rl-zoo3 with the project's configs, SuperSuit and TorchRL.
A snippet whose library is missing is skipped with its name (CI installs them: the ``peers`` extra).
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text()
SECTION = README.split("<!-- peer-snippets:start", 1)[1].split("<!-- peer-snippets:end -->", 1)[0]
SNIPPETS = re.findall(r"```python\n(.*?)```", SECTION, flags=re.DOTALL)
LIBRARIES = {"stable_baselines3": "stable_baselines3", "supersuit": "supersuit", "torchrl": "torchrl"}


def run(argv: list[str], cwd: Path, timeout: int = 600) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def snippet(word: str) -> str:
    (found,) = [code for code in SNIPPETS if word in code]
    return found


def run_snippet(code: str, folder: Path) -> None:
    for module in sorted(set(re.findall(r"^(?:from|import) (\w+)", code, flags=re.MULTILINE)) & set(LIBRARIES)):
        pytest.importorskip(module)
    path = folder / "snippet.py"
    path.write_text(code)
    done = run([sys.executable, str(path)], folder)
    assert done.returncode == 0, done.stderr[-3000:]


def test_the_section_holds_the_snippets() -> None:
    assert len(SNIPPETS) == 5  # SB3, make_vec_env, SubprocVecEnv, SuperSuit, TorchRL (rl-zoo3 is a shell command)
    assert "rl_zoo3.train" in SECTION


def test_sb3_snippet_logs_what_the_evaluator_reads(tmp_path) -> None:
    run_snippet(snippet("Monitor("), tmp_path)
    assert (tmp_path / "monitor.csv").read_text().splitlines()[1] == "r,l,t,is_success,layout_seed"
    argv = [sys.executable, "-m", "auvbench.evaluate", "agent.zip", "--scenario", "SingleObstacle", "--logs",
            "monitor.csv", "--no-progress", "--out", "result.json"]  # fmt: skip
    done = run(argv, tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "result.json").read_text())["logs"][0]["episodes"] >= 1


def test_make_vec_env_snippet_logs_every_env_in_one_file(tmp_path) -> None:
    run_snippet(snippet("auvbench.sb3"), tmp_path)
    lines = (tmp_path / "monitor.csv").read_text().splitlines()
    assert lines[1] == "r,l,t,is_success,layout_seed" and len(lines) > 2


def test_subprocess_workers_with_the_module_id_form(tmp_path) -> None:
    run_snippet(snippet("SubprocVecEnv"), tmp_path)


def test_supersuit_snippet(tmp_path) -> None:
    run_snippet(snippet("supersuit"), tmp_path)


def test_torchrl_snippet(tmp_path) -> None:
    """``GymEnv(id, num_envs=4)`` on gymnasium's AsyncVectorEnv (info_format="arrays") and the batched env."""
    pytest.importorskip("torchrl")  # imported under the snippet's main guard, so run_snippet does not see it
    run_snippet(snippet("torchrl"), tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("method", "algo", "evaluated_as"),
    [
        ("et-sac", "sac", "sac"),
        ("et-ppo", "ppo", "ppo"),
        ("et-sac-per", "sac", "sac-per"),
        ("et-sac-ere", "sac", "sac-ere"),
    ],
)
def test_rl_zoo3_trains_with_the_project_config_and_its_log_is_evaluated(method, algo, evaluated_as, tmp_path) -> None:
    """The README's rl-zoo3 command with a smoke budget; its Monitor log goes into ``evaluate --logs``. PER and ERE
    train with rl-zoo3's stock SAC, their buffer and callback from the config (the zip names the buffer)."""
    if importlib.util.find_spec("rl_zoo3") is None:  # not imported: importing rl_zoo3 patches gymnasium's TimeLimit
        pytest.skip("rl_zoo3 is not installed")
    config = REPO / "baselines" / "configs" / f"{method}.yml"
    small = ["learning_starts:100"] if algo == "sac" else ["n_steps:64", "batch_size:64"]
    argv = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", "auvbench/SingleObstacle-v0",
            "--gym-packages", "auvbench", "--conf-file", str(config), "--log-folder", "logs", "-n", "300",
            "--seed", "0", "--eval-freq", "-1", "--device", "cpu", "--hyperparams", *small]  # fmt: skip
    done = run(argv, tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    run_dir = tmp_path / "logs" / algo / "auvbench-SingleObstacle-v0_1"
    monitor = run_dir / "0.monitor.csv"
    assert monitor.read_text().splitlines()[1] == "r,l,t,is_success,layout_seed"
    argv = [sys.executable, "-m", "auvbench.evaluate", str(run_dir / "auvbench-SingleObstacle-v0.zip"),
            "--scenario", "SingleObstacle", "--logs", str(monitor), "--no-progress", "--json"]  # fmt: skip
    done = run(argv, tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["agents"][0]["algo"] == evaluated_as
