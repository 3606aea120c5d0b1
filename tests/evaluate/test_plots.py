"""The paper's figures from result documents (one PNG each; skipped when their data is absent)."""

from __future__ import annotations

import sys

import pytest
from helpers import constant_evaluation, controller_evaluation, three_logs

from auvbench.evaluate import plots
from auvbench.evaluate.result import AgentInfo, build_result

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def agents(n: int) -> list[AgentInfo]:
    return [AgentInfo(f"runs/seed{i}/agent.zip", None, "sac") for i in range(n)]


@pytest.mark.parametrize("scenario", ["MultiObstacle-v0", "DynamicObstacle-v0"])
def test_every_figure_of_a_fixed_scenario(tmp_path, scenario) -> None:
    evaluations = [controller_evaluation(scenario), constant_evaluation(scenario, 0.0)]
    result = build_result(evaluations, agents(2), three_logs(tmp_path))
    written = plots.save_figures(result, tmp_path / "figures")
    assert [p.name for p in written] == [
        "trajectories.png",
        "distances.png",
        "learning_curve.png",
        "steps_to_convergence.png",
    ]
    for path in written:
        assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10_000
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == sorted(p.name for p in written)


def test_random_scenario_without_logs_draws_nothing(tmp_path) -> None:
    result = build_result([constant_evaluation("RandomStatic-v0", 0.0, n_episodes=2)], agents(1))
    assert plots.save_figures(result, tmp_path) == []


def test_methods_are_compared_in_one_figure(tmp_path) -> None:
    logs = three_logs(tmp_path)
    results = {
        name: build_result([constant_evaluation("SingleObstacle-v0", 0.0)], agents(1), logs[i : i + 2])
        for i, name in enumerate(["ET-SAC", "ET-SAC-ERE"])
    }
    assert plots.plot_steps_to_convergence(results, tmp_path / "c.png").read_bytes()[:8] == PNG_MAGIC
    assert plots.plot_learning_curves(results, tmp_path / "l.png").read_bytes()[:8] == PNG_MAGIC


def test_missing_matplotlib_names_the_extra(monkeypatch, tmp_path) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    result = build_result([constant_evaluation("SingleObstacle-v0", 0.0)], agents(1))
    with pytest.raises(ImportError, match=r"pip install 'auvbench\[plot\]'"):
        plots.save_figures(result, tmp_path)


def test_random_scenario_trajectories_are_rolled_out_on_the_first_test_seeds(tmp_path) -> None:
    from auvbench.evaluate.test_seed_figure import plot_test_seed_trajectories

    straight = ("run 1: straight", lambda observation: [0.0])
    path = plot_test_seed_trajectories([straight], "RandomDynamic-v0", tmp_path / "t.png", seeds=[10_000, 10_001])
    assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10_000
    with pytest.raises(ValueError, match=r"auvbench/MultiObstacle-v0 is fixed"):
        plot_test_seed_trajectories([straight], "MultiObstacle-v0", tmp_path / "f.png")
    with pytest.raises(ValueError, match="policies must not be empty"):
        plot_test_seed_trajectories([], "RandomStatic-v0", tmp_path / "e.png")
