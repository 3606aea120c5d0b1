"""``python -m auvbench.evaluate agent.zip`` without ``--scenario``: every current scenario that fits, one table."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest
from conftest import SCENARIO, train_agent

from auvbench.evaluate.__main__ import main
from auvbench.evaluate.summary import (
    HEADER,
    SummaryRow,
    current_scenarios,
    detection_rate,
    fitting_scenarios,
    format_table,
    summary_row,
)
from auvbench.scenarios import names

PAPER = ["auvbench/SingleObstacle-v0", "auvbench/MultiObstacle-v0", "auvbench/DynamicObstacle-v0"]
MAIN = ["auvbench/RandomStatic-v3", "auvbench/RandomDynamic-v3", "auvbench/RandomStaticHard-v3",
        "auvbench/RandomDynamicHard-v3"]  # fmt: skip


@pytest.fixture(scope="module")
def main_agent(tmp_path_factory: pytest.TempPathFactory):
    """A PPO agent of the main-track family (v3: 10 obstacle slots, observation dim 24)."""
    path = tmp_path_factory.mktemp("main") / "main.zip"
    return train_agent("ppo", {"net_arch": [16]}, path, steps=64, env=gym.make("auvbench/RandomStatic-v3"))


def table_rows(text: str) -> dict[str, list[str]]:
    """Scenario -> the other cells of a printed summary table."""
    lines = text.splitlines()
    assert lines[0].split("  ")[0].strip() == HEADER[0]
    return {line.split()[0]: line.split()[1:] for line in lines[2:-1]}


def test_current_scenarios_are_the_newest_version_of_each_name() -> None:
    current = [s.gym_id for s in current_scenarios()]
    assert current == PAPER + MAIN
    bases = {name.rpartition("-v")[0] for name in names()}
    assert len(current) == len(bases)


def test_a_paper_agent_fits_the_paper_scenarios_and_a_main_track_agent_the_main_track(agent_zips, main_agent) -> None:
    assert [s.gym_id for s in fitting_scenarios([agent_zips["sac_64x64"]])] == PAPER
    assert [s.gym_id for s in fitting_scenarios([main_agent])] == MAIN
    # env kwargs apply to every scenario: with one slot everywhere, the paper agent fits the main-track family too
    assert [s.gym_id for s in fitting_scenarios([agent_zips["sac_64x64"]], {"obstacle_slots": 1})] == PAPER + MAIN
    with pytest.raises(ValueError, match="no current scenario has the agents' observation shape"):
        fitting_scenarios([agent_zips["sac_64x64"]], {"obstacle_slots": 3})
    with pytest.raises(ValueError, match="different observation/action shapes"):
        fitting_scenarios([agent_zips["sac_64x64"], main_agent])


def test_no_scenario_prints_one_row_per_fitting_scenario_and_no_json(agent_zips, capsys) -> None:
    agents = [str(agent_zips["sac_64x64"]), str(agent_zips["ppo_default"])]
    assert main([*agents, "--no-progress"]) == 0
    out = capsys.readouterr().out
    rows = table_rows(out)
    assert list(rows) == PAPER
    assert all(cells[-1] == "1" for cells in rows.values())  # one episode per agent on a fixed scenario
    assert out.splitlines()[-1].startswith("2 agents")
    assert "{" not in out


def test_main_agent_summary_and_json_out(main_agent, tmp_path, capsys) -> None:
    out = tmp_path / "summary.json"
    assert main([str(main_agent), "--episodes", "3", "--no-progress", "--out", str(out)]) == 0
    rows = table_rows(capsys.readouterr().out)
    assert list(rows) == MAIN and all(cells[-1] == "3" for cells in rows.values())
    document = json.loads(out.read_text())
    assert [row["scenario"] for row in document["summary"]] == MAIN
    assert sorted(document["results"]) == sorted(MAIN)
    for row in document["summary"]:
        result = document["results"][row["scenario"]]
        assert row["success"] == result["per_agent"][0]["final_success"]
        assert row["episodes"] == 3 and row["agents"] == 1
        assert 0.0 <= row["detection_rate"] <= 1.0


def test_with_a_scenario_the_terminal_gets_the_table_and_the_file_the_result(agent_zips, tmp_path, capsys) -> None:
    out = tmp_path / "result.json"
    assert main([str(agent_zips["sac_64x64"]), "--scenario", SCENARIO, "--no-progress", "--out", str(out)]) == 0
    assert list(table_rows(capsys.readouterr().out)) == [SCENARIO]
    assert json.loads(out.read_text())["scenario"]["id"] == SCENARIO


def test_logs_and_plots_need_a_scenario(agent_zips, capsys) -> None:
    assert main([str(agent_zips["sac_64x64"]), "--plots", "figures", "--no-progress"]) == 1
    assert capsys.readouterr().err.strip() == (
        "auvbench.evaluate: error: --plots needs --scenario (logs and figures belong to one scenario)"
    )


def episode(trigger_rate: float) -> dict:
    return {"trigger_rate": trigger_rate}


def test_summary_row_means_over_agents_and_detection_is_any_trigger() -> None:
    result = {
        "scenario": {"id": "auvbench/X-v1"},
        "evaluation": {"episodes_per_agent": 4},
        "per_agent": [
            {"final_success": 0.5, "mean_min_clearance": 2.0,
             "episodes": [episode(0.0), episode(0.0025), episode(0.5), episode(0.0)]},
            {"final_success": 1.0, "mean_min_clearance": 4.0,
             "episodes": [episode(0.1), episode(0.1), episode(0.1), episode(0.1)]},
        ],
    }  # fmt: skip
    assert detection_rate(result["per_agent"][0]) == 0.5
    assert summary_row(result) == SummaryRow("auvbench/X-v1", 0.75, 3.0, 0.75, 4, 2)


def test_format_table_aligns_columns_and_marks_missing_clearance() -> None:
    text = format_table([SummaryRow("auvbench/A-v0", 1.0, None, 0.0, 1, 1), SummaryRow("auvbench/Bb-v1", 0.25, 1.5,
                                                                                       0.5, 100, 1)])  # fmt: skip
    lines = text.splitlines()
    assert len({len(line) for line in lines[:4]}) == 1
    assert lines[2].split() == ["auvbench/A-v0", "1.00", "-", "0.00", "1"]
    assert lines[3].split() == ["auvbench/Bb-v1", "0.25", "1.50", "0.50", "100"]
    assert lines[-1].startswith("1 agent;")
